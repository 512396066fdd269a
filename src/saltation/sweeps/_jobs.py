"""Tasks that are not a (model, J, k) grid: one stored file per task key, run beside the grids.

A study (``saltation reproduce``) is a few named groups of independent units of
work. A group holds :class:`GridJob` s (a :class:`~saltation.sweeps.SweepGrid`
whose points are the units, kept in a resumable Zarr store ``<name>.zarr``) and
:class:`Job` s (one function call with plain keyword arguments, kept as one file
per key under ``<group>/``). :func:`run_tasks` computes every unit not yet
stored, all groups together on one executor (longest first, so the workers stay
busy to the end), and stores each as it finishes; :class:`TaskStore` reads a
group back.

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
retried unless asked.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import math
import re
import sys
import time
import traceback
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._status import Status
from ._executors import ERROR_LENGTH, evaluate_point
from ._grid import SweepGrid

__all__ = [
    "GridJob",
    "Job",
    "JobStatus",
    "JobStore",
    "StoredJob",
    "TaskCounts",
    "TaskStore",
    "evaluate_unit",
    "run_tasks",
]

#: Keys name files: letters, digits and ``._=+-`` only.
KEY_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._=+-]{0,150}$")


class JobStatus(Status):
    """State of one stored job."""

    DONE = 1, "computed and stored", True
    FAILED = 2, "the task raised; its error is stored (rerun with retry_failed to compute it again)", False


@dataclass(frozen=True)
class Job:
    """One independent unit of work: ``function(**kwargs)``, stored under ``key``.

    Parameters
    ----------
    key : str
        File stem of the stored result (letters, digits, ``._=+-``), unique in its group.
    function : callable
        A module-level function (it is pickled to the workers by name) returning an
        :class:`xarray.Dataset` or a mapping of plain values (numbers, strings, lists,
        NumPy arrays, nested mappings).
    kwargs : mapping
        Plain, picklable keyword arguments.
    cost : float
        Estimated seconds on one core: the longest units are started first.
    needs : tuple of str
        Keys of jobs of the same group whose values this one takes, as
        ``function(**kwargs, needs={key: value})``; it starts once they are stored
        (and fails without running if one of them failed).
    """

    key: str
    function: Callable[..., Any]
    kwargs: Mapping[str, Any] = field(default_factory=dict)
    cost: float = 1.0
    needs: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        if not isinstance(self.key, str) or not KEY_PATTERN.match(self.key):
            raise ValueError(f"key must be 1-151 letters, digits or ._=+- (starting alphanumeric); got {self.key!r}")
        if not callable(self.function):
            raise TypeError(f"function must be callable, got {self.function!r}")

    @property
    def task_id(self) -> str:
        """Hash of the function's name and the arguments: a stored result of other arguments is another task's."""
        spec = {
            "function": f"{getattr(self.function, '__module__', '')}.{getattr(self.function, '__qualname__', '')}",
            "kwargs": plain_value(dict(self.kwargs)),
            "needs": list(self.needs),
        }
        text = json.dumps(spec, sort_keys=True, allow_nan=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True)
class GridJob:
    """A sweep grid kept in the Zarr store ``<name>.zarr``; every point is a unit of work.

    ``cost`` is the estimated seconds of one point on one core.
    """

    name: str
    grid: SweepGrid
    cost: float = 1.0

    def __post_init__(self) -> None:
        if not isinstance(self.name, str) or not KEY_PATTERN.match(self.name):
            raise ValueError(f"name must be letters, digits or ._=+-; got {self.name!r}")
        if not isinstance(self.grid, SweepGrid):
            raise TypeError(f"grid must be a SweepGrid, got {type(self.grid).__name__}")


# ----------------------------------------------------------------- the worker side
def _error_text(exc: BaseException) -> str:
    message = " ".join(str(exc).split()) or traceback.format_exception_only(exc)[-1].strip()
    text = f"{type(exc).__name__}: {message}"
    return text if len(text) <= ERROR_LENGTH else text[: ERROR_LENGTH - 3] + "..."


def evaluate_unit(unit: Mapping[str, Any]) -> dict[str, Any]:
    """Run one unit in a worker: a grid point (``kind == "point"``) or a job (``"job"``).

    Returns the unit's ``id`` and ``cpu`` (processor seconds it took) with, for a point,
    :func:`~saltation.sweeps.evaluate_point`'s result; for a job, ``{"value", "error",
    "elapsed"}`` (value None when it raised).
    """
    cpu = time.process_time()
    if unit["kind"] == "point":
        return {"id": unit["id"], **evaluate_point(unit["tasks"], unit["point"]), "cpu": time.process_time() - cpu}
    if unit["kind"] == "blocked":
        return {"id": unit["id"], "value": None, "error": unit["error"], "elapsed": 0.0, "cpu": 0.0}
    start = time.perf_counter()
    try:
        value, error = unit["function"](**unit["kwargs"]), ""
    except Exception as exc:
        value, error = None, _error_text(exc)
    elapsed = time.perf_counter() - start
    return {"id": unit["id"], "value": value, "error": error, "elapsed": elapsed, "cpu": time.process_time() - cpu}


# ----------------------------------------------------------------------- the store
def plain_value(value: Any) -> Any:
    """``value`` as JSON-able data: NumPy arrays as lists, NumPy scalars as Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): plain_value(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return [plain_value(v) for v in value.tolist()]
    if isinstance(value, list | tuple):
        return [plain_value(v) for v in value]
    if isinstance(value, np.bool_ | bool):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, complex | np.complexfloating):
        raise TypeError(f"a job's value holds a complex number ({value!r}); store its real and imaginary parts")
    if value is None or isinstance(value, str | int | float):
        return value
    raise TypeError(f"a job's value must be plain data or an xarray Dataset; got {type(value).__name__}")


