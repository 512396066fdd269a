"""Atomic writes: a temporary file beside the target, flushed to disk and renamed over it.

``os.replace`` is atomic on POSIX, so a kill during the write leaves either the old
file or the new one, never a truncated one. A write that fails (full disk, a
file-size limit, a folder removed) raises one :class:`OSError` naming the file,
leaves the old file as it was and no temporary file behind. NetCDF files and
figures are built in memory and then written with plain file I/O, so the HDF5
library never sees a failed write (it cannot close such a file cleanly, and h5py
then crashes the interpreter at exit).
"""

from __future__ import annotations

import contextlib
import errno
import io
import os
import sys
import warnings
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any

from ._formats import ANIMATION_SUFFIXES, NETCDF_ENGINE
from ._temporaries import TEMPORARY_PREFIX, create_exclusive, host_tag, remove_stale_temporaries, temporary_stem

if TYPE_CHECKING:
    import xarray as xr
    from matplotlib.figure import Figure

__all__ = [
    "atomic_path",
    "write_dataset",
    "save_figure_atomic",
    "write_text_atomic",
    "save_animation_atomic",
    "ffmpeg_path",
]


def _io_failure(exc: BaseException) -> OSError | None:
    """``exc`` if it is an OSError, else the OSError it was raised in handling (a writer
    that fails while cleaning up after a failed write, as matplotlib's PDF backend does)."""
    seen: set[int] = set()
    current: BaseException | None = exc
    while current is not None and id(current) not in seen:
        if isinstance(current, OSError):
            return current
        seen.add(id(current))
        current = current.__cause__ or current.__context__
    return None


@contextlib.contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """A temporary path beside ``path``; on success it is flushed and renamed onto ``path``.

    The temporary file is created new (``O_EXCL | O_NOFOLLOW``, with the usual
    umask mode), never through a symbolic link. On any exception the temporary
    file is removed and ``path`` is untouched; a failure of the file system (an
    OSError, also one that the writer turned into another exception while
    cleaning up) is raised as one OSError naming ``path``. After a kill the
    temporary file stays (a hidden ``.saltation-<name>.<host>-<pid>-<random>.tmp``);
    the next write of ``path`` removes it (:func:`remove_stale_temporaries`).
    Renaming replaces a symbolic link at ``path`` itself, never its target.
    """
    import secrets

    target = Path(path)
    folder = target.parent if str(target.parent) else Path(".")
    remove_stale_temporaries(folder, name=target.name)
    prefix = f"{TEMPORARY_PREFIX}{temporary_stem(target.name)}.{host_tag()}-{os.getpid()}-"
    for attempt in range(100):
        tmp = folder / f"{prefix}{secrets.token_hex(4)}.tmp"
        try:
            os.close(create_exclusive(tmp))
            break
        except FileExistsError:  # a name taken (by chance, or a link planted there): draw another
            if attempt == 99:
                raise _named(FileExistsError(errno.EEXIST, os.strerror(errno.EEXIST)), target) from None
        except OSError as exc:
            raise _named(exc, target) from exc
    try:
        yield tmp
        fd = os.open(tmp, os.O_RDONLY | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        os.replace(tmp, target)
    except Exception as exc:
        with contextlib.suppress(OSError):
            tmp.unlink()
        failure = _io_failure(exc)
        if failure is None:
            raise
        raise _named(failure, target) from exc
    except BaseException:  # Ctrl-C: the old file stays, the temporary goes
        with contextlib.suppress(OSError):
            tmp.unlink()
        raise


def _named(exc: OSError, target: Path) -> OSError:
    """One OSError that names the file being written (not its temporary) and says what failed."""
    if exc.errno is None:
        return OSError(f"{exc}: {str(target)!r}")
    # The errno picks the subclass (PermissionError, FileNotFoundError, ...); the message is the
    # system's, without the HDF5 or zlib detail around it.
    return OSError(exc.errno, os.strerror(exc.errno), str(target))


def _write_bytes(data: bytes | memoryview, path: Path) -> None:
    # The temporary file atomic_path created: opened again without following a link, should one
    # have replaced it meanwhile. A buffered file retries short writes and raises on the failing one.
    fd = os.open(path, os.O_WRONLY | os.O_TRUNC | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0))
    with open(fd, "wb") as fh:
        fh.write(data)


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str]) -> Path:
    """Write ``ds`` as NetCDF-4 to ``path`` atomically; return the path.

    The file is built in memory (about the size of the data) and then written
    with plain file I/O, so that a failed write (full disk, file-size limit) is
    one OSError and leaves no half-closed HDF5 file behind. It is built by dask's
    local (synchronous) scheduler whatever distributed Client is the default: xarray
    would ask that cluster for a lock named after the in-memory file, which it
    does not know.
    """
    target = Path(path)
    local: Any = contextlib.nullcontext()
    if "dask" in sys.modules:  # a write never imports dask itself
        import dask

        local = dask.config.set(scheduler="synchronous")
    with local, warnings.catch_warnings():
        # Older dask warns that a local scheduler runs beside an active Client: here that is the point.
        warnings.filterwarnings("ignore", message="Running on a single-machine scheduler", category=UserWarning)
        data = ds.to_netcdf(engine=NETCDF_ENGINE)
    with atomic_path(target) as tmp:
        _write_bytes(data, tmp)
    return target


def save_figure_atomic(fig: Figure, path: str | os.PathLike[str], **savefig_kwargs: Any) -> Path:
    """Save ``fig`` to ``path`` atomically (format from the suffix); return the path.

    PDF and PostScript embed TrueType (Type 42) fonts, which journals accept and
    viewers render sharply, not matplotlib's default Type 3. The figure is
    rendered in memory and then written, so a failed write is one OSError.
    """
    import matplotlib

    target = Path(path)
    fmt = target.suffix.lower().lstrip(".")
    buffer = io.BytesIO()
    with matplotlib.rc_context({"pdf.fonttype": 42, "ps.fonttype": 42}):
        fig.savefig(buffer, format=fmt, **savefig_kwargs)
    with atomic_path(target) as tmp:
        _write_bytes(buffer.getbuffer(), tmp)
    return target


def write_text_atomic(text: str, path: str | os.PathLike[str]) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically; return the path."""
    target = Path(path)
    with atomic_path(target) as tmp:
        _write_bytes(text.encode("utf-8"), tmp)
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
    import subprocess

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
            os.close(create_exclusive(named))  # the writer then writes into saltation's own new file
            animation.save(str(named), writer=writer, dpi=dpi)
            os.replace(named, tmp)
        except subprocess.CalledProcessError as exc:
            # ffmpeg is another program: a write that fails there (SIGXFSZ, full disk) ends it.
            raise OSError(f"ffmpeg could not write the animation (exit status {exc.returncode})") from exc
        finally:
            with contextlib.suppress(OSError):
                named.unlink()
    return target
