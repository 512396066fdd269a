"""Time-stepping schemes of the simulator: a registry ``METHODS`` of scheme classes.

* ``"spectral"``: ETDRK4 [Cox & Matthews, J. Comput. Phys. 176, 430 (2002)] on the
  Fourier coefficients, with the full linear symbol ``L_m = sigma - i omega``
  (diffusion plus the linearised nonlocal term [KBH eq. 12]) treated exactly and
  the model's nonlinear remainder integrated; step size by step-doubling error
  control.
* ``"paper"``: the explicit scheme of [KBH Sec. V]: forward Euler in time, central
  differences in space, ``dxi/dx`` from the nearest upwind sign change of
  ``xi + 1 + h(xi) - x`` between grid sites.

A scheme is built for one model and domain, started from coefficients, and
advanced by :meth:`Scheme.advance`; every advance commits its state in one
assignment, so a KeyboardInterrupt never leaves a half-updated state.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, ClassVar

import numpy as np

from .._errors import SaltationError
from .._fourier import from_grid, to_grid, wavenumbers
from .._validation import check_choice
from ..models import LandingPointError, SaltationLaw, SaltationModel
from ._options import PaperOptions, SpectralOptions

__all__ = [
    "METHODS",
    "Scheme",
    "SpectralETDRK4",
    "PaperFTCS",
    "StepSizeError",
    "doubling_error",
    "get_method",
    "etdrk4_coefficients",
    "phi_functions",
    "step_factor",
]

#: |L dt| below which the phi-functions come from a contour integral instead of
#: their closed forms, whose cancellation would lose digits there.
PHI_SERIES_RADIUS = 1.0
#: Radius of that contour (centred at 0, so it stays away from the removable
#: singularity); with |z| < 1 the trapezoid rule converges like (1/2)^points.
PHI_CONTOUR_RADIUS = 2.0
#: The same two radii for the phi-functions of the Hochbruck–Ostermann variant
#: (:func:`phi_functions`), whose closed forms cancel more (up to ``1/z^3``).
PHI_HO_SERIES_RADIUS = 2.0
PHI_HO_CONTOUR_RADIUS = 4.0
#: The paper scheme unwraps the fundamental's phase every this many steps; with
#: dt ~ dx^2 the phase moves far less than pi in between.
PHASE_TRACK_STEPS = 16
#: Excess creep diffusivity (units of D) a nonlinear creep flux may keep in the explicit remainder of
#: the spectral scheme; beyond it the excess moves into the exact linear part (SpectralETDRK4).
#: Measured at J = 6, 64 modes: excess 0.57 (critical-slope creep, S_c = 5) runs unshifted in 46 steps,
#: excess 1.4 (S_c = 2.9) unshifted needs more than 10 minutes, shifted by 0.9 it takes 18 steps.
CREEP_EXPLICIT_DIFFUSIVITY = 0.5
#: Height range (in periods) beyond which the paper scheme declares a blow-up
#: rather than search that far upwind for takeoff points.
MAX_HEIGHT_RANGE = 4.0


class StepSizeError(SaltationError):
    """The step-size controller could not meet the tolerance above the step floor ``dt_min``."""


def _closed_forms(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    ez = np.exp(z)
    z3 = z**3
    q = (np.exp(z / 2) - 1.0) / z
    f1 = (-4.0 - z + ez * (4.0 - 3.0 * z + z**2)) / z3
    f2 = (2.0 + z + ez * (z - 2.0)) / z3
    f3 = (-4.0 - 3.0 * z - z**2 + ez * (4.0 - z)) / z3
    return q, f1, f2, f3


def etdrk4_coefficients(
    L: np.ndarray, dt: float, contour_points: int = 64
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """ETDRK4 coefficients ``E, E2, Q, f1, f2, f3`` for symbols ``L`` and step ``dt``.

    In the notation of Kassam & Trefethen (SIAM J. Sci. Comput. 26, 1214, 2005):
    ``E = e^{L dt}``, ``E2 = e^{L dt/2}``, ``Q = dt (e^{z/2} - 1)/z`` and the three
    weights ``f1, f2, f3`` (times ``dt``), ``z = L dt``. For ``|z| < 1`` the closed
    forms cancel catastrophically; there each is the mean of the closed form
    over a circle of radius 2 around 0 weighted by the Cauchy kernel, exact for
    ``z = 0`` (the mean mode) to round-off.
    """
    z = np.asarray(L, dtype=complex) * dt
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        E = np.exp(z)
        E2 = np.exp(z / 2)
        small = np.abs(z) < PHI_SERIES_RADIUS
        q = np.empty_like(z)
        f1 = np.empty_like(z)
        f2 = np.empty_like(z)
        f3 = np.empty_like(z)
        big = ~small
        if np.any(big):
            q[big], f1[big], f2[big], f3[big] = _closed_forms(z[big])
        if np.any(small):
            _contour_means((q, f1, f2, f3), _closed_forms, z, small, PHI_CONTOUR_RADIUS, contour_points)
    return E, E2, dt * q, dt * f1, dt * f2, dt * f3


def phi_functions(z: np.ndarray, contour_points: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:math:`\\varphi_1, \\varphi_2, \\varphi_3` of ``z``, stable for small ``|z|``.

    :math:`\\varphi_1 = (e^z - 1)/z`, :math:`\\varphi_2 = (e^z - 1 - z)/z^2`,
    :math:`\\varphi_3 = (e^z - 1 - z - z^2/2)/z^3`; closed forms for
    ``|z| >= PHI_HO_SERIES_RADIUS``, a Cauchy integral over the circle of radius
    ``PHI_HO_CONTOUR_RADIUS`` otherwise (trapezoid error
    about ``2^-contour_points``).
    """
    z = np.asarray(z, dtype=complex)

    def closed(t):
        e = np.exp(t)
        return (e - 1.0) / t, (e - 1.0 - t) / t**2, (e - 1.0 - t - t**2 / 2) / t**3

    out = tuple(np.empty_like(z) for _ in range(3))
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        small = np.abs(z) < PHI_HO_SERIES_RADIUS
        big = ~small
        if np.any(big):
            for o, value in zip(out, closed(z[big]), strict=True):
                o[big] = value
        if np.any(small):
            _contour_means(out, closed, z, small, PHI_HO_CONTOUR_RADIUS, contour_points)
    return out[0], out[1], out[2]


