"""Pseudo-arclength continuation of F(y, p) = 0 in one scalar parameter, at an adaptive resolution.

The problem is given as a :class:`Discretisation`: a family of
:class:`ContinuationProblem` s, one per resolution (number of Fourier modes
N), with a transfer of the unknowns between resolutions and an error estimate
of a point from the same point at a finer resolution. Nothing here knows what
the unknowns are; the travelling ripples of :mod:`saltation.travelling` are
one such problem (``continue_branch``, ``drift_reversal``).

Each step predicts along the unit tangent t of the curve in u = (y, p) and
corrects on the hyperplane t.(u - u_pred) = 0 by Newton's method with the
chord (a Jacobian is computed at the corrector's start, the second-order
prediction, and kept while the residual contracts; it also gives the next
tangent), so folds in p are passed. The step grows when the chord from the last
point would contract fast, shrinks when it would not, and halves after a failed
corrector. At every accepted point

* its error estimate is the difference to the point solved at 2N
  (:meth:`Discretisation.point_error`); where it exceeds ``tol`` the curve
  goes on at 2N (the resolution only grows), up to ``max_modes``;
* the observables are evaluated; a sign change of one between two points, or
  of the p-component of the tangent (a fold), is an event.

After the curve, every event is located on the curve between its two points
by Brent's method in the arclength along the first point's tangent, at the
resolutions N, 2N and 4N, and extrapolated in N (:func:`richardson`); with an
adaptive resolution further doublings follow while the estimate exceeds
``tol`` (times ``max(1, abs(p))``) and the modes allow.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
from scipy import optimize
from scipy.linalg.lapack import dgetrf as _DGETRF
from scipy.linalg.lapack import dgetrs as _DGETRS

from .._errors import SaltationError
from .._status import Status
from .._validation import check_finite, check_integer, check_positive
from ..limits import check_count
from ._richardson import Extrapolation, richardson

__all__ = [
    "ContinuationProblem",
    "Curve",
    "CurveEvent",
    "CurvePoint",
    "CurveStatus",
    "Discretisation",
    "EvaluationError",
    "FOLD",
    "Observable",
    "continue_curve",
]

#: The event name of a fold: the p-component of the tangent changes sign.
FOLD = "fold"
#: Residual evaluations of one corrector before it gives up.
CORRECTOR_MAX_ITERATIONS = 12
#: Fresh Jacobians one corrector may take when the chord iteration stops contracting.
CORRECTOR_REFRESHES = 2
#: A chord step that does not shrink the residual by this factor takes a fresh Jacobian.
CONTRACTION = 0.5
#: Step adaptation: grow after an easy corrector, shrink after a hard one.
STEP_GROW, STEP_SHRINK = 1.5, 0.5
#: Step control by the chord's contraction (the largest ratio of successive residuals): the step
#: grows below the first, shrinks above the second (and after a fresh Jacobian); the chord's rate is
#: about the step times the curvature, so it measures how far the Jacobian of the last point carries.
EASY_CONTRACTION, HARD_CONTRACTION = 0.1, 0.3
#: A corrector that moves farther than this fraction of the step from the prediction is refused (the
#: step is halved): it may have found another solution branch (the flat bed near a bifurcation).
MAX_CORRECTION = 0.25
#: The arclength condition holds when |t.(u - u_pred)| is below this times max(1, |u|).
ARC_TOL = 1e-10
#: Relative tolerance in arclength of the located events (Brent's method).
EVENT_XTOL = 1e-12
#: Floor of a located parameter's error estimate, relative to max(1, |p|): the root finder and round-off.
EVENT_FLOOR = 1e-11
#: The default steps are fractions of the range in p along the first tangent, at most this many times
#: the same fractions in arclength.
MAX_STRETCH = 10.0
#: Fewest modes of an event's first resolution.
EVENT_MIN_MODES = 8


class EvaluationError(SaltationError):
    """A problem cannot be evaluated at (y, p): a parameter outside its range, a landing map that fails.

    The continuation treats it as a failed corrector (the step is shortened).
    """


class CurveStatus(Status):
    """Why a continuation stopped."""

    REACHED_LIMIT = 0, "reached the end of the parameter range", True
    SUCCESS = 1, "produced the requested number of points", True
    STOPPED = 2, "the problem's own end rule stopped the curve", True
    MAX_POINTS = 3, "stopped at the most points before the end of the curve: ask for more points", False
    STEP_TOO_SMALL = 4, "the corrector failed with the smallest step: raise the resolution", False
    INTERRUPTED = 5, "interrupted: the points found so far are kept", False


class ContinuationProblem(Protocol):
    """One resolution of the problem: F(y, p) = 0, as many real equations as unknowns y."""

    @property
    def n_modes(self) -> int: ...

    def residual(self, y: np.ndarray, p: float) -> np.ndarray:
        """F(y, p) (real); raises :class:`EvaluationError` where it cannot be evaluated."""
        ...

    def jacobian(self, y: np.ndarray, p: float) -> np.ndarray:
        """[dF/dy | dF/dp] at (y, p), shape (n, n + 1)."""
        ...


class Discretisation(Protocol):
    """The problem at every resolution, and what relates two resolutions."""

    def problem(self, n_modes: int) -> ContinuationProblem:
        """The problem with ``n_modes`` Fourier modes."""
        ...

    def transfer(self, y: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        """The unknowns (or a direction in them) at ``n_from`` modes as unknowns at ``n_to`` (linear)."""
        ...

    def point_error(self, coarse: CurvePoint, fine: CurvePoint) -> float:
        """Error estimate of ``coarse`` from the same point at twice its modes, ``fine``."""
        ...


#: An observable: its value at a point (``problem`` is the point's resolution).
Observable = Callable[[ContinuationProblem, "CurvePoint"], float]


@dataclass(eq=False)
class CurvePoint:
    """A point of the curve.

    Attributes
    ----------
    y : ndarray
        The unknowns at ``n_modes`` modes.
    p : float
        The parameter.
    n_modes : int
        The resolution the point was solved at.
    tangent : ndarray or None
        Unit tangent in (y, p), oriented along the curve.
    iterations : int
        Residual evaluations of its corrector.
    residual : float
        Max-norm of F at the point.
    error_estimate : float or None
        From the point at 2 n_modes (None where not computed).
    observables : dict
        The observables at the point.
    data : dict
        Per-point data a problem caches (its own business).
    """

    y: np.ndarray
    p: float
    n_modes: int
    tangent: np.ndarray | None = None
    iterations: int = 0
    residual: float = math.nan
    error_estimate: float | None = None
    observables: dict[str, float] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def u(self) -> np.ndarray:
        return np.append(self.y, self.p)


@dataclass(frozen=True, eq=False)
class CurveEvent:
    """A fold or a sign change of an observable, located on the curve.

    Attributes
    ----------
    kind : str
        :data:`FOLD` or the observable's name.
    index : int
        It lies between points ``index`` and ``index + 1``.
    location : Extrapolation or None
        The parameter value at each resolution and extrapolated, with its error
        estimate; None if it could not be located.
    direction : int
        +1 if the observable (or, at a fold, dp/ds) goes from negative to positive along the curve.
    point : CurvePoint or None
        The point at the event, at the first resolution.
    resolved : bool
        Whether the error estimate meets ``tol`` (times ``max(1, abs(p))``).
    message : str
    """

    kind: str
    index: int
    location: Extrapolation | None
    direction: int
    point: CurvePoint | None
    resolved: bool
    message: str

    @property
    def parameter(self) -> float:
        return math.nan if self.location is None else self.location.value

    @property
    def error_estimate(self) -> float:
        return math.inf if self.location is None else self.location.error_estimate


@dataclass(eq=False)
class Curve:
    """The result of :func:`continue_curve`."""

    points: list[CurvePoint]
    events: list[CurveEvent]
    samples: list[CurvePoint]
    status: CurveStatus
    message: str
    #: The name the stop rule gave (status STOPPED), else "".
    reason: str = ""
    #: Indices of the points whose error estimate misses tol at the most modes.
    unresolved: list[int] = field(default_factory=list)


@dataclass
class _Corrected:
    u: np.ndarray
    iterations: int
    residual: float
    refreshed: bool
    contraction: float = 0.0
    #: The first correction and the residual it was taken from (max-norm), for step control.
    first_step: np.ndarray | None = None
    first_residual: float = 0.0


def _lu_factor(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LU factors of a square matrix by LAPACK's dgetrf, called directly.

    Why not scipy.linalg.lu_factor: its argument handling costs as much as the
    factorisation of the small (2N + 1)-square systems of a branch (tens of
    microseconds a point). Raises ValueError for a non-finite matrix and
    LinAlgError for a singular one, as lu_factor with check_finite does.
    """
    if not np.all(np.isfinite(a)):
        raise ValueError("the corrector's matrix has non-finite entries")
    lu, piv, info = _DGETRF(a)
    if info < 0:
        raise np.linalg.LinAlgError(f"dgetrf: argument {-info} is illegal")
    if info > 0:
        raise np.linalg.LinAlgError(f"the corrector's matrix is singular (dgetrf: U[{info - 1}, {info - 1}] = 0)")
    return lu, piv


