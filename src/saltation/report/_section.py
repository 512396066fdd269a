"""Report sections: what each computes (tasks) and how it is drawn (render), and where it writes.

A :class:`Section` is a name, ``tasks(quick)`` (the independent units of work
whose results it shows: :class:`saltation.sweeps.Job` and
:class:`saltation.sweeps.GridJob`) and ``render(store, doc, out)``, which reads
those results from the store (:class:`saltation.sweeps.TaskStore`), writes
headings, paragraphs, tables and figures into the document and files into the
output folder through :class:`ReportOutput`, and computes nothing. A study (such as
``saltation reproduce``) runs the tasks of its sections on one executor and
then renders them in order.

:meth:`ReportOutput.figure` draws a figure only when what it is drawn from
changed: each figure file's digest (of its inputs, the drawing code and the
versions of saltation and matplotlib) is kept in ``figures/.manifest.json`` with
the file's size and the SHA-256 of its bytes, so a rerun over a finished folder
writes no figure again, and draws again one whose file changed (a damaged PNG of
the same size, say). Every file is recorded in the folder's record of what
saltation wrote there (:class:`saltation._output.OwnedFolder`) before it is written. Given a ``saver`` (an
executor with ``submit``, such as the study's pool of workers), the figures are
drawn here and written there, side by side (:func:`save_figure_files`), while
the rest of the report is rendered.
"""

from __future__ import annotations

import functools
import hashlib
import json
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure as MplFigure

    from ..sweeps import GridJob, Job
    from ..sweeps._jobstore import TaskStore
    from ._document import ReportDocument

__all__ = ["FIGURE_MANIFEST", "ReportOutput", "Section", "digest", "file_sha256", "save_figure_files"]

#: The figure folder's record of what each figure file was drawn from.
FIGURE_MANIFEST = ".manifest.json"
#: Global attribute of a dataset written by :meth:`ReportOutput.dataset`: the digest of what it holds.
CONTENT_DIGEST = "saltation_content_digest"


def _held_digest(path: Path) -> str | None:
    """The content digest a NetCDF file carries, or None (no file, not readable, none)."""
    try:
        import h5netcdf

        with h5netcdf.File(str(path), "r") as f:
            value = f.attrs.get(CONTENT_DIGEST)
    except Exception:  # missing or unreadable: written again
        return None
    if isinstance(value, bytes):
        value = value.decode("ascii", "replace")
    return None if value is None else str(value)


@dataclass(frozen=True)
class Section:
    """One section of a report.

    Attributes
    ----------
    name : str
        Its name (``saltation reproduce --sections NAME,...``); also the folder of its stored jobs.
    title : str
        What it shows, in a few words.
    tasks : callable
        ``tasks(quick) -> tuple`` of :class:`~saltation.sweeps.Job` and
        :class:`~saltation.sweeps.GridJob`: everything the section's numbers come from.
    render : callable
        ``render(store, doc, out) -> dict`` of the files it wrote (name -> path):
        reads ``store`` (:class:`~saltation.sweeps.TaskStore`), writes into ``doc``
        (:class:`~saltation.report.ReportDocument`) and ``out`` (:class:`ReportOutput`).
    on_request : bool
        Computed only when asked for by name (``--sections NAME`` or ``all``), not in the
        default report: a study whose runs take far longer than the rest.
    """

    name: str
    title: str
    tasks: Callable[[bool], tuple[Job | GridJob, ...]]
    render: Callable[[TaskStore, ReportDocument, ReportOutput], Mapping[str, Path]]
    on_request: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not self.name.isidentifier():
            raise ValueError(f"name must be an identifier (letters, digits, _); got {self.name!r}")


# ------------------------------------------------------------------ digests
def _update(h: Any, obj: Any) -> None:
    import xarray as xr

    if isinstance(obj, xr.Dataset):
        for name in sorted(map(str, obj.variables)):
            h.update(f"<var {name}>".encode())
            _update(h, obj.variables[name])
        return
    if isinstance(obj, xr.DataArray | xr.Variable):
        h.update(repr(tuple(map(str, obj.dims))).encode())
        _update(h, np.asarray(obj.values))
        return
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind in "OUS":
            _update(h, obj.tolist())
            return
        a = np.ascontiguousarray(obj)
        h.update(f"<array {a.dtype.str} {a.shape}>".encode())
        h.update(a.tobytes())
        return
    if isinstance(obj, Mapping):
        h.update(b"<map>")
        for key in sorted(obj, key=str):
            h.update(repr(str(key)).encode())
            _update(h, obj[key])
        h.update(b"</map>")
        return
    if isinstance(obj, list | tuple):
        h.update(b"<seq>")
        for item in obj:
            _update(h, item)
        h.update(b"</seq>")
        return
    if isinstance(obj, float | np.floating):
        h.update(repr(float(obj)).encode() if math.isfinite(obj) else repr(str(float(obj))).encode())
        return
    if obj is None or isinstance(obj, bool | int | str | np.integer | np.bool_):
        h.update(repr(obj.item() if isinstance(obj, np.generic) else obj).encode())
        return
    if isinstance(obj, bytes):
        h.update(obj)
        return
    raise TypeError(f"a figure's inputs must be plain data, arrays or xarray objects; got {type(obj).__name__}")


