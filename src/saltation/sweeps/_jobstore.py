"""The stored jobs of a group: one file per job key, with its checksum, and a group's stores read back.

A job's file is ``<key>.nc`` (a result that is an xarray Dataset) or
``<key>.json`` (a mapping of plain values), written atomically, with the job's
status, error and wall time: in the file's attributes, or as the JSON object's
``status``, ``error``, ``elapsed`` beside its ``value``. Every file carries the
SHA-256 of what it holds (:func:`record_checksum`: the JSON object's ``sha256``
of its canonical JSON; the NetCDF file's ``task_sha256`` of its variables and the
job's attributes). A job is done when its file exists, reads, passes its
checksum and holds a value of a task's shape (a non-empty mapping, a Dataset
with variables); any other is computed again, with one line saying why. A job
that raised is stored as failed (``<key>.json`` with its error) and is not
retried unless asked. :class:`TaskStore` reads a group back (its grids and its jobs).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from .._status import Outcome
from ._job import GridJob, Job, plain_value

__all__ = ["JobStore", "StoredJob", "TaskStore", "UnsoundTaskFile", "dataset_checksum", "record_checksum"]


@dataclass(frozen=True)
class StoredJob:
    """One job as stored: its status, error, wall time and value (a Dataset, a mapping, or None)."""

    key: str
    status: Outcome
    error: str
    elapsed: float
    value: Any
    task_id: str = ""

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def message(self) -> str:
        return self.error or self.status.message


class UnsoundTaskFile(ValueError):
    """A stored task file that reads but cannot be trusted: its checksum fails, or its value lacks the task's shape.

    The message says why in a few words (it completes "stored task FILE ...").
    """


def canonical_json(data: Any) -> str:
    """``data`` (plain JSON values) as one canonical JSON text: sorted keys, no spaces, ASCII."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=True, ensure_ascii=True)


def record_checksum(record: Mapping[str, Any]) -> str:
    """The SHA-256 (hex) of a stored JSON task record: of its canonical JSON, without its ``sha256`` member."""
    body = {k: v for k, v in record.items() if k != "sha256"}
    return hashlib.sha256(canonical_json(body).encode("ascii")).hexdigest()


def dataset_checksum(ds: Any) -> str:
    """The SHA-256 (hex) of a stored NetCDF task: its variables (names, dims, values) and its ``task_*`` attributes."""
    from ..report._section import digest

    task = {k: ds.attrs[k] for k in sorted(ds.attrs) if str(k).startswith("task_") and k != "task_sha256"}
    return digest({"data": ds, "task": {k: v.item() if isinstance(v, np.generic) else v for k, v in task.items()}})


#: A cache, not state: the jobs last read in this process, by file, with the (inode, size, mtime)
#: they were read at; a file written again has another stamp and is read again. At most
#: _READ_KEPT entries (the oldest go first), so a long-lived process does not hold every result.
_READ: dict[str, tuple[tuple[int, int, int], StoredJob]] = {}
_READ_KEPT = 512