def _lu_solve(factors: tuple[np.ndarray, np.ndarray], b: np.ndarray) -> np.ndarray:
    """Solve with the factors of :func:`_lu_factor` (dgetrs)."""
    x, info = _DGETRS(factors[0], factors[1], b)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgetrs: argument {-info} is illegal")
    return x


class _Solver:
    """Chord-Newton corrector and tangents of one resolution; keeps its last Jacobian."""

    def __init__(self, problem: ContinuationProblem, residual_tol: float) -> None:
        self.problem = problem
        self.tol = residual_tol
        self.jac: np.ndarray | None = None
        self._lu: tuple[Any, np.ndarray] | None = None  # LU of [jac; normal] for self._normal
        self._normal: np.ndarray | None = None
        self._at: np.ndarray | None = None  # where self.jac was taken

    def refresh(self, u: np.ndarray) -> None:
        """A fresh Jacobian at u (kept if it is already there)."""
        if self._at is not None and self._at.shape == u.shape and np.array_equal(self._at, u):
            return
        self.jac = np.asarray(self.problem.jacobian(u[:-1], float(u[-1])), dtype=float)
        self._at = u.copy()
        self._lu = None

    def _factor(self, normal: np.ndarray) -> tuple[Any, np.ndarray]:
        if self._lu is None or self._normal is None or not np.array_equal(normal, self._normal):
            assert self.jac is not None
            self._lu = _lu_factor(np.vstack([self.jac, normal]))
            self._normal = normal.copy()
        return self._lu

    def correct(
        self, u_pred: np.ndarray, normal: np.ndarray, start: np.ndarray | None = None, *, fresh: bool = True
    ) -> _Corrected | None:
        """Solve F(u) = 0, normal.(u - u_pred) = 0 from ``start`` (default ``u_pred``), or None.

        ``fresh``: take a Jacobian at the start (else the kept one, refreshed when the chord stalls).
        """
        u = (u_pred if start is None else start).astype(float, copy=True)
        refreshes = 0
        refreshed = False
        res_prev = math.inf
        contraction = 0.0
        first_step: np.ndarray | None = None
        first_residual = 0.0
        try:
            if fresh or self.jac is None or self.jac.shape[0] + 1 != u.size:
                # a Jacobian asked for at the start: not a sign that the chord stalled
                self.refresh(u)
            for it in range(CORRECTOR_MAX_ITERATIONS):
                r = np.asarray(self.problem.residual(u[:-1], float(u[-1])), dtype=float)
                res = float(np.max(np.abs(r)))
                arc = float(normal @ (u - u_pred))
                if not math.isfinite(res):
                    return None
                if math.isfinite(res_prev) and res_prev > 0:
                    contraction = max(contraction, res / res_prev)
                if res <= self.tol and abs(arc) <= ARC_TOL * max(1.0, float(np.linalg.norm(u))):
                    return _Corrected(u, it + 1, res, refreshed, contraction, first_step, first_residual)
                if res > CONTRACTION * res_prev:
                    if refreshes == CORRECTOR_REFRESHES:
                        return None
                    refreshes += 1
                    refreshed = True
                    self.refresh(u)
                res_prev = res
                # r is finite (checked above), the factors were checked when made; the step is checked below
                step = _lu_solve(self._factor(normal), -np.append(r, arc))
                if not np.all(np.isfinite(step)):
                    return None
                if first_step is None:
                    first_step, first_residual = step, res
                u = u + step
        except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
            # ValueError: a non-finite matrix (check_finite) or a parameter the problem refused
            return None
        return None

    def tangent(self, u: np.ndarray, orientation: np.ndarray | None, direction: float) -> np.ndarray:
        """Unit tangent at u from the kept Jacobian, oriented like ``orientation`` (or ``direction`` in p)."""
        if self.jac is None or self.jac.shape[0] + 1 != u.size:
            self.refresh(u)
        assert self.jac is not None
        if orientation is None:
            dz = np.linalg.solve(self.jac[:, :-1], -self.jac[:, -1])
            t = np.append(dz, 1.0) * direction
        else:
            rhs = np.zeros(u.size)
            rhs[-1] = 1.0
            t = _lu_solve(self._factor(orientation), rhs)
        return t / np.linalg.norm(t)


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


