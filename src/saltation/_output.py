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
* A write that fails (full disk, a file-size limit, a folder removed) raises
  one :class:`OSError` naming the file, leaves the old file as it was and no
  temporary file behind. NetCDF files and figures are built in memory and then
  written with plain file I/O, so the HDF5 library never sees a failed write
  (it cannot close such a file cleanly, and h5py then crashes the interpreter
  at exit).
* :func:`output_lock` holds an advisory lock on an output folder for one run
  (``reproduce``, a sweep): a second run into the same folder is refused at
  once (:class:`OutputInUseError`, a ValueError: exit status 2, nothing
  written) with the pid and command line of the run that holds it. The lock
  dies with its process, also on ``kill -9``.
* :func:`remove_stale_temporaries` removes the temporary files of writes that a
  kill interrupted (only names of :func:`atomic_path`'s pattern).

A new command that writes files (``saltation lattice``, the 2D commands) needs
only: ``check_output_path(out, option="--out", kind="<command>", overwrite=...)``
for each file before any work, ``provenance_attributes(..., kind="<command>")``
on its dataset, and :func:`write_dataset` / :func:`save_figure_atomic` to write.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import errno
import io
import json
import os
import re
import socket
import stat
import sys
import tempfile
import warnings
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
    "output_lock",
    "OutputInUseError",
    "remove_stale_temporaries",
    "remove_stale_zarr_temporaries",
    "LOCK_NAME",
    "MANIFEST_NAME",
    "OwnedFolder",
    "check_owned_folder",
    "create_exclusive",
    "is_temporary",
    "text_value",
    "TEMPORARY_PATTERN",
    "TEMPORARY_PREFIX",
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
    _check_encodable(text, option)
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
            if held != kind:
                what = f"a {held!r} file" if held else "a NetCDF file not written by this version of saltation"
                raise ValueError(
                    f"{option} {text!r} exists and is {what}, not a {kind!r} file; "
                    "remove it, choose another path, or pass --overwrite"
                )
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} does not exist; create it first")
    if not _can_create_in(folder):
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} is not writable")
    return p


def _can_create_in(folder: Path) -> bool:
    """Whether a file can be created in ``folder``: the permission bits, and for root (whom
    ``os.access`` always lets write) or a virtual file system (``/proc``), a real exclusive
    creation of a probe file, removed at once; the folder's times are put back, so the check
    leaves it as it was."""
    if not os.access(folder, os.W_OK | os.X_OK):
        return False
    try:
        before = os.stat(folder)
        fd, name = tempfile.mkstemp(prefix=".saltation-probe.", dir=folder)
    except OSError:
        return False
    os.close(fd)
    with contextlib.suppress(OSError):
        os.unlink(name)
    with contextlib.suppress(OSError):
        os.utime(folder, ns=(before.st_atime_ns, before.st_mtime_ns))
    return True


def _check_encodable(text: str, option: str) -> None:
    """Refuse a path the file system cannot name (a character its encoding lacks), before any work.

    A name given on the command line always can be (its bytes come back as they
    were); one given in Python as text under a C locale may not.
    """
    try:
        os.fsencode(text)
    except UnicodeEncodeError as exc:
        bad = text[exc.start : exc.end]
        raise ValueError(
            f"{option} {text_value(text)!r} cannot be named on this file system: its encoding "
            f"({sys.getfilesystemencoding()}) has no {bad!r}; choose another name, or run under a UTF-8 locale"
        ) from None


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
    """The ``saltation_file_kind`` of a NetCDF file, or None (not NetCDF-4, unreadable, not saltation's)."""
    try:
        import h5netcdf

        with h5netcdf.File(os.fspath(path), "r") as f:
            value = f.attrs.get(KIND_ATTRIBUTE)
    except Exception:  # any unreadable file is "not of this kind"
        return None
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
    _check_encodable(str(text), option)
    p = Path(text)  # as given: the path checked is the path written (the shell expands ~)
    try:
        exists = p.exists()
    except OSError as exc:
        raise ValueError(f"{option} {text!r} cannot be used: {exc.strerror or exc}") from exc
    if exists:
        if not p.is_dir():
            raise ValueError(f"{option} {text!r} exists and is not a folder")
        if not _can_create_in(p):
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
    if not _can_create_in(parent):
        raise ValueError(f"{option} {text!r}: folder {str(parent)!r} is not writable")
    return p


