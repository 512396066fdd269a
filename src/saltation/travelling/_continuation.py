"""Pseudo-arclength continuation of ripple families in k (fixed J) or in J (fixed k).

A family starts at the bifurcation from the flat bed on the neutral curve
[KBH eq. 13]: a small ripple just inside the unstable band (from the amplitude
continuation of :func:`travelling_ripple`). Each step predicts along the
tangent of the solution curve in (C, v, p) and corrects with Newton on the
comoving residual plus the arclength condition, so folds in p are passed. The
family ends at a user limit, where the landing map folds
(:meth:`SaltationModel.min_landing_slope` < 0), where it returns to the flat
bed at the other edge of the band, or after ``n_points``.

With ``n_points`` given, the branch has that many points (status ``SUCCESS``)
unless the family ends first; without it, the family is followed to its end,
at most :data:`MAX_BRANCH_POINTS` points (``MAX_POINTS`` if that stopped it
early, with where it stopped and where the range ends).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import linear as lin
from .._results import NetCDFResult, default_message, law_fields, plain, status_fields
from .._status import Status
from .._validation import check_choice, check_finite, check_integer, check_positive
from ..limits import check_domain
from ..models import LandingPointError, SaltationModel, get_model
from ._bloch import bloch_stability
from ._comoving import (
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    pack_unknowns,
    real_rows,
    standard_free,
    unpack_unknowns,
)
from ._newton import ADAPTIVE_MAX_MODES, DEFAULT_ACCURACY, NEWTON_TOL, TravellingRippleError, travelling_ripple
from ._result import BlochStability, NewtonStatus, TravellingRipple

__all__ = ["Branch", "BranchStatus", "continue_branch", "PARAMETERS"]

#: Continuation parameters.
PARAMETERS = ("k", "J")
#: Start this fraction of the unstable band (in k) or of J_n (in J) inside the neutral curve.
START_OFFSET = 0.01
#: Corrector Newton iterations per step before the step is halved.
CORRECTOR_MAX_ITERATIONS = 8
#: Step adaptation: grow after an easy corrector, shrink after a hard one.
STEP_GROW, STEP_SHRINK = 1.5, 0.5
#: Corrector iterations at or below which the step grows.
EASY_CORRECTOR = 3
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


class BranchStatus(Status):
    """Why a continuation stopped."""

    SUCCESS = 6, "produced the requested number of points (n_points)", True
    REACHED_LIMIT = 0, "reached the end of the parameter range (--k-range)", True
    FLAT_BED = 1, "the family returned to the flat bed at the other edge of the band", True
    LANDING_FOLD = 2, "the landing map folds (min dT/dxi < 0): stopped before the fold", True
    MAX_POINTS = (
        3,
        "stopped at the most points before the end of the family: give --n-points (n_points) to go further",
        False,
    )
    STEP_TOO_SMALL = 4, "the corrector failed with the smallest arclength step: raise --modes", False
    INTERRUPTED = 5, "interrupted (Ctrl-C): the points found so far are kept", False


@dataclass(frozen=True)
class Branch(NetCDFResult):
    """A family of travelling ripples.

    Attributes
    ----------
    parameter : str
        ``"k"`` (J fixed) or ``"J"`` (k fixed).
    ripples : list of TravellingRipple
        The converged ripples, in continuation order.
    stability : list of BlochStability or None
        Their Floquet–Bloch stability (if computed).
    status : BranchStatus
    message : str
    """

    parameter: str
    ripples: list[TravellingRipple]
    stability: list[BlochStability] | None
    status: BranchStatus
    message: str
    corrector_iterations: list[int] = field(default_factory=list)

    def __post_init__(self) -> None:
        default_message(self)

    def __repr__(self) -> str:
        k = self.k
        span = f"k = {k.min():.5g} .. {k.max():.5g}" if k.size else "no points"
        return f"Branch(in {self.parameter}: {len(self)} ripples, {span}, {self.status.name}: {self.message})"

    def __len__(self) -> int:
        return len(self.ripples)

    @property
    def k(self) -> np.ndarray:
        return np.array([r.k for r in self.ripples])

    @property
    def J(self) -> np.ndarray:
        return np.array([r.J for r in self.ripples])

    @property
    def a1(self) -> np.ndarray:
        return np.array([r.a1 for r in self.ripples])

    @property
    def phase_velocity(self) -> np.ndarray:
        return np.array([r.phase_velocity for r in self.ripples])

    @property
    def stable(self) -> np.ndarray:
        if self.stability is None:
            return np.full(len(self.ripples), np.nan)
        return np.array([s.stable for s in self.stability])

    @property
    def max_growth(self) -> np.ndarray:
        if self.stability is None:
            return np.full(len(self.ripples), np.nan)
        return np.array([s.max_growth for s in self.stability])

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Per point: k, J and the shared diagnostic keys (plus stability)."""
        keys = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "residual")
        rows = [r.diagnostics for r in self.ripples]
        out = {key: np.array([row.get(key, np.nan) for row in rows], dtype=float) for key in keys}
        out["k"] = self.k
        out["J"] = self.J
        out["min_landing_slope"] = np.array([r.min_landing_slope for r in self.ripples])
        if self.stability is not None:
            out["max_growth"] = self.max_growth
            out["mu_max"] = np.array([s.mu_max for s in self.stability])
            out["stable"] = self.stable.astype(float)
        return out

    def to_dict(self) -> dict[str, Any]:
        """Law and its parameters, the continuation parameter, status, message and the diagnostics per point."""
        model = self.ripples[0].model if self.ripples else None
        d: dict[str, Any] = law_fields(model) if model is not None else {"model": "", "law_parameters": {}}
        d.update(parameter=self.parameter, points=len(self))
        d.update(status_fields(self.status, self.message))
        d.update(self.diagnostics())
        d["corrector_iterations"] = list(self.corrector_iterations)
        return plain(d)

    def to_dataset(self):
        """The branch as a CF-style :class:`xarray.Dataset` (dims ``point`` and ``mode``).

        See :func:`saltation.travelling.branch_to_dataset`.
        """
        from ._result import branch_to_dataset

        return branch_to_dataset(self)