class _Tracer:
    def __init__(
        self,
        disc: Discretisation,
        *,
        residual_tol: float,
        observables: Mapping[str, Observable],
        tol: float | None,
        adaptive: bool,
        max_modes: int,
    ) -> None:
        self.disc = disc
        self.residual_tol = residual_tol
        self.observables = dict(observables)
        self.tol = tol
        self.adaptive = adaptive
        self.max_modes = max_modes
        self._solvers: dict[int, _Solver] = {}

    def solver(self, n_modes: int) -> _Solver:
        s = self._solvers.get(n_modes)
        if s is None:
            if len(self._solvers) > 4:
                self._solvers.clear()
            s = self._solvers[n_modes] = _Solver(self.disc.problem(n_modes), self.residual_tol)
        return s

    def transfer_u(self, u: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        if n_from == n_to:
            return u.copy()
        return np.append(self.disc.transfer(u[:-1], n_from, n_to), u[-1])

    def transfer_t(self, t: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        out = self.transfer_u(t, n_from, n_to)
        return out / np.linalg.norm(out)

    def make_point(self, solver: _Solver, c: _Corrected, only: str | None = None) -> CurvePoint:
        """The point of a converged corrector, with its observables (``only`` that one; FOLD: none)."""
        point = CurvePoint(
            y=c.u[:-1].copy(),
            p=float(c.u[-1]),
            n_modes=solver.problem.n_modes,
            iterations=c.iterations,
            residual=c.residual,
        )
        self.observe(solver.problem, point, only)
        return point

    def observe(self, problem: ContinuationProblem, point: CurvePoint, only: str | None = None) -> None:
        """Evaluate the observables at ``point`` (``only`` that one; FOLD: none); NaN where one fails."""
        chosen = self.observables if only is None else {k: g for k, g in self.observables.items() if k == only}
        for name, g in chosen.items():
            try:
                point.observables[name] = float(g(problem, point))
            except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
                point.observables[name] = math.nan

    def at_fixed_p(self, solver: _Solver, u_start: np.ndarray, p: float, *, fresh: bool = True) -> _Corrected | None:
        """The point at parameter ``p`` from ``u_start`` (its p replaced by ``p``)."""
        normal = np.zeros(u_start.size)
        normal[-1] = 1.0
        u0 = u_start.copy()
        u0[-1] = p
        return solver.correct(u0, normal, fresh=fresh)

    def estimate(self, point: CurvePoint) -> tuple[float, CurvePoint | None]:
        """The point's error estimate from the point at twice its modes (and that point)."""
        n2 = 2 * point.n_modes
        fine_solver = self.solver(n2)
        u0 = self.transfer_u(point.u, point.n_modes, n2)
        c = self.at_fixed_p(fine_solver, u0, point.p)
        if c is None and point.tangent is not None:
            # near a fold the point at fixed p may not exist at 2N: the tangent's hyperplane does
            t = self.transfer_t(point.tangent, point.n_modes, n2)
            c = fine_solver.correct(u0, t)
        if c is None:
            return math.inf, None
        fine = self.make_point(fine_solver, c, only=FOLD)
        return float(self.disc.point_error(point, fine)), fine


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
    stop_rule: Callable[[CurvePoint, list[CurvePoint]], tuple[str, str] | None] | None = None,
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
    direction = 1.0 if stop > p0 else -1.0
    span = abs(stop - p0)
    lo, hi = min(p0, stop), max(p0, stop)
    adaptive = bool(adaptive and estimate_points)
    tracer = _Tracer(disc, residual_tol=residual_tol, observables=observables, tol=tol, adaptive=adaptive,
                     max_modes=max_modes)  # fmt: skip
    pending_samples = sorted((float(s) for s in samples), key=lambda s: (s - p0) * direction)

    n = first.n_modes
    solver = tracer.solver(n)
    start = tracer.at_fixed_p(solver, first.u, p0)
    if start is None:
        raise SaltationError(f"continuation: the first point at {parameter_name} = {p0:.6g} is no solution")
    point = tracer.make_point(solver, start)
    point.error_estimate = first.error_estimate
    point.data.update(first.data)
    unresolved: list[int] = []
    points: list[CurvePoint] = []
    sampled: list[CurvePoint] = []

    def settle(pt: CurvePoint, solver: _Solver) -> tuple[CurvePoint, _Solver]:
        """The point's error estimate, refining the resolution while it misses tol (adaptive)."""
        if tol is None or not estimate_points:
            return pt, solver
        while True:
            if pt.error_estimate is None:
                err, fine = tracer.estimate(pt)
                pt.error_estimate = err
            else:
                err, fine = pt.error_estimate, None
            if err <= tol or not adaptive or 4 * pt.n_modes > max_modes:
                if pt.observables.keys() != observables.keys():
                    tracer.observe(solver.problem, pt)  # a refined point: its observables at its modes
                return pt, solver
            if fine is None:
                _, fine = tracer.estimate(pt)
                if fine is None:
                    return pt, solver
            fine.tangent = None if pt.tangent is None else tracer.transfer_t(pt.tangent, pt.n_modes, fine.n_modes)
            solver = tracer.solver(fine.n_modes)
            pt = fine

    point, solver = settle(point, solver)
    points.append(point)
    if tol is not None and point.error_estimate is not None and point.error_estimate > tol:
        unresolved.append(0)
    if on_point is not None:
        on_point(point)
    while pending_samples and pending_samples[0] == p0:
        sampled.append(point)
        pending_samples.pop(0)
    # Default steps: 1/40 and 1/20 of the range in p along the first tangent (the arclength counts
    # the unknowns too: a phase velocity that changes fast with p would otherwise take all of it).
    solver.refresh(point.u)
    t0 = solver.tangent(point.u, None, direction)
    stretch = 1.0 / max(abs(float(t0[-1])), 1.0 / MAX_STRETCH)
    ds = stretch * span / 40.0 if step is None else step
    # A step longer than the whole range along the tangent (stretch * span) would leave it at
    # once: the largest step is clipped there, so that the smallest (1e-6 of it) stays a step.
    ds_max = min(stretch * span / 20.0 if max_step is None else max_step, stretch * span)
    ds = min(ds, ds_max)
    ds_min = 1e-6 * ds_max
    status, message, reason = CurveStatus.SUCCESS, "", ""
    t: np.ndarray | None = None
    u_prev: np.ndarray | None = None
    try:
        while len(points) < limit_points:
            u = point.u
            # One Jacobian per step, at the corrector's start: the first correction is a Newton step
            # and the chord after it contracts fast (the start is O(ds^3) from the curve). The next
            # tangent comes from the same Jacobian, taken that close to the accepted point.
            if solver.jac is None or solver.jac.shape[0] + 1 != u.size:
                solver.refresh(u)
            t = solver.tangent(u, t, direction)
            point.tangent = t
            jac_before = solver.jac
            done: _Corrected | None = None
            while ds >= ds_min:
                u_pred = u + ds * t
                starts = [_second_order_start(u, u_prev, t, u_pred, ds), None] if u_prev is not None else [None]
                for start_at in starts:
                    # every attempt takes its own Jacobian at its start: nothing of a failed one is kept
                    done = solver.correct(u_pred, t, start_at, fresh=True)
                    if done is not None and float(np.linalg.norm(done.u - u_pred)) > MAX_CORRECTION * ds:
                        done = None  # the corrector went farther than the step: another branch, perhaps
                    if done is not None:
                        break
                if done is not None:
                    break
                ds *= STEP_SHRINK
            if done is None:
                status = CurveStatus.STEP_TOO_SMALL
                message = (
                    f"the corrector failed with arclength steps below {ds_min:.2e} at {parameter_name} = "
                    f"{point.p:.6g} ({point.n_modes} modes)"
                )
                break
            p_new = float(done.u[-1])
            trial: CurvePoint | None = None
            if admissible is not None and lo <= p_new <= hi:
                trial = tracer.make_point(solver, done)
                if not admissible(point, trial):
                    ds *= STEP_SHRINK
                    if ds < ds_min:
                        status = CurveStatus.STEP_TOO_SMALL
                        message = f"no admissible step above {ds_min:.2e} at {parameter_name} = {point.p:.6g}"
                        break
                    continue
            if p_new > hi or p_new < lo:
                # Past an end of the range: the point exactly on it, then stop.
                bound = hi if p_new > hi else lo
                w = (bound - point.p) / (p_new - point.p)
                c = tracer.at_fixed_p(solver, (1 - w) * u + w * done.u, bound, fresh=True)
                if c is not None:
                    last = tracer.make_point(solver, c)
                    last, solver = settle(last, solver)
                    _take_samples(tracer, solver, point, last, pending_samples, sampled)
                    points.append(last)
                    if on_point is not None:
                        on_point(last)
                    if tol is not None and last.error_estimate is not None and last.error_estimate > tol:
                        unresolved.append(len(points) - 1)
                end = "the end of the range" if bound == stop else "the start of the range again, after a fold"
                status, message = CurveStatus.REACHED_LIMIT, f"reached {end}, {parameter_name} = {bound:.6g}"
                if c is None:
                    message += f" (the point exactly there did not converge; the last is at {point.p:.6g})"
                break
            new = trial if trial is not None else tracer.make_point(solver, done)
            new, new_solver = settle(new, solver)
            _take_samples(tracer, new_solver, point, new, pending_samples, sampled)
            if new.n_modes != point.n_modes:
                t = tracer.transfer_t(t, point.n_modes, new.n_modes)
                u_prev = None
            else:
                u_prev = u
            solver = new_solver
            points.append(new)
            if tol is not None and new.error_estimate is not None and new.error_estimate > tol:
                unresolved.append(len(points) - 1)
            if on_point is not None:
                on_point(new)
            point = new
            ended = stop_rule(new, points) if stop_rule is not None else None
            if ended is not None:
                reason, message = ended
                status = CurveStatus.STOPPED
                break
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
                ds = max(ds * STEP_SHRINK, ds_min)
            elif contraction < EASY_CONTRACTION:
                ds = min(ds * STEP_GROW, ds_max)
    except KeyboardInterrupt:
        return Curve(points, [], sampled, CurveStatus.INTERRUPTED, f"interrupted after {len(points)} points",
                     unresolved=unresolved)  # fmt: skip
    if status == CurveStatus.SUCCESS:
        where = f"{parameter_name} = {points[0].p:.6g} .. {points[-1].p:.6g}"
        end = f"the range goes on to {parameter_name} = {stop:.6g}"
        if requested:
            message = f"produced the requested {limit_points} points, {where} ({end})"
        else:
            status = CurveStatus.MAX_POINTS
            message = f"stopped at the most points ({limit_points}) at {parameter_name} = {points[-1].p:.6g} ({end})"
    # the last point's tangent, for a fold in the last interval
    last = points[-1]
    if last.tangent is None and len(points) > 1:
        with_solver = tracer.solver(last.n_modes)
        try:
            with_solver.refresh(last.u)
            orient = points[-2].tangent
            if orient is not None and orient.size != last.u.size:
                orient = tracer.transfer_t(orient, points[-2].n_modes, last.n_modes)
            last.tangent = with_solver.tangent(last.u, orient, direction)
        except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
            last.tangent = None
    events = _events(tracer, points, locate, parameter_name)
    return Curve(points, events, sampled, status, message, reason=reason, unresolved=unresolved)


def _take_samples(
    tracer: _Tracer,
    solver: _Solver,
    a: CurvePoint,
    b: CurvePoint,
    pending: list[float],
    out: list[CurvePoint],
) -> None:
    """Solve the points at the sample values between a and b (at b's resolution), in the order met."""
    lo, hi = sorted((a.p, b.p))
    hit = [s for s in pending if lo < s <= hi or (s == lo and s == b.p)]
    if not hit:
        return
    hit.sort(key=lambda s: (s - a.p) * (1.0 if b.p >= a.p else -1.0))
    ua = tracer.transfer_u(a.u, a.n_modes, b.n_modes)
    ub = b.u
    for s in hit:
        pending.remove(s)
        if s == b.p:
            out.append(b)
            continue
        w = (s - a.p) / (b.p - a.p)
        c = tracer.at_fixed_p(solver, (1 - w) * ua + w * ub, s, fresh=True)
        if c is not None:
            out.append(tracer.make_point(solver, c))


def _sign(x: float) -> int:
    return 1 if x > 0 else -1 if x < 0 else 0


def _events(tracer: _Tracer, points: list[CurvePoint], locate: Sequence[str], name: str) -> list[CurveEvent]:
    out: list[CurveEvent] = []
    for i in range(len(points) - 1):
        a, b = points[i], points[i + 1]
        for kind in locate:
            if kind == FOLD:
                if a.tangent is None or b.tangent is None:
                    continue
                fa, fb = float(a.tangent[-1]), float(b.tangent[-1])
            else:
                fa, fb = a.observables.get(kind, math.nan), b.observables.get(kind, math.nan)
            if not (math.isfinite(fa) and math.isfinite(fb)) or _sign(fa) * _sign(fb) >= 0:
                continue
            out.append(_locate(tracer, kind, i, a, b, _sign(fb), name))
    return out


def _event_levels(tracer: _Tracer, a: CurvePoint, b: CurvePoint) -> list[int]:
    """The first three resolutions of an event between a and b: N, 2N, 4N within max_modes."""
    n = max(a.n_modes, b.n_modes)
    if tracer.adaptive:
        while 4 * n > tracer.max_modes and n // 2 >= EVENT_MIN_MODES:
            n //= 2
    return [n, 2 * n, 4 * n]


class _Locator:
    """The curve between two points at one resolution, parametrised by the arclength s along a's tangent."""

    def __init__(self, tracer: _Tracer, kind: str, a: CurvePoint, b: CurvePoint, n_modes: int) -> None:
        assert a.tangent is not None
        self.tracer = tracer
        self.kind = kind
        self.solver = tracer.solver(n_modes)
        self.n = n_modes
        self.t = tracer.transfer_t(a.tangent, a.n_modes, n_modes)
        ua = tracer.transfer_u(a.u, a.n_modes, n_modes)
        ub = tracer.transfer_u(b.u, b.n_modes, n_modes)
        ca = self.solver.correct(ua, self.t)
        cb = self.solver.correct(ub, self.t, fresh=False)
        if ca is None or cb is None:
            raise _NotFound(f"the bracketing points do not converge at {n_modes} modes")
        self.ua, self.ub = ca.u, cb.u
        self.sb = float(self.t @ (self.ub - self.ua))
        self._points: dict[float, CurvePoint] = {}

    def point(self, s: float) -> CurvePoint:
        got = self._points.get(s)
        if got is not None:
            return got
        u_pred = self.ua + s * self.t
        w = s / self.sb if self.sb != 0.0 else 0.0
        start = (1 - w) * self.ua + w * self.ub
        start = start - self.t * float(self.t @ (start - u_pred))
        # the chord: every point of the segment with one Jacobian (one normal), refreshed where it stalls
        c = self.solver.correct(u_pred, self.t, start, fresh=False)
        if c is None:
            # far along a long bracket the chord may not contract: Newton from a Jacobian at the start
            c = self.solver.correct(u_pred, self.t, start, fresh=True)
        if c is None:
            raise _NotFound(f"the corrector failed at s = {s:.3g} along the bracket ({self.n} modes)")
        pt = self.tracer.make_point(self.solver, c, only=self.kind)
        if self.kind == FOLD:
            # the tangent of the point itself: a Jacobian there
            self.solver.refresh(c.u)
            pt.tangent = self.solver.tangent(c.u, self.t, 1.0)
        self._points[s] = pt
        return pt

    def value(self, s: float) -> float:
        pt = self.point(s)
        if self.kind == FOLD:
            assert pt.tangent is not None
            return float(pt.tangent[-1])
        return float(pt.observables[self.kind])

    def root(self, guess: float | None, width: float | None) -> CurvePoint:
        """The point where the event's function vanishes, bracketed around ``guess`` (default: the segment)."""
        lo, hi = 0.0, self.sb
        if guess is None or width is None or not width > 0:
            guess, width = 0.5 * self.sb, 0.5 * abs(self.sb)
        # At another resolution the event may have moved out of the segment: widen around the guess.
        w = width
        while w <= 8.0 * abs(self.sb):
            a, b = guess - w, guess + w
            try:
                if _sign(self.value(a)) * _sign(self.value(b)) < 0:
                    lo, hi = a, b
                    break
            except _NotFound:
                break  # the curve bends away from the line: no farther
            w *= 2.0
        fa, fb = self.value(lo), self.value(hi)
        if _sign(fa) * _sign(fb) > 0:
            raise _NotFound(f"no sign change of {self.kind} on the bracket at {self.n} modes")
        if fa == 0.0:
            return self.point(lo)
        if fb == 0.0:
            return self.point(hi)
        xtol = EVENT_XTOL * max(1.0, abs(self.sb))
        s = float(optimize.brentq(self.value, lo, hi, xtol=xtol))
        return self.point(s)


class _NotFound(Exception):
    pass


def _locate(
    tracer: _Tracer, kind: str, index: int, a: CurvePoint, b: CurvePoint, direction: int, name: str
) -> CurveEvent:
    label = "fold" if kind == FOLD else f"sign change of {kind}"
    levels = _event_levels(tracer, a, b)
    found: list[tuple[int, float, float]] = []  # (modes, p, s)
    first_point: CurvePoint | None = None
    reason = ""
    guess: float | None = None
    width: float | None = None
    n = levels[0]
    branch_modes = max(a.n_modes, b.n_modes)
    while True:
        try:
            loc = _Locator(tracer, kind, a, b, n)
            pt = loc.root(guess, width)
        except (_NotFound, SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            if not found and n < branch_modes:
                # below the branch's own resolution the event may lie elsewhere: start higher
                reason = f" (not at {n} modes: {exc})"
                n *= 2
                continue
            reason = f" (at {n} modes: {exc})"
            break
        s = float(loc.t @ (pt.u - loc.ua))
        if first_point is None:
            first_point = pt
        found.append((n, pt.p, s))
        if len(found) >= 2:
            width = 4.0 * abs(found[-1][2] - found[-2][2]) + 1e-9 * max(1.0, abs(loc.sb))
        else:
            width = 1e-3 * abs(loc.sb)
        guess = s
        if len(found) >= 3:
            ext = richardson([f[0] for f in found], [f[1] for f in found], _floor(found[-1][1]))
            good = tracer.tol is not None and ext.error_estimate <= tracer.tol * max(1.0, abs(ext.value))
            if good or not tracer.adaptive:
                break
        if tracer.adaptive and 2 * n > tracer.max_modes:
            break
        n *= 2
    if not found:
        return CurveEvent(kind, index, None, direction, None, False, f"{label} between {name} = {a.p:.6g} and "
                          f"{b.p:.6g}: not located{reason}")  # fmt: skip
    ext = richardson([f[0] for f in found], [f[1] for f in found], _floor(found[-1][1]))
    resolved = tracer.tol is not None and ext.error_estimate <= tracer.tol * max(1.0, abs(ext.value))
    message = f"{label} at {name} = {ext.message}{reason}"
    return CurveEvent(kind, index, ext, direction, first_point, resolved, message)


def _floor(p: float) -> float:
    return EVENT_FLOOR * max(1.0, abs(p))