def _contour_means(
    outs: tuple[np.ndarray, ...], closed, z: np.ndarray, where: np.ndarray, radius: float, points: int
) -> None:
    """Fill ``outs[i][where]`` with the Cauchy integral of ``closed(t)[i]`` at ``z[where]``.

    Each function is the mean of its closed form over the circle ``|t| = radius``
    weighted by the Cauchy kernel ``t / (t - z)`` (trapezoid rule with ``points``
    nodes), which avoids the cancellation of the closed forms near ``z = 0``.
    """
    theta = 2.0 * np.pi * (np.arange(points) + 0.5) / points
    t = radius * np.exp(1j * theta)
    kernel = t[None, :] / (t[None, :] - z[where][:, None])
    for out, value in zip(outs, closed(t), strict=True):
        out[where] = (value[None, :] * kernel).mean(axis=1)


def doubling_error(full: np.ndarray, two: np.ndarray, speed: float, dt: float, order: int, options) -> float:
    """Local error of a step by step doubling, in units of the tolerance (accept if <= 1).

    ``full`` is one step of ``dt``, ``two`` two steps of ``dt/2`` (modes ``m >= 1``
    along the last axis; the mean is exact). Two half steps of an order-p scheme
    err by about ``|two - full| / (2^p - 1)``. Errors are measured against the
    state (``rtol``) or against the change of the state over the step
    (``change_tol * dt * speed``, ``speed`` the largest rate of change): the
    transient need not be resolved to ``rtol``, because a travelling ripple is a
    fixed point of ETDRK4 in its co-moving frame for every dt, so the steady state
    is exact however it is approached; the second tolerance shrinks with the
    distance from it, which keeps the approach free of step noise.
    """
    scale = options.atol + max(
        options.rtol * float(np.max(np.abs(two[..., 1:]), initial=0.0)), options.change_tol * dt * speed
    )
    return float(np.max(np.abs(two[..., 1:] - full[..., 1:]), initial=0.0)) / (2.0**order - 1.0) / scale


