"""Output files that a user can trust: checked before any work, written atomically.

Every file saltation writes goes through this module:

* :func:`check_output_path` runs before any computation, so a bad path costs
  nothing: the folder must exist and be writable, the suffix must fit the file
  kind, the path must not be a directory or a device, and an existing file of
  another kind is refused unless ``overwrite``.
* :func:`write_dataset` and :func:`save_figure_atomic` write to a temporary file
  in the destination folder, flush it to disk and rename it over the target
  (``os.replace`` is atomic on POSIX), so a kill during the write leaves either
  the old file or the new one, never a truncated one.
* :func:`provenance_attributes` gives the CF global attributes (Conventions,
  history, source with the package version) and every run parameter, plus
  ``saltation_file_kind``, which lets :func:`check_output_path` refuse to write
  one command's file over another's.
* :func:`check_output_dir` does for an output folder (``reproduce --out``) what
  :func:`check_output_path` does for a file; :func:`write_text_atomic` writes
  reports; :func:`progress_enabled` is the one rule for progress bars (stderr is
  a terminal and not ``--quiet``).

A new command that writes files (``saltation lattice``, the 2D commands) needs
only: ``check_output_path(out, option="--out", kind="<command>", overwrite=...)``
for each file before any work, ``provenance_attributes(..., kind="<command>")``
on its dataset, and :func:`write_dataset` / :func:`save_figure_atomic` to write.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import json
import os
import stat
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

__all__ = [
    "CF_CONVENTIONS",
    "NETCDF_ENGINE",
    "check_output_path",
    "write_dataset",
    "save_figure_atomic",
    "provenance_attributes",
    "attribute_value",
    "atomic_path",
    "check_output_dir",
    "write_text_atomic",
    "save_animation_atomic",
    "progress_enabled",
    "file_kind",
    "KIND_ATTRIBUTE",
    "FIGURE_SUFFIXES",
    "ANIMATION_SUFFIXES",
]

#: The CF version whose conventions the files follow.
CF_CONVENTIONS = "CF-1.10"
#: The paper every file's numbers refer to [KBH].
PAPER_REFERENCE = (
    "D. A. Kurtze, J. A. Both and D. C. Hong, Surface instability in windblown sand, Phys. Rev. E 61, 6750 (2000)"
)
#: NetCDF engine; h5netcdf needs no netCDF C library.
NETCDF_ENGINE: Literal["h5netcdf"] = "h5netcdf"
#: Global attribute naming the kind of a NetCDF file (the command that wrote it).
KIND_ATTRIBUTE = "saltation_file_kind"
#: Kind of a NetCDF file written by a saltation before file kinds existed: replaced without --overwrite.
LEGACY_KIND = "saltation (earlier version)"
#: Figure formats (matplotlib backends that need nothing beyond matplotlib).
FIGURE_SUFFIXES = (".png", ".pdf", ".svg")
#: Animation formats: GIF via pillow, MP4 via ffmpeg (imageio-ffmpeg ships one).
ANIMATION_SUFFIXES = (".gif", ".mp4")
#: Longest file name most file systems take (bytes).
NAME_MAX = 255
#: What a file of each suffix starts with, to recognise "a file of another kind".
_SIGNATURES: dict[str, tuple[bytes, ...]] = {
    ".nc": (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02"),
    ".png": (b"\x89PNG",),
    ".pdf": (b"%PDF",),
    ".svg": (b"<?xml", b"<svg"),
    ".gif": (b"GIF8",),
    ".mp4": (b"\x00\x00\x00",),
    ".html": (b"<!DOCTYPE html", b"<html"),
}


def check_output_path(
    path: str | os.PathLike[str],
    *,
    option: str = "--out",
    suffixes: tuple[str, ...] = (".nc",),
    overwrite: bool = False,
    kind: str | None = None,
) -> Path:
    """Check an output path before any work is done; return it as a :class:`~pathlib.Path`.

    Parameters
    ----------
    path : str or path-like
        The file to be written.
    option : str
        Name of the argument or CLI option, used in the error message.
    suffixes : tuple of str
        Allowed suffixes (lower case, with the dot).
    overwrite : bool
        Allow replacing an existing file that is not of the expected kind.
    kind : str, optional
        For NetCDF files: the kind this command writes (``"simulate"``,
        ``"branch"``, ...). An existing NetCDF file whose
        ``saltation_file_kind`` differs (or is missing) is refused unless
        ``overwrite``.

    Raises
    ------
    ValueError
        One line naming ``option`` and the path, for an empty path, a wrong
        suffix, a directory or device, a missing or read-only folder, or an
        existing file of another kind.
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"{option} must be a path, got {path!r}")
    text = os.fspath(path)
    if isinstance(text, bytes):
        raise TypeError(f"{option} must be a str path, got bytes {text!r}")
    if not text.strip():
        raise ValueError(f"{option} must name a file, got an empty path")
    if "\0" in text:
        raise ValueError(f"{option} must not contain a NUL character, got {text!r}")
    p = Path(text)  # as given: the path checked is the path written (the shell expands ~)
    if text.endswith(("/", os.sep)) or p.name in ("", ".", ".."):
        raise ValueError(f"{option} must name a file, not a folder; got {text!r}")
    if len(p.name.encode("utf-8", "surrogateescape")) > NAME_MAX:
        raise ValueError(f"{option} file name is longer than {NAME_MAX} bytes; got {text[:40]!r}...")
    suffix = p.suffix.lower()
    if suffix not in suffixes:
        raise ValueError(f"{option} must end in one of {', '.join(suffixes)}; got {text!r}")
    try:
        exists, link = p.exists(), p.is_symlink()
    except OSError as exc:  # e.g. a path component that is a file, or too long a path
        raise ValueError(f"{option} {text!r} cannot be used: {exc.strerror or exc}") from exc
    if exists or link:
        mode = p.stat().st_mode if exists else 0
        if stat.S_ISDIR(mode):
            raise ValueError(f"{option} {text!r} is a directory, not a file")
        if exists and not stat.S_ISREG(mode):
            raise ValueError(f"{option} {text!r} is not a regular file (a device or pipe); give a file path")
        if link and not exists:
            raise ValueError(f"{option} {text!r} is a broken symbolic link; remove it or choose another path")
        if not overwrite and not _is_kind(p, suffix):
            raise ValueError(
                f"{option} {text!r} exists and is not a {suffix} file written by saltation; "
                "remove it, choose another path, or pass --overwrite"
            )
        if not overwrite and kind is not None and suffix == ".nc":
            held = file_kind(p)
            if held != kind and held != LEGACY_KIND:
                what = f"a {held!r} file" if held else "a NetCDF file not written by this version of saltation"
                raise ValueError(
                    f"{option} {text!r} exists and is {what}, not a {kind!r} file; "
                    "remove it, choose another path, or pass --overwrite"
                )
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} does not exist; create it first")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} is not writable")
    return p


