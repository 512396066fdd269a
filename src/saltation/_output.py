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
  history, source with the package version) and every run parameter.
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
]

#: The CF version whose conventions the files follow.
CF_CONVENTIONS = "CF-1.10"
#: NetCDF engine; h5netcdf needs no netCDF C library.
NETCDF_ENGINE: Literal["h5netcdf"] = "h5netcdf"
#: What a file of each suffix starts with, to recognise "a file of another kind".
_SIGNATURES: dict[str, tuple[bytes, ...]] = {
    ".nc": (b"\x89HDF\r\n\x1a\n", b"CDF\x01", b"CDF\x02"),
    ".png": (b"\x89PNG",),
    ".pdf": (b"%PDF",),
    ".svg": (b"<?xml", b"<svg"),
    ".gif": (b"GIF8",),
}


def check_output_path(
    path: str | os.PathLike[str],
    *,
    option: str = "--out",
    suffixes: tuple[str, ...] = (".nc",),
    overwrite: bool = False,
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
    if not text.strip():
        raise ValueError(f"{option} must name a file, got an empty path")
    p = Path(text).expanduser()
    suffix = p.suffix.lower()
    if suffix not in suffixes:
        raise ValueError(f"{option} must end in one of {', '.join(suffixes)}; got {text!r}")
    if p.exists() or p.is_symlink():
        mode = p.stat().st_mode if p.exists() else 0
        if stat.S_ISDIR(mode):
            raise ValueError(f"{option} {text!r} is a directory, not a file")
        if p.exists() and not stat.S_ISREG(mode):
            raise ValueError(f"{option} {text!r} is not a regular file (a device or pipe); give a file path")
        if not overwrite and not _is_kind(p, suffix):
            raise ValueError(
                f"{option} {text!r} exists and is not a {suffix} file written by saltation; "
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
    """Save ``fig`` to ``path`` atomically (format from the suffix); return the path."""
    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    with atomic_path(target) as tmp:
        fig.savefig(tmp, format=fmt, **savefig_kwargs)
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


def provenance_attributes(command: str, parameters: dict[str, Any] | None = None) -> dict[str, Any]:
    """CF global attributes for a file written by ``command``, with every run parameter.

    Parameters
    ----------
    command : str
        What produced the file (the CLI command line or the API function).
    parameters : dict, optional
        Run parameters, stored as attributes (non-scalars as JSON).
    """
    from . import __version__

    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CF_CONVENTIONS,
        "title": f"saltation: {command}",
        "history": f"{now} {command} (saltation {__version__}, Python {sys.version.split()[0]})",
        "source": f"saltation {__version__}",
        "saltation_version": __version__,
        "references": "D. A. Kurtze, J. A. Both and D. C. Hong, Surface instability in windblown sand",
    }
    for key, value in (parameters or {}).items():
        attrs.setdefault(str(key), attribute_value(value))
    return attrs
