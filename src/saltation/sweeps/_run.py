"""The sweep engine: pending points of a grid -> an executor -> the store."""

from __future__ import annotations

import contextlib
import dataclasses
import sys
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import xarray as xr

from .._errors import SaltationError
from .._output import output_lock, remove_stale_temporaries, remove_stale_zarr_temporaries
from .._results import NetCDFResult, plain, status_fields
from .._status import Outcome
from ._executors import SchedulerLostError, make_executor
from ._grid import SweepGrid
from ._progress import SweepCounts, SweepProgress
from ._store import FAILED, SweepStore, write_netcdf

__all__ = ["SweepResult", "run_sweep"]


@dataclass(frozen=True)
class SweepResult(NetCDFResult):
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    dataset : xarray.Dataset
        Every point of the grid (see :meth:`SweepStore.to_dataset`).
    counts : SweepCounts
        Points done, failed and skipped in this run, and its wall time.
    store : Path
        The Zarr store (resumable).
    netcdf : Path
        The NetCDF file of ``dataset``.
    executor : str
        Where the points ran.
    """

    dataset: xr.Dataset
    counts: SweepCounts
    store: Path
    netcdf: Path
    executor: str

    @property
    def status(self) -> Outcome:
        failed = self.counts.failed or int((self.dataset.status == FAILED).sum())
        return Outcome.PARTIAL if failed else Outcome.COMPLETE

    @property
    def message(self) -> str:
        return self.counts.summary()

    def to_dict(self) -> dict[str, Any]:
        """Status, message, the counts of this run and where the results are."""
        d: dict[str, Any] = status_fields(self.status, self.message)
        d.update(
            counts=dataclasses.asdict(self.counts),
            store=self.store,
            netcdf=self.netcdf,
            executor=self.executor,
            variables=sorted(str(v) for v in self.dataset.data_vars),
        )
        return plain(d)

    def to_dataset(self) -> xr.Dataset:
        """The grid's dataset (CF, per-point ``status``), with the run's status and message as attributes."""
        ds = self.dataset.copy()
        ds.attrs.update(sweep_status=self.status.name.lower(), sweep_message=self.message)
        return ds


def run_sweep(
    grid: SweepGrid,
    directory: str | Path,
    *,
    name: str = "sweep",
    workers: int | None = None,
    scheduler: Any = None,
    executor: Any = None,
    progress: bool = True,
    retry_failed: bool = False,
    overwrite: bool = False,
) -> SweepResult:
    """Compute every pending point of ``grid``, storing each as it finishes.

    Re-running with the same grid and directory skips the finished points; a
    run interrupted by Ctrl-C or a dead worker keeps every finished point, and
    the next run resumes with the rest. A point whose task raises records the
    error and the sweep goes on.

    Parameters
    ----------
    grid : SweepGrid
        The points (validated at construction, before any work).
    directory : str or Path
        Output directory: ``<name>.zarr`` (the store) and ``<name>.nc``.
    name : str
        Stem of the two files.
    workers : int, optional
        Local worker processes (default: the machine's cores; 1 runs in process).
    scheduler : str or distributed.Client, optional
        A Dask distributed scheduler address or client; overrides ``workers``.
    executor : object, optional
        An executor instance (see :data:`saltation.sweeps.EXECUTORS`); overrides both.
    progress : bool
        Show a progress bar (only if stderr is a terminal) and print the one-line summary on stderr.
    retry_failed : bool
        Recompute points that failed in an earlier run.
    overwrite : bool
        Discard an existing store of this name.

    Raises
    ------
    KeyboardInterrupt
        After storing every finished point and writing the NetCDF file.
    SaltationError
        If a worker process died; finished points are kept, re-run to resume.
    ConnectionError
        If ``scheduler`` does not answer as a Dask scheduler within
        :data:`SCHEDULER_TIMEOUT` seconds (before any file is created), or stops
        answering mid-run (then after storing every finished point, as for Ctrl-C).
    """
    if not isinstance(grid, SweepGrid):
        raise TypeError(f"grid must be a SweepGrid, got {type(grid).__name__}")
    directory = Path(directory)
    # The executor first: an unreachable scheduler is reported before any store is created.
    ex = executor if executor is not None else make_executor(workers, scheduler)
    with contextlib.ExitStack() as held:
        try:
            # One run per store: a second one is refused here, before any point is computed.
            held.enter_context(
                output_lock(directory, name=f".{name}.lock", what=f"sweep store {str(directory / name)!r}.zarr")
            )
            # What a killed run left: temporary files of the NetCDF file and of zarr's chunk writes.
            remove_stale_temporaries(directory, name=f"{name}.nc", locked=True)
            remove_stale_zarr_temporaries(directory / f"{name}.zarr")
            store = SweepStore(directory / f"{name}.zarr", grid, overwrite=overwrite)
        except BaseException:
            _close(ex, executor is None, abort=False)
            raise
        if progress:
            for line in store.notes:
                print(line, file=sys.stderr)
        return _run(grid, store, ex, executor is None, directory / f"{name}.nc", progress, retry_failed)


def _run(
    grid: SweepGrid, store: SweepStore, ex: Any, owned: bool, netcdf: Path, progress: bool, retry_failed: bool
) -> SweepResult:
    todo = store.pending(retry_failed=retry_failed)
    bar = SweepProgress(grid.size, grid.size - len(todo), enabled=progress)
    try:
        for result in ex.run(grid.task_objects, (grid.point(i) for i in todo)):
            bar.update(store.write(result) == FAILED)
    except BrokenProcessPool as exc:
        _close(ex, owned, abort=True)
        counts = _finish(store, netcdf, bar, progress, interrupted=True)
        raise SaltationError(
            f"a worker process of the sweep died ({exc}); {counts.done + counts.skipped} finished points are "
            f"stored in {store.path}; re-run the same sweep to resume, or use fewer workers if memory ran out"
        ) from exc
    except SchedulerLostError as exc:
        _close(ex, owned, abort=True)
        counts = _finish(store, netcdf, bar, progress, interrupted=True)
        raise SchedulerLostError(
            f"{exc}; the store {str(store.path)!r} is kept with {counts.done + counts.skipped} finished points: "
            "re-run the same sweep, on a cluster or on local workers, to resume"
        ) from exc
    except BaseException as exc:
        _close(ex, owned, abort=True)
        # After a failed store write (a full disk) the NetCDF file fails too: report the first failure.
        with contextlib.suppress(OSError) if isinstance(exc, OSError) else contextlib.nullcontext():
            _finish(store, netcdf, bar, progress, interrupted=True)
        raise
    _close(ex, owned, abort=False)
    counts = _finish(store, netcdf, bar, progress, interrupted=False)
    # The dataset as written (one call, so that its history attribute is the file's).
    from .._output import NETCDF_ENGINE

    with xr.open_dataset(netcdf, engine=NETCDF_ENGINE) as written:
        dataset = written.load()
    return SweepResult(dataset=dataset, counts=counts, store=store.path, netcdf=netcdf, executor=ex.describe())


def _close(ex: Any, owned: bool, *, abort: bool) -> None:
    if abort and hasattr(ex, "abort"):
        ex.abort()
    elif owned:
        ex.close()


def _finish(store: SweepStore, netcdf: Path, bar: SweepProgress, progress: bool, *, interrupted: bool) -> SweepCounts:
    counts = bar.close(interrupted=interrupted)
    write_netcdf(store.to_dataset(), netcdf)
    if progress:
        print(counts.summary(), file=sys.stderr)
    return counts