def digest(obj: Any) -> str:
    """A SHA-256 of plain data, NumPy arrays and xarray objects (values and names, not attributes)."""
    h = hashlib.sha256()
    _update(h, obj)
    return h.hexdigest()


_SOURCE_DIGESTS: dict[str, str] = {}


def _source_digest(files: tuple[str, ...]) -> str:
    key = "\0".join(files)
    if key not in _SOURCE_DIGESTS:
        h = hashlib.sha256()
        for f in files:
            try:
                h.update(Path(f).read_bytes())
            except OSError:
                h.update(f.encode())
        _SOURCE_DIGESTS[key] = h.hexdigest()
    return _SOURCE_DIGESTS[key]


def _drawing_code(draw: Callable[..., Any]) -> tuple[str, ...]:
    """Source files a figure depends on: the module of ``draw`` and saltation.figures."""
    import inspect

    from .. import figures

    files = sorted(str(p) for p in Path(figures.__file__).parent.glob("*.py"))
    while isinstance(draw, functools.partial):
        draw = draw.func
    module = inspect.getmodule(draw)
    own = getattr(module, "__file__", None)
    return tuple(files + ([own] if own else []))


def file_sha256(path: str | Path) -> str | None:
    """The SHA-256 of the bytes of the file ``path``, or None if it cannot be read."""
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    return h.hexdigest()


def save_figure_files(figure: bytes, paths: list[str], dpi: int) -> list[tuple[int, str | None]]:
    """Write a pickled figure to each of ``paths`` (format from the suffix, atomically).

    Returns each file's size and the SHA-256 of its bytes (:func:`file_sha256`).
    A module-level function so that a worker process can run it.
    """
    import pickle

    from .._output import save_figure_atomic

    fig = pickle.loads(figure)
    written = []
    for path in paths:
        save_figure_atomic(fig, path, dpi=dpi)
        written.append((Path(path).stat().st_size, file_sha256(path)))
    return written


