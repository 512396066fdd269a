"""Exponential time stepping of the 2D state: ETDRK4 with step-doubling error control.

The same integrator as the 1D simulator (:class:`saltation.simulation.SpectralETDRK4`,
Hochbruck–Ostermann variant by default, the same :class:`~saltation.simulation.SpectralOptions`
and controller), applied to the flattened 2D coefficients ``c[q, m]`` with the
full linear symbol :math:`L_{qm} = \\sigma(\\kappa_m, \\ell_q) - i\\omega(\\kappa_m, \\ell_q)`
[KBH eq. 20] treated exactly. It is written out here rather than subclassed
because the 1D class's stages and frame handling are private to it; the
phi-functions are the 1D ones (:func:`saltation.simulation.phi_functions`), and
for a y-independent bed the numbers are the 1D ones operation by operation
(tests/test_planform.py checks the reduction to round-off).

A step whose landing points fail (:class:`~saltation.models.LandingPointError`)
or whose stages become non-finite is rejected and retried with
``dt * min_factor``; the run fails only below ``dt_min``.
"""

from __future__ import annotations

import math

import numpy as np

from .._errors import SaltationError
from ..models import LandingPointError, SaltationModel
from ..simulation import SpectralOptions, doubling_error, phi_functions, step_factor
from ._gain import PlanformGain
from ._layout import nyquist_row, x_wavenumbers, y_wavenumbers

__all__ = ["PlanformETDRK4", "PlanformStepError"]

#: Step floor when the options carry none (older SpectralOptions).
DEFAULT_DT_MIN = 1e-12
#: Integrator options when none are given: the 1D defaults, co-moving frame included.
#: The frame matters: ``change_tol`` bounds the error against the change of the state
#: per step, and in the lab frame that change is the ripple's drift, so a lab-frame
#: run at the same tolerance is far less accurate (64 x 64 from noise, t = 100: the
#: amplitude differed by 40 % between the frames; the co-moving one agrees with a
#: run at 100 times tighter tolerance, benchmarks/bench_planform.py).
DEFAULT_OPTIONS = SpectralOptions()
#: Order of the scheme (step doubling divides the difference by 2^4 - 1).
ORDER = 4


class PlanformStepError(SaltationError):
    """The 2D step-size controller could not meet the tolerance above ``dt_min``."""


