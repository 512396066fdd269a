"""What a sweep computes at one point: the task registry.

A task is a pure, module-level function of a point specification (model name,
J, k and options, plain data so that it pickles to any worker) returning a dict
of scalar diagnostics. The solvers are imported inside the functions, so a
worker loads only what its tasks need.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..diagnostics import DIAGNOSTIC_KEYS

__all__ = ["TASKS", "Task", "get_task"]

#: Shape diagnostics of a ripple, shared by simulate, travelling and theory.
SHAPE_KEYS = DIAGNOSTIC_KEYS


@dataclass(frozen=True)
class Task:
    """One kind of computation at a grid point.

    Parameters
    ----------
    name : str
        Registry name; the dataset variables are ``<name>_<key>``.
    function : callable
        ``function(point) -> dict``; ``point`` has keys ``model``, ``J``, ``k``,
        ``options`` (only the options this task declares) and ``index``. It must
        be importable by name (module level) to run on worker processes.
    keys : tuple of str
        The scalar diagnostics it returns (missing ones are stored as NaN).
    options : mapping
        Option names and defaults. ``None`` as default means "the solver's own
        default"; the type of any other default is the type an option must have.
        In a grid, ``"<task>.<option>"`` sets an option for this task only (it wins
        over a plain ``"<option>"`` shared by several tasks).
    description : str
        One line for listings.
    """

    name: str
    function: Callable[[dict[str, Any]], Mapping[str, Any]]
    keys: tuple[str, ...]
    options: Mapping[str, Any] = field(default_factory=dict)
    description: str = ""

    def check_option(self, name: str, value: Any) -> None:
        """Raise ValueError/TypeError unless ``value`` suits option ``name``."""
        if name not in self.options:
            raise ValueError(f"task {self.name!r} has no option {name!r}; valid: {', '.join(self.options)}")
        default = self.options[name]
        if value is None or default is None:
            return
        kinds: tuple[type, ...] = (int, float) if isinstance(default, float) else (type(default),)
        if isinstance(value, bool) and not isinstance(default, bool):
            kinds = ()
        if not isinstance(value, kinds):
            raise TypeError(
                f"option {name!r} of task {self.name!r} must be {type(default).__name__}, "
                f"got {value!r} ({type(value).__name__})"
            )

    def run(self, point: Mapping[str, Any]) -> dict[str, float]:
        """Evaluate at ``point`` and return the declared keys as floats."""
        given = dict(point.get("options", {}))
        options = {n: v for n, v in given.items() if n in self.options}
        prefix = f"{self.name}."
        options.update({n[len(prefix) :]: v for n, v in given.items() if n.startswith(prefix)})
        out = self.function({**point, "options": options})
        return {key: _scalar(out.get(key, math.nan)) for key in self.keys}


def _scalar(value: Any) -> float:
    if value is None:
        return math.nan
    if hasattr(value, "value") and not isinstance(value, int | float | np.generic):  # enums
        value = value.value
    try:
        return float(np.real(value))
    except (TypeError, ValueError):
        return math.nan


def _given(options: Mapping[str, Any]) -> dict[str, Any]:
    # None means "leave the solver's default", so it is not passed on.
    return {n: v for n, v in options.items() if v is not None}


def _model(point: Mapping[str, Any]):
    from ..models import get_model

    return get_model(point["model"], point["J"])


# ----------------------------------------------------------------------- linear
def linear_task(point: Mapping[str, Any]) -> dict[str, float]:
    """Growth rate, frequency, phase and group velocity of the flat bed [KBH eqs. 12–14]."""
    from .. import linear as lin

    model = _model(point)
    k = np.atleast_1d(point["k"])
    ky = point["options"].get("ky", 0.0)
    return {
        "sigma": float(lin.growth_rate(model, k, ky)[0]),
        "omega": float(lin.frequency(model, k)[0]),
        "phase_velocity": float(lin.phase_velocity(model, k)[0]),
        "group_velocity": float(lin.group_velocity(model, k)[0]),
    }


# -------------------------------------------------------------------- simulate
SIMULATE_KEYS = (*SHAPE_KEYS, "t_end", "steps", "folded", "converged")


def simulate_task(point: Mapping[str, Any]) -> dict[str, float]:
    """Time integration to steady state from the paper's sinusoid [KBH Sec. V].

    Option ``amplitude="theory"`` starts from the sinusoid with the weakly
    nonlinear amplitude; the other options are simulate's flat keywords
    (``simulate_arguments``).
    """
    from ..simulation import simulate
    from ..simulation._options import simulate_arguments

    model = _model(point)
    options = _given(point["options"])
    if options.get("amplitude") == "theory":
        # Start the sinusoid at the weakly nonlinear amplitude (still centred on h = 0):
        # the slow approach along the amplitude direction is skipped, the shape still relaxes.
        prediction = _prediction(point["model"], float(point["J"]), float(point["k"]))
        options["amplitude"] = prediction.a1 if prediction.exists else None
        options = _given(options)
    result = simulate(model, point["k"], **simulate_arguments(**options))
    return dict(result.diagnostics)


SIMULATE_OPTIONS = {
    "n_modes": None,
    "method": None,
    "amplitude": None,
    "t_end": None,
    "steady_tol": None,
    "wavelengths": None,
}


# ------------------------------------------------------------------ travelling
TRAVELLING_KEYS = (*SHAPE_KEYS, "residual", "iterations", "stable", "max_growth")


def travelling_task(point: Mapping[str, Any]) -> dict[str, float]:
    """Steadily travelling ripple by Newton's method, optionally its Bloch stability."""
    from ..travelling import bloch_stability, travelling_ripple

    options = _given(point["options"])
    bloch = bool(options.pop("bloch", False))
    ripple = travelling_ripple(_model(point), point["k"], **options)
    out = dict(ripple.diagnostics)
    if bloch:
        stab = bloch_stability(ripple)
        out.update(stable=float(bool(stab.stable)), max_growth=float(stab.max_growth))
    return out


