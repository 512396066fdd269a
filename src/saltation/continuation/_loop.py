"""The continuation loop: :func:`continue_curve`, a loop over the predictor-corrector step and its control.

Each step predicts along the unit tangent t of the curve in u = (y, p) and
corrects on the hyperplane t.(u - u_pred) = 0 by Newton's method with the
chord (a Jacobian is computed at the corrector's start, the second-order
prediction, and kept while the residual contracts; it also gives the next
tangent), so folds in p are passed (:mod:`._step`, :mod:`._corrector`). At
every accepted point

* its error estimate is the difference to the point solved at 2N
  (:meth:`Discretisation.point_error`); where it exceeds ``tol`` the curve
  goes on at 2N (the resolution only grows), up to ``max_modes``
  (:mod:`._tracer`);
* the observables are evaluated; a sign change of one between two points, or
  of the p-component of the tangent (a fold), is an event, located after the
  curve (:mod:`._events`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

import numpy as np

from .._errors import SaltationError
from .._status import Outcome
from .._validation import check_finite, check_integer, check_positive
from ..limits import check_count
from ._corrector import Solver
from ._events import locate_events
from ._step import StepControl, predictor_corrector
from ._tracer import Tracer
from ._types import FOLD, Curve, CurvePoint, Discretisation, Observable

__all__ = ["checked_steps", "continue_curve"]

#: A stop rule: ``stop_rule(point, points)`` -> (reason, message) ends the curve after ``point``.
StopRule = Callable[[CurvePoint, list[CurvePoint]], tuple[str, str] | None]


def checked_steps(step: object, max_step: object) -> tuple[float | None, float | None]:
    """``step`` and ``max_step``: finite and > 0, and the first no larger than the largest."""
    first = None if step is None else check_positive("step", step)
    largest = None if max_step is None else check_positive("max_step", max_step)
    if first is not None and largest is not None and first > largest:
        raise ValueError(f"step must not exceed max_step, got step = {first!r} > max_step = {largest!r}")
    return first, largest


def continue_curve(
    disc: Discretisation,
    first: CurvePoint,
    stop: float,
    *,
    step: float | None = None,
    max_step: float | None = None,
    n_points: int | None = None,
    max_points: int = 200,
    tol: float | None = None,
    estimate_points: bool = True,
    adaptive: bool = True,
    max_modes: int = 512,
    residual_tol: float = 1e-12,
    observables: Mapping[str, Observable] | None = None,
    locate: Sequence[str] = (FOLD,),
    samples: Sequence[float] = (),
    stop_rule: StopRule | None = None,
    admissible: Callable[[CurvePoint, CurvePoint], bool] | None = None,
    on_point: Callable[[CurvePoint], None] | None = None,
    parameter_name: str = "p",
) -> Curve:
    """Follow the curve F(y, p) = 0 from ``first`` towards ``stop`` by pseudo-arclength continuation.

    Parameters
    ----------
    disc : Discretisation
        The problem at every resolution.
    first : CurvePoint
        A solution (its ``error_estimate``, if set, is kept).
    stop : float
        The end of the parameter range; the curve also ends where it returns to
        ``first.p`` after a fold.
    step, max_step : float, optional
        First and largest arclength step (default: those that advance p by 1/40 and 1/20 of
        ``abs(stop - p0)`` along the first tangent, at most 10 times those fractions); each
        finite and > 0, ``step <= max_step``. A ``max_step`` longer than the whole range
        along the first tangent is clipped to it; the smallest step tried is 1e-6 of it.
    n_points : int, optional
        Produce this many points (the first included) unless the curve ends
        first (status SUCCESS); by default follow it to its end, at most
        ``max_points`` (status MAX_POINTS if that stopped it).
    tol : float, optional
        Accuracy of every point (its error estimate, relative) and of every
        located event (absolute, times ``max(1, abs(p))``); None: no error estimates.
    estimate_points : bool
        Estimate every point's error (a solve at twice its modes); False: only the events'.
    adaptive : bool
        Double the modes where a point misses ``tol`` (else the points keep
        ``first.n_modes``, and events are located at N, 2N, 4N only).
    max_modes : int
        Most modes of a point's error estimate (the points have at most half) and of an event.
    residual_tol : float
        Newton tolerance (max-norm of F).
    observables : mapping, optional
        Name -> :data:`Observable`, evaluated at every point.
    locate : sequence of str
        Events to locate: :data:`FOLD` and names of ``observables``.
    samples : sequence of float
        Parameter values at which points are solved too (``Curve.samples``, at fixed p).
    stop_rule : callable, optional
        ``stop_rule(point, points)`` -> (reason, message) ends the curve after ``point``.
    admissible : callable, optional
        ``admissible(last, new)``: False refuses the step to ``new`` (it is halved), e.g. a jump
        onto a trivial solution branch.
    on_point : callable, optional
        Called with every accepted point (a progress bar).
    parameter_name : str
        The parameter's name in messages.

    Returns
    -------
    Curve
        Stops cleanly on KeyboardInterrupt, keeping the points found (no events located then).
    """
    # Longer than most functions for its signature and documentation: it checks the arguments, and
    # the work is _Run's (the first point, the steps, the end) and the step's (_step).
    stop = check_finite("stop", stop)
    p0 = float(first.p)
    if stop == p0:
        raise ValueError(f"stop must differ from the first point's {parameter_name} = {p0!r}")
    max_points = check_count("max_points", max_points, domain="n_points")
    requested = n_points is not None
    limit_points = check_count("n_points", n_points) if requested else max_points
    step, max_step = checked_steps(step, max_step)
    max_modes = check_integer("max_modes", max_modes, minimum=3)
    if tol is not None:
        tol = check_positive("tol", tol)
    observables = dict(observables or {})
    for name in locate:
        if name != FOLD and name not in observables:
            raise ValueError(f"locate: {name!r} is neither {FOLD!r} nor an observable ({', '.join(observables)})")
    tracer = Tracer(disc, residual_tol=residual_tol, observables=observables, tol=tol,
                    estimate_points=estimate_points, adaptive=bool(adaptive and estimate_points),
                    max_modes=max_modes)  # fmt: skip
    run = _Run(tracer, p0, stop, samples=samples, stop_rule=stop_rule, admissible=admissible, on_point=on_point,
               parameter_name=parameter_name)  # fmt: skip
    point, solver = run.start(first)
    solver.refresh(point.u)
    control = StepControl.first(solver.tangent(point.u, None, run.direction), abs(stop - p0), step, max_step)
    try:
        status, message, reason = run.follow(point, solver, control, limit_points)
    except KeyboardInterrupt:
        return Curve(run.points, [], run.sampled, Outcome.INTERRUPTED, f"interrupted after {len(run.points)} "
                     "points", unresolved=run.unresolved)  # fmt: skip
    return run.finish(status, message, reason, requested=requested, limit_points=limit_points, locate=locate)


class _Run:
    """One continuation under way: its points, samples and unresolved points, and how it ends."""

    def __init__(
        self,
        tracer: Tracer,
        p0: float,
        stop: float,
        *,
        samples: Sequence[float],
        stop_rule: StopRule | None,
        admissible: Callable[[CurvePoint, CurvePoint], bool] | None,
        on_point: Callable[[CurvePoint], None] | None,
        parameter_name: str,
    ) -> None:
        self.tracer = tracer
        self.p0, self.stop = p0, stop
        self.direction = 1.0 if stop > p0 else -1.0
        self.lo, self.hi = min(p0, stop), max(p0, stop)
        self.pending = sorted((float(s) for s in samples), key=lambda s: (s - p0) * self.direction)
        self.stop_rule, self.admissible, self.on_point = stop_rule, admissible, on_point
        self.name = parameter_name
        self.points: list[CurvePoint] = []
        self.sampled: list[CurvePoint] = []
        self.unresolved: list[int] = []

    def _mark(self, pt: CurvePoint) -> None:
        """Note the last point as unresolved where its error estimate misses tol."""
        tol = self.tracer.tol
        if tol is not None and pt.error_estimate is not None and pt.error_estimate > tol:
            self.unresolved.append(len(self.points) - 1)

    def _notify(self, pt: CurvePoint) -> None:
        if self.on_point is not None:
            self.on_point(pt)

    def start(self, first: CurvePoint) -> tuple[CurvePoint, Solver]:
        """The first point solved again at its own p (keeping its error estimate and data), and its solver."""
        tracer = self.tracer
        solver = tracer.solver(first.n_modes)
        start = tracer.at_fixed_p(solver, first.u, self.p0)
        if start is None:
            raise SaltationError(f"continuation: the first point at {self.name} = {self.p0:.6g} is no solution")
        point = tracer.make_point(solver, start)
        point.error_estimate = first.error_estimate
        point.data.update(first.data)
        point, solver = tracer.settle(point, solver)
        self.points.append(point)
        self._mark(point)
        self._notify(point)
        while self.pending and self.pending[0] == self.p0:
            self.sampled.append(point)
            self.pending.pop(0)
        return point, solver

    def follow(
        self, point: CurvePoint, solver: Solver, control: StepControl, limit_points: int
    ) -> tuple[Outcome, str, str]:
        """Step from ``point`` until the curve ends or has ``limit_points`` points: (status, message, reason)."""
        tracer = self.tracer
        t: np.ndarray | None = None
        u_prev: np.ndarray | None = None
        while len(self.points) < limit_points:
            u = point.u
            # One Jacobian per step, at the corrector's start: the first correction is a Newton step
            # and the chord after it contracts fast (the start is O(ds^3) from the curve). The next
            # tangent comes from the same Jacobian, taken that close to the accepted point.
            if solver.jac is None or solver.jac.shape[0] + 1 != u.size:
                solver.refresh(u)
            t = solver.tangent(u, t, self.direction)
            point.tangent = t
            jac_before = solver.jac
            done = predictor_corrector(solver, u, u_prev, t, control)
            if done is None:
                message = (
                    f"the corrector failed with arclength steps below {control.ds_min:.2e} at {self.name} = "
                    f"{point.p:.6g} ({point.n_modes} modes)"
                )
                return Outcome.STEP_TOO_SMALL, message, ""
            p_new = float(done.u[-1])
            trial: CurvePoint | None = None
            if self.admissible is not None and self.lo <= p_new <= self.hi:
                trial = tracer.make_point(solver, done)
                if not self.admissible(point, trial):
                    if not control.refused():
                        message = f"no admissible step above {control.ds_min:.2e} at {self.name} = {point.p:.6g}"
                        return Outcome.STEP_TOO_SMALL, message, ""
                    continue
            if p_new > self.hi or p_new < self.lo:
                return self._end_of_range(point, solver, u, done.u, p_new)
            new = trial if trial is not None else tracer.make_point(solver, done)
            new, new_solver = tracer.settle(new, solver)
            tracer.take_samples(new_solver, point, new, self.pending, self.sampled)
            if new.n_modes != point.n_modes:
                t = tracer.transfer_t(t, point.n_modes, new.n_modes)
                u_prev = None
            else:
                u_prev = u
            solver = new_solver
            self.points.append(new)
            self._mark(new)
            self._notify(new)
            point = new
            ended = self.stop_rule(new, self.points) if self.stop_rule is not None else None
            if ended is not None:
                reason, message = ended
                return Outcome.STOPPED, message, reason
            control.adapt(done, solver, jac_before)
        return Outcome.SUCCESS, "", ""

    def _end_of_range(
        self, point: CurvePoint, solver: Solver, u: np.ndarray, u_new: np.ndarray, p_new: float
    ) -> tuple[Outcome, str, str]:
        """A step from ``point`` past an end of the range to ``u_new``: the point exactly on that end, then stop."""
        tracer = self.tracer
        bound = self.hi if p_new > self.hi else self.lo
        w = (bound - point.p) / (p_new - point.p)
        c = tracer.at_fixed_p(solver, (1 - w) * u + w * u_new, bound, fresh=True)
        if c is not None:
            last = tracer.make_point(solver, c)
            last, solver = tracer.settle(last, solver)
            tracer.take_samples(solver, point, last, self.pending, self.sampled)
            self.points.append(last)
            self._notify(last)
            self._mark(last)
        end = "the end of the range" if bound == self.stop else "the start of the range again, after a fold"
        message = f"reached {end}, {self.name} = {bound:.6g}"
        if c is None:
            message += f" (the point exactly there did not converge; the last is at {point.p:.6g})"
        return Outcome.REACHED_LIMIT, message, ""

    def finish(
        self, status: Outcome, message: str, reason: str, *, requested: bool, limit_points: int,
        locate: Sequence[str],
    ) -> Curve:  # fmt: skip
        """The curve: the message of a curve that ran out of points, the last tangent, the located events."""
        points = self.points
        if status == Outcome.SUCCESS:
            where = f"{self.name} = {points[0].p:.6g} .. {points[-1].p:.6g}"
            end = f"the range goes on to {self.name} = {self.stop:.6g}"
            if requested:
                message = f"produced the requested {limit_points} points, {where} ({end})"
            else:
                status = Outcome.MAX_POINTS
                message = f"stopped at the most points ({limit_points}) at {self.name} = {points[-1].p:.6g} ({end})"
        # the last point's tangent, for a fold in the last interval
        last = points[-1]
        if last.tangent is None and len(points) > 1:
            with_solver = self.tracer.solver(last.n_modes)
            try:
                with_solver.refresh(last.u)
                orient = points[-2].tangent
                if orient is not None and orient.size != last.u.size:
                    orient = self.tracer.transfer_t(orient, points[-2].n_modes, last.n_modes)
                last.tangent = with_solver.tangent(last.u, orient, self.direction)
            except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
                last.tangent = None
        events = locate_events(self.tracer, points, locate, self.name)
        return Curve(points, events, self.sampled, status, message, reason=reason, unresolved=self.unresolved)
