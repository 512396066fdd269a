"""The adaptive exponential integrator: frame, stiff-creep shift, step doubling, rejected steps.

:class:`ETDIntegrator` advances :math:`\\partial_t c = L c + N(c)` for one
:class:`SemilinearProblem` with a registered scheme (:data:`METHODS`) and one
step-size controller (:func:`doubling_error`, :func:`step_factor`) that takes
the scheme's declared order. The state is a flat array of coefficients with the
conserved mean first (a 1D spectrum, a 2D spectrum flattened row by row), or a
batch of such arrays along a leading axis (independent beds advanced with one
step size, each measured against its own tolerance and moving in its own frame).
Besides the stages, the integrator does three things for every caller:

* **co-moving frame**: the equation is translation invariant along ``kappa``,
  so it runs with the symbol ``L + i kappa s``, ``s`` the current drift
  velocity of each bed; a travelling ripple is then a fixed point for every step;
* **stiff-creep shift**: a nonlinear creep flux is a diffusion with a
  bed-dependent coefficient. Explicit in the remainder, an excess diffusivity
  above about the linear one makes the stiff top modes unstable at any step the
  exact linear part would allow (their weights ~ ``1/|L dt|`` leave a factor
  ``-excess``). Each step moves the excess beyond
  :data:`CREEP_EXPLICIT_DIFFUSIVITY` on the current bed into the exact linear
  part, ``L - excess kappa^2``, and subtracts it from the remainder (stabilised
  ETD): ``L + N`` is unchanged, and so are the fixed points;
* **landing on output times**: :meth:`ETDIntegrator.land` gives the state at a
  time inside the last accepted step by a separate step of the same scheme
  from that step's start (same frame, same shift), for output only: the run
  goes on from its own accepted state, so output times never change its steps;
* **rejected steps**: a step whose doubling error exceeds the tolerance, in
  which a stage fails (a landing point that does not converge, a non-finite
  value) or that ends on a bed the law cannot evaluate is rejected and retried
  smaller, as an implicit integrator does with a failed Newton solve; below the
  step floor ``dt_min`` the run fails with a :class:`StepSizeError` that says
  when, why and what to change. The remainder at the accepted state is kept for
  the next step, so that check costs no evaluation.

Every advance commits its state in one assignment, so a KeyboardInterrupt never
leaves a half-updated state.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._threads import one_blas_thread
from ..models import LandingPointError
from ._control import StepSizeError, doubling_error, step_factor
from ._options import SpectralOptions
from ._steppers import get_stepper

__all__ = ["CREEP_EXPLICIT_DIFFUSIVITY", "STAGE_FAILURES", "ETDIntegrator", "SemilinearProblem"]

#: Excess creep diffusivity (units of D) a nonlinear creep flux may keep in the explicit remainder;
#: beyond it the excess moves into the exact linear part (see the module docstring).
#: Measured at J = 6, 64 modes: excess 0.57 (critical-slope creep, S_c = 5) runs unshifted in 46 steps,
#: excess 1.4 (S_c = 2.9) unshifted needs more than 10 minutes, shifted by 0.9 it takes 18 steps.
CREEP_EXPLICIT_DIFFUSIVITY = 0.5
#: Exceptions of a remainder evaluation that mean "the stages went too far for this step".
STAGE_FAILURES: tuple[type[BaseException], ...] = (LandingPointError, FloatingPointError)


@dataclass(frozen=True)
class SemilinearProblem:
    """The equation :math:`\\partial_t c = L c + N(c)` on flat coefficient arrays.

    Parameters
    ----------
    linear : complex array, shape (n,)
        The linear symbol ``L``, treated exactly; ``linear[0]`` belongs to the
        conserved mean and must be 0.
    remainder : callable
        ``N(c)`` for ``c`` of shape ``(n,)`` or ``(batch, n)``, same shape out;
        it may raise one of :data:`STAGE_FAILURES` where it cannot be evaluated.
    kappa : real array, shape (n,), optional
        Wave number of each coefficient along the direction of drift (the wind):
        the co-moving frame and the stiff-creep shift act along it. Default 0
        (no frame, no shift).
    stiffness : callable, optional
        Largest excess diffusivity (units of D) of a nonlinear creep flux along
        ``kappa`` on bed ``c``: a float, or one per bed of a batch. None: no flux.
    """

    linear: np.ndarray
    remainder: Callable[[np.ndarray], np.ndarray]
    kappa: np.ndarray | None = None
    stiffness: Callable[[np.ndarray], Any] | None = None


class ETDIntegrator:
    """Adaptive exponential time stepping of one :class:`SemilinearProblem`.

    Parameters
    ----------
    problem : SemilinearProblem
    options : SpectralOptions, optional
        Tolerances, step limits and the scheme (``variant``); default ``SpectralOptions()``.
    fundamental : int, optional
        Index of the coefficient whose phase velocity sets the co-moving frame;
        default: the least-squares drift of all modes,
        :math:`v = -\\sum \\kappa\\,\\mathrm{Im}(\\bar c\\,\\dot c) / \\sum \\kappa^2|c|^2`.
    name : str
        What the messages call the integrator ("spectral scheme", ...).

    Attributes
    ----------
    evaluations : int
        Remainder evaluations.
    rejections, total_rejections : int
        Rejected trials since the last accepted step, and in all.
    last_failure : str
        Why the last failed trial failed.
    """

    def __init__(
        self,
        problem: SemilinearProblem,
        options: SpectralOptions | None = None,
        *,
        fundamental: int | None = None,
        name: str = "exponential integrator",
    ) -> None:
        self.options = SpectralOptions() if options is None else options
        if not isinstance(self.options, SpectralOptions):
            raise TypeError(f"options must be SpectralOptions, got {type(self.options).__name__}")
        self.problem = problem
        self.stepper = get_stepper(self.options.variant)
        self.L = np.asarray(problem.linear, dtype=complex)
        if self.L.ndim != 1 or self.L.size < 1:
            raise ValueError(f"linear must be a flat array of symbols, got shape {self.L.shape}")
        self.kappa = np.zeros(self.L.shape) if problem.kappa is None else np.asarray(problem.kappa, dtype=float)
        self.fundamental = None if fundamental is None else int(fundamental)
        self.name = name
        self._stiff = problem.stiffness is not None
        self._shift: Any = 0.0
        self._dt = self.options.dt_initial
        self._v: Any = 0.0
        self._accepted: tuple[np.ndarray, np.ndarray] | None = None
        #: The last accepted step's start, for :meth:`land`: (t, d, X, s, N(d), symbol, shift).
        self._last: tuple[Any, ...] | None = None
        self.evaluations = 0
        self.rejections = 0
        self.total_rejections = 0
        self.last_failure = ""
        self.start(np.zeros(self.L.shape, dtype=complex))

    # ------------------------------------------------------------------ state
    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        """Set the state (lab frame, shape ``(n,)`` or ``(batch, n)``) at time ``t0``."""
        c = np.array(coefficients, dtype=complex)
        if c.ndim not in (1, 2) or c.shape[-1] != self.L.size:
            raise ValueError(f"coefficients must have shape ({self.L.size},) or (batch, {self.L.size}), got {c.shape}")
        zero = np.zeros(c.shape[:-1])
        # (time, accepted steps, frame coefficients d, frame offset X, frame velocity s)
        self._state: tuple[float, int, np.ndarray, Any, Any] = (float(t0), 0, c, zero, zero)
        self._v = zero
        self._accepted = None
        self._last = None
        self.rejections = 0
        self.total_rejections = 0
        self.last_failure = ""

    @property
    def t(self) -> float:
        return self._state[0]

    @property
    def steps(self) -> int:
        return self._state[1]

    @property
    def state(self) -> tuple[float, int, np.ndarray, Any, Any]:
        """``(t, steps, d, X, s)``: frame coefficients ``d``, frame offset ``X`` and velocity ``s``."""
        return self._state

    @property
    def dt(self) -> float:
        """The next step size (the controller's proposal)."""
        return self._dt

    @dt.setter
    def dt(self, value: float) -> None:
        self._dt = float(value)

    @property
    def velocity(self) -> Any:
        """Drift velocity of each bed at the start of the last step (a float for one bed)."""
        v = np.asarray(self._v)
        return float(v) if v.ndim == 0 else v

    def coefficients(self) -> np.ndarray:
        """The state in the lab frame."""
        _, _, d, X, _ = self._state
        with np.errstate(under="ignore"):
            return d * np.exp(-1j * self.kappa * np.asarray(X)[..., None])

    # -------------------------------------------------------------- remainder
    def remainder(self, d: np.ndarray) -> np.ndarray:
        """The problem's remainder ``N(d)`` (counted in :attr:`evaluations`)."""
        self.evaluations += 1
        return self.problem.remainder(d)

    def _N(self, d: np.ndarray) -> np.ndarray:
        """The remainder the stages integrate: the problem's, minus the stabilising diffusion of this step."""
        out = self.remainder(d)
        return out - self._shift * d if self._stiff else out

    def _N_state(self, d: np.ndarray) -> np.ndarray:
        """N at the current state: the one the last accepted step already evaluated, if it is this state."""
        cached = self._accepted
        if cached is None or cached[0] is not d:
            return self._N(d)
        return cached[1] - self._shift * d if self._stiff else cached[1]

    def drift_velocity(self, d: np.ndarray, Nd: np.ndarray, v_old: Any = 0.0) -> Any:
        """Phase velocity of each bed from the instantaneous rotation of its modes, frame independent.

        With a fundamental ``n``: ``v = omega_n / k_n - Im(N_n / d_n) / k_n``; else the
        least-squares drift of all modes. Where it is undefined (a vanished mode, a flat
        bed) the old velocity ``v_old`` is kept.
        """
        n = self.fundamental
        with np.errstate(under="ignore", invalid="ignore", divide="ignore", over="ignore"):
            if n is not None:
                dn = d[..., n]
                v = (-np.imag(self.L[n]) - np.imag(Nd[..., n] / dn)) / self.kappa[n]
                bad = (dn == 0.0) | ~np.isfinite(v)
            else:
                rate = self.L * d + Nd  # lab-frame time derivative
                num = -np.sum(self.kappa * np.imag(np.conj(d) * rate), axis=-1)
                den = np.sum(self.kappa**2 * np.abs(d) ** 2, axis=-1)
                v = num / den
                bad = (den == 0.0) | ~np.isfinite(v)
        return np.where(bad, v_old, v)

    @one_blas_thread  # the stages' small dense products: one BLAS thread (saltation._threads)
    def land(self, t: float) -> np.ndarray:
        """The state (lab frame) at time ``t`` inside the last accepted step, for output only.

        One step of the scheme from the start of the last accepted step to ``t``,
        with that step's frame and stabilising shift; the run's own state is left
        as it is, so the steps of a run do not depend on the times it is looked at.
        ``t`` at the end of the step gives the state itself. A stage that fails
        (it did not in the accepted, longer step) splits the landing in two, up to
        16 pieces.
        """
        t_now = self.t
        if t >= t_now or abs(t - t_now) <= 1e-12 * max(1.0, abs(t_now)):
            return self.coefficients()
        last = self._last
        if last is None or not last[0] <= t:
            start = "no step" if last is None else f"the last step from t = {last[0]:.6g}"
            raise ValueError(f"t = {t:.6g} is not inside the last accepted step ({start}, to t = {t_now:.6g})")
        t0, d, X, s, Nd, Lf, shift = last
        stepper, points, h = self.stepper, self.options.contour_points, t - t0
        saved = self._shift
        self._shift = shift
        try:
            for pieces in (1, 2, 4, 8, 16):
                try:
                    u, Nu = d, Nd
                    with np.errstate(under="ignore"):
                        weights = stepper.coefficients(Lf, h / pieces, points)
                        for i in range(pieces):
                            u = stepper.apply(weights, u, Nu, self._N, h / pieces)
                            u[..., 0] = d[..., 0]
                            if i + 1 < pieces:
                                Nu = self._N(u)
                except STAGE_FAILURES as exc:
                    self.last_failure = f"{type(exc).__name__}: {exc}"
                    continue
                if np.all(np.isfinite(u)):
                    break
                self.last_failure = "a stage of the landing step became non-finite"
            else:
                raise SaltationError(
                    f"{self.name}: the state at the output time t = {t:.6g} could not be evaluated "
                    f"({self.last_failure}); use a smaller `dt_max`"
                )
        finally:
            self._shift = saved
        with np.errstate(under="ignore"):
            return u * np.exp(-1j * self.kappa * np.asarray(X + s * h)[..., None])

    # ------------------------------------------------------------------- steps
    def _trial(self, d: np.ndarray, Nd: np.ndarray, Lf: np.ndarray, dt: float):
        """One step of ``dt`` and its two half steps, or ``None`` if a stage failed."""
        stepper, points = self.stepper, self.options.contour_points
        try:
            with np.errstate(under="ignore"):
                full = stepper.apply(stepper.coefficients(Lf, dt, points), d, Nd, self._N, dt)
                full[..., 0] = d[..., 0]
                half_weights = stepper.coefficients(Lf, dt / 2, points)
                half = stepper.apply(half_weights, d, Nd, self._N, dt / 2)
                half[..., 0] = d[..., 0]
                two = stepper.apply(half_weights, half, self._N(half), self._N, dt / 2)
                two[..., 0] = d[..., 0]
        except STAGE_FAILURES as exc:
            self.last_failure = f"{type(exc).__name__}: {exc}"
            return None
        if not (np.all(np.isfinite(two)) and np.all(np.isfinite(full))):
            self.last_failure = "a stage of the step became non-finite"
            return None
        return full, two

    def _end_state_remainder(self, two: np.ndarray) -> np.ndarray | None:
        """N at the step's end, or None if the law cannot be evaluated there (the step is then rejected).

        The new state must be one the law can evaluate (a landing map that solves, a slope below a
        creep law's critical slope). The next step needs N there anyway, so this costs no extra
        evaluation.
        """
        try:
            with np.errstate(under="ignore"):
                out = self.remainder(two)
        except STAGE_FAILURES as exc:
            self.last_failure = f"{type(exc).__name__}: {exc}"
            return None
        if not np.all(np.isfinite(out)):
            self.last_failure = "the remainder is non-finite on the bed the step ends on"
            return None
        return out

    @one_blas_thread
    def advance(self, t_limit: float) -> float:
        """One accepted step, not beyond ``t_limit``; the step size taken (0 at ``t_limit``).

        Rejected trials are retried smaller; :class:`StepSizeError` below ``dt_min``.
        """
        opts = self.options
        t, steps, d, X, s = self._state
        if self._stiff:
            assert self.problem.stiffness is not None
            stiffness = np.asarray(self.problem.stiffness(d), dtype=float)
            self._shift = -np.maximum(0.0, stiffness - CREEP_EXPLICIT_DIFFUSIVITY)[..., None] * self.kappa**2
        Nd = self._N_state(d)
        if not np.all(np.isfinite(Nd)):
            raise SaltationError(
                f"{self.name}: the state became non-finite at t = {t:.6g}; use a smaller `rtol` or `dt_max`, "
                "or a lower `amplitude`"
            )
        v = self.drift_velocity(d, Nd, self._v)
        self._v = v
        s = v if opts.co_moving else np.zeros_like(v)
        Lf = self.L + 1j * self.kappa * s[..., None]
        if self._stiff:
            Lf = Lf + self._shift
        speed = np.max(np.abs(Lf[..., 1:] * d[..., 1:] + Nd[..., 1:]), axis=-1, initial=0.0)
        order = self.stepper.order
        while True:
            dt = min(self._dt, opts.dt_max, t_limit - t)
            if dt <= 0:
                return 0.0
            trial = self._trial(d, Nd, Lf, dt)
            err = math.inf if trial is None else doubling_error(trial[0], trial[1], speed, dt, order, opts)
            N_new = None
            if trial is not None and err <= 1.0:
                N_new = self._end_state_remainder(trial[1])
                if N_new is None:
                    trial, err = None, math.inf
            factor = step_factor(err, order, opts)
            if trial is not None and N_new is not None and err <= 1.0:
                two = trial[1]
                self._dt = max(dt * factor, self._dt) if dt < self._dt else dt * factor
                self._last = (t, d, X, s, Nd, Lf, self._shift)
                self._state = (t + dt, steps + 1, two, X + s * dt, s)
                self._accepted = (two, N_new)
                self.rejections = 0
                return dt
            self._dt = dt * factor
            self.rejections += 1
            self.total_rejections += 1
            if self._dt < opts.dt_min:
                cause = (
                    self.last_failure
                    if trial is None
                    else f"the local error stayed {err:.3g} times the tolerance (rtol = {opts.rtol:g})"
                )
                raise StepSizeError(
                    f"{self.name}: the step size fell below dt_min = {opts.dt_min:g} at t = {t:.6g} after "
                    f"{self.rejections} rejected steps ({cause}); the state is too rough for the modes: "
                    "use more modes (`n_modes`), a looser `rtol`, or a lower `amplitude`"
                )