def progress_enabled(quiet: bool = False, stream: Any = None) -> bool:
    """Whether to draw a progress bar: not ``quiet`` and ``stream`` (stderr) is a terminal."""
    stream = sys.stderr if stream is None else stream
    try:
        return not quiet and bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or odd stream
        return False


#: Longest part (bytes) of a target's name kept in its temporary file's name, so that the
#: temporary name (prefix, host, pid, random part, suffixes) stays within NAME_MAX.
_TEMPORARY_NAME_MAX = 160
#: What every temporary file of :func:`atomic_path` starts with: no other program's names do.
TEMPORARY_PREFIX = ".saltation-"
#: Names of the temporary files of :func:`atomic_path`:
#: ``.saltation-<name>.<host>-<pid>-<random>.tmp``, with the animation's suffix appended
#: while its writer runs (``.tmp.gif``).
TEMPORARY_PATTERN = re.compile(
    r"^\.saltation-(?P<name>.+)\.(?P<host>[A-Za-z0-9_]{1,16})-(?P<pid>[0-9]{1,10})-[0-9a-f]{8}\.tmp(?:\.gif|\.mp4)?$"
)
#: Temporary files of zarr's own atomic chunk writes (``<chunk>.<32 hex digits>.partial``).
ZARR_TEMPORARY_PATTERN = re.compile(r"^.*\.[0-9a-f]{32}\.partial$")
#: Flags of every file saltation creates: a new file (never an existing one, never through a symbolic link).
_CREATE_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)


def _host_tag() -> str:
    host = re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname())[:16]
    return host or "host"


def _temporary_stem(name: str) -> str:
    # Cut in the file system's bytes (what NAME_MAX counts), and given back as the file system
    # decodes them: a name that is not UTF-8, or a C locale, gives a name the system takes.
    return os.fsdecode(os.fsencode(name)[:_TEMPORARY_NAME_MAX])


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except (PermissionError, OverflowError):  # another user's process, or not a pid at all
        return True
    return True


def is_temporary(name: str) -> bool:
    """Whether ``name`` is the name of one of saltation's temporary files (:data:`TEMPORARY_PATTERN`)."""
    return TEMPORARY_PATTERN.match(name) is not None


def remove_stale_temporaries(
    folder: str | os.PathLike[str], *, name: str | None = None, locked: bool = False
) -> list[Path]:
    """Remove the temporary files that killed writes left in ``folder``; return them.

    Only saltation's own names (:data:`TEMPORARY_PATTERN`: the prefix
    ``.saltation-``, a host and a pid) are touched, only regular files, only in
    ``folder`` itself (not below it): every other file is left alone, whatever
    its name. A temporary file of this host is stale when its process is gone
    (a running one, this process included, is writing it). With ``locked`` (the
    caller holds :func:`output_lock` on ``folder``, so no other run writes
    there) those of other hosts, whose pids cannot be checked here, are stale too.

    Parameters
    ----------
    folder : path
        The folder to clean (a missing folder holds nothing).
    name : str, optional
        Only the temporary files of this target file name.
    locked : bool
        The caller holds the folder's lock.
    """
    folder = Path(folder)
    try:
        entries = list(os.scandir(folder))
    except OSError:  # missing, or unreadable: nothing to clean
        return []
    host = _host_tag()
    removed = []
    for entry in entries:
        match = TEMPORARY_PATTERN.match(entry.name)
        if match is None or (name is not None and match["name"] != _temporary_stem(name)):
            continue
        pid = int(match["pid"])
        if match["host"] != host:
            stale = locked
        else:
            stale = pid != os.getpid() and not _alive(pid)
        try:
            if stale and entry.is_file(follow_symlinks=False):
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:  # gone meanwhile, or not ours to remove
            continue
    return removed