class _Continuation:
    """Residual and Jacobian of the extended system in (z_free, p)."""

    def __init__(self, model: SaltationModel, parameter: str, fixed: float, n_modes: int, mean_height: float):
        self.model = model
        self.parameter = parameter
        self.fixed = fixed
        self.n_modes = n_modes
        self.mean_height = mean_height
        self.m = n_modes - 1
        self.free = standard_free(self.m)
        self._problems: dict[float, ComovingProblem] = {}
        self._columns = np.concatenate([self.free, [2 * self.m + 1]])
        # The last landing map: the warm start of the next one (see ComovingProblem.state).
        # Each corrector starts from the last accepted point's, not from a failed attempt's.
        self.last_state: LandingState | None = None
        self.accepted_state: LandingState | None = None

    def problem(self, k: float) -> ComovingProblem:
        p = self._problems.get(k)
        if p is None:
            if len(self._problems) > 8:
                self._problems.clear()
            p = self._problems[k] = ComovingProblem(self.model, k, self.n_modes)
        return p

    def kJ(self, p: float) -> tuple[float, float]:
        return (p, self.fixed) if self.parameter == "k" else (self.fixed, p)

    def full(self, y: np.ndarray) -> np.ndarray:
        z = np.zeros(2 * self.m + 2)
        z[self.free] = y[:-1]
        _, J = self.kJ(y[-1])
        z[2 * self.m + 1] = J
        return z

    def evaluate(self, y: np.ndarray, jacobian: bool):
        k, J = self.kJ(y[-1])
        problem = self.problem(k)
        c, v, _ = unpack_unknowns(self.full(y), self.mean_height)
        s = problem.state(c, self.last_state)
        self.last_state = s
        r = real_rows(problem.residual(s, v, J))
        if not jacobian:
            return r, None, s
        return r, self.jacobian_at(y, s), s

    def jacobian_at(self, y: np.ndarray, s) -> np.ndarray:
        """Exact Jacobian of the residual by (z_free, p) at y, whose landing map is s."""
        k, J = self.kJ(y[-1])
        problem = self.problem(k)
        _c, v, _ = unpack_unknowns(self.full(y), self.mean_height)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        d_p = d_J if self.parameter == "J" else problem.k_derivative(s, v, J)
        jac = real_rows(np.concatenate([d_c, d_v[:, None], d_p[:, None]], axis=1))
        return jac[:, self._columns]

    def tangent(
        self, y: np.ndarray, previous: np.ndarray | None, direction: float, jac: np.ndarray | None = None
    ) -> np.ndarray:
        """Unit tangent at y; ``jac`` may be the corrector's last Jacobian (one Newton step away)."""
        if jac is None:
            _, jac, _ = self.evaluate(y, True)
        if previous is None:
            # Along +p at the start: F_z dz = -F_p.
            dz = np.linalg.solve(jac[:, :-1], -jac[:, -1])
            t = np.append(dz, 1.0) * direction
        else:
            t = np.linalg.solve(np.vstack([jac, previous]), np.append(np.zeros(jac.shape[0]), 1.0))
        return t / np.linalg.norm(t)

    def correct(self, y_pred: np.ndarray, t: np.ndarray, tol: float, start: np.ndarray | None = None):
        """Newton on F(y) = 0, t.(y - y_pred) = 0 from ``start`` (default ``y_pred``).

        Returns (y, state, iterations, residual, last Jacobian) or None.
        """
        y = (y_pred if start is None else start).copy()
        jac_prev = None
        if self.accepted_state is not None:
            self.last_state = self.accepted_state
        for it in range(CORRECTOR_MAX_ITERATIONS + 1):
            # Residual first: the Jacobian at the converged point is not needed.
            r, _, s = self.evaluate(y, False)
            res = float(np.max(np.abs(r)))
            arc = float(t @ (y - y_pred))
            if not np.isfinite(res):
                return None
            if res <= tol and abs(arc) <= 1e-10 * max(1.0, float(np.linalg.norm(y))):
                return y, s, it, res, jac_prev
            if it == CORRECTOR_MAX_ITERATIONS:
                return None
            jac = self.jacobian_at(y, s)
            jac_prev = jac
            step = np.linalg.solve(np.vstack([jac, t]), -np.append(r, arc))
            if not np.all(np.isfinite(step)):
                return None
            y = y + step
        return None

    def ripple(self, y: np.ndarray, s, it: int, res: float) -> TravellingRipple:
        k, J = self.kJ(y[-1])
        model = self.model.with_flux(J)
        problem = self.problem(k)
        out = NewtonOutcome(self.full(y), [res], NewtonStatus.CONVERGED, s, it)
        return out.to_ripple(problem, model, self.mean_height, NEWTON_TOL)