class JobStore:
    """The folder of one group's jobs: ``<key>.nc`` or ``<key>.json`` per job.

    Reads are cached: a job read once (to decide whether it is done) is not read again to render it.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._cache: dict[str, StoredJob] = {}
        # Keys whose file could not be trusted: noted once, then not stored until put again.
        self._unsound: set[str] = set()
        #: One line per stored job that could not be read or trusted (it is computed again).
        self.notes: list[str] = []

    def _files(self, key: str) -> tuple[Path, Path]:
        return self.path / f"{key}.nc", self.path / f"{key}.json"

    def get(self, key: str) -> StoredJob | None:
        """The stored job, or None if it is not stored (or cannot be read: then a note says so)."""
        if key in self._cache:
            return self._cache[key]
        if key in self._unsound:
            return None
        nc, js = self._files(key)
        found: StoredJob | None = None
        for path in (nc, js):
            try:
                st = path.stat()
            except OSError:  # not stored in this format
                continue
            # A stored file is written once (atomically): the same file read again in this process
            # (to decide that it is done, then to render it) is not decoded twice.
            stamp = (st.st_ino, st.st_size, st.st_mtime_ns)
            held = _READ.get(str(path))
            if held is not None and held[0] == stamp:
                found = held[1]
                break
            try:
                found = self._read(key, path)
                _READ[str(path)] = (stamp, found)
                while len(_READ) > _READ_KEPT:
                    del _READ[next(iter(_READ))]
            except UnsoundTaskFile as exc:  # it reads, but its checksum or its shape says it is not the result
                self.notes.append(f"stored task {str(path)!r} {exc}; computing it again")
                self._unsound.add(key)
                found = None
            except Exception as exc:  # a truncated or garbled file: computed again
                self.notes.append(
                    f"stored task {str(path)!r} could not be read ({type(exc).__name__}); computing it again"
                )
                self._unsound.add(key)
                found = None
            break
        if found is not None:
            self._cache[key] = found
        return found

    @staticmethod
    def _read(key: str, path: Path) -> StoredJob:
        if path.suffix == ".nc":
            import xarray as xr

            from .._output import NETCDF_ENGINE

            with xr.open_dataset(path, engine=NETCDF_ENGINE) as ds:
                value = ds.load()
            attrs = value.attrs
            held = attrs.get("task_sha256")
            if held is None:
                raise UnsoundTaskFile("carries no checksum (written by an earlier version of saltation)")
            if str(held) != dataset_checksum(value):
                raise UnsoundTaskFile("fails its checksum (its content changed since it was written)")
            status = Outcome[str(attrs["task_status"]).upper()]
            if status is Outcome.DONE and not value.data_vars:
                raise UnsoundTaskFile("holds no variable of its task's result")
            return StoredJob(
                key,
                status,
                str(attrs.get("task_error", "")),
                float(attrs["task_elapsed"]),
                value,
                str(attrs.get("task_id", "")),
            )
        data = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(data, dict) or data.get("key") != key:
            raise ValueError(f"{path.name} is not the stored task {key!r}")
        if "sha256" not in data:
            raise UnsoundTaskFile("carries no checksum (written by an earlier version of saltation)")
        if data["sha256"] != record_checksum(data):
            raise UnsoundTaskFile("fails its checksum (its content changed since it was written)")
        status = Outcome[str(data["status"]).upper()]
        held = data.get("value")
        if status is Outcome.DONE and not (isinstance(held, dict) and held):
            what = "an empty mapping" if isinstance(held, dict) else type(held).__name__
            raise UnsoundTaskFile(f"holds no value of its task's shape ({what}, not a mapping of results)")
        if status is Outcome.FAILED and not str(data.get("error", "")).strip():
            raise UnsoundTaskFile("is marked failed but holds no error")
        return StoredJob(
            key,
            status,
            str(data.get("error", "")),
            float(data["elapsed"]),
            data.get("value"),
            str(data.get("task_id", "")),
        )

    def put(self, key: str, value: Any, error: str, elapsed: float, task_id: str = "") -> StoredJob:
        """Store one job's outcome atomically (``task_id``: :attr:`Job.task_id`); return it as stored."""
        from .._output import write_dataset, write_text_atomic

        self.path.mkdir(parents=True, exist_ok=True)
        status = Outcome.FAILED if error else Outcome.DONE
        nc, js = self._files(key)
        if not error and _is_dataset(value):
            ds = value.copy()
            ds.attrs.update(
                task_key=key,
                task_id=task_id,
                task_status=status.name.lower(),
                task_error="",
                task_elapsed=float(elapsed),
            )
            ds.attrs["task_sha256"] = dataset_checksum(ds)
            write_dataset(ds, nc)
            stale = js
        else:
            record = {
                "key": key,
                "task_id": task_id,
                "status": status.name.lower(),
                "error": error,
                "elapsed": float(elapsed),
                "saltation_version": _version(),
                "value": None if error else plain_value(value),
            }
            record["sha256"] = record_checksum(record)
            write_text_atomic(json.dumps(record, indent=1, allow_nan=True) + "\n", js)
            stale = nc
        with contextlib.suppress(FileNotFoundError):
            stale.unlink()
        kept = value if not error else None
        if not error and not _is_dataset(value):
            # What a later read gives (lists for arrays): the renderer sees the same either way.
            kept = json.loads(json.dumps(plain_value(value)))
        stored = StoredJob(key, status, error, float(elapsed), kept, task_id)
        self._cache[key] = stored
        self._unsound.discard(key)
        return stored

    def files(self, keys: Iterable[str]) -> list[Path]:
        """The stored files of ``keys``."""
        out: list[Path] = []
        for key in keys:
            out.extend(p for p in self._files(key) if p.is_file())
        return out


def _is_dataset(value: Any) -> bool:
    import xarray as xr

    return isinstance(value, xr.Dataset)


def _version() -> str:
    from .. import __version__

    return __version__


class TaskStore:
    """What a group's tasks stored, for its renderer: grid datasets and job values.

    Parameters
    ----------
    directory : path
        The stores' folder (``out/sweeps``): grids are ``<directory>/<name>.zarr``,
        jobs ``<directory>/<group>/<key>.*``.
    group : str
        The group's name.
    tasks : sequence of Job and GridJob
        The group's tasks (their grids identify the Zarr stores).
    """

    def __init__(self, directory: str | Path, group: str, tasks: Sequence[Job | GridJob]) -> None:
        self.directory = Path(directory)
        self.group = group
        self.tasks = tuple(tasks)
        self.jobs = JobStore(self.directory / group)
        self._grids = {t.name: t for t in self.tasks if isinstance(t, GridJob)}
        self._jobs = {t.key: t for t in self.tasks if isinstance(t, Job)}
        self._datasets: dict[str, Any] = {}

    @property
    def keys(self) -> tuple[str, ...]:
        """The keys of the group's jobs, in order."""
        return tuple(t.key for t in self.tasks if isinstance(t, Job))

    def grid(self, name: str):
        """The stored grid ``name`` as one Dataset (:meth:`SweepStore.to_dataset`)."""
        if name not in self._grids:
            raise KeyError(f"group {self.group!r} has no grid {name!r}; it has {sorted(self._grids)}")
        if name not in self._datasets:
            from ._store import SweepStore

            path = self.directory / f"{name}.zarr"
            if not path.exists():
                raise FileNotFoundError(f"no stored grid {str(path)!r}: run the study first")
            self._datasets[name] = SweepStore(path, self._grids[name].grid).to_dataset()
        return self._datasets[name]

    def get(self, key: str) -> StoredJob | None:
        """The stored job ``key`` (None if not stored, or stored by a task of other arguments)."""
        if key not in self._jobs:
            raise KeyError(f"group {self.group!r} has no task {key!r}")
        stored = self.jobs.get(key)
        return stored if stored is not None and stored.task_id == self._jobs[key].task_id else None

    def value(self, key: str) -> Any:
        """The value of job ``key``, or None if it is not stored or failed."""
        stored = self.get(key)
        return None if stored is None or not stored.success else stored.value

    def failures(self) -> list[StoredJob]:
        """The group's jobs that are stored as failed."""
        return [s for s in (self.get(k) for k in self.keys) if s is not None and not s.success]

    def files(self) -> list[Path]:
        """Every file of the group's stores (Zarr folders and job files)."""
        out = [self.directory / f"{name}.zarr" for name in self._grids]
        return [p for p in out if p.exists()] + self.jobs.files(self.keys)