def _is_kind(path: Path, suffix: str) -> bool:
    signatures = _SIGNATURES.get(suffix)
    if signatures is None:
        return True
    try:
        with open(path, "rb") as fh:
            head = fh.read(16)
    except OSError:
        return False
    return len(head) == 0 or head.startswith(signatures)


def file_kind(path: str | os.PathLike[str]) -> str | None:
    """The ``saltation_file_kind`` of a NetCDF file, :data:`LEGACY_KIND` for a file of an earlier
    saltation (a ``saltation_version`` but no kind), or None (not NetCDF-4, unreadable, not saltation's)."""
    try:
        import h5netcdf

        with h5netcdf.File(os.fspath(path), "r") as f:
            value = f.attrs.get(KIND_ATTRIBUTE)
            legacy = value is None and "saltation_version" in f.attrs
    except Exception:  # any unreadable file is "not of this kind"
        return None
    if legacy:
        return LEGACY_KIND
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    return None if value is None else str(value)


def check_output_dir(
    path: str | os.PathLike[str],
    *,
    option: str = "--out",
    contents: tuple[str, ...] = (),
    overwrite: bool = False,
) -> Path:
    """Check an output folder before any work; return it (not created here).

    The folder may exist (then it must be a writable directory) or not (then
    its parent must be a writable directory). Files named in ``contents`` that
    the folder already holds are checked with :func:`check_output_path` (their
    suffix gives the kind: ``name.nc`` must be a NetCDF file).

    Raises
    ------
    ValueError
        One line naming ``option``.
    """
    if not isinstance(path, str | os.PathLike):
        raise TypeError(f"{option} must be a path, got {path!r}")
    text = os.fspath(path)
    if not str(text).strip():
        raise ValueError(f"{option} must name a folder, got an empty path")
    if "\0" in str(text):
        raise ValueError(f"{option} must not contain a NUL character, got {text!r}")
    p = Path(text)  # as given: the path checked is the path written (the shell expands ~)
    try:
        exists = p.exists()
    except OSError as exc:
        raise ValueError(f"{option} {text!r} cannot be used: {exc.strerror or exc}") from exc
    if exists:
        if not p.is_dir():
            raise ValueError(f"{option} {text!r} exists and is not a folder")
        if not os.access(p, os.W_OK | os.X_OK):
            raise ValueError(f"{option} folder {text!r} is not writable")
        for name in contents:
            target = p / name
            if target.exists() or target.is_symlink():
                suffix = Path(name).suffix.lower()
                check_output_path(target, option=f"{option} ({name})", suffixes=(suffix,), overwrite=overwrite)
        return p
    parent = p.parent
    if not parent.is_dir():
        raise ValueError(f"{option} {text!r}: folder {str(parent)!r} does not exist; create it first")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"{option} {text!r}: folder {str(parent)!r} is not writable")
    return p