@dataclass(frozen=True)
class StoredJob:
    """One job as stored: its status, error, wall time and value (a Dataset, a mapping, or None)."""

    key: str
    status: JobStatus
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
            status = JobStatus[str(attrs["task_status"]).upper()]
            if status is JobStatus.DONE and not value.data_vars:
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
        status = JobStatus[str(data["status"]).upper()]
        held = data.get("value")
        if status is JobStatus.DONE and not (isinstance(held, dict) and held):
            what = "an empty mapping" if isinstance(held, dict) else type(held).__name__
            raise UnsoundTaskFile(f"holds no value of its task's shape ({what}, not a mapping of results)")
        if status is JobStatus.FAILED and not str(data.get("error", "")).strip():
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
        status = JobStatus.FAILED if error else JobStatus.DONE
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


# ----------------------------------------------------------------------- the engine
@dataclass(frozen=True)
class TaskCounts:
    """What one run did for one group of tasks.

    ``done``/``failed``: units computed in this run; ``skipped``: already stored;
    ``wall_time``: seconds from the start of the run until the group's last unit
    finished (groups run side by side); ``worker_time``: seconds its units took on
    the workers, summed; ``cpu_time``: processor seconds they took, summed (what a
    busy machine does not inflate); ``stored_failed``: units among the skipped ones
    that an earlier run stored as failed.
    """

    group: str
    total: int
    done: int
    failed: int
    skipped: int
    wall_time: float
    worker_time: float
    interrupted: bool = False
    cpu_time: float = math.nan
    stored_failed: int = 0

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed - self.skipped

    def summary(self) -> str:
        line = (
            f"{self.group}: {self.total} tasks: {self.done} done, {self.failed} failed, "
            f"{self.skipped} skipped (already stored), wall time {self.wall_time:.1f} s"
        )
        if self.interrupted:
            line += f"; interrupted with {self.remaining} pending (re-run to resume)"
        return line


