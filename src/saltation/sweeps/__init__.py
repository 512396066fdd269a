"""Parameter sweeps: grids of independent runs on a local pool or a Dask cluster.

A :class:`SweepGrid` (models x J x k x options, validated before any work) is
turned into independent tasks (:data:`TASKS`), run by an executor
(:data:`EXECUTORS`: in process, a local process pool, or Dask distributed) and
stored point by point in a resumable Zarr store; the result is one xarray
Dataset with dims ``(model, J, k)``, also written as NetCDF. Work that is not a
grid (:class:`Job`: one call, one stored file per key) runs beside grids
(:class:`GridJob`) on the same executor with :func:`run_tasks`. Beside the 1D tasks, the 2D model
(:data:`PLANFORM_TASK`) and the lattice (:data:`LATTICE_TASK`, :func:`lattice_sweep`,
:func:`compare_with_continuum`) run as tasks of the same engine.

Example
-------
>>> grid = SweepGrid(models=("no", "symmetric"), J=(4.62, 4.7), band_fractions=(0.25, 0.5, 0.75))
>>> result = run_sweep(grid, "out")          # doctest: +SKIP
>>> result.dataset.linear_phase_velocity     # doctest: +SKIP
"""

from __future__ import annotations

from ._executors import (
    EXECUTORS,
    SCHEDULER_TIMEOUT,
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    default_workers,
    evaluate_point,
    make_executor,
)
from ._grid import PointSpec, SweepGrid
from ._job import GridJob, Job, JobStatus, evaluate_unit
from ._jobstore import JobStore, StoredJob, TaskStore
from ._lattice import (
    LATTICE_KEYS,
    LATTICE_TASK,
    compare_with_continuum,
    lattice_dataset,
    lattice_grid,
    lattice_sweep,
    lattice_task,
)
from ._planform import PLANFORM_KEYS, PLANFORM_TASK, planform_task
from ._progress import SweepCounts, SweepProgress, TaskCounts
from ._run import SweepResult, SweepStatus, run_sweep
from ._schedule import run_tasks
from ._store import DONE, FAILED, PENDING, SweepStore, write_netcdf
from ._tasks import TASKS, Task, get_task

__all__ = [
    "DONE",
    "EXECUTORS",
    "FAILED",
    "GridJob",
    "Job",
    "JobStatus",
    "JobStore",
    "LATTICE_KEYS",
    "LATTICE_TASK",
    "PLANFORM_KEYS",
    "PLANFORM_TASK",
    "PENDING",
    "SCHEDULER_TIMEOUT",
    "TASKS",
    "DaskExecutor",
    "PointSpec",
    "ProcessExecutor",
    "SerialExecutor",
    "StoredJob",
    "SweepCounts",
    "SweepGrid",
    "SweepProgress",
    "SweepResult",
    "SweepStatus",
    "SweepStore",
    "Task",
    "TaskCounts",
    "TaskStore",
    "compare_with_continuum",
    "default_workers",
    "evaluate_point",
    "evaluate_unit",
    "get_task",
    "lattice_dataset",
    "lattice_grid",
    "lattice_sweep",
    "lattice_task",
    "make_executor",
    "planform_task",
    "run_sweep",
    "run_tasks",
    "write_netcdf",
]