def _start_value(model, parameter, fixed, start, stop) -> tuple[float, float]:
    """The first parameter value (just inside the neutral curve) and the stop value."""
    if parameter == "k":
        bands = lin.unstable_bands(model.with_flux(fixed))
        if not bands:
            raise ValueError(f"J = {fixed} is below J_c: the flat bed is stable, no ripple family exists")
        band = bands[0]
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


def _start(model, parameter, fixed, start, stop, n_modes, mean_height, tol=DEFAULT_ACCURACY):
    """The first point: a small ripple just inside the neutral curve (``n_modes=None``: adaptive), and the stop."""
    p0, p_stop = _start_value(model, parameter, fixed, start, stop)
    if parameter == "k":
        return travelling_ripple(model.with_flux(fixed), p0, n_modes=n_modes, mean_height=mean_height, tol=tol), p_stop
    return travelling_ripple(model.with_flux(p0), fixed, n_modes=n_modes, mean_height=mean_height, tol=tol), p_stop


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
    progress: bool = False,
) -> Branch:
    """Follow a ripple family by pseudo-arclength continuation.

    The resolution is adaptive unless ``n_modes`` is given: the first point is
    solved by the adaptive :func:`travelling_ripple`, the branch is followed at
    its modes, and if any point's ``error_estimate`` exceeds ``tol`` (the ripple
    steepens along the branch) the branch is followed again at twice the
    modes, up to ``max_modes``. Every point carries ``n_modes`` and
    ``error_estimate``; the message says whether ``tol`` was met everywhere.

    Parameters
    ----------
    model : SaltationModel or name
        Saltation relation (its J is the fixed flux of a k-continuation unless ``J`` is given).
    parameter : {"k", "J"}
        Continue in the wave number at fixed J, or in the flux at fixed ``k``.
    J, k : float, optional
        The fixed flux (``parameter="k"``) or the fixed wave number (``parameter="J"``, required).
    start : float, optional
        First parameter value; by default just inside the neutral curve
        (``START_OFFSET`` of the band in k, or of J_n(k) in J).
    stop : float, optional
        User limit of the parameter: by default the upper edge of the band in k,
        or 2 J_n(k) in J.
    n_points : int, optional
        Points on the branch (the first included): the branch ends after them
        (status ``SUCCESS``) unless the family ends first. By default the
        family is followed to its end (at most :data:`MAX_BRANCH_POINTS`).
    step, max_step : float, optional
        First and largest arclength step (default: 1/40 and 1/20 of ``|stop - start|``).
    n_modes : int, optional
        Force the Fourier coefficients per ripple (default: adaptive).
    tol : float
        Requested relative accuracy of a1 and v at every point.
    max_modes : int
        Most modes of the adaptive resolution.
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
    progress : bool
        Show a tqdm progress bar.

    Returns
    -------
    Branch
        Stops cleanly on KeyboardInterrupt, keeping the finished points.
    """
    tol = check_domain("tol", tol)  # below TOL_MIN no error estimate can meet it
    max_modes = check_integer("max_modes", max_modes, minimum=3)
    if start is not None and stop is not None and check_finite("start", start) == check_finite("stop", stop):
        # as drift_reversal's range: a branch from a point to itself has no points but that one
        raise ValueError(f"start and stop must differ, got start = stop = {start!r}")
    fixed_kwargs: dict[str, Any] = dict(
        parameter=parameter,
        J=J,
        k=k,
        start=start,
        stop=stop,
        n_points=n_points,
        step=step,
        max_step=max_step,
        mean_height=mean_height,
        stability=stability,
        n_mu=n_mu,
        n_bloch_modes=n_bloch_modes,
        tol=residual_tol,
        progress=progress,
    )
    if n_modes is not None:
        return _continue_fixed(model, n_modes=n_modes, **fixed_kwargs)
    parameter = check_choice("parameter", parameter, PARAMETERS)
    if not isinstance(model, SaltationModel):
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    fixed = (model.J if J is None else check_positive("J", J)) if parameter == "k" else k
    if fixed is None:
        raise TypeError("k is required for parameter='J'")
    first, _ = _start(model, parameter, fixed, start, stop, None, mean_height, tol)
    n = first.n_modes
    while True:
        branch = _continue_fixed(model, n_modes=n, first=first, **fixed_kwargs)
        worst = max((r.error_estimate for r in branch.ripples), default=0.0)
        if worst <= tol or 2 * n > max_modes // 2 or branch.status == BranchStatus.INTERRUPTED:
            break
        n *= 2
    if worst <= tol:
        note = f"; every point resolved with {n} modes to an estimated relative error <= {worst:.1e}"
    else:
        note = (
            f"; NOT resolved to tol {tol:.1e} everywhere: worst estimated relative error {worst:.1e} with {n} "
            "modes; raise --max-modes or loosen --tol"
        )
    return dataclasses.replace(branch, message=branch.message + note)


