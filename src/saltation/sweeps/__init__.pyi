# The public names of ``saltation.sweeps``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._executors import (
    EXECUTORS,
    SCHEDULER_TIMEOUT,
    DaskExecutor,
    ProcessExecutor,
    SerialExecutor,
    make_executor,
)
from ._executors import default_workers as default_workers
from ._executors import evaluate_point as evaluate_point
from ._grid import PointSpec as PointSpec
from ._grid import SweepGrid
from ._job import GridJob, Job
from ._job import evaluate_unit as evaluate_unit
from ._jobstore import JobStore as JobStore
from ._jobstore import StoredJob as StoredJob
from ._jobstore import TaskStore
from ._lattice import LATTICE_KEYS as LATTICE_KEYS
from ._lattice import LATTICE_TASK, compare_with_continuum, lattice_sweep
from ._lattice import lattice_dataset as lattice_dataset
from ._lattice import lattice_grid as lattice_grid
from ._lattice import lattice_task as lattice_task
from ._planform import PLANFORM_KEYS as PLANFORM_KEYS
from ._planform import PLANFORM_TASK
from ._planform import planform_task as planform_task
from ._progress import SweepCounts as SweepCounts
from ._progress import SweepProgress as SweepProgress
from ._progress import TaskCounts as TaskCounts
from ._run import SweepResult, run_sweep
from ._schedule import run_tasks

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._store import DONE as DONE
from ._store import FAILED as FAILED
from ._store import PENDING as PENDING
from ._store import SweepStore
from ._store import write_netcdf as write_netcdf
from ._tasks import TASKS, Task, get_task

__all__ = [
    "SweepGrid",
    "run_sweep",
    "SweepResult",
    "SweepStore",
    "EXECUTORS",
    "make_executor",
    "SerialExecutor",
    "ProcessExecutor",
    "DaskExecutor",
    "SCHEDULER_TIMEOUT",
    "Job",
    "GridJob",
    "run_tasks",
    "TASKS",
    "Task",
    "get_task",
    "TaskStore",
    "PLANFORM_TASK",
    "LATTICE_TASK",
    "lattice_sweep",
    "compare_with_continuum",
]