TRAVELLING_OPTIONS = {"n_modes": None, "tol": None, "bloch": False}


# ---------------------------------------------------------------------- theory
THEORY_KEYS = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "group_velocity", "landau", "exists")


def theory_task(point: Mapping[str, Any]) -> dict[str, float]:
    """Weakly nonlinear prediction of the ripple [KBH eqs. 38–42, 49–53]."""
    return dict(_prediction(point["model"], float(point["J"]), float(point["k"])).to_dict())


@functools.lru_cache(maxsize=16)
def _prediction(model: str, J: float, k: float) -> Any:
    """The weakly nonlinear prediction at a point, once per worker: the theory task and the simulation's
    starting amplitude at the same point ask for the same one."""
    from ..models import get_model
    from ..weakly_nonlinear import ripple_prediction

    return ripple_prediction(get_model(model, J), k)


# -------------------------------------------------------------------- dynamics
DYNAMICS_KEYS = (
    "slipped",
    "first_slip_time",
    "n_slips",
    "measured_growth",
    "measured_mu",
    "bloch_growth",
    "bloch_mu",
    "bloch_growth_continuum",
    "growth_error",
    "k_final",
    "crests_final",
    "k_final_in_band",
    "inside_band",
    "agrees",
    "k_low",
    "k_high",
    "t_end",
)


def dynamics_task(point: Mapping[str, Any]) -> dict[str, float]:
    """The Eckhaus test by simulation (:func:`saltation.dynamics.eckhaus_test`): a uniform train at k plus noise."""
    from ..dynamics import eckhaus_test

    result = eckhaus_test(_model(point), point["k"], **_given(point["options"]))
    out = result.to_dict()
    out["k_low"], out["k_high"] = result.band
    out["first_slip_time"] = result.first_slip_time
    return out


DYNAMICS_OPTIONS = {
    "wavelengths": None,
    "t_end": None,
    "seed": None,
    "noise": None,
    "modes_per_wavelength": None,
    "sample_interval": None,
    "settle_time": None,
}


#: Registry of tasks by name.
TASKS: dict[str, Task] = {
    "linear": Task(
        "linear",
        linear_task,
        ("sigma", "omega", "phase_velocity", "group_velocity"),
        {"ky": 0.0},
        "flat-bed growth rate, frequency, phase and group velocity",
    ),
    "simulate": Task("simulate", simulate_task, SIMULATE_KEYS, SIMULATE_OPTIONS, "time integration to steady state"),
    "travelling": Task(
        "travelling", travelling_task, TRAVELLING_KEYS, TRAVELLING_OPTIONS, "travelling-ripple Newton solver"
    ),
    "theory": Task("theory", theory_task, THEORY_KEYS, {}, "weakly nonlinear prediction"),
    "dynamics": Task(
        "dynamics",
        dynamics_task,
        DYNAMICS_KEYS,
        DYNAMICS_OPTIONS,
        "Eckhaus test by simulation: slips, sideband growth and final k of a uniform train",
    ),
}


def get_task(task: str | Task) -> Task:
    """A task from its registry name, or ``task`` itself if it is a :class:`Task`."""
    if isinstance(task, Task):
        return task
    if not isinstance(task, str) or task not in TASKS:
        raise ValueError(f"tasks must be names in {', '.join(map(repr, TASKS))} or Task objects; got {task!r}")
    return TASKS[task]