def _continue_fixed(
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
    n_modes: int = 32,
    mean_height: float = 0.0,
    stability: bool = True,
    n_mu: int = BRANCH_N_MU,
    n_bloch_modes: int = BRANCH_BLOCH_MODES,
    tol: float = NEWTON_TOL,
    progress: bool = False,
    first: TravellingRipple | None = None,
) -> Branch:
    """Follow a ripple family by pseudo-arclength continuation at a fixed resolution.

    The parameters are those of :func:`continue_branch`, with ``n_modes`` required,
    ``tol`` the Newton tolerance of each corrector, and ``first`` (optional) the
    first point already solved at ``n_modes``. Stops cleanly on KeyboardInterrupt,
    keeping the finished points.
    """
    parameter = check_choice("parameter", parameter, PARAMETERS)
    if not isinstance(model, SaltationModel):
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    requested = n_points is not None
    n_points = check_integer("n_points", n_points, minimum=2) if requested else MAX_BRANCH_POINTS
    n_modes = check_integer("n_modes", n_modes, minimum=3)
    mean_height = check_finite("mean_height", mean_height)
    if parameter == "k":
        fixed = model.J if J is None else check_positive("J", J)
    else:
        if k is None:
            raise TypeError("k is required for parameter='J'")
        fixed = check_positive("k", k)

    def _stab(r: TravellingRipple, state: LandingState | None = None) -> BlochStability:
        return bloch_stability(r, n_mu=n_mu, n_bloch_modes=n_bloch_modes, refine=False, state=state)

    if first is None or first.n_modes != n_modes:
        first, p_stop = _start(model, parameter, fixed, start, stop, n_modes, mean_height)
    else:
        _, p_stop = _start_value(model, parameter, fixed, start, stop)
    p0 = first.k if parameter == "k" else first.J
    direction = 1.0 if p_stop >= p0 else -1.0
    span = abs(p_stop - p0)
    ds = span / 40.0 if step is None else check_positive("step", step)
    ds_max = span / 20.0 if max_step is None else check_positive("max_step", max_step)
    ds_min = 1e-6 * ds_max
    cont = _Continuation(
        model.with_flux(first.J) if parameter == "k" else model, parameter, fixed, n_modes, mean_height
    )
    z = pack_unknowns(first.coefficients, first.phase_velocity, first.J)
    y = np.append(z[cont.free], p0)
    ripples = [first]
    iterations = [first.iterations]
    stab: list[BlochStability] | None = [_stab(first)] if stability else None
    t: np.ndarray | None = None
    jac_last: np.ndarray | None = None
    status, message = BranchStatus.SUCCESS, ""
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=n_points, desc=f"branch in {parameter}", initial=1)
    a1_max = first.a1
    y_prev: np.ndarray | None = None
    try:
        while len(ripples) < n_points:
            t = cont.tangent(y, t, direction, jac_last)
            done = None
            while ds >= ds_min:
                y_pred = y + ds * t
                # Newton starts on the parabola through the last two points (on the
                # corrector's hyperplane, so the point found is the same), which
                # usually saves one corrector iteration; plain y_pred if that fails.
                starts = [_second_order_start(y, y_prev, t, y_pred, ds), None] if y_prev is not None else [None]
                for start_at in starts:
                    try:
                        done = cont.correct(y_pred, t, tol, start_at)
                    except (LandingPointError, np.linalg.LinAlgError, FloatingPointError):
                        done = None
                    if done is not None:
                        break
                if done is not None:
                    break
                ds *= STEP_SHRINK
            if done is None:
                status = BranchStatus.STEP_TOO_SMALL
                message = (
                    f"corrector failed with arclength step below {ds_min:.2e} at {parameter} = {y[-1]:.6g}; "
                    "raise --modes (n_modes) or lower max_step (API)"
                )
                break
            y_new, s, it, res, jac_last = done
            if (y_new[-1] - p_stop) * direction > 0:
                # Past the user limit: land exactly on it with Newton at fixed p.
                last = _finish(cont, y, y_new, p_stop, tol)
                message = f"reached {parameter} = {p_stop:.6g}"
                if last is not None and last.min_landing_slope >= 0:
                    ripples.append(last)
                    iterations.append(last.iterations)
                    if stab is not None:
                        stab.append(_stab(last))
                else:
                    # At the band's edge the ripple vanishes and Newton there may not converge.
                    message += f" (no ripple at the limit itself: the last point is at {parameter} = {y[-1]:.6g})"
                status = BranchStatus.REACHED_LIMIT
                break
            ripple = cont.ripple(y_new, s, it, res)
            if ripple.min_landing_slope < 0:
                status = BranchStatus.LANDING_FOLD
                message = (
                    f"the landing map folds (min dT/dxi = {ripple.min_landing_slope:.3g}) at "
                    f"{parameter} = {y_new[-1]:.6g}; stopped before it"
                )
                break
            ripples.append(ripple)
            iterations.append(it)
            cont.accepted_state = s
            if stab is not None:
                stab.append(_stab(ripple, s))
            if bar is not None:
                bar.update(1)
            a1_max = max(a1_max, ripple.a1)
            y_prev, y = y, y_new
            if ripple.a1 < FLAT_FRACTION * a1_max:
                status = BranchStatus.FLAT_BED
                message = f"returned to the flat bed (a1 = {ripple.a1:.3g}) at {parameter} = {y[-1]:.6g}"
                break
            ds = min(ds * STEP_GROW, ds_max) if it <= EASY_CORRECTOR else max(ds * STEP_SHRINK, ds_min)
    except KeyboardInterrupt:
        status, message = BranchStatus.INTERRUPTED, f"interrupted after {len(ripples)} points"
    finally:
        if bar is not None:
            bar.close()
    if status == BranchStatus.SUCCESS:
        # Every point asked for was produced; the family goes on past the last one.
        where = f"{parameter} = {ripples[0].k if parameter == 'k' else ripples[0].J:.6g} .. {y[-1]:.6g}"
        end = f"the range goes on to {parameter} = {p_stop:.6g}"
        if requested:
            message = f"produced the requested {n_points} points, {where} ({end})"
        else:
            status = BranchStatus.MAX_POINTS
            message = (
                f"stopped at the most points ({n_points}) at {parameter} = {y[-1]:.6g} before the end of the "
                f"family ({end}): give --n-points (n_points) to go further"
            )
    return Branch(
        parameter=parameter,
        ripples=ripples,
        stability=stab,
        status=status,
        message=message,
        corrector_iterations=iterations,
    )


