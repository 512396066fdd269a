"""One predictor-corrector step along the curve, and the control of its length.

The step predicts along the unit tangent t of the curve in u = (y, p) and
corrects on the hyperplane t.(u - u_pred) = 0 (:class:`Solver`), from the
second-order prediction when there is a previous point. The step grows when
the chord from the last point would contract fast, shrinks when it would not,
and halves after a failed corrector.
"""

from __future__ import annotations

import numpy as np

from ._corrector import Corrected, Solver

__all__ = ["StepControl", "predictor_corrector"]

#: Step adaptation: grow after an easy corrector, shrink after a hard one.
STEP_GROW, STEP_SHRINK = 1.5, 0.5
#: Step control by the chord's contraction (the largest ratio of successive residuals): the step
#: grows below the first, shrinks above the second (and after a fresh Jacobian); the chord's rate is
#: about the step times the curvature, so it measures how far the Jacobian of the last point carries.
EASY_CONTRACTION, HARD_CONTRACTION = 0.1, 0.3
#: A corrector that moves farther than this fraction of the step from the prediction is refused (the
#: step is halved): it may have found another solution branch (the flat bed near a bifurcation).
MAX_CORRECTION = 0.25
#: The default steps are fractions of the range in p along the first tangent, at most this many times
#: the same fractions in arclength.
MAX_STRETCH = 10.0


def _second_order_start(u: np.ndarray, u_prev: np.ndarray, t: np.ndarray, u_pred: np.ndarray, ds: float) -> np.ndarray:
    """Start of the corrector: the parabola through u_prev and u with tangent t at u, at ds.

    Projected onto the corrector's hyperplane t.(u - u_pred) = 0. Its error is
    O(ds^3) against O(ds^2) for the tangent predictor.
    """
    chord = u - u_prev
    h = float(np.linalg.norm(chord))
    if h == 0.0:
        return u_pred
    curvature = (h * t - chord) / h**2
    start = u_pred + ds**2 * curvature
    return start - t * float(t @ (start - u_pred))


class StepControl:
    """The arclength step ``ds`` between ``ds_min`` and ``ds_max``."""

    def __init__(self, ds: float, ds_min: float, ds_max: float) -> None:
        self.ds, self.ds_min, self.ds_max = ds, ds_min, ds_max

    @classmethod
    def first(cls, t0: np.ndarray, span: float, step: float | None, max_step: float | None) -> StepControl:
        """The steps from the first tangent ``t0`` and the range ``span`` in p, or those asked for."""
        # Default steps: 1/40 and 1/20 of the range in p along the first tangent (the arclength counts
        # the unknowns too: a phase velocity that changes fast with p would otherwise take all of it).
        stretch = 1.0 / max(abs(float(t0[-1])), 1.0 / MAX_STRETCH)
        ds = stretch * span / 40.0 if step is None else step
        # A step longer than the whole range along the tangent (stretch * span) would leave it at
        # once: the largest step is clipped there, so that the smallest (1e-6 of it) stays a step.
        ds_max = min(stretch * span / 20.0 if max_step is None else max_step, stretch * span)
        ds = min(ds, ds_max)
        return cls(ds, 1e-6 * ds_max, ds_max)

    def refused(self) -> bool:
        """Shrink the step after a refused point; False where it falls below ``ds_min``."""
        self.ds *= STEP_SHRINK
        return not self.ds < self.ds_min

    def adapt(self, done: Corrected, solver: Solver, jac_before: np.ndarray | None) -> None:
        """The next step after the accepted corrector ``done`` (``solver`` at the new point's resolution)."""
        # Step control by the contraction that the chord with the Jacobian near the last point
        # would show over this step: ||(J_start - J_last) delta|| / ||F(start)||, delta the first
        # (Newton) correction; to first order the ratio of that chord's first two residuals.
        contraction = done.contraction
        if done.first_step is not None and jac_before is not None and done.first_residual > 0:
            assert solver.jac is not None
            if solver.jac.shape == jac_before.shape:
                change = solver.jac @ done.first_step - jac_before @ done.first_step
                contraction = float(np.max(np.abs(change))) / done.first_residual
        if done.refreshed or contraction > HARD_CONTRACTION:
            self.ds = max(self.ds * STEP_SHRINK, self.ds_min)
        elif contraction < EASY_CONTRACTION:
            self.ds = min(self.ds * STEP_GROW, self.ds_max)


def predictor_corrector(
    solver: Solver, u: np.ndarray, u_prev: np.ndarray | None, t: np.ndarray, control: StepControl
) -> Corrected | None:
    """The next point from u along the tangent t, the step halved until the corrector converges; None below ds_min."""
    while control.ds >= control.ds_min:
        ds = control.ds
        u_pred = u + ds * t
        starts = [_second_order_start(u, u_prev, t, u_pred, ds), None] if u_prev is not None else [None]
        for start_at in starts:
            # every attempt takes its own Jacobian at its start: nothing of a failed one is kept
            done = solver.correct(u_pred, t, start_at, fresh=True)
            if done is not None and float(np.linalg.norm(done.u - u_pred)) > MAX_CORRECTION * ds:
                done = None  # the corrector went farther than the step: another branch, perhaps
            if done is not None:
                return done
        control.ds *= STEP_SHRINK
    return None