class _Group:
    """Book-keeping of one group during :func:`run_tasks`."""

    def __init__(self, name: str, directory: Path, tasks: Sequence[Job | GridJob]) -> None:
        self.name = name
        self.store = TaskStore(directory, name, tasks)
        self.sweeps: dict[str, Any] = {}
        self.total = self.skipped = self.done = self.failed = self.stored_failed = 0
        self.worker_time = 0.0
        self.cpu_time = 0.0
        self.finished = 0.0


def run_tasks(
    groups: Mapping[str, Sequence[Job | GridJob]],
    directory: str | Path,
    *,
    executor: Any,
    progress: bool = True,
    overwrite: Iterable[str] = (),
    retry_failed: bool = False,
    stream: Any = None,
    bars: bool | None = None,
) -> dict[str, TaskCounts]:
    """Compute every unit of ``groups`` not yet stored under ``directory``, all on ``executor``.

    Parameters
    ----------
    groups : mapping
        Group name -> its tasks (:class:`Job` and :class:`GridJob`).
    directory : path
        Where the stores are: ``<name>.zarr`` per grid, ``<group>/<key>.*`` per job.
    executor : object
        An executor of :data:`saltation.sweeps.EXECUTORS` (it stays open; the caller closes it).
    progress : bool
        One progress bar per group (count, rate, ETA; drawn only if stderr is a
        terminal), the stores' repair notes and one summary line per group on stderr.
    overwrite : names
        Grids to start afresh (a store of another grid).
    retry_failed : bool
        Compute again the units stored as failed.
    stream : text stream, optional
        Where the notes and summaries go (default stderr).
    bars : bool, optional
        The progress bars alone (default: as ``progress``); the notes and summaries follow ``progress``.

    Returns
    -------
    dict
        Group name -> :class:`TaskCounts`.

    Raises
    ------
    KeyboardInterrupt, SaltationError, ConnectionError
        As :func:`saltation.sweeps.run_sweep`: every finished unit is stored first
        (ConnectionError: the Dask scheduler stopped answering; a rerun resumes).
    """
    from concurrent.futures.process import BrokenProcessPool

    from .._errors import SaltationError
    from .._output import output_lock, remove_stale_temporaries, remove_stale_zarr_temporaries
    from ._executors import SchedulerLostError
    from ._store import FAILED, PENDING, SweepStore

    directory = Path(directory)
    out = sys.stderr if stream is None else stream
    fresh = set(overwrite)
    start = time.perf_counter()
    state: dict[str, _Group] = {}
    units: list[_Unit] = []
    targets: dict[int, tuple[_Group, str, Any]] = {}
    stored_ok: set[tuple[str, str]] = set()
    with contextlib.ExitStack() as held:
        for name, tasks in groups.items():
            group = state[name] = _Group(name, directory, tasks)
            keys = {t.key for t in tasks if isinstance(t, Job)}
            for task in tasks:
                if isinstance(task, GridJob):
                    # One run per store, as run_sweep; then what a killed run left in it.
                    held.enter_context(
                        output_lock(
                            directory, name=f".{task.name}.lock", what=f"sweep store {str(directory / task.name)!r}"
                        )
                    )
                    remove_stale_zarr_temporaries(directory / f"{task.name}.zarr")
                    sweep = SweepStore(directory / f"{task.name}.zarr", task.grid, overwrite=task.name in fresh)
                    group.sweeps[task.name] = sweep
                    if progress:
                        for line in sweep.notes:
                            print(line, file=out)
                    status = sweep.status()
                    todo = status == PENDING
                    if retry_failed:
                        todo |= status == FAILED
                    group.total += int(status.size)
                    group.skipped += int(status.size - todo.sum())
                    group.stored_failed += int(((status == FAILED) & ~todo).sum())
                    tasks_of = task.grid.task_objects
                    for index in np.argwhere(todo):
                        uid = len(targets)
                        targets[uid] = (group, "point", task.name)
                        point = task.grid.point(tuple(int(i) for i in index))
                        units.append(
                            _Unit(task.cost, uid, {"kind": "point", "id": uid, "tasks": tasks_of, "point": point})
                        )
                else:
                    missing = [k for k in task.needs if k not in keys]
                    if missing:
                        raise ValueError(f"task {name}/{task.key} needs {missing}, which are not tasks of {name!r}")
                    group.total += 1
                    stored = group.store.get(task.key)
                    previous = group.store.jobs.get(task.key)
                    if stored is None and previous is not None:
                        group.store.jobs.notes.append(
                            f"stored task {name}/{task.key} was computed from other inputs (another grid, or "
                            "another version of saltation); computing it again"
                        )
                    if stored is not None and stored.success:
                        stored_ok.add((name, task.key))
                    if stored is not None and (stored.success or not retry_failed):
                        group.skipped += 1
                        group.stored_failed += int(not stored.success)
                        continue
                    uid = len(targets)
                    targets[uid] = (group, "job", task)
                    unit = {"kind": "job", "id": uid, "function": task.function, "kwargs": dict(task.kwargs)}
                    units.append(_Unit(task.cost, uid, unit, group=name, key=task.key, needs=task.needs))
            if progress:
                for line in group.store.jobs.notes:
                    print(line, file=out)
            remove_stale_temporaries(directory / name, locked=True)
        # Longest first: the last units to finish are short ones, so no worker idles long at the end.
        units.sort(key=lambda u: (-u.cost, u.uid))
        feed = _Feed(units, state, stored_ok)
        meter = _Bars(state, enabled=progress if bars is None else bool(bars), stream=stream)
        try:
            for result in executor.map(evaluate_unit, feed, failed=_lost_unit):
                group, kind, where = targets[result["id"]]
                if kind == "point":
                    failed = group.sweeps[where].write(result) == FAILED
                    # A dead worker's point has no time of its own.
                    elapsed = result.get("elapsed", math.nan)
                else:
                    stored = group.store.jobs.put(
                        where.key, result["value"], result["error"], result["elapsed"], where.task_id
                    )
                    failed = not stored.success
                    elapsed = result["elapsed"]
                    feed.settled(group.name, where.key, ok=not failed)
                if failed:
                    group.failed += 1
                else:
                    group.done += 1
                if math.isfinite(elapsed):
                    group.worker_time += elapsed
                group.cpu_time += float(result.get("cpu", 0.0))
                group.finished = time.perf_counter() - start
                meter.update(group.name, failed)
        except BrokenProcessPool as exc:
            kept = _stop(executor, meter, state, progress, out)
            raise SaltationError(
                f"a worker process died ({exc}); {kept} finished tasks are stored in {str(directory)!r}; "
                "re-run the same command to resume, or use fewer workers if memory ran out"
            ) from exc
        except SchedulerLostError as exc:
            kept = _stop(executor, meter, state, progress, out)
            raise SchedulerLostError(
                f"{exc}; the store {str(directory)!r} is kept with {kept} finished tasks: re-run the same "
                "command, on a cluster or without --scheduler, to resume"
            ) from exc
        except BaseException:
            if hasattr(executor, "abort"):
                executor.abort()
            meter.close()
            _summaries(_counts(state, interrupted=True), progress, out)
            raise
        meter.close()
    counts = _counts(state, interrupted=False)
    _summaries(counts, progress, out)
    return counts