def _second_order_start(y: np.ndarray, y_prev: np.ndarray, t: np.ndarray, y_pred: np.ndarray, ds: float) -> np.ndarray:
    """Start of the corrector: the parabola through y_prev and y with tangent t at y, at ds.

    Projected onto the corrector's hyperplane t.(y - y_pred) = 0. Its error is
    O(ds^3) against O(ds^2) for the tangent predictor.
    """
    chord = y - y_prev
    h = float(np.linalg.norm(chord))
    if h == 0.0:
        return y_pred
    curvature = (h * t - chord) / h**2
    start = y_pred + ds**2 * curvature
    return start - t * float(t @ (start - y_pred))


def _finish(cont: _Continuation, y0: np.ndarray, y1: np.ndarray, p: float, tol: float) -> TravellingRipple | None:
    """The ripple at parameter ``p`` between two branch points (linear guess, then Newton)."""
    w = (p - y0[-1]) / (y1[-1] - y0[-1])
    y = (1 - w) * y0 + w * y1
    k, J = cont.kJ(p)
    c, v, _ = unpack_unknowns(cont.full(y), cont.mean_height)
    try:
        return travelling_ripple(
            cont.model.with_flux(J),
            k,
            n_modes=cont.n_modes,
            mean_height=cont.mean_height,
            guess=(c, v),
            residual_tol=tol,
        )
    except TravellingRippleError:
        return None