def step_factor(err: float, order: int, options) -> float:
    """Factor on the step after a trial with :func:`doubling_error` ``err`` (``inf``: a stage failed).

    ``safety * err**(-1/(p+1))`` (the error scales as ``dt^(p+1)``), clipped to
    ``[min_factor, max_factor]``; a failed stage shrinks the step by ``min_factor``.
    """
    if err == 0:
        factor = options.max_factor
    elif math.isfinite(err):
        factor = options.safety * err ** (-1.0 / (order + 1.0))
    else:
        factor = options.min_factor
    return min(options.max_factor, max(options.min_factor, factor))


class Scheme(ABC):
    """A time stepper for one model on one periodic domain.

    Attributes
    ----------
    t : float
        Time reached.
    steps : int
        Accepted time steps.
    evaluations : int
        Right-hand-side evaluations.
    """

    name: ClassVar[str] = ""
    #: Order of accuracy in time (the paper's scheme: also its order in space).
    order: ClassVar[int] = 0
    #: Whether the scheme controls its step size (then :meth:`restart` keeps it).
    adaptive_step: ClassVar[bool] = False
    #: Whether the steady state is the fixed point of the spectral semi-discrete
    #: equations (then it is checked against that fixed point; else against the
    #: resolved travelling ripple, which measures the scheme's whole error).
    spectral: ClassVar[bool] = False
    options_class: ClassVar[type] = object

    def __init__(
        self, model: SaltationModel, length: float, n_modes: int, options: Any = None, fundamental: int = 1
    ) -> None:
        self.model = model
        #: Index of the coefficient whose phase is tracked (the fundamental).
        self.fundamental = int(fundamental)
        self.length = float(length)
        self.n_modes = int(n_modes)
        if options is None:
            options = self.options_class()
        if not isinstance(options, self.options_class):
            raise TypeError(
                f"options for method {self.name!r} must be {self.options_class.__name__}, got {type(options).__name__}"
            )
        self.options: Any = options
        self.evaluations = 0
        self._phase: float = 0.0

    # Subclasses keep their whole state in one tuple ``_state = (t, steps, ...)``,
    # replaced in one assignment per step, and the step size in ``_dt``.
    _state: tuple
    _dt: float

    @property
    def t(self) -> float:
        return self._state[0]

    @property
    def steps(self) -> int:
        return self._state[1]

    @abstractmethod
    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        """Set the state to the profile with these coefficients at time ``t0``."""

    def restart(self, coefficients: np.ndarray, t0: float, *, phase: float, dt: float | None = None) -> None:
        """:meth:`start` that continues a run: keeps the unwrapped ``phase`` and the step size ``dt``."""
        self.start(coefficients, t0)
        self._phase = float(phase)
        if dt is not None and self.adaptive_step:
            self._dt = float(dt)

    def track_mode(self, index: int) -> None:
        """Track the phase of coefficient ``index`` from now on (the pattern's fundamental changed)."""
        self.fundamental = int(index)
        self._phase = -float(np.angle(self.coefficients()[self.fundamental]))

    @abstractmethod
    def advance(self, t_limit: float) -> None:
        """Advance by one step (or one batch of steps), not beyond ``t_limit``."""

    @abstractmethod
    def coefficients(self) -> np.ndarray:
        """Current state as ``n_modes`` normalised rfft coefficients (lab frame)."""

    @property
    def dt(self) -> float:
        """Current (or next) step size."""
        return self._dt

    @property
    def phase(self) -> float:
        """Unwrapped phase ``phi = -arg c_n`` of the fundamental, continuous in time."""
        return self._phase

    def _track_phase(self, raw: float, predicted_change: float) -> None:
        # Unwrap against the change the current velocity predicts, so that
        # steps much longer than a period of the phase are still unwrapped right.
        guess = self._phase + predicted_change
        self._phase = guess + math.remainder(raw - guess, 2.0 * math.pi)

    def parameters(self) -> dict[str, Any]:
        """Scheme parameters for result attributes."""
        return {f"{self.name}_{k}": v for k, v in vars(self.options).items()}