# ------------------------------------------------------------------ the output folder
@dataclass
class ReportOutput:
    """Where a report's sections write: the folder, its figures (drawn only when changed), its datasets.

    Attributes
    ----------
    folder : Path
        The output folder; figures go into ``folder / "figures"``.
    quick : bool
        The study's small grid (sections may show less).
    options : dict
        What the study hands its sections besides the store (printed values, ...).
    files : dict
        Name -> path of every file written or kept up to date, in order.
    saver : executor, optional
        Where figures are written (``saver.submit(save_figure_files, ...)``); default here, at once.
        Call :meth:`wait` (or :meth:`flush`) before reading them.
    """

    folder: Path
    quick: bool = False
    options: dict[str, Any] = field(default_factory=dict)
    files: dict[str, Path] = field(default_factory=dict)
    saver: Any = None
    #: Figures drawn in this run / kept from an earlier one (their inputs unchanged).
    drawn: list[str] = field(default_factory=list)
    kept: list[str] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.folder = Path(self.folder)
        self._manifest_path = self.folder / "figures" / FIGURE_MANIFEST
        self._manifest: dict[str, list[Any]] = {}
        try:
            held = json.loads(self._manifest_path.read_text(encoding="utf-8"))
            if isinstance(held, dict):
                # [digest of what it shows, size, SHA-256 of the file's bytes]; an entry without the
                # file's checksum (an earlier version's) vouches for nothing: that figure is drawn again.
                self._manifest = {str(k): list(v) for k, v in held.items() if isinstance(v, list) and len(v) == 3}
        except (OSError, ValueError):  # none yet, or unreadable: every figure is drawn
            pass
        from .._output import OwnedFolder

        #: The folder's record of what saltation wrote there: every file is recorded before it is written.
        self.owned = OwnedFolder(self.folder)
        #: One line per figure drawn again because its file's bytes changed since it was written.
        self.notes: list[str] = []
        self._dirty = False
        self._pending: list[tuple[Any, list[Path], str]] = []

    def relative(self, path: Path) -> str:
        """``path`` as the report refers to it (relative to :attr:`folder`)."""
        return Path(path).relative_to(self.folder).as_posix()

    def dataset(self, name: str, ds: Any) -> Path:
        """Write ``ds`` as ``folder/name`` (NetCDF, atomically) unless the file holds it already; return its path.

        The file carries the digest of what it holds (variables, coordinates, attributes
        but the time stamp of its history) as ``saltation_content_digest``: a rerun
        over the same results keeps the file as it is.
        """
        from .._output import write_dataset

        attrs = {k: v for k, v in ds.attrs.items() if k != "history"}
        stamp = digest({"data": ds, "attrs": {k: attrs[k] for k in sorted(attrs)}})
        path = self.folder / name
        if _held_digest(path) != stamp:
            self.folder.mkdir(parents=True, exist_ok=True)
            self.owned.claim(name)
            ds = ds.copy()
            ds.attrs[CONTENT_DIGEST] = stamp
            write_dataset(ds, path)
        self.files[name] = path
        return path

    def figure(
        self,
        stem: str,
        draw: Callable[[], MplFigure],
        *,
        inputs: Any,
        formats: tuple[str, ...] = ("png",),
        dpi: int = 150,
    ) -> Path:
        """The figure ``figures/<stem>.<format>`` for each format; return the first file's path.

        ``draw()`` makes the figure; it is called only if ``inputs`` (plain data,
        arrays, xarray objects: everything the figure shows), the drawing code,
        the formats or ``dpi`` changed since the files were written, or a file
        is missing.
        """
        from .._output import save_figure_atomic

        figdir = self.folder / "figures"
        names = [f"{stem}.{fmt}" for fmt in formats]
        stamp = digest(
            {
                "inputs": inputs,
                "code": _source_digest(_drawing_code(draw)),
                "versions": _versions(),
                "dpi": int(dpi),
                "formats": list(formats),
            }
        )
        paths = [figdir / n for n in names]
        if all(self._fresh(p, stamp) for p in paths):
            self.kept.append(stem)
        else:
            figdir.mkdir(parents=True, exist_ok=True)
            self.owned.claim(*(f"figures/{n}" for n in names))
            fig = draw()
            data = self._pickled(fig) if self.saver is not None else None
            if data is not None:
                future = self.saver.submit(save_figure_files, data, [str(p) for p in paths], int(dpi))
                self._pending.append((future, paths, stamp))
            else:
                for p in paths:
                    save_figure_atomic(fig, p, dpi=dpi)
                    self._manifest[p.name] = [stamp, p.stat().st_size, file_sha256(p)]
                    self._dirty = True
            self.drawn.append(stem)
        for n, p in zip(names, paths, strict=True):
            self.files[n] = p
        return paths[0]

    @staticmethod
    def _pickled(fig: Any) -> bytes | None:
        """The figure pickled for a worker, or None if it holds what cannot be pickled (it is written here)."""
        import pickle

        try:
            return pickle.dumps(fig)
        except (pickle.PicklingError, AttributeError, TypeError):  # a secondary axis of local functions, say
            return None

    def _fresh(self, path: Path, stamp: str) -> bool:
        """Whether ``path`` was drawn from ``stamp`` and its bytes are those written then (size and SHA-256)."""
        held = self._manifest.get(path.name)
        if held is None or held[0] != stamp:
            return False
        try:
            if not path.stat().st_size == held[1] > 0:
                return False
        except OSError:
            return False
        if file_sha256(path) != held[2]:
            self.notes.append(f"figure {str(path)!r} changed since it was written (its checksum); drawing it again")
            return False
        return True

    def wait(self) -> None:
        """Wait for the figures being written by the saver (a failed write raises here)."""
        pending, self._pending = self._pending, []
        for future, paths, stamp in pending:
            for path, (size, sha) in zip(paths, future.result(), strict=True):
                self._manifest[path.name] = [stamp, int(size), sha]
                self._dirty = True

    def flush(self) -> None:
        """Wait for the figures being written, then write the figure manifest (atomically) if one changed."""
        from .._output import write_text_atomic

        self.wait()
        if not self._dirty:
            return
        self._manifest_path.parent.mkdir(parents=True, exist_ok=True)
        self.owned.claim(f"figures/{FIGURE_MANIFEST}")
        # Only entries of files that exist: a manifest never vouches for a missing figure.
        held = {n: v for n, v in sorted(self._manifest.items()) if (self._manifest_path.parent / n).is_file()}
        write_text_atomic(json.dumps(held, indent=0) + "\n", self._manifest_path)
        self._dirty = False


def _versions() -> list[str]:
    import matplotlib

    from .._output import package_version

    return [package_version(), matplotlib.__version__]