def remove_stale_zarr_temporaries(store: str | os.PathLike[str]) -> list[Path]:
    """Remove the temporary chunk files (``*.<hex>.partial``) that a kill left in a Zarr store.

    Call only with the store's :func:`output_lock` held: zarr names them without a pid.
    """
    removed = []
    for root, _, files in os.walk(store):
        for file in files:
            if ZARR_TEMPORARY_PATTERN.match(file):
                path = Path(root, file)
                with contextlib.suppress(OSError):
                    path.unlink()
                    removed.append(path)
    return removed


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


def create_exclusive(path: str | os.PathLike[str], mode: int = 0o666) -> int:
    """Create the new file ``path`` and return its descriptor (open for writing).

    ``O_EXCL | O_NOFOLLOW``: an existing file, or a symbolic link (even one to a
    missing file), is FileExistsError; nothing is ever written through a link.
    """
    return os.open(path, _CREATE_FLAGS, mode)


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
    prefix = f"{TEMPORARY_PREFIX}{_temporary_stem(target.name)}.{_host_tag()}-{os.getpid()}-"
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


class OutputInUseError(ValueError):
    """Another run holds the lock of an output folder (:func:`output_lock`).

    A ValueError: like every refusal before any work, the CLI prints one line and exits with status 2.
    """


#: Name of the lock file :func:`output_lock` holds in an output folder.
LOCK_NAME = ".saltation.lock"


def _lock_holder(lock: Path) -> str:
    try:
        lines = lock.read_text(encoding="utf-8", errors="replace").splitlines()
    except OSError:
        lines = []
    if len(lines) >= 2 and lines[0].strip().isdigit():
        return f"pid {lines[0].strip()}: {lines[1].strip()}"
    return "a process that has not yet said which"


@contextlib.contextmanager
def output_lock(
    folder: str | os.PathLike[str], *, name: str = LOCK_NAME, what: str = "output folder"
) -> Iterator[Path]:
    """Hold an advisory lock (``flock``) on ``folder`` for the duration of the block.

    The folder is created if missing. The lock file ``folder/name`` records the
    pid and command line of the holder; it stays in the folder (removing it
    would let a third run lock a new file while the second still holds the
    old). The operating system releases the lock when the process ends, also on
    ``kill -9``. A file system without locks (some network file systems) is run
    on without one.

    Raises
    ------
    OutputInUseError
        At once, if another process holds the lock: one line naming the folder
        and the other run's pid and command.
    """
    import fcntl

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    lock = folder / name
    # Never through a symbolic link (O_NOFOLLOW), never blocking on a pipe put there (O_NONBLOCK).
    flags = os.O_RDWR | os.O_CREAT | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
    try:
        fd = os.open(lock, flags, 0o666)
    except OSError as exc:
        if exc.errno in (errno.ELOOP, errno.EMLINK) or lock.is_symlink():
            raise ValueError(
                f"{what} {str(folder)!r}: its lock file {name!r} is a symbolic link, not saltation's lock; "
                "remove it, or choose another folder"
            ) from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise ValueError(
            f"{what} {str(folder)!r}: its lock file {name!r} is not a regular file; remove it, or choose another folder"
        )
    try:
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            raise OutputInUseError(
                f"{what} {str(folder)!r} is in use by another saltation run ({_lock_holder(lock)}); "
                "wait for it to finish, or choose another folder"
            ) from None
        except OSError:  # no locks on this file system: go on without
            pass
        with contextlib.suppress(OSError):  # who holds it; a failed note (full disk) does not stop the run
            os.ftruncate(fd, 0)
            command = " ".join([Path(sys.argv[0]).name, *sys.argv[1:]]) if sys.argv and sys.argv[0] else "python"
            os.pwrite(fd, f"{os.getpid()}\n{' '.join(command.split())}\n".encode(errors="replace"), 0)
        yield lock
    finally:
        os.close(fd)  # releases the lock


