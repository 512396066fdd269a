# The public names of ``saltation.sweeps``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._executors import EXECUTORS, SCHEDULER_TIMEOUT, DaskExecutor, ProcessExecutor, SerialExecutor, make_executor
from ._grid import SweepGrid
from ._job import GridJob, Job
from ._jobstore import TaskStore
from ._lattice import LATTICE_TASK, compare_with_continuum, lattice_sweep
from ._planform import PLANFORM_TASK
from ._run import SweepResult, run_sweep
from ._schedule import run_tasks
from ._store import SweepStore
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
