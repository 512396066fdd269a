"""What a run does at a steady state by the criterion: stop (and how it ended), wait, or refine.

:func:`judge` turns a :class:`~saltation.simulation.SteadyCheck` (the simulated
state against the travelling ripple of the same modes) into a :class:`Verdict`:

* ``"stop"`` with a status and message: verified to ``tol``, or the best the
  run can do (forced modes, the most modes allowed, a time integration that
  settles off its fixed point);
* ``"wait"``: still approaching the fixed point (exponentially, however
  slowly), or still more than one ripple pattern: integrate on;
* ``"double"``: the truncation error dominates: continue on twice the modes;
* ``"one-ripple"``: the same, on one of several identical ripples.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._status import Outcome
from ._verify import SteadyCheck

__all__ = ["STAGNATION", "TIME_ERROR_FRACTION", "Verdict", "judge"]

#: A steady state is verified once its distance from the fixed point is below
#: this fraction of ``tol`` (the distance decays exponentially: cheap to wait).
TIME_ERROR_FRACTION = 0.1
#: The approach to the fixed point counts as stalled when the time error did not
#: fall below this fraction of its value at the previous check (a slow but
#: steady exponential approach is waited for).
STAGNATION = 0.99


@dataclass(frozen=True)
class Verdict:
    """The decision at a steady state; ``error_estimate`` None leaves the run's estimate as it was."""

    action: str
    status: Outcome | None = None
    message: str = ""
    error_estimate: float | None = None


def judge(
    check: SteadyCheck,
    *,
    spectral: bool,
    tol: float,
    adaptive: bool,
    n_modes: int,
    max_modes: int,
    previous_time_error: float,
    min_slope: float,
) -> Verdict:
    """The :class:`Verdict` on ``check`` for a run at ``n_modes`` (see the module docstring)."""
    if not spectral and not math.isfinite(check.time_error):
        # No resolved ripple to measure against: no error to state (never a NaN in the message).
        return Verdict(
            "stop",
            Outcome.UNRESOLVED,
            f"a1 and v stationary, but the error could not be estimated: {check.reason}; "
            "try more `n_sites` or a lower `tol`",
            math.nan,
        )
    if not spectral:
        # The paper's scheme: its whole error, measured against the resolved ripple.
        return Verdict(
            "stop",
            Outcome.STEADY,
            f"steady ripple; differs from the travelling ripple resolved to {tol:g} by "
            f"{check.time_error:.2g} (relative, a1 and v)",
            check.error_estimate,
        )
    if check.ripple is None and check.reason.startswith("modes off"):
        return Verdict("wait")
    if check.ripple is None:
        return Verdict(
            "stop",
            Outcome.UNRESOLVED,
            f"a1 and v stationary, but the error could not be estimated: {check.reason}; "
            "try more modes (`n_modes`) or a smaller step (`dt_max`)",
            math.nan,
        )
    if check.time_error > TIME_ERROR_FRACTION * tol and check.time_error < STAGNATION * previous_time_error:
        # Still approaching the fixed point (exponentially, however slowly): integrate on.
        return Verdict("wait")
    estimate = check.error_estimate
    if estimate <= tol:
        return Verdict(
            "stop",
            Outcome.STEADY,
            f"steady ripple, verified: the travelling ripple of the same {n_modes} modes is "
            f"{check.time_error:.1e} away, estimated error {estimate:.1e} (relative, a1 and v)",
            estimate,
        )
    if check.truncation_error > check.time_error and adaptive and 2 * n_modes <= max_modes:
        action = "one-ripple" if check.fundamental > 1 else "double"
        return Verdict(action, message=f"error estimate {estimate:.1e} > tol", error_estimate=estimate)
    if not adaptive:
        # The modes were forced: the run did reach its steady state; say how accurate it is.
        return Verdict(
            "stop",
            Outcome.STEADY,
            f"steady ripple with the {n_modes} modes asked for; estimated error "
            f"{estimate:.1e} > tol = {tol:g} (relative, a1 and v): leave the modes "
            "to the adaptive resolution (no `n_modes`) to meet it",
            estimate,
        )
    if check.truncation_error > check.time_error:
        return Verdict(
            "stop",
            Outcome.UNRESOLVED,
            f"steady ripple, but NOT resolved to tol = {tol:g}: estimated error "
            f"{estimate:.1e} with {n_modes} modes (the landing map "
            f"{'folds' if min_slope < 0 else 'is steep'}, min dT/dxi = {min_slope:.3g}); "
            "raise `max_modes` or `n_modes`, or loosen `tol`",
            estimate,
        )
    return Verdict(
        "stop",
        Outcome.UNRESOLVED,
        f"steady ripple, but NOT resolved to tol = {tol:g}: the time integration settles "
        f"{check.time_error:.1e} from the fixed point of its {n_modes} modes (estimated error "
        f"{estimate:.1e}); lower `rtol` or `dt_max`, or loosen `tol`",
        estimate,
    )