#: Name of the record, in an output folder, of the files saltation wrote there (:class:`OwnedFolder`).
MANIFEST_NAME = ".saltation-manifest.json"


def _read_nofollow(path: Path) -> bytes | None:
    """The bytes of the regular file ``path`` (not through a symbolic link), or None."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0))
    except OSError:
        return None
    try:
        if not stat.S_ISREG(os.fstat(fd).st_mode):
            return None
        with open(fd, "rb", closefd=False) as fh:
            return fh.read()
    except OSError:
        return None
    finally:
        os.close(fd)


class OwnedFolder:
    """What saltation owns in an output folder: the files and folders it wrote there.

    The record is the hidden JSON file :data:`MANIFEST_NAME` in the folder,
    written atomically. A name is recorded *before* its file is first written
    (:meth:`claim`), so that a run killed during any write leaves a folder that
    a rerun recognises as its own. A recorded folder (a *tree*, such as the
    stores' ``sweeps``) is saltation's with everything below it.

    A file is *foreign* (:meth:`foreign`) if the record does not list it: the
    user's notes, a report of their own, a symbolic link (saltation never makes
    one), a pipe. The lock file, the record itself and saltation's own
    temporary files (:data:`TEMPORARY_PATTERN`) are never foreign. Files the
    user let a run write beside (``--overwrite``) are recorded as accepted
    (:meth:`accept_foreign`): left alone, and not asked about again.
    """

    def __init__(self, folder: str | os.PathLike[str]) -> None:
        self.folder = Path(folder)
        self.path = self.folder / MANIFEST_NAME
        self.files: set[str] = set()
        self.trees: set[str] = set()
        self.accepted: set[str] = set()
        self._load()

    def _load(self) -> None:
        raw = _read_nofollow(self.path)
        try:
            held = json.loads(raw.decode("utf-8")) if raw is not None else {}
        except ValueError:  # a damaged record vouches for nothing: every file is foreign until --overwrite
            held = {}
        if not isinstance(held, dict):
            held = {}
        for attr in ("files", "trees", "accepted"):
            names = held.get(attr, [])
            if isinstance(names, list):
                getattr(self, attr).update(str(n) for n in names if isinstance(n, str))

    def owns(self, name: str) -> bool:
        """Whether the relative path ``name`` (``/``-separated) is saltation's."""
        parts = name.split("/")
        return name in self.files or any("/".join(parts[:i]) in self.trees for i in range(1, len(parts) + 1))

    def foreign(self, *, first: bool = True) -> list[str]:
        """The files in the folder saltation did not write (relative paths, sorted); only the first if ``first``."""
        found: list[str] = []

        def walk(folder: Path, prefix: str) -> bool:
            try:
                entries = sorted(os.scandir(folder), key=lambda e: e.name)
            except OSError:  # unreadable: nothing listed (the write there fails later, naming it)
                return False
            for entry in entries:
                rel = prefix + entry.name
                try:
                    is_dir = entry.is_dir(follow_symlinks=False)
                    is_file = entry.is_file(follow_symlinks=False)
                except OSError:
                    is_dir = is_file = False
                if is_dir:
                    if rel not in self.trees and walk(Path(entry.path), rel + "/"):
                        return True
                    continue
                ours = is_file and (
                    self.owns(rel)
                    or rel in self.accepted
                    or (not prefix and entry.name in (LOCK_NAME, MANIFEST_NAME))
                    or is_temporary(entry.name)
                )
                if not ours:  # also a link or a pipe under one of saltation's names: it never makes one
                    found.append(rel)
                    if first:
                        return True
            return False

        if self.folder.is_dir():
            walk(self.folder, "")
        return found

    def _save(self) -> None:
        # Merge with what is on disk: another OwnedFolder of the same folder in this run may have recorded more.
        disk = OwnedFolder.__new__(OwnedFolder)
        disk.folder, disk.path = self.folder, self.path
        disk.files, disk.trees, disk.accepted = set(), set(), set()
        disk._load()
        self.files |= disk.files
        self.trees |= disk.trees
        self.accepted = (self.accepted | disk.accepted) - self.files
        record = {
            "saltation_manifest": 1,
            "about": "the files saltation wrote into this folder; any other file here is the user's",
            "trees": sorted(self.trees),
            "files": sorted(self.files),
            "accepted": sorted(self.accepted),
        }
        self.folder.mkdir(parents=True, exist_ok=True)
        write_text_atomic(json.dumps(record, indent=1) + "\n", self.path)

    def claim(self, *names: str, trees: tuple[str, ...] = ()) -> None:
        """Record ``names`` (files) and ``trees`` (folders), relative to the folder, before writing them."""
        files = {n for n in names if not self.owns(n)}
        new_trees = set(trees) - self.trees
        if not files and not new_trees and self.path.is_file():
            return
        self.files |= files
        self.trees |= new_trees
        self._save()

    def accept_foreign(self) -> list[str]:
        """Record every foreign file as accepted (the user passed ``--overwrite``); return them."""
        found = self.foreign(first=False)
        if found or not self.path.is_file():
            self.accepted |= set(found)
            self._save()
        return found


