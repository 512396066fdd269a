"""Parameter sweeps: grids of independent runs on a local pool or a Dask cluster.

A :class:`SweepGrid` (models x J x k x options, validated before any work) is
turned into independent tasks (:data:`TASKS`), run by an executor
(:data:`EXECUTORS`: in process, a local process pool, or Dask distributed) and
stored point by point in a resumable Zarr store; the result is one xarray
Dataset with dims ``(model, J, k)``, also written as NetCDF.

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
from ._progress import SweepCounts, SweepProgress
from ._run import SweepResult, SweepStatus, run_sweep
from ._store import DONE, FAILED, PENDING, SweepStore, write_netcdf
from ._tasks import TASKS, Task, get_task

__all__ = [
    "DONE",
    "EXECUTORS",
    "FAILED",
    "PENDING",
    "SCHEDULER_TIMEOUT",
    "TASKS",
    "DaskExecutor",
    "PointSpec",
    "ProcessExecutor",
    "SerialExecutor",
    "SweepCounts",
    "SweepGrid",
    "SweepProgress",
    "SweepResult",
    "SweepStatus",
    "SweepStore",
    "Task",
    "default_workers",
    "evaluate_point",
    "get_task",
    "make_executor",
    "run_sweep",
    "write_netcdf",
]
