"""Families of travelling ripples: continuation in k, in J, or in any parameter of a law.

The comoving problem of a travelling ripple (``saltation._ripple``) is handed to the
continuation engine (:func:`saltation.continuation.continue_curve`) as a
problem at every number of modes: unknowns y = (Re C_1..C_M, Im C_2..C_M, v)
(the phase fixed by Im C_1 = 0), parameter p = k (J fixed), J (k fixed) or a
law parameter (k and J fixed). The engine predicts along the tangent of the
solution curve in (y, p) and corrects on the arclength hyperplane, so folds in
p are passed; it estimates every point's error from the point at twice the
modes and doubles the modes where a point misses ``tol``; it locates folds and
the sign changes of the phase velocity (reversals of the drift), of the
leading Bloch growth rate and of the landing map's slope min dT/dxi on the
branch, each extrapolated in the modes with its own error estimate.

A family in k or J starts at the bifurcation from the flat bed on the neutral
curve [KBH eq. 13]: a small ripple just inside the unstable band (from the
amplitude continuation of :func:`travelling_ripple`); one in a law parameter
starts at the ripple of the start value. It ends at the end of the range, where
it returns to the flat bed (a1 below :data:`FLAT_FRACTION` of its largest), or
after ``n_points``. It goes on where the landing map folds
(:meth:`SaltationModel.min_landing_slope` < 0): the gain stays exact there,
the ripple only converges algebraically in the modes (the adaptive resolution
takes care of it), unless ``stop_at_landing_fold``.

With ``n_points`` given, the branch has that many points (status ``SUCCESS``)
unless the family ends first; without it, the family is followed to its end,
at most :data:`MAX_BRANCH_POINTS` points (``MAX_POINTS`` if that stopped it
early, with where it stopped and where the range ends).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .. import linear as lin
from .._ripple import ADAPTIVE_MAX_MODES, NEWTON_TOL, TravellingRipple, solve_ripple
from .._status import Outcome
from .._validation import check_finite, check_integer, check_positive
from ..continuation import FOLD, Curve, CurveEvent, CurvePoint, continue_curve
from ..continuation._loop import checked_steps
from ..diagnostics import DEFAULT_ACCURACY
from ..limits import bloch_memory, check_count, check_domain, check_memory, travelling_memory
from ..models import SaltationModel, get_model
from ._bloch import SPECTRUM_BATCH, bloch_stability
from ._branch import EVENTS, PARAMETERS, Branch, BranchEvent
from ._branch_problem import BranchFamily, BranchResolution, pack_point
from ._result import BlochStability
from ._start import solve_without_guess

__all__ = ["continue_branch", "START_OFFSET", "FLAT_FRACTION", "MAX_BRANCH_POINTS"]

#: Start this fraction of the unstable band (in k) or of J_n (in J) inside the neutral curve.
START_OFFSET = 0.01
#: The family has returned to the flat bed when a1 falls below this fraction of its maximum.
FLAT_FRACTION = 0.02
#: Bloch modes per sign for the stability along a branch: cheaper than the full
#: ripple; the truncation error shows in the neutral-mode defect, which sets the
#: tolerance of ``stable`` (see :func:`bloch_stability`).
BRANCH_BLOCH_MODES = 12
#: Bloch wave numbers per branch point.
BRANCH_N_MU = 16
#: Most points of a branch followed to its end (``n_points`` not given).
MAX_BRANCH_POINTS = 200


def _start_value(model, parameter, fixed, start, stop) -> tuple[float, float]:
    """The first parameter value (just inside the neutral curve) and the stop value."""
    if parameter == "k":
        bands = lin.unstable_bands(model.with_flux(fixed))
        if not bands:
            raise ValueError(f"J = {fixed} is below J_c: the flat bed is stable, no ripple family exists")
        band = bands[0]
        if band.k_low == 0.0 and start is None:
            # A long-wave band has no neutral lower edge for the family to bifurcate from.
            raise ValueError(
                f"at J = {fixed} the unstable band 0 < k < {band.k_high:.6g} reaches k = 0 (a long-wave onset): "
                "there is no neutral lower edge to start the family from; give `start` and `stop` inside it"
            )
        width = band.k_high - band.k_low
        p0 = band.k_low + START_OFFSET * width if start is None else check_positive("start", start)
        p_stop = band.k_high if stop is None else check_positive("stop", stop)
        return p0, p_stop
    J_n = float(np.ravel(lin.neutral_flux(model, fixed))[0])
    if not np.isfinite(J_n):
        raise ValueError(f"k = {fixed}: saltation does not destabilise the flat bed at this wave number")
    p0 = J_n * (1.0 + START_OFFSET) if start is None else check_positive("start", start)
    p_stop = 2.0 * J_n if stop is None else check_positive("stop", stop)
    return p0, p_stop


def continue_branch(
    model: str | SaltationModel,
    *,
    parameter: str = "k",
    J: float | None = None,
    k: float | None = None,
    start: float | None = None,
    stop: float | None = None,
    n_points: int | None = None,
    step: float | None = None,
    max_step: float | None = None,
    n_modes: int | None = None,
    tol: float = DEFAULT_ACCURACY,
    max_modes: int = ADAPTIVE_MAX_MODES,
    mean_height: float = 0.0,
    stability: bool = True,
    n_mu: int = BRANCH_N_MU,
    n_bloch_modes: int = BRANCH_BLOCH_MODES,
    residual_tol: float = NEWTON_TOL,
    events: Sequence[str] | None = None,
    samples: Sequence[float] = (),
    stop_at_landing_fold: bool = False,
    progress: bool = False,
) -> Branch:
    """Follow a ripple family by pseudo-arclength continuation in k, J or a law parameter.

    The engine is :func:`saltation.continuation.continue_curve`. The resolution
    is adaptive unless ``n_modes`` is given: the first point is solved by the
    adaptive :func:`travelling_ripple`, every point's error is estimated from
    the point at twice its modes, and where it exceeds ``tol`` (the ripple
    steepens, or the landing map folds and the convergence turns algebraic)
    the branch goes on at twice the modes, up to ``max_modes`` for the estimate.
    Every point carries ``n_modes`` and ``error_estimate``; the status is
    ``UNRESOLVED`` if a point missed ``tol`` at the most modes. Folds and the
    sign changes of ``events`` are located on the branch and extrapolated in
    the modes (``richardson``), each with its own
    error estimate (:attr:`Branch.events`).

    Parameters
    ----------
    model : SaltationModel or name
        Saltation relation or law (its J is the fixed flux unless ``J`` is given;
        its parameters are the law's, the continued one at ``start``).
    parameter : str
        ``"k"`` (at fixed J), ``"J"`` (at fixed ``k``) or a parameter of the law
        (at fixed J and ``k``).
    J, k : float, optional
        The fixed flux, and the fixed wave number (``parameter="J"``: required;
        a law parameter: default the fastest-growing mode at ``start``).
    start : float, optional
        First parameter value; by default just inside the neutral curve
        (``START_OFFSET`` of the band in k, or of J_n(k) in J), or the law's
        value of the parameter.
    stop : float, optional
        The end of the range: by default the upper edge of the band in k, or
        2 J_n(k) in J; required for a law parameter.
    n_points : int, optional
        Points on the branch (the first included): the branch ends after them
        (status ``SUCCESS``) unless the family ends first. By default the
        family is followed to its end (at most :data:`MAX_BRANCH_POINTS`).
    step, max_step : float, optional
        First and largest arclength step (default: 1/40 and 1/20 of ``|stop - start|``).
    n_modes : int, optional
        Force the Fourier coefficients per ripple (default: adaptive); events are
        then located at n_modes, 2 n_modes and 4 n_modes.
    tol : float
        Requested relative accuracy of a1 and v at every point, and of every
        located event (absolute, times ``max(1, abs(value))``).
    max_modes : int
        Most modes of the adaptive resolution (of a point's error estimate, and of an event).
    mean_height : float
        Mean height (the band edges assume 0).
    stability : bool
        Compute the Floquet–Bloch stability of every point.
    n_mu : int
        Bloch wave numbers per stability computation (no refinement along a branch).
    n_bloch_modes : int
        Bloch modes per sign (see :func:`bloch_stability`); use n_modes - 1 for the full operator.
    residual_tol : float
        Newton tolerance of each corrector.
    events : sequence of str, optional
        Which of :data:`EVENTS` to locate; default folds, ``"v"``, and ``"growth"`` with ``stability``.
    samples : sequence of float
        Parameter values at which the ripples are solved too (:attr:`Branch.samples`).
    stop_at_landing_fold : bool
        End the branch before the first point whose landing map folds (status ``LANDING_FOLD``).
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Branch
        Stops cleanly on KeyboardInterrupt, keeping the finished points.
    """
    # (The docstring is most of this function: its body checks the arguments, solves the first point,
    # hands the family to the engine and makes the branch of its curve, each in a helper below.)
    tol = check_domain("tol", tol)  # below TOL_MIN no error estimate can meet it
    max_modes = check_integer("max_modes", max_modes, minimum=3)
    model = _checked_model(model, parameter, J, start, stop)
    chosen = _events(events, stability)
    n_modes = _checked_modes(n_modes)
    n_points = None if n_points is None else check_count("n_points", n_points)
    step, max_step = checked_steps(step, max_step)  # before the first solve
    mean_height = check_finite("mean_height", mean_height)
    residual_tol = check_positive("residual_tol", residual_tol)
    if stability:
        n_mu, n_bloch_modes = _checked_bloch(n_mu, n_bloch_modes, n_modes, max_modes)
    adaptive = n_modes is None
    solve_tol = tol if adaptive else DEFAULT_ACCURACY

    # as travelling_ripple: without a guess the first point may start from the family in J, followed by this function
    without_guess = functools.partial(solve_without_guess, follow=continue_branch)

    def solve(m: SaltationModel, kk: float) -> TravellingRipple:
        return solve_ripple(
            m, kk, n_modes=n_modes, tol=solve_tol, max_modes=max_modes, mean_height=mean_height,
            residual_tol=residual_tol, start=without_guess,
        )  # fmt: skip

    family, p0, p_stop, first = _first_point(model, parameter, J, k, start, stop, mean_height, solve)
    y0 = pack_point(first.coefficients, first.phase_velocity)
    point0 = CurvePoint(y0, p0, first.n_modes, error_estimate=first.estimate if adaptive else None)
    point0.data["ripple"] = first
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_points, desc=f"branch in {parameter}")
    try:
        curve = continue_curve(
            family,
            point0,
            p_stop,
            step=step,
            max_step=max_step,
            n_points=n_points,
            max_points=MAX_BRANCH_POINTS,
            tol=tol,
            estimate_points=adaptive,
            adaptive=adaptive,
            max_modes=max_modes,
            residual_tol=residual_tol,
            observables=_observables(family, stability, n_mu, n_bloch_modes),
            locate=chosen,
            samples=samples,
            stop_rule=_stop_rule(parameter, first.a1, stop_at_landing_fold),
            admissible=_admissible,
            on_point=(lambda _pt: bar.update(1)) if bar is not None else None,
            parameter_name=parameter,
        )
    finally:
        if bar is not None:
            bar.close()
    return _branch(
        family, curve, p_stop, n_points, tol, adaptive, (n_mu, n_bloch_modes) if stability else None, n_bloch_modes
    )


def _checked_model(
    model: str | SaltationModel, parameter: str, J: float | None, start: float | None, stop: float | None
) -> SaltationModel:
    """The model (a name needs ``J``), once ``parameter`` is k, J or the law's and ``start`` is not ``stop``."""
    if start is not None and stop is not None and check_finite("start", start) == check_finite("stop", stop):
        # as drift_reversal's range: a branch from a point to itself has no points but that one
        raise ValueError(f"start and stop must differ, got start = stop = {start!r}")
    if not isinstance(model, SaltationModel):
        if J is None and parameter != "J":
            raise TypeError("J is required when model is given by name")
        model = get_model(model, 1.0 if J is None else J)  # in J the flux is the parameter
    allowed = (*PARAMETERS, *getattr(model, "parameters", {}))
    if not isinstance(parameter, str) or parameter not in allowed:
        raise ValueError(
            f"parameter must be one of {', '.join(map(repr, allowed))} (k, J or a parameter of the {model.name!r} "
            f"law); got {parameter!r}"
        )
    return model


def _checked_modes(n_modes: int | None) -> int | None:
    """A forced resolution, once the solver and the events located at up to 4 ``n_modes`` fit in memory."""
    if n_modes is None:
        return None
    n_modes = check_integer("n_modes", n_modes, minimum=3)
    # the points' solver first (as travelling_ripple), then the events, located at up to 4 n_modes
    # (the adaptive case stays within max_modes, which travelling_ripple checks)
    check_memory(travelling_memory(n_modes), label="n_modes", value=n_modes, what="the travelling-ripple solver")
    check_memory(travelling_memory(4 * n_modes), label="n_modes", value=n_modes, what="the located events")
    return n_modes


def _checked_bloch(n_mu: int, n_bloch_modes: int, n_modes: int | None, max_modes: int) -> tuple[int, int]:
    """``n_mu`` and ``n_bloch_modes``, once every point's Bloch matrices fit in memory."""
    n_mu = check_count("n_mu", n_mu)
    n_bloch_modes = check_integer("n_bloch_modes", n_bloch_modes)
    # every point's Bloch matrices, at most max_modes (or 4 n_modes) per ripple
    top = 4 * n_modes if n_modes is not None else max_modes
    nb = min(n_bloch_modes, top)
    check_memory(bloch_memory(min(n_mu, SPECTRUM_BATCH), nb, top), label="n_bloch_modes", value=n_bloch_modes,
                 what="the Bloch analysis of the points")  # fmt: skip
    return n_mu, n_bloch_modes


def _first_point(
    model: SaltationModel,
    parameter: str,
    J: float | None,
    k: float | None,
    start: float | None,
    stop: float | None,
    mean_height: float,
    solve: Callable[[SaltationModel, float], TravellingRipple],
) -> tuple[BranchFamily, float, float, TravellingRipple]:
    """The family, the first and the stop value of the parameter, and the ripple at the first value."""
    if parameter == "k":
        fixed_J = model.J if J is None else check_positive("J", J)
        p0, p_stop = _start_value(model, "k", fixed_J, start, stop)
        family = BranchFamily(model, "k", p0, fixed_J, mean_height)
        first = solve(model.with_flux(fixed_J), p0)
    elif parameter == "J":
        if k is None:
            raise TypeError("k is required for parameter='J'")
        fixed_k = check_positive("k", k)
        p0, p_stop = _start_value(model, "J", fixed_k, start, stop)
        family = BranchFamily(model, "J", fixed_k, p0, mean_height)
        first = solve(model.with_flux(p0), fixed_k)
    else:
        if stop is None:
            raise TypeError(f"stop is required for the law parameter {parameter!r}")
        fixed_J = model.J if J is None else check_positive("J", J)
        p0 = float(getattr(model, parameter)) if start is None else check_finite("start", start)
        p_stop = check_finite("stop", stop)
        base = model.with_flux(fixed_J)
        at_start = base.with_parameter(parameter, p0)
        base.with_parameter(parameter, p_stop)  # both ends validated before any work
        if k is None:
            fastest = lin.fastest_mode(at_start)
            if fastest.k is None:
                raise ValueError(
                    f"no fastest-growing mode at {parameter} = {p0:g}: {fastest.message}; give k (--k) or raise J"
                )
            kk = fastest.k
        else:
            kk = check_positive("k", k)
        family = BranchFamily(base, parameter, kk, fixed_J, mean_height)
        first = solve(at_start, kk)
    if p_stop == p0:
        raise ValueError(f"start and stop must differ, got start = stop = {p0!r}")
    return family, p0, p_stop, first


def _observables(family: BranchFamily, stability: bool, n_mu: int, n_bloch_modes: int) -> dict[str, Any]:
    """What the engine evaluates at every point: v, a1, min dT/dxi and, with ``stability``, the Bloch growth."""
    observables: dict[str, Any] = {"v": lambda _prob, pt: float(pt.y[-1])}

    def ripple_of(prob, pt: CurvePoint) -> TravellingRipple:
        return family.ripple(pt, prob)

    observables["a1"] = lambda prob, pt: ripple_of(prob, pt).a1
    observables["landing_slope"] = lambda prob, pt: ripple_of(prob, pt).min_landing_slope
    if stability:

        def growth(prob: BranchResolution, pt: CurvePoint) -> float:
            ripple = ripple_of(prob, pt)
            state = prob.state(pt.y, pt.p) if prob.n_modes == pt.n_modes else None
            stab = bloch_stability(ripple, n_mu=n_mu, n_bloch_modes=n_bloch_modes, refine=False, state=state)
            pt.data["stability"] = stab
            # the growth over mu^2: the sign of the growth, finite as mu -> 0 (the phase mode grows like
            # -D mu^2), so it changes sign sharply at the Eckhaus boundary, not at round-off
            return float(stab.max_scaled_growth)

        observables["growth"] = growth
    return observables


def _stop_rule(
    parameter: str, a1_first: float, stop_at_landing_fold: bool
) -> Callable[[CurvePoint, list[CurvePoint]], tuple[str, str] | None]:
    """The branch's own ends: back at the flat bed, or (if asked) where the landing map folds."""
    a1_max = [a1_first]

    def stop_rule(pt: CurvePoint, _points: list[CurvePoint]) -> tuple[str, str] | None:
        a1 = pt.observables.get("a1", math.nan)
        if math.isfinite(a1):
            a1_max[0] = max(a1_max[0], a1)
            if a1 < FLAT_FRACTION * a1_max[0]:
                return "FLAT", f"returned to the flat bed (a1 = {a1:.3g}) at {parameter} = {pt.p:.6g}"
        slope = pt.observables.get("landing_slope", math.nan)
        if stop_at_landing_fold and slope < 0:
            return "LANDING_FOLD", (
                f"the landing map folds (min dT/dxi = {slope:.3g}) at {parameter} = {pt.p:.6g}; stopped before it"
            )
        return None

    return stop_rule


def _admissible(last: CurvePoint, new: CurvePoint) -> bool:
    # Near the flat bed (c = 0 solves the problem for every v and p) the corrector may fall onto
    # it: a step that more than halves a1 is shortened instead.
    a_last, a_new = last.observables.get("a1", math.nan), new.observables.get("a1", math.nan)
    return not (math.isfinite(a_last) and math.isfinite(a_new)) or a_new >= 0.5 * a_last


def _branch(
    family: BranchFamily,
    curve: Curve,
    p_stop: float,
    n_points: int | None,
    tol: float,
    adaptive: bool,
    bloch: tuple[int, int] | None,
    n_bloch_modes: int,
) -> Branch:
    """The :class:`Branch` of the engine's curve: its ripples, their stability, its events and the verdict.

    ``bloch`` is ``(n_mu, n_bloch_modes)`` of the points' stability, or None without it.
    """
    parameter = family.parameter
    points = list(curve.points)
    status, message = _status(curve, parameter, p_stop, n_points)
    if status == Outcome.LANDING_FOLD:
        points = points[:-1]  # stopped before the fold
    ripples = [_finished(family, pt, tol if adaptive else math.nan) for pt in points]
    stab: list[BlochStability] | None = None
    if bloch is not None:
        n_mu = bloch[0]
        stab = []
        for pt, r in zip(points, ripples, strict=True):
            got = pt.data.get("stability")
            if got is None or pt.n_modes != r.n_modes:
                got = bloch_stability(r, n_mu=n_mu, n_bloch_modes=n_bloch_modes, refine=False)
            stab.append(got)
    located = [_branch_event(family, e, n_bloch_modes) for e in curve.events]
    if curve.unresolved and status.success:
        worst = max(r.error_estimate for r in ripples)
        status = Outcome.UNRESOLVED
        message += (
            f"; {len(curve.unresolved)} of {len(ripples)} points miss tol {tol:.1e} at the most modes "
            f"(worst estimated relative error {worst:.1e} with {max(r.n_modes for r in ripples)} modes): raise "
            "`max_modes` or loosen `tol`"
        )
    elif adaptive and ripples:
        worst = max(r.error_estimate for r in ripples)
        message += (
            f"; every point resolved to an estimated relative error <= {worst:.1e} "
            f"({min(r.n_modes for r in ripples)}-{max(r.n_modes for r in ripples)} modes)"
        )
    for e in located:
        message += f"; {e.message}"
    return Branch(
        parameter=parameter,
        ripples=ripples,
        stability=stab,
        status=status,
        message=message,
        corrector_iterations=[pt.iterations for pt in points],
        events=located,
        samples=[_finished(family, pt, math.nan) for pt in curve.samples],
    )


def _events(events: Sequence[str] | None, stability: bool) -> tuple[str, ...]:
    if events is None:
        return (FOLD, "v", "growth") if stability else (FOLD, "v")
    chosen = tuple(str(e) for e in events)
    bad = [e for e in chosen if e not in EVENTS]
    if bad:
        raise ValueError(f"events must be among {', '.join(map(repr, EVENTS))}; got {bad[0]!r}")
    if "growth" in chosen and not stability:
        raise ValueError("events: 'growth' (the Bloch growth rate) needs stability=True")
    return chosen


def _finished(family: BranchFamily, pt: CurvePoint, tol: float) -> TravellingRipple:
    r = family.ripple(pt)
    return dataclasses.replace(r, estimate=pt.error_estimate, tol=tol)


def _status(curve, parameter: str, p_stop: float, n_points: int | None) -> tuple[Outcome, str]:
    message = curve.message
    if curve.status == Outcome.STOPPED:
        return Outcome[curve.reason], message
    if curve.status == Outcome.MAX_POINTS:
        last = curve.points[-1].p
        return Outcome.MAX_POINTS, (
            f"stopped at the most points ({len(curve.points)}) at {parameter} = {last:.6g} before the end of the "
            f"family (the range goes on to {parameter} = {p_stop:.6g}): raise `n_points` to go further"
        )
    if curve.status == Outcome.STEP_TOO_SMALL:
        message += "; raise `n_modes` or lower `max_step`"
    return Outcome[curve.status.name], message


#: How a branch's messages name its events.
EVENT_LABELS = {
    FOLD: "fold",
    "v": "drift reversal (v = 0)",
    "growth": "stability change (leading Bloch growth rate = 0)",
    "landing_slope": "the landing map starts or stops folding (min dT/dxi = 0)",
}


def _branch_event(family: BranchFamily, e: CurveEvent, n_bloch_modes: int) -> BranchEvent:
    loc = e.location
    message = e.message
    if loc is not None:
        message = f"{EVENT_LABELS.get(e.kind, e.kind)} at {family.parameter} = {loc.message}"
        if e.kind == "growth":
            message += f" (Bloch operator at {n_bloch_modes} modes per sign: its truncation is not in the estimate)"
    ripple = None
    if e.point is not None:
        try:
            ripple = family.ripple(e.point)
        except (ArithmeticError, ValueError):
            ripple = None
    return BranchEvent(
        kind=e.kind,
        value=math.nan if loc is None else loc.value,
        error_estimate=math.inf if loc is None else loc.error_estimate,
        n_modes=() if loc is None else loc.n_modes,
        values=() if loc is None else loc.values,
        order=None if loc is None else loc.order,
        direction=e.direction,
        resolved=e.resolved,
        ripple=ripple,
        message=message,
    )
