"""What a study runs beside its grids: a job (one function call) or a grid job, and the worker's side of both.

A study (``saltation reproduce``) is a few named groups of independent units of
work. A group holds :class:`GridJob` s (a :class:`~saltation.sweeps.SweepGrid`
whose points are the units, kept in a resumable Zarr store ``<name>.zarr``) and
:class:`Job` s (one function call with plain keyword arguments, kept as one file
per key under ``<group>/``, see ``JobStore`` (``sweeps._jobstore``)).
:func:`evaluate_unit` runs one unit in a worker; :func:`plain_value` turns a
job's value into the JSON-able data it is stored as.
"""

from __future__ import annotations

import hashlib
import json
import re
import time
import traceback
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._executors import ERROR_LENGTH, evaluate_point
from ._grid import SweepGrid

__all__ = ["GridJob", "Job", "evaluate_unit", "plain_value"]

#: Keys name files: letters, digits and ``._=+-`` only.
KEY_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._=+-]{0,150}$")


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
def error_text(exc: BaseException) -> str:
    """``exc`` as one line, ``Type: message``, cut to the stored error's length."""
    message = " ".join(str(exc).split()) or traceback.format_exception_only(exc)[-1].strip()
    text = f"{type(exc).__name__}: {message}"
    return text if len(text) <= ERROR_LENGTH else text[: ERROR_LENGTH - 3] + "..."


def evaluate_unit(unit: Mapping[str, Any]) -> dict[str, Any]:
    """Run one unit in a worker: a grid point (``kind == "point"``) or a job (``"job"``).

    Returns the unit's ``id`` and ``cpu`` (processor seconds it took) with, for a point,
    ``evaluate_point``'s result; for a job, ``{"value", "error",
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
        value, error = None, error_text(exc)
    elapsed = time.perf_counter() - start
    return {"id": unit["id"], "value": value, "error": error, "elapsed": elapsed, "cpu": time.process_time() - cpu}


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