@dataclass
class _Unit:
    """One unit waiting to run: its estimated cost, id, what the worker gets, and the jobs it needs."""

    cost: float
    uid: int
    unit: dict[str, Any]
    group: str = ""
    key: str = ""
    needs: tuple[str, ...] = ()


class _Feed:
    """The units in order of cost, each handed out once the jobs it needs are stored.

    Iterating gives the next ready unit, None when none is ready until a running
    one finishes, and stops when every unit was handed out. A unit that needs a
    job that failed is handed out as "blocked": the worker returns its error at once.
    """

    def __init__(self, units: list[_Unit], state: Mapping[str, _Group], stored_ok: set[tuple[str, str]]) -> None:
        self.waiting = list(units)
        self.state = state
        self.ok = set(stored_ok)
        self.failed: set[tuple[str, str]] = set()

    def settled(self, group: str, key: str, *, ok: bool) -> None:
        (self.ok if ok else self.failed).add((group, key))

    def __iter__(self) -> _Feed:
        return self

    def __next__(self) -> dict[str, Any] | None:
        for i, u in enumerate(self.waiting):
            needs = [(u.group, k) for k in u.needs]
            lost = [k for g, k in needs if (g, k) in self.failed]
            if lost:
                del self.waiting[i]
                error = f"not computed: it needs {', '.join(lost)}, which failed"
                return {"kind": "blocked", "id": u.uid, "error": error}
            if all(n in self.ok for n in needs):
                del self.waiting[i]
                if u.needs:
                    jobs = self.state[u.group].store.jobs
                    values = {k: jobs.get(k).value for k in u.needs}  # type: ignore[union-attr]
                    return {**u.unit, "kwargs": {**u.unit["kwargs"], "needs": values}}
                return u.unit
        if not self.waiting:
            raise StopIteration
        return None


