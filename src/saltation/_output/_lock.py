"""The lock of an output folder: one run at a time (``reproduce``, a sweep), released when its process ends."""

from __future__ import annotations

import contextlib
import errno
import os
import stat
import sys
from collections.abc import Iterator
from pathlib import Path

__all__ = ["OutputInUseError", "LOCK_NAME", "output_lock"]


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
