"""The record, in an output folder, of the files saltation wrote there (:class:`OwnedFolder`)."""

from __future__ import annotations

import json
import os
import stat
from pathlib import Path

from ._atomic import write_text_atomic
from ._lock import LOCK_NAME
from ._temporaries import is_temporary

__all__ = ["MANIFEST_NAME", "OwnedFolder", "check_owned_folder"]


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