def _stop(executor: Any, meter: Any, state: Mapping[str, _Group], progress: bool, out: Any) -> int:
    """End a run that cannot go on: the workers stopped, the bars closed, the counts said; the tasks kept."""
    if hasattr(executor, "abort"):
        executor.abort()
    meter.close()
    counts = _counts(state, interrupted=True)
    _summaries(counts, progress, out)
    return sum(c.done + c.failed + c.skipped for c in counts.values())


def _lost_unit(unit: Mapping[str, Any], exc: BaseException) -> dict[str, Any]:
    """The result of a unit whose worker died repeatedly (a Dask KilledWorker): stored as failed."""
    error = _error_text(exc)
    if unit["kind"] == "point":
        return {"id": unit["id"], "index": unit["point"]["index"], "values": {}, "error": error, "elapsed": math.nan}
    return {"id": unit["id"], "value": None, "error": error, "elapsed": math.nan}


def _counts(state: Mapping[str, _Group], *, interrupted: bool) -> dict[str, TaskCounts]:
    return {
        name: TaskCounts(
            group=name,
            total=g.total,
            done=g.done,
            failed=g.failed,
            skipped=g.skipped,
            wall_time=g.finished,
            worker_time=g.worker_time,
            interrupted=interrupted and g.done + g.failed + g.skipped < g.total,
            cpu_time=g.cpu_time,
            stored_failed=g.stored_failed,
        )
        for name, g in state.items()
    }


def _summaries(counts: Mapping[str, TaskCounts], progress: bool, out: Any) -> None:
    if progress:
        for c in counts.values():
            print(c.summary(), file=out)


class _Bars:
    """One tqdm bar per group (count, rate, ETA), on stderr only if it is a terminal."""

    def __init__(self, state: Mapping[str, _Group], *, enabled: bool, stream: Any) -> None:
        from tqdm.auto import tqdm

        from .._output import progress_enabled

        show = enabled and (stream is not None or progress_enabled())
        width = max((len(n) for n in state), default=0)
        self._bars = {
            name: tqdm(
                total=g.total,
                initial=g.skipped,
                unit="task",
                desc=name.ljust(width),
                position=i,
                leave=True,
                disable=not show,
                file=stream if stream is not None else sys.stderr,
                dynamic_ncols=True,
                smoothing=0.1,
            )
            for i, (name, g) in enumerate(state.items())
        }
        self._failed = dict.fromkeys(state, 0)

    def update(self, name: str, failed: bool) -> None:
        bar = self._bars[name]
        if failed:
            self._failed[name] += 1
            bar.set_postfix(failed=self._failed[name], refresh=False)
        bar.update(1)

    def close(self) -> None:
        for bar in self._bars.values():
            bar.close()
        self._bars = {}
