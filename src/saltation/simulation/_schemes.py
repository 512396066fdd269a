"""Time-stepping schemes of the simulator: a registry ``METHODS`` of scheme classes.

* ``"spectral"``: an exponential integrator (:mod:`saltation.integrate`, ETDRK4 of
  Hochbruck & Ostermann by default) on the Fourier coefficients, with the full
  linear symbol ``L_m = sigma - i omega`` (diffusion plus the linearised nonlocal
  term [KBH eq. 12]) treated exactly and the model's nonlinear remainder
  integrated; step size by step-doubling error control.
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
from ..integrate import (
    ETDIntegrator,
    SemilinearProblem,
    SpectralOptions,
    StepSizeError,
    etdrk4_coefficients,
    phi_functions,
)
from ..integrate._control import doubling_error, step_factor
from ..models import SaltationModel
from ._options import PaperOptions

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

#: The paper scheme unwraps the fundamental's phase every this many steps; with
#: dt ~ dx^2 the phase moves far less than pi in between.
PHASE_TRACK_STEPS = 16
#: A remainder within this fraction of a step counts as a whole step of the paper scheme
#: (the round-off of t accumulated over many steps must not leave a shortened step of ~1e-16).
LANDING_SLACK = 1e-9
#: Height range (in periods) beyond which the paper scheme declares a blow-up
#: rather than search that far upwind for takeoff points.
MAX_HEIGHT_RANGE = 4.0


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
    order: int = 0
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
    def advance(self, t_limit: float, *, output_time: float = math.inf) -> None:
        """Advance by one step (or one batch of steps), not beyond ``t_limit``.

        ``output_time``: a time at which the caller wants the state; a batch of
        steps returns after the step that reaches it, so that :meth:`land` can
        give the state there. It never changes the steps themselves.
        """

    def land(self, t: float) -> np.ndarray:
        """The state (coefficients) at time ``t`` inside the last step, for output only.

        The run goes on from its own state; this scheme gives only the state at
        the end of its step, so other times are an error.
        """
        if abs(t - self.t) <= 1e-12 * max(1.0, abs(self.t)):
            return self.coefficients()
        raise ValueError(f"the {self.name} scheme gives its state only at t = {self.t:.6g}, not at {t:.6g}")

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
    """The exponential integrator of :mod:`saltation.integrate` on the Fourier coefficients.

    The state obeys ``dc/dt = L c + N(c)`` with ``L_m = model.linear_symbol(kappa_m)``
    and ``N = model.nonlinear_remainder`` [KBH eqs. 8, 12]; the scheme
    (``options.variant``, default Hochbruck–Ostermann ETDRK4), the co-moving frame,
    the stiff-creep shift of a nonlinear creep flux and the step-size control
    are those of :class:`saltation.integrate.ETDIntegrator`. Results are returned
    in the lab frame. ``N_0 = 0`` and ``L_0 = 0`` exactly, so ``c_0`` never
    changes. This class adds the unwrapped phase of the fundamental.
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
        n_quad = self.options.n_quad
        stiff = model.nonlinear_creep
        eps = self.options.nufft_eps
        problem = SemilinearProblem(
            self.L,
            (lambda d: model.nonlinear_remainder(d, self.length, n_quad, nufft_eps=eps))
            if eps
            else (lambda d: model.nonlinear_remainder(d, self.length, n_quad)),
            kappa=self.kappa,
            stiffness=(lambda d: model.creep_stiffness(d, self.length, n_quad)) if stiff else None,  # type: ignore[attr-defined]
        )
        self.core = ETDIntegrator(problem, self.options, fundamental=self.fundamental, name="spectral scheme")
        #: The declared order of the variant in use.
        self.order = self.core.stepper.order

    # The state, step size and counters are the integrator's.
    @property
    def t(self) -> float:
        return self.core.t

    @property
    def steps(self) -> int:
        return self.core.steps

    @property
    def dt(self) -> float:
        return self.core.dt

    @property
    def evaluations(self) -> int:  # type: ignore[override]
        return self.core.evaluations if hasattr(self, "core") else 0

    @evaluations.setter
    def evaluations(self, value: int) -> None:
        if hasattr(self, "core"):
            self.core.evaluations = int(value)

    @property
    def rejections(self) -> int:
        return self.core.rejections

    @property
    def total_rejections(self) -> int:
        return self.core.total_rejections

    @property
    def last_failure(self) -> str:
        return self.core.last_failure

    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.array(coefficients, dtype=complex)
        self.core.start(c, t0)
        self._phase = -float(np.angle(c[self.fundamental]))

    def restart(self, coefficients: np.ndarray, t0: float, *, phase: float, dt: float | None = None) -> None:
        super().restart(coefficients, t0, phase=phase)
        if dt is not None:
            self.core.dt = dt

    def track_mode(self, index: int) -> None:
        super().track_mode(index)
        self.core.fundamental = self.fundamental

    def coefficients(self) -> np.ndarray:
        _, _, d, X, _ = self.core.state
        return d * np.exp(-1j * self.kappa * X)

    def land(self, t: float) -> np.ndarray:
        """The state at ``t`` inside the last step: a separate step of the scheme from its start (output only)."""
        return self.core.land(t)

    def advance(self, t_limit: float, *, output_time: float = math.inf) -> None:
        # One step per call: the output time needs no stop.
        dt = self.core.advance(t_limit)
        if dt > 0:
            _, _, d, X, _ = self.core.state
            n = self.fundamental
            raw = -float(np.angle(d[n])) + self.kappa[n] * X
            self._track_phase(raw, self.kappa[n] * self.core.velocity * dt)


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
        self._last: tuple[float, float, np.ndarray] | None = None

    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.asarray(coefficients, dtype=complex)
        h = to_grid(c, self.options.n_sites)
        self._state = (float(t0), 0, h)
        self._last = None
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
                "steep for the grid: use more `n_sites` or a lower `amplitude`"
            )
        gap = f[self._sites, first] - f[self._sites, first + 1]
        dxi = dx / gap
        if bmax > bmin:
            dxi = dxi * (1.0 + (np.roll(base, -1) - np.roll(base, 1)) / (2.0 * dx))
        return dxi

    def land(self, t: float) -> np.ndarray:
        """The state at ``t`` inside the last step: an Euler step of ``t - t_prev`` from its start (output only)."""
        last = self._last
        if last is None or t >= last[1] or abs(t - self.t) <= 1e-12 * max(1.0, abs(self.t)):
            return self.coefficients()
        t0, _, h0 = last
        if t < t0:
            raise ValueError(f"t = {t:.6g} is not inside the last step (from t = {t0:.6g} to {last[1]:.6g})")
        J = self.model.J
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            lap = (np.roll(h0, -1) - 2.0 * h0 + np.roll(h0, 1)) / self.dx**2
            h = h0 + (t - t0) * (lap + J * (self.dxi_dx(h0) - 1.0))
        self.evaluations += 1
        return from_grid(h, self.n_modes)

    def advance(self, t_limit: float, *, output_time: float = math.inf) -> None:
        t, steps, h = self._state
        dt, dx2, J = self._dt, self.dx**2, self.model.J
        # The full steps that fit (a last shortened one lands on the limit, below): never past it.
        n_steps = min(self.options.batch_steps, int(np.floor((t_limit - t) / dt + LANDING_SLACK)))
        taken = 0
        with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
            for _ in range(max(n_steps, 0)):
                lap = (np.roll(h, -1) - 2.0 * h + np.roll(h, 1)) / dx2
                # (start time, end time, start state) of the step, for land()
                self._last = (t, t + dt, h)
                h = h + dt * (lap + J * (self.dxi_dx(h) - 1.0))
                steps += 1
                taken += 1
                t = t + dt
                self._state = (t, steps, h)
                if steps % PHASE_TRACK_STEPS == 0:
                    if not np.isfinite(h[0]):
                        break
                    self._track_phase(-float(np.angle(h @ self._fundamental_kernel)), 0.0)
                if t >= output_time:
                    break  # the output lies in this step: the caller lands on it
        if n_steps <= 0 and t_limit > t:
            # Less than a step left: one shortened step (stable, dt' < dt) lands on the limit.
            # Jumping there without one stood the state still and faked a zero drift in that window.
            with np.errstate(over="ignore", invalid="ignore", divide="ignore", under="ignore"):
                lap = (np.roll(h, -1) - 2.0 * h + np.roll(h, 1)) / dx2
                self._last = (t, t_limit, h)
                h = h + (t_limit - t) * (lap + J * (self.dxi_dx(h) - 1.0))
            steps += 1
            taken += 1
            self._state = (t_limit, steps, h)
        self.evaluations += taken
        if not np.all(np.isfinite(h)):
            raise _blow_up(t, "paper")
        self._track_phase(-float(np.angle(h @ self._fundamental_kernel)), 0.0)


def _blow_up(t: float, method: str) -> SaltationError:
    remedy = "a smaller `dt_factor` or more `n_sites`" if method == "paper" else "a smaller `rtol` or `dt_max`"
    return SaltationError(
        f"{method} scheme: the state became non-finite at t = {t:.6g}; use {remedy}, or a lower `amplitude`"
    )


#: Registry of time-stepping schemes by name.
METHODS: dict[str, type[Scheme]] = {SpectralETDRK4.name: SpectralETDRK4, PaperFTCS.name: PaperFTCS}


def get_method(method: str | type[Scheme]) -> type[Scheme]:
    """A scheme class from its registry name or the class itself."""
    if isinstance(method, type) and issubclass(method, Scheme):
        return method
    return METHODS[check_choice("method", method, tuple(METHODS))]