class SpectralETDRK4(Scheme):
    """ETDRK4 with step-doubling error control on the Fourier coefficients.

    The state obeys ``dc/dt = L c + N(c)`` with ``L_m = model.linear_symbol(kappa_m)``
    and ``N = model.nonlinear_remainder`` [KBH eqs. 8, 12]. Optionally the
    integration runs in a frame moving at velocity ``s`` (``L_m + i kappa_m s``),
    updated each step to the current phase velocity; results are returned in the
    lab frame. ``N_0 = 0`` and ``L_0 = 0`` exactly, so ``c_0`` never changes.
    """

    name = "spectral"
    order = 4
    adaptive_step = True
    spectral = True
    options_class = SpectralOptions

    def __init__(self, model, length, n_modes, options=None, fundamental=1) -> None:
        super().__init__(model, length, n_modes, options, fundamental)
        self.kappa = wavenumbers(self.n_modes, self.length)
        self.L = np.asarray(model.linear_symbol(self.kappa), dtype=complex)
        self.L[0] = 0.0
        self._dt = self.options.dt_initial
        # A nonlinear creep flux is a diffusion with a coefficient that depends on the bed. Explicit in
        # the remainder, an excess diffusivity above about the linear one (1) makes the stiff top modes
        # unstable at any dt the exact linear part would allow (their ETD weights ~ 1/|L dt| leave a
        # factor -excess). Each step moves the excess beyond CREEP_EXPLICIT_DIFFUSIVITY on the current bed
        # into the exact linear part and subtracts it from the remainder (stabilised ETD): L + N is
        # unchanged, so are the fixed points; below that excess nothing changes.
        self._stiff = isinstance(model, SaltationLaw) and model.nonlinear_creep
        self._shift = np.zeros(self.n_modes)

    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.array(coefficients, dtype=complex)
        # state: (t, steps, frame coefficients d, frame offset X, frame velocity s)
        self._state = (float(t0), 0, c, 0.0, 0.0)
        self.rejections = 0
        self.total_rejections = 0
        self.last_failure = ""
        self._phase = -float(np.angle(c[self.fundamental]))

    def coefficients(self) -> np.ndarray:
        _, _, d, X, _ = self._state
        return d * np.exp(-1j * self.kappa * X)

    def _N_raw(self, d: np.ndarray) -> np.ndarray:
        self.evaluations += 1
        return self.model.nonlinear_remainder(d, self.length, self.options.n_quad)

    def _N(self, d: np.ndarray) -> np.ndarray:
        """The remainder the stages integrate: the model's, minus the stabilising diffusion of this step."""
        out = self._N_raw(d)
        return out - self._shift * d if self._stiff else out

    def _N_state(self, d: np.ndarray) -> np.ndarray:
        """N at the current state: the one the last accepted step already evaluated, if it is this state."""
        cached = getattr(self, "_N_accepted", None)
        if cached is None or cached[0] is not d:
            return self._N(d)
        return cached[1] - self._shift * d if self._stiff else cached[1]

    def _velocity(self, d: np.ndarray, Nd: np.ndarray, v_old: float) -> float:
        # Instantaneous phase velocity of the fundamental, frame independent:
        # v = omega_n / k_n - Im(N_n / d_n) / k_n.
        n = self.fundamental
        if abs(d[n]) == 0.0:
            return v_old
        v = float((-np.imag(self.L[n]) - np.imag(Nd[n] / d[n])) / self.kappa[n])
        return v if np.isfinite(v) else v_old

    def _step(self, u, Nu, Lf, dt):
        if self.options.variant == "hochbruck-ostermann":
            return self._step_ho(u, Nu, Lf, dt)
        E, E2, Q, f1, f2, f3 = etdrk4_coefficients(Lf, dt, self.options.contour_points)
        a = E2 * u + Q * Nu
        Na = self._N(a)
        b = E2 * u + Q * Na
        Nb = self._N(b)
        c = E2 * a + Q * (2.0 * Nb - Nu)
        Nc = self._N(c)
        out = E * u + f1 * Nu + 2.0 * f2 * (Na + Nb) + f3 * Nc
        out[0] = u[0]
        return out

    def _step_ho(self, u, N1, Lf, h):
        # Hochbruck & Ostermann, SIAM J. Numer. Anal. 43, 1069 (2005), eq. (5.19):
        # stiff order 4 (Cox-Matthews has stiff order 2 in the worst case).
        z = Lf * h
        with np.errstate(under="ignore"):
            E, E2 = np.exp(z), np.exp(z / 2)
        P1, P2, P3 = phi_functions(z, self.options.contour_points)
        Q1, Q2, Q3 = phi_functions(z / 2, self.options.contour_points)
        a52 = 0.5 * Q2 - P3 + 0.25 * P2 - 0.5 * Q3
        a54 = 0.25 * Q2 - a52
        a51 = 0.5 * Q1 - 2.0 * a52 - a54
        N2 = self._N(E2 * u + h * 0.5 * Q1 * N1)
        N3 = self._N(E2 * u + h * ((0.5 * Q1 - Q2) * N1 + Q2 * N2))
        N4 = self._N(E * u + h * ((P1 - 2.0 * P2) * N1 + P2 * (N2 + N3)))
        N5 = self._N(E2 * u + h * (a51 * N1 + a52 * (N2 + N3) + a54 * N4))
        out = E * u + h * ((P1 - 3.0 * P2 + 4.0 * P3) * N1 + (4.0 * P3 - P2) * N4 + (4.0 * P2 - 8.0 * P3) * N5)
        out[0] = u[0]
        return out

    def _trial(self, d, Nd, Lf, dt):
        """One step of ``dt`` and its two half steps, or ``None`` if a stage failed.

        A landing point that does not converge or a non-finite stage means the
        stages went too far from the state for this ``dt``: the step is rejected
        and retried smaller, as an implicit integrator does with a failed Newton
        solve. The failure is kept for the message should ``dt`` reach its floor.
        """
        try:
            with np.errstate(under="ignore"):
                full = self._step(d, Nd, Lf, dt)
                half = self._step(d, Nd, Lf, dt / 2)
                two = self._step(half, self._N(half), Lf, dt / 2)
        except (LandingPointError, FloatingPointError) as exc:
            self.last_failure = f"{type(exc).__name__}: {exc}"
            return None
        if not (np.all(np.isfinite(two)) and np.all(np.isfinite(full))):
            self.last_failure = "a stage of the step became non-finite"
            return None
        return full, two

    def advance(self, t_limit: float) -> None:
        opts = self.options
        t, steps, d, X, s = self._state
        if self._stiff:
            stiffness = self.model.creep_stiffness(d, self.length, self.options.n_quad)  # type: ignore[attr-defined]
            self._shift = -max(0.0, stiffness - CREEP_EXPLICIT_DIFFUSIVITY) * self.kappa**2
        Nd = self._N_state(d)
        if not np.all(np.isfinite(Nd)):
            raise _blow_up(t, "spectral")
        v = self._velocity(d, Nd, getattr(self, "_v", 0.0))
        self._v = v
        s = v if opts.co_moving else 0.0
        Lf = self.L + 1j * self.kappa * s + self._shift
        speed = float(np.max(np.abs(Lf[1:] * d[1:] + Nd[1:]), initial=0.0))
        p = self.order
        while True:
            dt = min(self._dt, opts.dt_max, t_limit - t)
            if dt <= 0:
                return
            trial = self._trial(d, Nd, Lf, dt)
            err = math.inf if trial is None else doubling_error(trial[0], trial[1], speed, dt, p, opts)
            N_new = None
            if err <= 1.0:
                # The new state must be one the law can evaluate (a landing map that solves, a slope below
                # a creep law's critical slope): else the step is rejected like a failed stage. The next
                # step needs N there anyway, so this costs no extra evaluation.
                assert trial is not None
                try:
                    with np.errstate(under="ignore"):
                        N_new = self._N_raw(trial[1])
                except (LandingPointError, FloatingPointError) as exc:
                    self.last_failure = f"{type(exc).__name__}: {exc}"
                    trial, err = None, math.inf
            factor = step_factor(err, p, opts)
            if err <= 1.0:
                assert trial is not None
                two = trial[1]
                self._dt = max(dt * factor, self._dt) if dt < self._dt else dt * factor
                X_new = X + s * dt
                n = self.fundamental
                raw = -float(np.angle(two[n])) + self.kappa[n] * X_new
                self._track_phase(raw, self.kappa[n] * v * dt)
                self._state = (t + dt, steps + 1, two, X_new, s)
                self._N_accepted = (two, N_new)
                self.rejections = 0
                return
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
                    f"spectral scheme: the step size fell below dt_min = {opts.dt_min:g} at t = {t:.6g} after "
                    f"{self.rejections} rejected steps ({cause}); the state is too rough for the modes: "
                    "use more modes (--modes), a looser --rtol, or a lower --amplitude"
                )


