"""Output paths checked before any work: a file (:func:`check_output_path`) or a folder (:func:`check_output_dir`).

A bad path costs nothing: the folder must exist and be writable, the suffix must fit
the file kind, the path must not be a directory or a device, and an existing file of
another kind is refused unless ``overwrite``.
"""

from __future__ import annotations

import contextlib
import os
import stat
import sys
import tempfile
from pathlib import Path

from ._formats import KIND_ATTRIBUTE, NAME_MAX, SIGNATURES
from ._provenance import text_value

__all__ = ["check_output_path", "check_output_dir", "file_kind"]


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
        _check_existing_file(p, text, option, suffix, exists=exists, link=link, overwrite=overwrite, kind=kind)
    folder = p.parent if str(p.parent) else Path(".")
    if not folder.is_dir():
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} does not exist; create it first")
    if not _can_create_in(folder):
        raise ValueError(f"{option} {text!r}: folder {str(folder)!r} is not writable")
    return p


def _check_existing_file(
    p: Path, text: str, option: str, suffix: str, *, exists: bool, link: bool, overwrite: bool, kind: str | None
) -> None:
    """Refuse an existing ``p`` (or a link there) that is not a regular file of this kind, unless ``overwrite``."""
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
    signatures = SIGNATURES.get(suffix)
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
