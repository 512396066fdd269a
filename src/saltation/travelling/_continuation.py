"""Families of travelling ripples: continuation in k, in J, or in any parameter of a law.

The comoving problem of a travelling ripple (``_comoving.py``) is handed to the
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
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import linear as lin
from .._results import NetCDFResult, default_message, law_fields, plain, status_fields
from .._status import Status
from .._validation import check_finite, check_integer, check_positive
from ..continuation import (
    FOLD,
    CurveEvent,
    CurvePoint,
    CurveStatus,
    EvaluationError,
    continue_curve,
)
from ..continuation._loop import checked_steps
from ..limits import bloch_memory, check_count, check_domain, check_memory, travelling_memory
from ..models import SaltationModel, get_model
from ._bloch import SPECTRUM_BATCH, bloch_stability
from ._comoving import (
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    pack_unknowns,
    real_rows,
    standard_free,
    unpack_unknowns,
)
from ._newton import (
    ADAPTIVE_MAX_MODES,
    DEFAULT_ACCURACY,
    NEWTON_TOL,
    resolution_error,
    travelling_ripple,
)
from ._result import BlochStability, NewtonStatus, TravellingRipple

__all__ = ["Branch", "BranchEvent", "BranchStatus", "continue_branch", "PARAMETERS", "EVENTS"]

#: Continuation parameters of every law (a law's own parameters may be continued too).
PARAMETERS = ("k", "J")
#: Events a branch can locate: folds, and sign changes of the phase velocity (drift reversals), of the
#: leading Bloch growth rate (stability changes; over mu^2, BlochStability.max_scaled_growth) and of
#: min dT/dxi (where the landing map starts to fold).
EVENTS = (FOLD, "v", "growth", "landing_slope")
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
#: Relative step of the central difference of the residual in a law parameter (its derivative
#: is O(1) per unit: truncation ~1e-12, round-off ~1e-16/1e-6 relative).
LAW_STEP = 1e-6


class BranchStatus(Status):
    """Why a continuation stopped."""

    SUCCESS = 6, "produced the requested number of points (n_points)", True
    REACHED_LIMIT = 0, "reached the end of the parameter range (--range, --k-range)", True
    FLAT_BED = 1, "the family returned to the flat bed (the ripple vanished)", True
    LANDING_FOLD = 2, "the landing map folds (min dT/dxi < 0): stopped before the fold, as asked", True
    MAX_POINTS = (
        3,
        "stopped at the most points before the end of the family: give --n-points (n_points) to go further",
        False,
    )
    STEP_TOO_SMALL = 4, "the corrector failed with the smallest arclength step: raise --modes", False
    INTERRUPTED = 5, "interrupted (Ctrl-C): the points found so far are kept", False
    UNRESOLVED = (
        7,
        "some points miss the requested accuracy at the most modes: raise --max-modes or loosen --tol",
        False,
    )


@dataclass(frozen=True)
class BranchEvent:
    """A fold or a sign change on a branch, located and extrapolated in the modes.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"v"`` (the drift reverses), ``"growth"`` (the leading
        Bloch growth rate changes sign) or ``"landing_slope"`` (min dT/dxi
        through 0: the landing map starts or stops folding).
    value : float
        The parameter value (Richardson-extrapolated in the modes where they converge algebraically).
    error_estimate : float
        Absolute error estimate of ``value``.
    n_modes, values : tuple
        The resolutions it was located at and the value at each.
    order : float or None
        The fitted convergence order in the modes.
    direction : int
        +1 if the quantity goes from negative to positive along the branch.
    resolved : bool
        Whether ``error_estimate`` meets ``tol`` (times ``max(1, abs(value))``).
    ripple : TravellingRipple or None
        The ripple at the event (at the first resolution).
    message : str
    """

    kind: str
    value: float
    error_estimate: float
    n_modes: tuple[int, ...]
    values: tuple[float, ...]
    order: float | None
    direction: int
    resolved: bool
    ripple: TravellingRipple | None
    message: str

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "kind": self.kind,
            "value": self.value,
            "error_estimate": self.error_estimate,
            "n_modes": list(self.n_modes),
            "values": list(self.values),
            "order": self.order,
            "direction": self.direction,
            "resolved": self.resolved,
            "message": self.message,
        }
        if self.ripple is not None:
            d.update(a1=self.ripple.a1, phase_velocity=self.ripple.phase_velocity)
        return plain(d)


@dataclass(frozen=True)
class Branch(NetCDFResult):
    """A family of travelling ripples.

    Attributes
    ----------
    parameter : str
        ``"k"`` (J fixed), ``"J"`` (k fixed) or a law parameter (k and J fixed).
    ripples : list of TravellingRipple
        The converged ripples, in continuation order; each with ``n_modes`` and ``error_estimate``.
    stability : list of BlochStability or None
        Their Floquet–Bloch stability (if computed).
    status : BranchStatus
    message : str
    corrector_iterations : list of int
        Residual evaluations of each point's corrector.
    events : list of BranchEvent
        Folds and sign changes, located (see :attr:`folds`, :attr:`reversals`).
    samples : list of TravellingRipple
        The ripples at the sample values asked for (``samples`` of :func:`continue_branch`).
    """

    parameter: str
    ripples: list[TravellingRipple]
    stability: list[BlochStability] | None
    status: BranchStatus
    message: str
    corrector_iterations: list[int] = field(default_factory=list)
    events: list[BranchEvent] = field(default_factory=list)
    samples: list[TravellingRipple] = field(default_factory=list)

    def __post_init__(self) -> None:
        default_message(self)

    def __repr__(self) -> str:
        p = self.values
        span = f"{self.parameter} = {p.min():.5g} .. {p.max():.5g}" if p.size else "no points"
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
    def values(self) -> np.ndarray:
        """The continuation parameter at each point (k, J or the law parameter)."""
        return np.array([parameter_value(r, self.parameter) for r in self.ripples], dtype=float)

    @property
    def a1(self) -> np.ndarray:
        return np.array([r.a1 for r in self.ripples])

    @property
    def phase_velocity(self) -> np.ndarray:
        return np.array([r.phase_velocity for r in self.ripples])

    @property
    def error_estimates(self) -> np.ndarray:
        """Each point's error estimate (computed on access for a forced resolution)."""
        return np.array([r.error_estimate for r in self.ripples])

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

    @property
    def folds(self) -> list[BranchEvent]:
        """The folds in the parameter."""
        return [e for e in self.events if e.kind == FOLD]

    @property
    def reversals(self) -> list[BranchEvent]:
        """Where the phase velocity changes sign (the drift reverses)."""
        return [e for e in self.events if e.kind == "v"]

    @property
    def stability_changes(self) -> list[BranchEvent]:
        """Where the leading Bloch growth rate changes sign."""
        return [e for e in self.events if e.kind == "growth"]

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Per point: k, J and the shared diagnostic keys (plus stability, and a law parameter's value)."""
        keys = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "residual")
        # the shape and the solve, not r.diagnostics: that would compute every forced point's error estimate
        rows = [{**r.shape.to_dict(), "phase_velocity": r.phase_velocity, "residual": r.residual} for r in self.ripples]
        out = {key: np.array([row.get(key, np.nan) for row in rows], dtype=float) for key in keys}
        out["k"] = self.k
        out["J"] = self.J
        if self.parameter not in PARAMETERS:
            out[self.parameter] = self.values
        out["min_landing_slope"] = np.array([r.min_landing_slope for r in self.ripples])
        if self.stability is not None:
            out["max_growth"] = self.max_growth
            out["mu_max"] = np.array([s.mu_max for s in self.stability])
            out["stable"] = self.stable.astype(float)
        return out

    def point_records(self) -> list[dict[str, Any]]:
        """One record per point: parameter value, a1, v, error estimate, modes, min dT/dxi, Bloch growth."""
        out = []
        for i, r in enumerate(self.ripples):
            rec: dict[str, Any] = {
                "parameter": parameter_value(r, self.parameter),
                "k": float(r.k),
                "J": float(r.J),
                "a1": float(r.a1),
                "phase_velocity": float(r.phase_velocity),
                "error_estimate": float(r.error_estimate),
                "n_modes": int(r.n_modes),
                "min_landing_slope": float(r.min_landing_slope),
            }
            if self.stability is not None:
                s = self.stability[i]
                rec.update(max_growth=float(s.max_growth), stable=bool(s.stable))
            out.append(rec)
        return out

    def to_dict(self) -> dict[str, Any]:
        """Law and parameters, the continuation parameter, status, message, the points, folds and reversals.

        ``points`` has one record per point (:meth:`point_records`), ``n_points``
        their number; the diagnostics also come per key as lists, and every
        located event under ``folds``, ``reversals`` and ``stability_changes``.
        """
        model = self.ripples[0].model if self.ripples else None
        d: dict[str, Any] = law_fields(model) if model is not None else {"model": "", "law_parameters": {}}
        d.update(parameter=self.parameter, n_points=len(self))
        d.update(status_fields(self.status, self.message))
        d.update(self.diagnostics())
        d["points"] = self.point_records()
        d["folds"] = [e.to_dict() for e in self.folds]
        d["reversals"] = [e.to_dict() for e in self.reversals]
        d["stability_changes"] = [e.to_dict() for e in self.stability_changes]
        d["events"] = [e.to_dict() for e in self.events if e.kind not in (FOLD, "v", "growth")]
        d["corrector_iterations"] = list(self.corrector_iterations)
        return plain(d)

    def to_dataset(self):
        """The branch as a CF-style :class:`xarray.Dataset` (dims ``point`` and ``mode``).

        See :func:`saltation.travelling.branch_to_dataset`.
        """
        from ._result import branch_to_dataset

        return branch_to_dataset(self)