def check_owned_folder(path: str | os.PathLike[str], *, option: str = "--out", overwrite: bool = False) -> Path:
    """Refuse an output folder that holds a file saltation did not write (:class:`OwnedFolder`), unless ``overwrite``.

    Run before any work. A missing or empty folder, or one that holds only what
    saltation wrote (a finished run, or one killed mid-way), passes.

    Raises
    ------
    ValueError
        One line naming ``option`` and the first foreign file.
    """
    folder = Path(path)
    if overwrite:
        return folder
    found = OwnedFolder(folder).foreign()
    if found:
        raise ValueError(
            f"{option} {str(folder)!r} holds {found[0]!r}, which saltation did not write there (its record "
            f"{MANIFEST_NAME} does not list it); move it away, choose another folder, or pass --overwrite"
        )
    return folder


def text_value(text: str) -> str:
    """``text`` as a string that UTF-8 can encode (a NetCDF attribute, a JSON file, a terminal line).

    A file name the system gave in bytes that are not UTF-8 (``$'\\xff.nc'``, or any
    non-ASCII name under a C locale) reaches Python with surrogates
    (``surrogateescape``): its bytes are decoded again as UTF-8, and the bytes that
    are not UTF-8 are written as ``\\xff``, so the name stays readable and the write
    does not fail.
    """
    if text.isascii():
        return text
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def attribute_value(value: Any) -> Any:
    """A NetCDF attribute value: numbers and strings as they are, the rest as JSON."""
    if value is None:
        return "none"
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, str):
        return text_value(value)
    if isinstance(value, int | float | np.integer | np.floating):
        return value
    return text_value(json.dumps(value, default=str))


def _package_version() -> str:
    """The installed version of saltation, read from its metadata (not from the package, which sits above)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("saltation")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def provenance_attributes(
    command: str, parameters: dict[str, Any] | None = None, *, kind: str | None = None
) -> dict[str, Any]:
    """CF global attributes for a file written by ``command``, with every run parameter.

    Parameters
    ----------
    command : str
        What produced the file (the CLI command line or the API function); ``source``
        names it with the package version, ``history`` with the time as well.
    parameters : dict, optional
        Run parameters, stored as attributes (non-scalars as JSON).
    kind : str, optional
        The file kind (``saltation_file_kind``), checked by :func:`check_output_path`
        before the file is overwritten.
    """
    __version__ = _package_version()
    command = text_value(command)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CF_CONVENTIONS,
        "title": f"saltation: {command}",
        "history": f"{now} {command} (saltation {__version__}, Python {sys.version.split()[0]})",
        "source": f"saltation {__version__}: {command}",
        "saltation_version": __version__,
        "institution": "saltation (open-source toolkit)",
        "references": PAPER_REFERENCE,
    }
    if kind is not None:
        attrs[KIND_ATTRIBUTE] = kind
    for key, value in (parameters or {}).items():
        attrs.setdefault(str(key), attribute_value(value))
    return attrs
