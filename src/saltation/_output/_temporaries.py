"""Saltation's temporary files: their names, their exclusive creation, and the removal of those a kill left."""

from __future__ import annotations

import contextlib
import os
import re
import socket
from pathlib import Path

__all__ = [
    "TEMPORARY_PREFIX",
    "TEMPORARY_PATTERN",
    "ZARR_TEMPORARY_PATTERN",
    "is_temporary",
    "create_exclusive",
    "remove_stale_temporaries",
    "remove_stale_zarr_temporaries",
]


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


def host_tag() -> str:
    host = re.sub(r"[^A-Za-z0-9]", "_", socket.gethostname())[:16]
    return host or "host"


def temporary_stem(name: str) -> str:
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
    host = host_tag()
    removed = []
    for entry in entries:
        match = TEMPORARY_PATTERN.match(entry.name)
        if match is None or (name is not None and match["name"] != temporary_stem(name)):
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


def create_exclusive(path: str | os.PathLike[str], mode: int = 0o666) -> int:
    """Create the new file ``path`` and return its descriptor (open for writing).

    ``O_EXCL | O_NOFOLLOW``: an existing file, or a symbolic link (even one to a
    missing file), is FileExistsError; nothing is ever written through a link.
    """
    return os.open(path, _CREATE_FLAGS, mode)