def parameter_value(ripple: TravellingRipple, parameter: str) -> float:
    """The value of the continuation parameter ``parameter`` at ``ripple`` (k, J or a law parameter)."""
    if parameter == "k":
        return float(ripple.k)
    if parameter == "J":
        return float(ripple.J)
    return float(getattr(ripple.model, parameter))


# --------------------------------------------------------------- the problem


class _Family:
    """The comoving problem at every resolution (the engine's Discretisation), in one parameter."""

    def __init__(self, model: SaltationModel, parameter: str, k: float, J: float, mean_height: float):
        self.base = model.with_flux(J)
        self.parameter = parameter
        self.k = k
        self.J = J
        self.mean_height = mean_height
        self._models: dict[float, SaltationModel] = {}
        spec = getattr(model, "parameters", {}).get(parameter) if parameter not in PARAMETERS else None
        self.bounds = (spec.min, spec.max) if spec is not None else (-math.inf, math.inf)

    def model_at(self, p: float) -> SaltationModel:
        """The law at the parameter value p (k: the fixed law; J: at flux p)."""
        if self.parameter == "k":
            return self.base
        got = self._models.get(p)
        if got is None:
            try:
                if self.parameter == "J":
                    got = self.base.with_flux(p)
                else:
                    got = self.base.with_parameter(self.parameter, p)
            except ValueError as exc:
                raise EvaluationError(str(exc)) from exc
            if len(self._models) > 16:
                self._models.clear()
            self._models[p] = got
        return got

    def kJ(self, p: float) -> tuple[float, float]:
        if self.parameter == "k":
            if not p > 0:
                raise EvaluationError(f"k must be > 0, got {p!r}")
            return p, self.J
        if self.parameter == "J":
            return self.k, p
        return self.k, self.J

    def problem(self, n_modes: int) -> _Resolution:
        return _Resolution(self, n_modes)

    def transfer(self, y: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        c, v = _unpack(y, n_from, 0.0)
        out = np.zeros(n_to, complex)
        n = min(n_from, n_to)
        out[:n] = c[:n]
        return _pack(out, v)

    def ripple(self, point: CurvePoint, problem: _Resolution | None = None) -> TravellingRipple:
        """The point as a TravellingRipple (cached in the point)."""
        got = point.data.get("ripple")
        if got is not None and got.n_modes == point.n_modes:
            return got
        res = problem if problem is not None and problem.n_modes == point.n_modes else _Resolution(self, point.n_modes)
        ripple = res.ripple(point)
        point.data["ripple"] = ripple
        return ripple

    def point_error(self, coarse: CurvePoint, fine: CurvePoint) -> float:
        err = resolution_error(self.ripple(coarse), self.ripple(fine))
        # at a fold the finer point is the one on the tangent's hyperplane: it differs in p too
        return max(err, 4.0 * abs(coarse.p - fine.p) / max(1.0, abs(coarse.p)))


def _unpack(y: np.ndarray, n_modes: int, mean_height: float) -> tuple[np.ndarray, float]:
    m = n_modes - 1
    z = np.zeros(2 * m + 2)
    z[standard_free(m)] = y
    c, v, _ = unpack_unknowns(z, mean_height)
    return c, v


def _pack(c: np.ndarray, v: float) -> np.ndarray:
    return pack_unknowns(c, v, 0.0)[standard_free(c.size - 1)]


class _Resolution:
    """The comoving problem at one resolution as F(y, p) (the engine's ContinuationProblem)."""

    def __init__(self, family: _Family, n_modes: int) -> None:
        self.family = family
        self.n_modes = check_integer("n_modes", n_modes, minimum=3)
        self.m = n_modes - 1
        self._columns = np.concatenate([standard_free(self.m), [2 * self.m + 1]])
        self._problems: dict[tuple[float, float], ComovingProblem] = {}
        self._last: LandingState | None = None
        self._key: tuple[bytes, float] | None = None
        self._state: LandingState | None = None
        self._v = 0.0

    def comoving(self, p: float) -> ComovingProblem:
        k, _ = self.family.kJ(p)
        key = (k, p if self.family.parameter not in PARAMETERS else 0.0)
        got = self._problems.get(key)
        if got is None:
            if len(self._problems) > 8:
                self._problems.clear()
            got = self._problems[key] = ComovingProblem(self.family.model_at(p), k, self.n_modes)
        return got

    def state(self, y: np.ndarray, p: float) -> LandingState:
        return self._state_v(y, p)[0]

    def _state_v(self, y: np.ndarray, p: float) -> tuple[LandingState, float]:
        """The landing state at (y, p) and the phase velocity in y; the last one is kept (the corrector
        asks for the residual and the Jacobian at the same point)."""
        key = (y.tobytes(), float(p))
        if self._key == key and self._state is not None:
            return self._state, self._v
        c, v = _unpack(y, self.n_modes, self.family.mean_height)
        s = self.comoving(p).state(c, self._last)
        self._last = self._state = s
        self._key, self._v = key, v
        return s, v

    def residual(self, y: np.ndarray, p: float) -> np.ndarray:
        s, v = self._state_v(y, p)
        _, J = self.family.kJ(p)
        return real_rows(self.comoving(p).residual(s, v, J))

    def jacobian(self, y: np.ndarray, p: float) -> np.ndarray:
        s, v = self._state_v(y, p)
        _, J = self.family.kJ(p)
        problem = self.comoving(p)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        parameter = self.family.parameter
        if parameter == "J":
            d_p = d_J
        elif parameter == "k":
            d_p = problem.k_derivative(s, v, J)
        else:
            d_p = self._law_derivative(s, v, J, p)
        jac = real_rows(np.concatenate([d_c, d_v[:, None], d_p[:, None]], axis=1))
        return jac[:, self._columns]

    def _law_derivative(self, s: LandingState, v: float, J: float, p: float) -> np.ndarray:
        """d residual / d p of a law parameter: a central difference (one-sided at an end of its range)."""
        lo, hi = self.family.bounds
        h = LAW_STEP * max(1.0, abs(p))

        def residual_at(q: float) -> np.ndarray:
            other = ComovingProblem(self.family.model_at(q), self.family.k, self.n_modes)
            return other.residual(other.state(s.c, s), v, J)

        if p + h <= hi and p - h >= lo:
            return (residual_at(p + h) - residual_at(p - h)) / (2.0 * h)
        sign = -1.0 if p + h > hi else 1.0
        # second-order one-sided: (-3 f(p) + 4 f(p + s h) - f(p + 2 s h)) / (2 s h)
        f0 = self.comoving(p).residual(s, v, J)
        return (-3.0 * f0 + 4.0 * residual_at(p + sign * h) - residual_at(p + 2 * sign * h)) / (2.0 * sign * h)

    def ripple(self, point: CurvePoint) -> TravellingRipple:
        s = self.state(point.y, point.p)
        _k, J = self.family.kJ(point.p)
        problem = self.comoving(point.p)
        z = np.zeros(2 * self.m + 2)
        z[standard_free(self.m)] = point.y
        z[2 * self.m + 1] = J
        out = NewtonOutcome(z, [point.residual], NewtonStatus.CONVERGED, s, point.iterations)
        return out.to_ripple(problem, self.family.model_at(point.p), self.family.mean_height, NEWTON_TOL)


# --------------------------------------------------------------- the branch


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
                "there is no neutral lower edge to start the family from; give start and stop (--range A B) inside it"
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
    the modes (:func:`saltation.continuation.richardson`), each with its own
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
    tol = check_domain("tol", tol)  # below TOL_MIN no error estimate can meet it
    max_modes = check_integer("max_modes", max_modes, minimum=3)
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
    chosen = _events(events, stability)
    if n_modes is not None:
        n_modes = check_integer("n_modes", n_modes, minimum=3)
        # the points' solver first (as travelling_ripple), then the events, located at up to 4 n_modes
        # (the adaptive case stays within max_modes, which travelling_ripple checks)
        check_memory(travelling_memory(n_modes), label="n_modes", value=n_modes, what="the travelling-ripple solver")
        check_memory(travelling_memory(4 * n_modes), label="n_modes", value=n_modes, what="the located events")
    n_points = None if n_points is None else check_count("n_points", n_points)
    step, max_step = checked_steps(step, max_step)  # before the first solve
    mean_height = check_finite("mean_height", mean_height)
    residual_tol = check_positive("residual_tol", residual_tol)
    if stability:
        n_mu = check_count("n_mu", n_mu)
        n_bloch_modes = check_integer("n_bloch_modes", n_bloch_modes)
        # every point's Bloch matrices, at most max_modes (or 4 n_modes) per ripple
        top = 4 * n_modes if n_modes is not None else max_modes
        nb = min(n_bloch_modes, top)
        check_memory(bloch_memory(min(n_mu, SPECTRUM_BATCH), nb, top), label="n_bloch_modes", value=n_bloch_modes,
                     what="the Bloch analysis of the points")  # fmt: skip
    adaptive = n_modes is None
    solve_tol = tol if adaptive else DEFAULT_ACCURACY

    def solve(m: SaltationModel, kk: float) -> TravellingRipple:
        return travelling_ripple(
            m, kk, n_modes=n_modes, tol=solve_tol, max_modes=max_modes, mean_height=mean_height,
            residual_tol=residual_tol,
        )  # fmt: skip

    if parameter == "k":
        fixed_J = model.J if J is None else check_positive("J", J)
        p0, p_stop = _start_value(model, "k", fixed_J, start, stop)
        family = _Family(model, "k", p0, fixed_J, mean_height)
        first = solve(model.with_flux(fixed_J), p0)
    elif parameter == "J":
        if k is None:
            raise TypeError("k is required for parameter='J'")
        fixed_k = check_positive("k", k)
        p0, p_stop = _start_value(model, "J", fixed_k, start, stop)
        family = _Family(model, "J", fixed_k, p0, mean_height)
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
        family = _Family(base, parameter, kk, fixed_J, mean_height)
        first = solve(at_start, kk)
    if p_stop == p0:
        raise ValueError(f"start and stop must differ, got start = stop = {p0!r}")
    y0 = _pack(first.coefficients, first.phase_velocity)
    point0 = CurvePoint(y0, p0, first.n_modes, error_estimate=first.estimate if adaptive else None)
    point0.data["ripple"] = first

    observables: dict[str, Any] = {"v": lambda _prob, pt: float(pt.y[-1])}

    def ripple_of(prob, pt: CurvePoint) -> TravellingRipple:
        return family.ripple(pt, prob)

    observables["a1"] = lambda prob, pt: ripple_of(prob, pt).a1
    observables["landing_slope"] = lambda prob, pt: ripple_of(prob, pt).min_landing_slope
    if stability:

        def growth(prob: _Resolution, pt: CurvePoint) -> float:
            ripple = ripple_of(prob, pt)
            state = prob.state(pt.y, pt.p) if prob.n_modes == pt.n_modes else None
            stab = bloch_stability(ripple, n_mu=n_mu, n_bloch_modes=n_bloch_modes, refine=False, state=state)
            pt.data["stability"] = stab
            # the growth over mu^2: the sign of the growth, finite as mu -> 0 (the phase mode grows like
            # -D mu^2), so it changes sign sharply at the Eckhaus boundary, not at round-off
            return float(stab.max_scaled_growth)

        observables["growth"] = growth
    a1_max = [first.a1]

    def stop_rule(pt: CurvePoint, _points: list[CurvePoint]) -> tuple[str, str] | None:
        a1 = pt.observables.get("a1", math.nan)
        if math.isfinite(a1):
            a1_max[0] = max(a1_max[0], a1)
            if a1 < FLAT_FRACTION * a1_max[0]:
                return "FLAT_BED", f"returned to the flat bed (a1 = {a1:.3g}) at {parameter} = {pt.p:.6g}"
        slope = pt.observables.get("landing_slope", math.nan)
        if stop_at_landing_fold and slope < 0:
            return "LANDING_FOLD", (
                f"the landing map folds (min dT/dxi = {slope:.3g}) at {parameter} = {pt.p:.6g}; stopped before it"
            )
        return None

    def admissible(last: CurvePoint, new: CurvePoint) -> bool:
        # Near the flat bed (c = 0 solves the problem for every v and p) the corrector may fall onto
        # it: a step that more than halves a1 is shortened instead.
        a_last, a_new = last.observables.get("a1", math.nan), new.observables.get("a1", math.nan)
        return not (math.isfinite(a_last) and math.isfinite(a_new)) or a_new >= 0.5 * a_last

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
            observables=observables,
            locate=chosen,
            samples=samples,
            stop_rule=stop_rule,
            admissible=admissible,
            on_point=(lambda _pt: bar.update(1)) if bar is not None else None,
            parameter_name=parameter,
        )
    finally:
        if bar is not None:
            bar.close()
    points = list(curve.points)
    status, message = _status(curve, parameter, p_stop, n_points)
    if status == BranchStatus.LANDING_FOLD:
        points = points[:-1]  # stopped before the fold
    ripples = [_finished(family, pt, tol if adaptive else math.nan) for pt in points]
    stab: list[BlochStability] | None = None
    if stability:
        stab = []
        for pt, r in zip(points, ripples, strict=True):
            got = pt.data.get("stability")
            if got is None or pt.n_modes != r.n_modes:
                got = bloch_stability(r, n_mu=n_mu, n_bloch_modes=n_bloch_modes, refine=False)
            stab.append(got)
    located = [_branch_event(family, e, n_bloch_modes) for e in curve.events]
    if curve.unresolved and status.success:
        worst = max(r.error_estimate for r in ripples)
        status = BranchStatus.UNRESOLVED
        message += (
            f"; {len(curve.unresolved)} of {len(ripples)} points miss tol {tol:.1e} at the most modes "
            f"(worst estimated relative error {worst:.1e} with {max(r.n_modes for r in ripples)} modes): raise "
            "--max-modes or loosen --tol"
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


def _finished(family: _Family, pt: CurvePoint, tol: float) -> TravellingRipple:
    r = family.ripple(pt)
    return dataclasses.replace(r, estimate=pt.error_estimate, tol=tol)


def _status(curve, parameter: str, p_stop: float, n_points: int | None) -> tuple[BranchStatus, str]:
    message = curve.message
    if curve.status == CurveStatus.STOPPED:
        return BranchStatus[curve.reason], message
    if curve.status == CurveStatus.MAX_POINTS:
        last = curve.points[-1].p
        return BranchStatus.MAX_POINTS, (
            f"stopped at the most points ({len(curve.points)}) at {parameter} = {last:.6g} before the end of the "
            f"family (the range goes on to {parameter} = {p_stop:.6g}): give --n-points (n_points) to go further"
        )
    if curve.status == CurveStatus.STEP_TOO_SMALL:
        message += "; raise --modes (n_modes) or lower max_step (API)"
    return BranchStatus[curve.status.name], message


#: How a branch's messages name its events.
EVENT_LABELS = {
    FOLD: "fold",
    "v": "drift reversal (v = 0)",
    "growth": "stability change (leading Bloch growth rate = 0)",
    "landing_slope": "the landing map starts or stops folding (min dT/dxi = 0)",
}


def _branch_event(family: _Family, e: CurveEvent, n_bloch_modes: int) -> BranchEvent:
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