class PaperFTCS(Scheme):
    """The explicit scheme of [KBH Sec. V], vectorised over the sites.

    ``h_i^{n+1} = h_i^n + dt [(h_{i+1} - 2h_i + h_{i-1})/dx^2 + J (dxi/dx|_i - 1)]``
    with ``dt = dt_factor * dx^2``. For each site ``x_i`` the takeoff point is the
    nearest upwind root of ``f(xi) = xi + 1 + h(xi) - x_i`` (symmetric relation:
    ``xi + 1 + h(xi) - h(x_i) - x_i``), located between the two sites upwind of
    ``x_i`` and nearest to it where ``f`` changes sign; ``dxi/dx`` uses ``h`` at
    these two sites: ``1/(1 + (h_{j+1} - h_j)/dx)``, times ``1 + h'(x_i)`` (central
    difference) for the symmetric relation, from differentiating
    ``x + h(x) = xi + 1 + h(xi)``. Only the nearest root counts, as in the paper,
    so a folded map loses the other takeoff points.

    The relation comes from the model, not from its name:
    :meth:`~saltation.models.SaltationModel.paper_takeoff_rule` gives the
    landing offsets of the sites (the two paper relations give their printed
    rule; any other law, its own landing points), so every registered law runs
    with the dynamics of that law.
    """

    name = "paper"
    order = 1
    options_class = PaperOptions

    def __init__(self, model, length, n_modes, options=None, fundamental=1) -> None:
        super().__init__(model, length, n_modes, options, fundamental)
        n = self.options.n_sites
        if self.n_modes > n // 2:
            raise ValueError(f"n_modes must be <= n_sites // 2 = {n // 2} for method 'paper', got {self.n_modes}")
        self.dx = self.length / n
        self._dt = self.options.dt_factor * self.dx**2
        self._sites = np.arange(n)
        self._window_key: tuple[int, int] | None = None

    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.asarray(coefficients, dtype=complex)
        h = to_grid(c, self.options.n_sites)
        self._state = (float(t0), 0, h)
        self._phase = -float(np.angle(c[self.fundamental]))
        self._set_kernel()

    def _set_kernel(self) -> None:
        n = self.options.n_sites
        self._fundamental_kernel = np.exp(-2j * np.pi * self.fundamental * np.arange(n) / n) / n

    def track_mode(self, index: int) -> None:
        super().track_mode(index)
        self._set_kernel()

    def coefficients(self) -> np.ndarray:
        return from_grid(self._state[2], self.n_modes)

    def grid(self) -> np.ndarray:
        """Current heights on the sites."""
        return self._state[2].copy()

    def dxi_dx(self, h: np.ndarray) -> np.ndarray:
        """``dxi/dx`` at every site by the nearest-upwind-sign-change rule of the model's
        :meth:`~saltation.models.SaltationModel.paper_takeoff_rule`."""
        n, dx = h.size, self.dx
        if not np.all(np.isfinite(h)):
            raise _blow_up(self.t, "paper")
        excess, shift = self.model.paper_takeoff_rule(h, dx, self.length)
        excess = np.asarray(excess, dtype=float)
        base = np.broadcast_to(np.asarray(shift, dtype=float), h.shape)
        emin, emax = float(excess.min()), float(excess.max())
        bmin, bmax = float(base.min()), float(base.max())
        if (
            not (math.isfinite(emin) and math.isfinite(emax))
            or emax - emin + bmax - bmin > MAX_HEIGHT_RANGE * self.length
        ):
            # the search window would span many periods: the state has blown up.
            raise _blow_up(self.t, "paper")
        # G(p) = e_{i-p} - p dx - b_i is > 0 for p dx < emin - bmax and < 0 for
        # p dx > emax - bmin: the first sign change lies between.
        p_lo = max(int(np.floor((emin - bmax) / dx)) - 1, 0)
        width = int(np.ceil((emax - emin + bmax - bmin) / dx)) + 4
        if self._window_key != (p_lo, width):
            p = p_lo + np.arange(width)
            self._index = (self._sites[:, None] - p[None, :]) % n
            self._offset = p * dx
            self._window_key = (p_lo, width)
        f = (excess[self._index] - base[:, None]) - self._offset[None, :]
        positive = f > 0
        change = positive[:, :-1] != positive[:, 1:]
        first = np.argmax(change, axis=1)
        if not np.all(change[self._sites, first]):
            raise SaltationError(
                f"paper scheme: no upwind takeoff point at t = {self.t:.6g}; the profile is too "
                "steep for the grid: use more --sites or a lower --amplitude"
            )
        gap = f[self._sites, first] - f[self._sites, first + 1]
        dxi = dx / gap
        if bmax > bmin:
            dxi = dxi * (1.0 + (np.roll(base, -1) - np.roll(base, 1)) / (2.0 * dx))
        return dxi

    def advance(self, t_limit: float) -> None:
        t, steps, h = self._state
        dt, dx2, J = self._dt, self.dx**2, self.model.J
        n_steps = min(self.options.batch_steps, int(np.floor((t_limit - t) / dt + 0.5)))
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            for _ in range(max(n_steps, 0)):
                lap = (np.roll(h, -1) - 2.0 * h + np.roll(h, 1)) / dx2
                h = h + dt * (lap + J * (self.dxi_dx(h) - 1.0))
                steps += 1
                t = t + dt
                self._state = (t, steps, h)
                if steps % PHASE_TRACK_STEPS == 0:
                    if not np.isfinite(h[0]):
                        break
                    self._track_phase(-float(np.angle(h @ self._fundamental_kernel)), 0.0)
        self.evaluations += max(n_steps, 0)
        if n_steps <= 0:
            # fewer than half a step left: jump to the limit so the caller's loop ends.
            self._state = (t_limit, steps, h)
        if not np.all(np.isfinite(h)):
            raise _blow_up(t, "paper")
        self._track_phase(-float(np.angle(h @ self._fundamental_kernel)), 0.0)


def _blow_up(t: float, method: str) -> SaltationError:
    remedy = "a smaller --dt-factor or more --sites" if method == "paper" else "a smaller --rtol or --dt-max"
    return SaltationError(
        f"{method} scheme: the state became non-finite at t = {t:.6g}; use {remedy}, or a lower --amplitude"
    )


#: Registry of time-stepping schemes by name.
METHODS: dict[str, type[Scheme]] = {SpectralETDRK4.name: SpectralETDRK4, PaperFTCS.name: PaperFTCS}


def get_method(method: str | type[Scheme]) -> type[Scheme]:
    """A scheme class from its registry name or the class itself."""
    if isinstance(method, type) and issubclass(method, Scheme):
        return method
    return METHODS[check_choice("method", method, tuple(METHODS))]