class PlanformETDRK4:
    """ETDRK4 for :math:`\\partial_t c = L c + N(c)` on the 2D coefficients.

    Parameters
    ----------
    model : SaltationModel
    length_x, length_y : float
        Domain (L0).
    n_modes_x, n_rows : int
        ``M`` x coefficients and ``N_y`` rows.
    options : SpectralOptions, optional
        Default :data:`DEFAULT_OPTIONS` (the 1D defaults).
    gain_method : str
        See :class:`~saltation.planform.PlanformGain`.
    fundamental : (int, int), optional
        ``(q, m)`` of the mode whose phase velocity sets the co-moving frame, as the
        1D scheme does with its fundamental; default: the least-squares drift of all
        modes, :math:`v = -\\sum \\kappa\\,\\mathrm{Im}(\\bar c\\,\\dot c) / \\sum \\kappa^2|c|^2`.
    nthreads : int
        finufft threads.
    nufft_eps : float, optional
        Requested accuracy of the 2D NUFFT (default: the accuracy finufft accepts
        for its size, see :class:`~saltation.planform.PlanformGain`).
    """

    def __init__(
        self,
        model: SaltationModel,
        length_x: float,
        length_y: float,
        n_modes_x: int,
        n_rows: int,
        options: SpectralOptions | None = None,
        gain_method: str = "auto",
        fundamental: tuple[int, int] | None = None,
        nthreads: int = 1,
        nufft_eps: float | None = None,
    ) -> None:
        from ..models import quadrature_size

        self.model = model
        self.options = DEFAULT_OPTIONS if options is None else options
        if not isinstance(self.options, SpectralOptions):
            raise TypeError(f"options must be SpectralOptions, got {type(self.options).__name__}")
        self.shape = (int(n_rows), int(n_modes_x))
        n_quad = self.options.n_quad or quadrature_size(n_modes_x)
        self.gainer = PlanformGain(
            model, length_x, length_y, n_modes_x, n_rows, n_quad, gain_method, nthreads, nufft_eps
        )
        kx = x_wavenumbers(n_modes_x, length_x)
        ky = y_wavenumbers(n_rows, length_y)
        self.kappa = np.broadcast_to(kx[None, :], self.shape).ravel().copy()
        self.ell = np.broadcast_to(ky[:, None], self.shape).ravel().copy()
        self.creep = np.asarray(model.creep_symbol(self.kappa, self.ell), dtype=complex)
        self.L = np.asarray(model.linear_symbol(self.kappa, self.ell), dtype=complex)
        self.L[0] = 0.0
        keep = np.ones(self.shape, dtype=bool)
        ny = nyquist_row(n_rows)
        if ny is not None:
            keep[ny] = False
        self._keep = keep.ravel()
        self.fundamental = None if fundamental is None else int(fundamental[0]) * self.shape[1] + int(fundamental[1])
        self._dt = self.options.dt_initial
        self.evaluations = 0
        self.rejections = 0
        self.total_rejections = 0
        self.last_failure = ""
        self._v = 0.0

    # state: (t, steps, frame coefficients d (flat), frame offset X, frame velocity s)
    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.array(coefficients, dtype=complex).reshape(-1)
        c[~self._keep] = 0.0
        self._state = (float(t0), 0, c, 0.0, 0.0)

    @property
    def t(self) -> float:
        return self._state[0]

    @property
    def steps(self) -> int:
        return self._state[1]

    @property
    def dt(self) -> float:
        return self._dt

    @property
    def velocity(self) -> float:
        """Frame (drift) velocity of the last step (D/L0)."""
        return self._v

    def coefficients(self) -> np.ndarray:
        """The state in the lab frame, shape ``(N_y, M)``."""
        _, _, d, X, _ = self._state
        with np.errstate(under="ignore"):
            return (d * np.exp(-1j * self.kappa * X)).reshape(self.shape)

    def remainder(self, d: np.ndarray) -> np.ndarray:
        """Nonlinear remainder :math:`N(c) = \\mathrm{rhs}(c) - L c` (flat), as the 1D model computes it per row."""
        self.evaluations += 1
        out = self.gainer.remainder(d.reshape(self.shape)).reshape(-1)
        out[0] = 0.0  # the mean height never moves (its remainder is 0 for a mass-conserving law)
        return out

    def drift_velocity(self, d: np.ndarray, Nd: np.ndarray, v_old: float = 0.0) -> float:
        """Phase velocity of the pattern from the instantaneous rotation of its modes (D/L0)."""
        if self.fundamental is not None:
            n = self.fundamental
            if abs(d[n]) == 0.0:
                return v_old
            v = float((-np.imag(self.L[n]) - np.imag(Nd[n] / d[n])) / self.kappa[n])
            return v if np.isfinite(v) else v_old
        with np.errstate(under="ignore"):  # tiny modes of a noisy bed
            rate = self.L * d + Nd  # lab-frame time derivative
            num = -float(np.sum(self.kappa * np.imag(np.conj(d) * rate)))
            den = float(np.sum(self.kappa**2 * np.abs(d) ** 2))
        if den == 0.0 or not math.isfinite(num / den):
            return v_old
        return num / den

    def _step(self, u: np.ndarray, N1: np.ndarray, Lf: np.ndarray, h: float) -> np.ndarray:
        z = Lf * h
        opts = self.options
        if opts.variant == "cox-matthews":
            raise ValueError("variant must be 'hochbruck-ostermann' for the 2D scheme, got 'cox-matthews'")
        # Hochbruck & Ostermann, SIAM J. Numer. Anal. 43, 1069 (2005), eq. (5.19), as in 1D.
        with np.errstate(under="ignore"):
            E, E2 = np.exp(z), np.exp(z / 2)
        P1, P2, P3 = phi_functions(z, opts.contour_points)
        Q1, Q2, Q3 = phi_functions(z / 2, opts.contour_points)
        a52 = 0.5 * Q2 - P3 + 0.25 * P2 - 0.5 * Q3
        a54 = 0.25 * Q2 - a52
        a51 = 0.5 * Q1 - 2.0 * a52 - a54
        N2 = self.remainder(E2 * u + h * 0.5 * Q1 * N1)
        N3 = self.remainder(E2 * u + h * ((0.5 * Q1 - Q2) * N1 + Q2 * N2))
        N4 = self.remainder(E * u + h * ((P1 - 2.0 * P2) * N1 + P2 * (N2 + N3)))
        N5 = self.remainder(E2 * u + h * (a51 * N1 + a52 * (N2 + N3) + a54 * N4))
        out = E * u + h * ((P1 - 3.0 * P2 + 4.0 * P3) * N1 + (4.0 * P3 - P2) * N4 + (4.0 * P2 - 8.0 * P3) * N5)
        out[0] = u[0]
        return out

    def _trial(self, d, Nd, Lf, dt):
        # A failed landing point or a non-finite stage: the stages went too far for this dt.
        try:
            with np.errstate(under="ignore"):
                full = self._step(d, Nd, Lf, dt)
                half = self._step(d, Nd, Lf, dt / 2)
                two = self._step(half, self.remainder(half), Lf, dt / 2)
        except (LandingPointError, FloatingPointError) as exc:
            self.last_failure = f"{type(exc).__name__}: {exc}"
            return None
        if not (np.all(np.isfinite(two)) and np.all(np.isfinite(full))):
            self.last_failure = "a stage of the step became non-finite"
            return None
        return full, two

    def advance(self, t_limit: float) -> None:
        """One accepted step, not beyond ``t_limit`` (rejected trials are retried smaller)."""
        # Modes of a noisy bed decay to nothing: their underflow is harmless.
        with np.errstate(under="ignore"):
            self._advance(t_limit)

    def _advance(self, t_limit: float) -> None:
        opts = self.options
        dt_min = float(getattr(opts, "dt_min", DEFAULT_DT_MIN))
        t, steps, d, X, s = self._state
        Nd = self.remainder(d)
        if not np.all(np.isfinite(Nd)):
            raise SaltationError(
                f"planform scheme: the state became non-finite at t = {t:.6g}; use more modes, "
                "a looser rtol or a lower amplitude"
            )
        v = self.drift_velocity(d, Nd, self._v)
        self._v = v
        s = v if opts.co_moving else 0.0
        Lf = self.L + 1j * self.kappa * s
        speed = float(np.max(np.abs(Lf[1:] * d[1:] + Nd[1:]), initial=0.0))
        while True:
            dt = min(self._dt, opts.dt_max, t_limit - t)
            if dt <= 0:
                return
            trial = self._trial(d, Nd, Lf, dt)
            # The 1D controller, shared: error against the state (rtol) or its change over the step.
            err = math.inf if trial is None else doubling_error(trial[0], trial[1], speed, dt, ORDER, opts)
            factor = step_factor(err, ORDER, opts)
            if err <= 1.0 and trial is not None:
                self._dt = max(dt * factor, self._dt) if dt < self._dt else dt * factor
                self._state = (t + dt, steps + 1, trial[1], X + s * dt, s)
                self.rejections = 0
                return
            self._dt = dt * factor
            self.rejections += 1
            self.total_rejections += 1
            if self._dt < dt_min:
                cause = self.last_failure if trial is None else f"the local error stayed {err:.3g} times the tolerance"
                raise PlanformStepError(
                    f"planform scheme: the step size fell below dt_min = {dt_min:g} at t = {t:.6g} after "
                    f"{self.rejections} rejected steps ({cause}); the bed is too rough for the modes: "
                    "use more modes (--modes), a looser --rtol, or a lower --amplitude"
                )
