"""The scheduler: every unit of a study's groups not yet stored, on one executor, stored as it finishes.

:func:`run_tasks` plans the units of every group (the points of its grids not
yet stored, its jobs not yet stored), runs them all together on one executor
(longest first, so the workers stay busy to the end; a job that needs others
starts once they are stored) and stores each as it finishes: a grid point in its
Zarr store, a job in its group's ``JobStore`` (``sweeps._jobstore``).
"""

from __future__ import annotations

import contextlib
import math
import sys
import time
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._job import GridJob, Job, error_text, evaluate_unit
from ._jobstore import TaskStore
from ._progress import GroupBars, TaskCounts, print_summaries

__all__ = ["run_tasks"]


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
    from ._executors import SchedulerLostError

    directory = Path(directory)
    out = sys.stderr if stream is None else stream
    start = time.perf_counter()
    with contextlib.ExitStack() as held:
        plan = _plan(
            groups, directory, held, fresh=set(overwrite), retry_failed=retry_failed, progress=progress, out=out
        )
        state = plan.state
        meter = GroupBars(
            {name: (g.total, g.skipped) for name, g in state.items()},
            enabled=progress if bars is None else bool(bars),
            stream=stream,
        )
        try:
            _run(executor, plan, meter, start)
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
                "command, on a cluster or without `scheduler`, to resume"
            ) from exc
        except BaseException:
            if hasattr(executor, "abort"):
                executor.abort()
            meter.close()
            print_summaries(_counts(state, interrupted=True), progress, out)
            raise
        meter.close()
    counts = _counts(state, interrupted=False)
    print_summaries(counts, progress, out)
    return counts


@dataclass
class _Plan:
    """What a run is to do: the groups' book-keeping, the units to run, and where each one's result goes.

    ``targets`` maps a unit's id to its group, its kind (``"point"`` or ``"job"``) and
    where it is stored (the grid's name, or the :class:`Job`); ``stored_ok`` holds the
    (group, key) of the jobs stored as done before the run.
    """

    state: dict[str, _Group] = field(default_factory=dict)
    units: list[_Unit] = field(default_factory=list)
    targets: dict[int, tuple[_Group, str, Any]] = field(default_factory=dict)
    stored_ok: set[tuple[str, str]] = field(default_factory=set)

    def target(self, group: _Group, kind: str, where: Any) -> int:
        """A new unit's id, noting where its result goes."""
        uid = len(self.targets)
        self.targets[uid] = (group, kind, where)
        return uid


def _plan(
    groups: Mapping[str, Sequence[Job | GridJob]],
    directory: Path,
    held: contextlib.ExitStack,
    *,
    fresh: set[str],
    retry_failed: bool,
    progress: bool,
    out: Any,
) -> _Plan:
    """Every unit of ``groups`` not yet stored, longest first; the stores' notes printed if ``progress``.

    The grids' locks are held on ``held`` until the run ends.
    """
    from .._output import remove_stale_temporaries

    plan = _Plan()
    for name, tasks in groups.items():
        group = plan.state[name] = _Group(name, directory, tasks)
        keys = {t.key for t in tasks if isinstance(t, Job)}
        for task in tasks:
            if isinstance(task, GridJob):
                _plan_grid(
                    plan,
                    group,
                    task,
                    directory,
                    held,
                    fresh=fresh,
                    retry_failed=retry_failed,
                    progress=progress,
                    out=out,
                )
            else:
                _plan_job(plan, group, task, keys, retry_failed=retry_failed)
        if progress:
            for line in group.store.jobs.notes:
                print(line, file=out)
        remove_stale_temporaries(directory / name, locked=True)
    # Longest first: the last units to finish are short ones, so no worker idles long at the end.
    plan.units.sort(key=lambda u: (-u.cost, u.uid))
    return plan


def _plan_grid(
    plan: _Plan,
    group: _Group,
    task: GridJob,
    directory: Path,
    held: contextlib.ExitStack,
    *,
    fresh: set[str],
    retry_failed: bool,
    progress: bool,
    out: Any,
) -> None:
    """Open the grid's store (locked until the run ends; its notes printed if ``progress``) and plan its points."""
    from .._output import output_lock, remove_stale_zarr_temporaries
    from ._store import FAILED, PENDING, SweepStore

    # One run per store, as run_sweep; then what a killed run left in it.
    held.enter_context(
        output_lock(directory, name=f".{task.name}.lock", what=f"sweep store {str(directory / task.name)!r}")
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
        uid = plan.target(group, "point", task.name)
        point = task.grid.point(tuple(int(i) for i in index))
        plan.units.append(_Unit(task.cost, uid, {"kind": "point", "id": uid, "tasks": tasks_of, "point": point}))


def _plan_job(plan: _Plan, group: _Group, task: Job, keys: set[str], *, retry_failed: bool) -> None:
    """Plan the job unless it is stored (as done, or as failed and not ``retry_failed``)."""
    name = group.name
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
        plan.stored_ok.add((name, task.key))
    if stored is not None and (stored.success or not retry_failed):
        group.skipped += 1
        group.stored_failed += int(not stored.success)
        return
    uid = plan.target(group, "job", task)
    unit = {"kind": "job", "id": uid, "function": task.function, "kwargs": dict(task.kwargs)}
    plan.units.append(_Unit(task.cost, uid, unit, group=name, key=task.key, needs=task.needs))


def _run(executor: Any, plan: _Plan, meter: GroupBars, start: float) -> None:
    """Run the planned units on ``executor``, storing and counting each as it finishes."""
    from ._store import FAILED

    feed = _Feed(plan.units, plan.state, plan.stored_ok)
    for result in executor.map(evaluate_unit, feed, failed=_lost_unit):
        group, kind, where = plan.targets[result["id"]]
        if kind == "point":
            failed = group.sweeps[where].write(result) == FAILED
            # A dead worker's point has no time of its own.
            elapsed = result.get("elapsed", math.nan)
        else:
            stored = group.store.jobs.put(where.key, result["value"], result["error"], result["elapsed"], where.task_id)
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


def _stop(executor: Any, meter: GroupBars, state: Mapping[str, _Group], progress: bool, out: Any) -> int:
    """End a run that cannot go on: the workers stopped, the bars closed, the counts said; the tasks kept."""
    if hasattr(executor, "abort"):
        executor.abort()
    meter.close()
    counts = _counts(state, interrupted=True)
    print_summaries(counts, progress, out)
    return sum(c.done + c.failed + c.skipped for c in counts.values())


def _lost_unit(unit: Mapping[str, Any], exc: BaseException) -> dict[str, Any]:
    """The result of a unit whose worker died repeatedly (a Dask KilledWorker): stored as failed."""
    error = error_text(exc)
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
