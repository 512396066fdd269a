"""One outcome vocabulary for every result: an integer enum whose members carry a message.

As diffrax's ``RESULTS`` (one enumeration whose members are messages), every result
class of saltation has a ``status``, a member of :class:`Outcome`, and a ``message``.
A member is still an ``int`` (files store it, with ``flag_values``/``flag_meanings``),
``str()`` gives its name, and it carries

* ``message``: what it means and, for a failure, what to change. Messages name the
  API's arguments in backquotes (```t_end```); the command line prints each as the
  option that sets it (``--t-end``), ``tests/test_robustness.py`` checks that every
  name is an argument of the public API;
* ``success``: whether the computation delivered what was asked.

A result's own ``message`` defaults to its status's message and may say more (the
residual, the step, the parameter value). A result takes the few members that apply
to it; its docstring lists them.
"""

from __future__ import annotations

import enum
from typing import Any

import numpy as np

__all__ = ["Outcome"]


class Outcome(enum.IntEnum):
    """The outcome of a computation: ``int(status)``, ``status.name``, ``status.message``, ``status.success``.

    The members are grouped by the kind of computation (any, time runs, the state a
    long bed ends in, Newton's method, the continuation of a curve, the answers of
    the theory).
    """

    message: str
    success: bool

    def __new__(cls, value: int, message: str = "", success: bool = True) -> Outcome:
        obj = int.__new__(cls, value)
        obj._value_ = value
        obj.message = message
        obj.success = bool(success)
        return obj

    def __str__(self) -> str:
        return self.name

    @classmethod
    def flag_attributes(cls, long_name: str) -> dict[str, Any]:
        """CF attributes of an integer variable holding a member: ``flag_values``, ``flag_meanings``."""
        members = list(cls)
        return {
            "long_name": long_name,
            "units": "1",
            "flag_values": np.array([int(s) for s in members], dtype=np.int8),
            "flag_meanings": " ".join(s.name.lower() for s in members),
        }

    def variable(self, long_name: str) -> tuple[tuple[()], np.int8, dict[str, Any]]:
        """An xarray variable ``(dims, value, attrs)`` holding this member (see :meth:`flag_attributes`)."""
        return ((), np.int8(int(self)), type(self).flag_attributes(long_name))

    # ---- any computation
    COMPUTED = 0, "computed", True
    DONE = 1, "computed and stored", True
    COMPLETE = 2, "every task computed", True
    PARTIAL = 3, "some tasks failed (their messages say why): run again to retry them", False
    FAILED = 4, "failed (the message says why)", False
    PASSED = 5, "every check passed", True
    INTERRUPTED = 6, "interrupted (Ctrl-C): what was computed so far is kept", False
    TIME_LIMIT = 7, "stopped at `max_time` (wall clock): what was computed so far is kept", False
    # ---- time runs
    T_END = 10, "reached `t_end`", True
    STEADY = 11, "reached a steady state", True
    FLAT = 12, "the bed is flat: the ripple decayed or vanished", True
    STOPPED = 13, "the run's own stop rule ended it", True
    SETTLED = 14, "the crest count kept its value for `settle_time` after a slip", True
    NOT_STEADY = 15, "reached `t_end` before a steady state: raise `t_end`", False
    MAX_STEPS = 16, "reached the step limit `max_steps` before `t_end`: raise `dt_max` or `max_steps`", False
    UNRESOLVED = 17, "not resolved to `tol` at the most modes allowed: raise `max_modes` or loosen `tol`", False
    # ---- the state a long bed ends in
    UNIFORM = 20, "the modulation decayed: a uniform ripple train", True
    TRAVELLING = 21, "a travelling modulation: constant variances, the pattern drifts", True
    IRREGULAR = 22, "an irregular modulation: the variances keep fluctuating", True
    GROWING = 23, "still growing at `t_end`: no final state yet", True
    FROZEN = 24, "the crest count stopped changing (frozen)", True
    COARSENING = 25, "the mean wavelength still grows at `t_end` (coarsening)", True
    UNSETTLED = 26, "the crest count still changes at `t_end` without a growing wavelength", True
    NO_RIPPLES = 27, "the bed carries no ripple band (flat to round-off): nothing to measure", False
    RIPPLED = 28, "a ripple pattern stands", True
    # ---- Newton's method
    CONVERGED = 30, "Newton converged", True
    MAX_ITERATIONS = (
        31,
        "Newton reached its iteration cap before the residual tolerance: move `J` closer to onset or raise `n_modes`",
        False,
    )
    DIVERGED = (
        32,
        "Newton diverged (the landing map failed or the residual grew): move `J` closer to onset or raise `n_modes`",
        False,
    )
    # ---- continuation of a curve
    REACHED_LIMIT = 40, "reached the end of the parameter range", True
    SUCCESS = 41, "produced the requested number of points (`n_points`)", True
    MAX_POINTS = 42, "stopped at the most points before the end of the curve: raise `n_points` to go further", False
    STEP_TOO_SMALL = 43, "the corrector failed at the smallest step: raise the resolution (`n_modes`)", False
    LANDING_FOLD = 44, "the landing map folds (min dT/dxi < 0): stopped before the fold, as asked", True
    # ---- answers of the theory
    STABLE = 50, "stable: no perturbation grows", True
    UNSTABLE = 51, "unstable: some perturbation grows", True
    NO_GROWING_MODE = 52, "the flat bed is linearly stable: no mode grows, so none grows fastest (raise `J`)", False
    BAND = 53, "a band of stable ripples exists", True
    NO_BAND = 54, "no stable ripple at this `J` (the band's edges are NaN)", True
    UNCERTAIN = 55, "the band's edges could not be computed to the tolerance: they are uncertain", True
    UNSTABLE_AT_ONSET = 56, "no stable ripple near onset: even the ripple at k_c is sideband-unstable", True
    SUBCRITICAL = 57, "the bifurcation is subcritical (Re Gamma >= 0): no small-amplitude ripples", True
    REVERSAL = 58, "the phase velocity changes sign in the range", True
    NO_REVERSAL = 59, "the ripple keeps its direction through the range (widen `value_range` to look further)", True
    BRANCH_ENDED = (
        60,
        "the ripple ceased to exist before the end of the range: narrow `value_range` or choose another `k`",
        False,
    )
    DEFINED = 61, "(A-13) has a single positive maximum: the printed Eckhaus band", True
    UNDEFINED = (
        62,
        "(A-13) changes sign or diverges: the printed analysis does not apply to this law; "
        "use the rederived sidebands or the exact band (eckhaus_rederived, eckhaus_boundary)",
        False,
    )
    EXISTS = 63, "a supercritical ripple exists (sigma/lambda > 0)", True
    NO_RIPPLE = 64, "no supercritical ripple (sigma/lambda <= 0): choose `k` inside the band above onset", True
    OUTSIDE_EXPANSION = (
        65,
        "outside the range of the weakly nonlinear expansion (eps = sqrt((J - J_c)/J_c) too large): "
        "the leading-order values are no prediction; move `J` closer to onset",
        False,
    )