def progress_enabled(quiet: bool = False, stream: Any = None) -> bool:
    """Whether to draw a progress bar: not ``quiet`` and ``stream`` (stderr) is a terminal."""
    stream = sys.stderr if stream is None else stream
    try:
        return not quiet and bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or odd stream
        return False


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path``; on success it is flushed and renamed onto ``path``.

    On any exception (or a kill) the temporary file is removed (or left as a
    hidden ``.*.tmp`` file) and ``path`` is untouched.
    """
    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=folder)
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        yield tmp
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        # mkstemp creates the file with mode 0600; give it the usual umask mode.
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write ``ds`` as NetCDF-4 to ``path`` atomically; return the path."""
    target = Path(path)
    with atomic_path(target) as tmp:
        ds.to_netcdf(tmp, engine=NETCDF_ENGINE)
    return target


def save_figure_atomic(fig: Figure, path: str | os.PathLike[str], **savefig_kwargs: Any) -> Path:
    """Save ``fig`` to ``path`` atomically (format from the suffix); return the path.

    PDF and PostScript embed TrueType (Type 42) fonts, which journals accept and
    viewers render sharply, not matplotlib's default Type 3.
    """
    import matplotlib

    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    with atomic_path(target) as tmp, matplotlib.rc_context({"pdf.fonttype": 42, "ps.fonttype": 42}):
        fig.savefig(tmp, format=fmt, **savefig_kwargs)
    return target


def write_text_atomic(text: str, path: str | os.PathLike[str]) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    target = Path(path)
    with atomic_path(target) as tmp:
        tmp.write_text(text, encoding="utf-8")
    return target


def ffmpeg_path() -> str | None:
    """An ffmpeg executable for MP4 animations (on PATH, or the one imageio-ffmpeg ships), or None."""
    import shutil

    found = shutil.which("ffmpeg")
    if found:
        return found
    try:
        import imageio_ffmpeg

        return str(imageio_ffmpeg.get_ffmpeg_exe())
    except Exception:  # not installed, or its binary missing
        return None


def save_animation_atomic(animation: Any, path: str | os.PathLike[str], *, fps: int = 15, dpi: int = 100) -> Path:
    """Save a :class:`matplotlib.animation.Animation` as GIF (pillow) or MP4 (ffmpeg), atomically."""
    import matplotlib
    from matplotlib import animation as manim

    target = Path(path)
    suffix = target.suffix.lower()
    if suffix == ".gif":
        writer: Any = manim.PillowWriter(fps=fps)
    elif suffix == ".mp4":
        exe = ffmpeg_path()
        if exe is None:
            raise ValueError("an .mp4 animation needs ffmpeg (pip install imageio-ffmpeg); write a .gif instead")
        matplotlib.rcParams["animation.ffmpeg_path"] = exe
        writer = manim.FFMpegWriter(fps=fps)
    else:
        raise ValueError(f"animation must end in one of {', '.join(ANIMATION_SUFFIXES)}; got {str(path)!r}")
    with atomic_path(target) as tmp:
        # The writer picks the format from the file name: give the temporary file the suffix.
        named = tmp.with_name(tmp.name + suffix)
        try:
            animation.save(str(named), writer=writer, dpi=dpi)
            os.replace(named, tmp)
        finally:
            with contextlib.suppress(OSError):
                named.unlink()
    return target


def attribute_value(value: Any) -> Any:
    """A NetCDF attribute value: numbers and strings as they are, the rest as JSON."""
    if value is None:
        return "none"
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.integer | np.floating):
        return value
    return json.dumps(value, default=str)


def provenance_attributes(
    command: str, parameters: dict[str, Any] | None = None, *, kind: str | None = None
) -> dict[str, Any]:
    """CF global attributes for a file written by ``command``, with every run parameter.

    Parameters
    ----------
    command : str
        What produced the file (the CLI command line or the API function).
    parameters : dict, optional
        Run parameters, stored as attributes (non-scalars as JSON).
    kind : str, optional
        The file kind (``saltation_file_kind``), checked by :func:`check_output_path`
        before the file is overwritten.
    """
    from . import __version__

    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CF_CONVENTIONS,
        "title": f"saltation: {command}",
        "history": f"{now} {command} (saltation {__version__}, Python {sys.version.split()[0]})",
        "source": f"saltation {__version__}",
        "saltation_version": __version__,
        "institution": "saltation (open-source toolkit)",
        "references": PAPER_REFERENCE,
    }
    if kind is not None:
        attrs[KIND_ATTRIBUTE] = kind
    for key, value in (parameters or {}).items():
        attrs.setdefault(str(key), attribute_value(value))
    return attrs
