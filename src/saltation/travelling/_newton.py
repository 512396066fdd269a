"""Newton solver for travelling ripples :math:`h = H(x - vt)` of the full model.

In the comoving frame a ripple is a fixed point: with :math:`h = H(x - vt)` every
coefficient rotates as :math:`\\dot c_m = -i\\kappa_m v c_m`, so (C, v) solves

.. math:: R_m(C, v) = \\mathrm{rhs}_m(C) + i\\kappa_m v C_m = 0, \\qquad m = 1..M,

where rhs is the model's right-hand side of [KBH eq. 8] (creep symbol plus the
gain :math:`(J/N_q)\\sum_j e^{-i\\kappa_m T_j}` minus J). The mean :math:`C_0` is
fixed (it is conserved) and the phase by :math:`\\mathrm{Im}\\,C_1 = 0`; the
unknowns are Re C_1..C_M, Im C_2..C_M and v — as many as the real equations.

The Jacobian is exact: a change :math:`\\delta c` moves the landing points by
:meth:`SaltationModel.landing_sensitivity` (NO: :math:`\\delta T = \\delta h(\\xi)`;
symmetric: :math:`(\\delta h(\\xi) - \\delta h(T))/(1 + h'(T))`), and
:math:`\\delta G_m = (J/N_q)\\sum_j (-i\\kappa_m) e^{-i\\kappa_m T_j}\\,\\delta T_j`; all
2M Fourier directions are handled at once as matrices.

The landing points come from the model's own :meth:`SaltationModel.landing_points`;
only the evaluation of the profile off the grid is replaced by a faster one
(phases by repeated doubling, cached between the value and slope calls that the
symmetric relation's Newton makes at the same points), and an implicit relation
(``model.implicit_landing``) is warm-started from the previous iterate's
landing points (:meth:`ComovingProblem.state`). ``tests/test_travelling.py``
checks that :meth:`ComovingProblem.residual` equals ``model.rhs + i kappa v C``
and that warm and cold landing maps agree.
"""

from __future__ import annotations

import dataclasses
import functools
from dataclasses import dataclass

import numpy as np

from .._errors import SaltationError
from .._fourier import wavenumbers
from .._validation import check_finite, check_integer, check_positive
from ..diagnostics import relative_difference
from ..models import LandingPointError, SaltationLaw, SaltationModel, get_model, quadrature_size
from ._result import NewtonStatus, TravellingRipple

__all__ = [
    "ComovingProblem",
    "LandingState",
    "TravellingRippleError",
    "refine",
    "resolution_error",
    "travelling_ripple",
]

#: Default requested relative accuracy of a1 and v (adaptive resolution).
DEFAULT_ACCURACY = 1e-8
#: Modes of the first solve of the adaptive resolution.
ADAPTIVE_START_MODES = 16
#: Default cap on the modes of the adaptive resolution.
ADAPTIVE_MAX_MODES = 512
#: Factor on the coarse-fine difference in :func:`resolution_error`.
ERROR_SAFETY = 4.0
#: Floor of an error estimate (relative): round-off of a1 and v.
ERROR_FLOOR = 1e-13
#: Initial amplitude and duration (units of L0^2/D) of the short simulation that
#: gives Newton a start when the onset continuation does not reach J.
SIMULATION_GUESS_AMPLITUDE = 0.1
SIMULATION_GUESS_T_END = 200.0
#: A simulated start that decayed below this fraction of GUESS_SMALL_AMPLITUDE is the flat bed, not a ripple.
SIMULATION_GUESS_MIN_AMPLITUDE = 1e-3
#: Default Newton tolerance on the max-norm of the comoving residual.
NEWTON_TOL = 1e-12
#: Default cap on Newton iterations of one solve.
NEWTON_MAX_ITERATIONS = 20
#: Step halvings tried when a Newton step raises the residual or fails in the landing map.
NEWTON_BACKTRACKS = 6
#: Fundamental amplitude of the first solve of the amplitude continuation (units of L0/b).
GUESS_SMALL_AMPLITUDE = 1e-2
#: Secant steps in a1^2 of the amplitude continuation towards the target flux.
GUESS_MAX_STEPS = 30
#: The amplitude continuation stops when |J(a1) - J| is below this times |J - J_n|.
GUESS_FLUX_RTOL = 1e-3


class TravellingRippleError(SaltationError):
    """Newton's method for a travelling ripple did not converge."""


def _powers(x: np.ndarray, n_modes: int, k1: float) -> np.ndarray:
    """:math:`e^{i m k_1 x_j}` for m = 0..n_modes-1, modes-major: shape (n_modes, x.size).

    One complex exponential per point; the higher powers by repeated doubling
    (rows n..2n-1 are rows 0..n-1 times :math:`e^{i n k_1 x}`), so mode m carries
    about log2(m) roundings instead of m (a cumulative product) and each step is
    one vectorised multiply over a contiguous block.
    """
    x = np.ravel(x)
    p = np.empty((n_modes, x.size), dtype=complex)
    p[0] = 1.0
    if n_modes > 1:
        p[1] = np.exp(1j * k1 * x)
    n = 2
    while n < n_modes:
        width = min(n, n_modes - n)
        np.multiply(p[:width], p[n // 2] * p[n // 2], out=p[n : n + width])
        n += width
    return p


class _Profile:
    """A periodic profile for the saltation relations, fast at repeated points.

    Satisfies :class:`saltation.models.Profile`. Phases :math:`e^{i\\kappa_m x}` are
    built by :func:`_powers`, and the last phase matrix is kept: the symmetric
    relation asks for h and h' at the same iterates, and its landing sensitivity
    at the landing points whose phases the state already holds. A solver that
    knows the phases at some points (the previous landing points) can
    :meth:`seed` them.
    """

    def __init__(self, coefficients: np.ndarray, length: float, kappa: np.ndarray) -> None:
        self.coefficients = coefficients
        self.length = length
        self._kappa = kappa
        w = coefficients.astype(complex, copy=True)
        w[1:] *= 2.0
        self._weights = w
        self._derivative_weights: dict[int, np.ndarray] = {0: w}
        self._x: np.ndarray | None = None
        self._powers: np.ndarray | None = None

    def seed(self, x: np.ndarray, powers: np.ndarray) -> None:
        """Take ``powers`` (from :func:`_powers`) as the phases at ``x`` (neither is modified later)."""
        self._x, self._powers = x, powers

    def powers(self, x: np.ndarray) -> np.ndarray:
        """:math:`e^{i\\kappa_m x_j}`, modes (rows) by points (columns, ``x`` flattened)."""
        cx = self._x
        if cx is not None and self._powers is not None and x.shape == cx.shape and (x is cx or (x == cx).all()):
            return self._powers
        p = _powers(x, self._kappa.size, float(self._kappa[1]) if self._kappa.size > 1 else 0.0)
        self._x, self._powers = np.array(x, copy=True), p
        return p

    def weights(self, derivative: int) -> np.ndarray:
        """Coefficients of the ``derivative``-th derivative in the sum over :math:`e^{i\\kappa_m x}`."""
        w = self._derivative_weights.get(derivative)
        if w is None:
            w = self._derivative_weights[derivative] = (1j * self._kappa) ** derivative * self._weights
        return w

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return (self.weights(derivative) @ self.powers(x)).real.reshape(x.shape)


@functools.lru_cache(maxsize=32)
def _grid_phases(n_modes: int, n_quad: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Phases e^{i kappa_m xi_j} = e^{2 pi i m j / N_q} on the takeoff grid, and the real directions.

    They do not depend on k, so a continuation in k reuses them. Returned: the
    phases points-major (n_quad, n_modes) and modes-major (n_modes, n_quad), and
    the directions Re c_m -> dh = 2 cos(kappa_m x), Im c_m -> dh = -2 sin(kappa_m x).
    """
    phases = np.exp(2j * np.pi * np.multiply.outer(np.arange(n_quad), np.arange(n_modes)) / n_quad)
    modes_major = np.ascontiguousarray(phases.T)
    directions = np.concatenate([2.0 * phases[:, 1:].real, -2.0 * phases[:, 1:].imag], axis=1)
    for a in (phases, modes_major, directions):
        a.setflags(write=False)
    return phases, modes_major, directions


@dataclass
class _LawTerms:
    """What a general law (:class:`~saltation.models.SaltationLaw`) adds to a state.

    Takeoff rate ``rate`` and its coefficients (n0, n1), landing coefficients
    (a, a1, b, b1), and for a hop-length distribution the gain phases
    ``e^{-i kappa_m xi_j} chi(kappa_m, L_j)`` and their L-derivative (modes-major).
    """

    rate: np.ndarray
    n0: np.ndarray
    n1: np.ndarray
    a: np.ndarray
    a1: np.ndarray
    b: np.ndarray
    b1: np.ndarray
    phases: np.ndarray  # e^{-i kappa_m xi_j} chi(kappa_m, L_j), (n_modes, n_quad)
    phases_hop: np.ndarray  # e^{-i kappa_m xi_j} d chi / d L, (n_modes, n_quad)
    density: np.ndarray


@dataclass
class LandingState:
    """Landing map of one profile, shared by the residual and the Jacobian."""

    c: np.ndarray
    landing: np.ndarray
    profile: _Profile
    powers: np.ndarray  # e^{+i kappa_m T_j}, modes-major, shape (n_modes, n_quad)
    xi: np.ndarray
    k: float
    h_xi: np.ndarray
    _density: np.ndarray | None = None
    _sensitivity: tuple[np.ndarray, np.ndarray] | None = None
    law: _LawTerms | None = None

    @property
    def phases(self) -> np.ndarray:
        """:math:`e^{-i\\kappa_m T_j}`, points-major, shape (n_quad, n_modes)."""
        return self.powers.T.conj()

    @property
    def density(self) -> np.ndarray:
        """Landing-point density :math:`(1/N_q)\\sum_j e^{-i\\kappa_m T_j}` (m = 0..M)."""
        if self.law is not None:
            return self.law.density
        if self._density is None:
            self._density = self.powers.sum(axis=1).conj() / self.landing.size
        return self._density


def landing_sensitivity_coefficients(
    model: SaltationModel, xi: np.ndarray, landing: np.ndarray, profile
) -> tuple[np.ndarray, np.ndarray]:
    """(a, b) with :math:`\\delta T_j = a_j\\,\\delta h(\\xi_j) + b_j\\,\\delta h(T_j)`.

    :meth:`SaltationModel.landing_sensitivity` is linear in the profile change
    and sees it only at the takeoff and landing points, so two probes give it for
    every direction at once: NO :math:`(1, 0)`, symmetric
    :math:`(1, -1)/(1 + h'(T))`. The Jacobian and the Bloch operator are then
    matrix products with the phases instead of one sensitivity per direction.
    """
    n = xi.size
    probe_xi = np.zeros((n, 2))
    probe_xi[:, 0] = 1.0
    probe_t = np.zeros((n, 2))
    probe_t[:, 1] = 1.0
    d = np.broadcast_to(model.landing_sensitivity(xi, landing, profile, probe_xi, probe_t), (n, 2))
    return np.ascontiguousarray(d[:, 0]), np.ascontiguousarray(d[:, 1])


class ComovingProblem:
    """The comoving residual of one (model, k, n_modes) and its exact Jacobian.

    Everything that does not change during Newton (wave numbers, takeoff grid,
    phases and Fourier directions on it) is computed once here.

    Parameters
    ----------
    model : SaltationModel
        The saltation relation; its J is the default flux.
    k : float
        Ripple wave number (1/L0); the period is 2 pi / k.
    n_modes : int
        Coefficients c_0..c_{n_modes-1}.
    n_quad : int, optional
        Quadrature points in xi (default :func:`saltation.models.quadrature_size`).
    """

    def __init__(self, model: SaltationModel, k: float, n_modes: int, n_quad: int | None = None) -> None:
        self.model = model
        self.k = check_positive("k", k)
        self.n_modes = check_integer("n_modes", n_modes, minimum=3)
        self.n_quad = (
            quadrature_size(self.n_modes)
            if n_quad is None
            else check_integer("n_quad", n_quad, minimum=2 * self.n_modes)
        )
        self.length = 2.0 * np.pi / self.k
        self.kappa = wavenumbers(self.n_modes, self.length)
        self.creep = model.creep_symbol(self.kappa)
        self.xi = np.arange(self.n_quad) * (self.length / self.n_quad)
        self.xi_phases, self.xi_powers, self.xi_directions = _grid_phases(self.n_modes, self.n_quad)
        self._rows = np.arange(1, self.n_modes)
        self._warm = model.implicit_landing
        # A general law that needs more than the pushforward of a uniform takeoff by a
        # landing map with (a, b) response takes the generic Jacobian (general_jacobian).
        self.general = isinstance(model, SaltationLaw) and not (
            model.uniform_takeoff and model.deterministic and not model.slope_dependent
        )

    @property
    def M(self) -> int:
        return self.n_modes - 1

    def state(self, c: np.ndarray, guess: LandingState | None = None) -> LandingState:
        """Landing points of the profile ``c`` by the model's saltation relation.

        ``guess``, the state of a nearby profile (the previous Newton or
        continuation iterate), warm-starts a relation whose ``landing_points``
        takes a ``guess`` (the symmetric one); at the same k its phases are reused
        for the first landing-point iteration. A failed warm start is retried cold.
        """
        c = np.asarray(c, dtype=complex)
        profile = _Profile(c, self.length, self.kappa)
        h_xi = (profile.weights(0) @ self.xi_powers).real
        landing = None
        if guess is not None and self._warm and guess.landing.shape == self.xi.shape and guess.c.shape == c.shape:
            if guess.k == self.k:
                start = guess.landing
                profile.seed(guess.landing, guess.powers)
            else:
                start = self._predict_landing(guess, profile, h_xi)
            try:
                landing = self.model.landing_points(self.xi, h_xi, profile, guess=start)
            except (LandingPointError, FloatingPointError):
                profile = _Profile(c, self.length, self.kappa)
        if landing is None:
            landing = self.model.landing_points(self.xi, h_xi, profile)
        powers = profile.powers(landing)
        state = LandingState(c=c, landing=landing, profile=profile, powers=powers, xi=self.xi, k=self.k, h_xi=h_xi)
        if self.general:
            state.law = self._law_terms(state)
        return state

    def _law_terms(self, s: LandingState) -> _LawTerms:
        """The general law's pieces at the state ``s`` (see :class:`_LawTerms`)."""
        model = self.model
        assert isinstance(model, SaltationLaw)
        n = self.n_quad
        ones = np.ones(n)
        co = model.landing_coefficients(self.xi, s.landing, s.profile)
        n0, n1 = model.takeoff_coefficients(self.xi, s.h_xi, s.profile)
        rate = ones if model.uniform_takeoff else np.asarray(model.takeoff_rate(self.xi, s.h_xi, s.profile), float)
        xi_conj = self.xi_powers.conj()  # e^{-i kappa_m xi_j}
        if model.deterministic:
            phases = s.powers.conj()
            phases_hop = -1j * self.kappa[:, None] * phases
        else:
            chi, chi_l = model.hop_characteristic(self.kappa[:, None], (s.landing - self.xi)[None, :])
            phases, phases_hop = xi_conj * chi, xi_conj * chi_l
        density = (phases - xi_conj) @ rate / n
        density[0] += 1.0  # the residual subtracts J at m = 0: it cancels exactly
        return _LawTerms(
            rate=rate,
            n0=np.broadcast_to(np.asarray(n0, float), (n,)),
            n1=np.broadcast_to(np.asarray(n1, float), (n,)),
            a=np.broadcast_to(np.asarray(co.a, float), (n,)),
            a1=np.broadcast_to(np.asarray(co.a1, float), (n,)),
            b=np.broadcast_to(np.asarray(co.b, float), (n,)),
            b1=np.broadcast_to(np.asarray(co.b1, float), (n,)),
            phases=phases,
            phases_hop=phases_hop,
            density=density,
        )

    @functools.cached_property
    def _xi_slope_directions(self) -> np.ndarray:
        """dh'(xi_j) for the real directions Re c_m, Im c_m: (n_quad, 2M)."""
        p = self.xi_phases[:, 1:]
        kap = self.kappa[1:][None, :]
        return np.concatenate([-2.0 * kap * p.imag, -2.0 * kap * p.real], axis=1)

    def general_jacobian(self, s: LandingState) -> np.ndarray:
        r"""Exact derivative of the saltation sum of a general law by the real directions, (n_modes, 2M).

        :math:`\delta s_m = (J/N_q)\sum_j [N_j E_{mj}' \delta L_j + (E_{mj} - F_{mj})\delta N_j]`
        with :math:`E = e^{-i\kappa\xi}\chi`, :math:`E' = e^{-i\kappa\xi}\chi_L`,
        :math:`F = e^{-i\kappa\xi}`, and :math:`\delta L`, :math:`\delta N` from the
        law's coefficients on the directions at the takeoff and landing points.
        """
        t = s.law
        assert t is not None
        p = s.powers[1:]
        kap = self.kappa[1:][:, None]
        d_xi = self.xi_directions
        d1_xi = self._xi_slope_directions
        d_landing = t.a[:, None] * d_xi + t.a1[:, None] * d1_xi
        if np.any(t.b):
            d_landing += t.b[:, None] * np.concatenate([2.0 * p.real, -2.0 * p.imag], axis=0).T
        if np.any(t.b1):
            d_landing += t.b1[:, None] * np.concatenate([-2.0 * kap * p.imag, -2.0 * kap * p.real], axis=0).T
        out = (t.phases_hop * t.rate[None, :]) @ d_landing
        if np.any(t.n0) or np.any(t.n1):
            d_rate = t.n0[:, None] * d_xi + t.n1[:, None] * d1_xi
            out += (t.phases - self.xi_powers.conj()) @ d_rate
        return out / self.n_quad

    def _predict_landing(self, guess: LandingState, profile: _Profile, h_xi: np.ndarray) -> np.ndarray:
        """First-order prediction of the landing points from a state at another k.

        Both states are indexed by the same scaled takeoff points :math:`k\\xi_j`.
        The coefficient change moves T by :math:`a\\,\\delta h(\\xi) + b\\,\\delta h(T)`
        and the change of k by :math:`dT/dk\\,\\delta k` (see :meth:`k_derivative`),
        so the landing-point Newton starts an order closer than from the old T.
        """
        if guess._sensitivity is None:
            guess._sensitivity = landing_sensitivity_coefficients(self.model, guess.xi, guess.landing, guess.profile)
        a, b = guess._sensitivity
        excess = guess.landing - guess.xi
        dw = profile.weights(0) - guess.profile.weights(0)
        dh_t = (dw @ guess.powers).real
        dk_rel = (self.k - guess.k) / guess.k
        slope_t = guess.profile(guess.landing, 1)
        return guess.landing + a * (h_xi - guess.h_xi) + b * dh_t + dk_rel * (-guess.xi + b * slope_t * excess)

    def residual(self, s: LandingState, v: float, J: float) -> np.ndarray:
        """:math:`\\mathrm{rhs}(C) + i\\kappa v C` (complex, m = 0..M) [KBH eq. 8]."""
        out = self.creep * s.c + J * s.density + 1j * v * self.kappa * s.c
        out[0] -= J
        return out

    def sensitivity(self, s: LandingState) -> tuple[np.ndarray, np.ndarray]:
        """:func:`landing_sensitivity_coefficients` of the state (computed once)."""
        if s._sensitivity is None:
            s._sensitivity = landing_sensitivity_coefficients(self.model, self.xi, s.landing, s.profile)
        return s._sensitivity

    def jacobian(self, s: LandingState, v: float, J: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Exact derivatives of :meth:`residual`.

        Returns
        -------
        d_c : complex array (n_modes, 2M)
            Derivative by Re c_1..Re c_M, then Im c_1..Im c_M.
        d_v, d_J : complex arrays (n_modes,)
            Derivatives by v and by J.
        """
        if self.general:
            d_c = J * self.general_jacobian(s)
            return self._finish_jacobian(s, d_c, v)
        a, b = self.sensitivity(s)
        p = s.powers
        # dT for every real direction: dh(xi) on the grid, and at the landing points
        # Re c_m -> 2 cos(kappa_m T), Im c_m -> -2 sin(kappa_m T).
        d_landing = a[:, None] * self.xi_directions
        if np.any(b):
            t_directions = np.concatenate([2.0 * p[1:].real, -2.0 * p[1:].imag], axis=0).T
            d_landing += b[:, None] * t_directions
        # sum_j (-i kappa_m) e^{-i kappa_m T_j} dT_j, in real arithmetic (dT is real).
        re = p.real @ d_landing
        im = p.imag @ d_landing
        scale = (J / self.n_quad) * self.kappa[:, None]
        d_c = scale * (-im - 1j * re)
        return self._finish_jacobian(s, d_c, v)

    def _finish_jacobian(self, s: LandingState, d_c: np.ndarray, v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Add the creep and comoving diagonal to the gain part ``d_c``; the v and J columns."""
        diagonal = self.creep[1:] + 1j * v * self.kappa[1:]
        m = self.M
        d_c[self._rows, self._rows - 1] += diagonal
        d_c[self._rows, m + self._rows - 1] += 1j * diagonal
        d_v = 1j * self.kappa * s.c
        d_J = s.density.copy()
        d_J[0] -= 1.0
        return d_c, d_v, d_J

    def k_derivative(self, s: LandingState, v: float, J: float) -> np.ndarray:
        """Exact derivative of :meth:`residual` by the wave number k at fixed C, v, J.

        A change of k scales the takeoff grid, :math:`\\delta\\xi = -\\xi\\,\\delta k/k`,
        and the profile, :math:`\\delta h = x h_x\\,\\delta k/k`. The relation is
        invariant under translation, so moving a takeoff point equals shifting
        the profile: :math:`\\partial T/\\partial\\xi = 1 + a h_x(\\xi) + b h_x(T)` with
        (a, b) of :meth:`sensitivity`. Together,
        :math:`k\\,dT/dk = -\\xi + b\\,h_x(T)(T - \\xi)`, and

        .. math:: \\partial_k R_m = C'(\\kappa_m) m C_m + i m v C_m
           - i m \\frac{J}{N_q}\\sum_j e^{-i\\kappa_m T_j}(T_j - \\xi_j)(1 + b_j h_x(T_j)).
        """
        if self.general:
            return self._k_derivative_differences(s, v, J)
        _a, b = self.sensitivity(s)
        excess = s.landing - self.xi
        weight = excess if not np.any(b) else excess * (1.0 + b * s.profile(s.landing, 1))
        m = np.arange(self.n_modes)
        gain = (-1j * J / self.n_quad) * m * (s.powers @ weight).conj()
        return self._creep_slope * m * s.c + 1j * v * m * s.c + gain

    def _k_derivative_differences(self, s: LandingState, v: float, J: float) -> np.ndarray:
        """d residual / dk of a general law by a fourth-order central difference (step 2e-4 k).

        Measured on the slope-ejection ripple (16 modes): truncation ~1e-9, round-off ~1e-12 of max|R_k|.

        A general law's response to stretching the bed involves h' and h'' at the
        takeoff and landing points and the hop distribution; differences of the
        exact residual avoid per-law algebra at the cost of four landing maps.
        """
        h = 2e-4 * self.k
        out = np.zeros(self.n_modes, complex)
        for weight, step in ((8.0, h), (-8.0, -h), (-1.0, 2 * h), (1.0, -2 * h)):
            other = ComovingProblem(self.model, self.k + step, self.n_modes, self.n_quad)
            out += weight * other.residual(other.state(s.c), v, J)
        return out / (12.0 * h)

    @functools.cached_property
    def _creep_slope(self) -> np.ndarray:
        """d/dkappa of the creep symbol at the kappa_m: exact for the base class, else central differences."""
        if type(self.model).creep_symbol is SaltationModel.creep_symbol:
            return -2.0 * self.kappa + 0j
        h = 1e-6 * self.k
        return (self.model.creep_symbol(self.kappa + h) - self.model.creep_symbol(self.kappa - h)) / (2 * h)

    def min_landing_slope(self, s: LandingState) -> float:
        """Minimum of dT/dxi (spectral derivative of T - xi), as :meth:`SaltationModel.min_landing_slope`."""
        excess = np.fft.rfft(s.landing - self.xi)
        slope = 1.0 + np.fft.irfft(1j * self.kappa[1] * np.arange(excess.size) * excess, self.n_quad)
        return float(slope.min())

    def linear_symbol(self, mean_height: float, J: float) -> complex:
        """Exact linear growth rate of mode 1 about the flat bed at ``mean_height``.

        The derivative of the residual (at v = 0) by c_1; for h_0 = 0 it equals
        :meth:`SaltationModel.linear_symbol` at kappa_1 = k.
        """
        c = np.zeros(self.n_modes, complex)
        c[0] = mean_height
        d_c, _, _ = self.jacobian(self.state(c), 0.0, J)
        return complex(d_c[1, 0])


# ---------------------------------------------------------------- unknowns
# The full real vector z = [Re c_1..c_M, Im c_1..c_M, v, J]; a solve frees a subset.


def _pack(c: np.ndarray, v: float, J: float) -> np.ndarray:
    return np.concatenate([c[1:].real, c[1:].imag, [v, J]])


def _unpack(z: np.ndarray, mean_height: float) -> tuple[np.ndarray, float, float]:
    m = (z.size - 2) // 2
    c = np.empty(m + 1, complex)
    c[0] = mean_height
    c[1:] = z[:m] + 1j * z[m : 2 * m]
    return c, float(z[2 * m]), float(z[2 * m + 1])


def _real_rows(r: np.ndarray) -> np.ndarray:
    """Re and Im of the equations m = 1..M (m = 0 holds identically: mass is conserved)."""
    return np.concatenate([r[1:].real, r[1:].imag], axis=0)


def _standard_free(m: int) -> np.ndarray:
    """Re c_1..c_M, Im c_2..c_M, v (phase condition Im c_1 = 0; J fixed)."""
    return np.concatenate([np.arange(m), np.arange(m + 1, 2 * m), [2 * m]])


def _amplitude_free(m: int) -> np.ndarray:
    """Re c_2..c_M, Im c_2..c_M, v, J (Re c_1 = a1/2 prescribed)."""
    return np.concatenate([np.arange(1, m), np.arange(m + 1, 2 * m), [2 * m, 2 * m + 1]])


@dataclass
class _NewtonOutcome:
    z: np.ndarray
    history: list[float]
    status: NewtonStatus
    state: LandingState | None
    iterations: int


def _newton(
    problem: ComovingProblem,
    z0: np.ndarray,
    free: np.ndarray,
    mean_height: float,
    *,
    tol: float,
    max_iterations: int,
) -> _NewtonOutcome:
    """Damped Newton on the comoving residual over the unknowns ``free`` of z."""
    z = z0.astype(float, copy=True)
    history: list[float] = []

    def evaluate(zz, guess=None):
        c, v, J = _unpack(zz, mean_height)
        s = problem.state(c, guess)
        return s, _real_rows(problem.residual(s, v, J))

    try:
        s, r = evaluate(z)
    except (LandingPointError, FloatingPointError):
        return _NewtonOutcome(z, [float("inf")], NewtonStatus.DIVERGED, None, 0)
    res = float(np.max(np.abs(r)))
    for it in range(max_iterations + 1):
        history.append(res)
        if not np.isfinite(res):
            return _NewtonOutcome(z, history, NewtonStatus.DIVERGED, None, it)
        if res <= tol:
            return _NewtonOutcome(z, history, NewtonStatus.CONVERGED, s, it)
        if it == max_iterations:
            break
        _c, v, J = _unpack(z, mean_height)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        jac = _real_rows(np.concatenate([d_c, d_v[:, None], d_J[:, None]], axis=1))[:, free]
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return _NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
        if not np.all(np.isfinite(step)):
            return _NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
        # Backtrack only when the full step fails; near the root it is always taken.
        scale = 1.0
        for _ in range(NEWTON_BACKTRACKS + 1):
            trial = z.copy()
            trial[free] += scale * step
            try:
                s_new, r_new = evaluate(trial, s)
                res_new = float(np.max(np.abs(r_new)))
            except (LandingPointError, FloatingPointError):
                res_new = float("inf")
            if np.isfinite(res_new) and (res_new < res or res_new <= tol or (scale == 1.0 and res_new < 4 * res)):
                break
            scale *= 0.5
        else:
            return _NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
        z, s, r, res = trial, s_new, r_new, res_new
    return _NewtonOutcome(z, history, NewtonStatus.MAX_ITERATIONS, s, max_iterations)


# ------------------------------------------------------------------ guesses


def _normalise_phase(c: np.ndarray) -> np.ndarray:
    """Shift the profile so that c_1 is real and positive (the phase condition)."""
    c = np.asarray(c, dtype=complex).copy()
    if abs(c[1]) > 0:
        rot = np.exp(-1j * np.angle(c[1]) * np.arange(c.size))
        c *= rot
    c[1] = abs(c[1])
    return c


def _resize(c: np.ndarray, n_modes: int) -> np.ndarray:
    out = np.zeros(n_modes, complex)
    n = min(n_modes, c.size)
    out[:n] = c[:n]
    return out


def _onset_guess(
    problem: ComovingProblem, J: float, mean_height: float, *, tol: float, max_iterations: int
) -> np.ndarray:
    """A start for Newton at flux ``J`` by a short continuation in amplitude.

    The flat bed's exact linear symbol gives the neutral flux :math:`J_n(k)` and
    phase velocity; a solve at a small prescribed amplitude with J free gives the
    Landau-type coefficient :math:`b = (J(a_1) - J_n)/a_1^2`; secant steps in
    :math:`a_1^2` then reach the target J [KBH eqs. 36, 38].
    """
    m = problem.M
    lin = problem.linear_symbol(mean_height, 1.0)
    creep = float(problem.creep[1].real)
    salt = lin - problem.creep[1]
    if salt.real <= 0:
        raise TravellingRippleError(
            f"travelling_ripple: at k = {problem.k:.6g} saltation does not destabilise the flat bed "
            f"(Re S(k) = {salt.real:.3g} <= 0), so no ripple bifurcates; choose k inside the unstable band."
        )
    J_n = -creep / salt.real
    v_n = -float((creep + J_n * salt).imag) / problem.kappa[1]
    free = _amplitude_free(m)

    def solve_at(a1, start):
        z = start.copy()
        z[0] = a1 / 2.0
        return _newton(problem, z, free, mean_height, tol=tol, max_iterations=max_iterations)

    c = np.zeros(m + 1, complex)
    c[0] = mean_height
    c[1] = GUESS_SMALL_AMPLITUDE / 2.0
    out = solve_at(GUESS_SMALL_AMPLITUDE, _pack(c, v_n, J_n))
    if out.status != NewtonStatus.CONVERGED:
        raise TravellingRippleError(
            f"travelling_ripple: no small-amplitude ripple at k = {problem.k:.6g} (Newton with a1 = "
            f"{GUESS_SMALL_AMPLITUDE:g} and free J stalled at residual {out.history[-1]:.3g}); "
            "raise --modes (n_modes) or give a guess (API)."
        )
    # Secant iteration on f(a1^2) = J(a1) - J, starting from (0, J_n - J).
    pts = [(0.0, J_n - J, None), (GUESS_SMALL_AMPLITUDE**2, out.z[2 * m + 1] - J, out.z)]
    for _ in range(GUESS_MAX_STEPS):
        (x0, f0, _), (x1, f1, z1) = pts[-2], pts[-1]
        if abs(f1) <= GUESS_FLUX_RTOL * abs(J - J_n) or f1 == 0.0:
            return z1
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        if x2 <= 0:
            raise TravellingRippleError(
                f"travelling_ripple: no ripple of wave number k = {problem.k:.6g} at J = {J:.6g}: the "
                f"small-amplitude branch from the neutral flux J_n(k) = {J_n:.6g} turns away from J "
                "(k outside the existence band); choose --k inside the band or give a guess (API)."
            )
        # Limit growth of a1 per step so that Newton's start stays close.
        x2 = min(x2, 4.0 * x1)
        z2 = None
        for _halving in range(8):
            ratio = np.sqrt(x2 / x1)
            start = z1.copy()
            # Harmonic n scales as a1^n near onset [KBH eq. 31].
            powers = ratio ** np.arange(1, m + 1)
            start[:m] *= powers
            start[m : 2 * m] *= powers
            trial = solve_at(np.sqrt(x2), start)
            if trial.status == NewtonStatus.CONVERGED:
                z2 = trial.z
                break
            x2 = 0.5 * (x1 + x2)
        if z2 is None:
            break
        pts.append((x2, z2[2 * m + 1] - J, z2))
    raise TravellingRippleError(
        f"travelling_ripple: the amplitude continuation from the flat bed at k = {problem.k:.6g} did not "
        f"reach J = {J:.6g} (last J = {pts[-1][1] + J:.6g} at a1 = {np.sqrt(pts[-1][0]):.4g}); the ripple "
        "is far from onset: raise --modes, give a guess (API: a nearby travelling_ripple), or follow the "
        "branch (saltation branch)."
    )


def _guess_vector(guess, n_modes: int, mean_height: float, J: float) -> np.ndarray:
    if isinstance(guess, TravellingRipple):
        c, v = guess.coefficients, guess.phase_velocity
    elif isinstance(guess, tuple) and len(guess) == 2:
        c, v = guess
    else:
        raise TypeError(
            f"guess must be a TravellingRipple or a tuple (coefficients, phase_velocity), got {type(guess).__name__}"
        )
    c = _normalise_phase(_resize(np.asarray(c, dtype=complex), n_modes))
    c[0] = mean_height
    return _pack(c, check_finite("guess phase velocity", v), J)


def _result(
    problem: ComovingProblem, model: SaltationModel, out: _NewtonOutcome, mean_height: float, tol: float
) -> TravellingRipple:
    c, v, _ = _unpack(out.z, mean_height)
    slope = problem.min_landing_slope(out.state) if out.state is not None else float("nan")
    res = out.history[-1] if out.history else float("inf")
    if out.status == NewtonStatus.CONVERGED:
        msg = f"converged in {out.iterations} Newton iterations to residual {res:.2e}"
    else:
        msg = f"Newton {out.status.name.lower().replace('_', ' ')}: residual {res:.2e} > tol {tol:.1e}"
    return TravellingRipple(
        model=model,
        k=problem.k,
        coefficients=c,
        phase_velocity=v,
        residual=res,
        iterations=out.iterations,
        status=out.status,
        message=msg,
        residual_history=tuple(out.history),
        min_landing_slope=slope,
        n_quad=problem.n_quad,
    )


def _failure_message(model: SaltationModel, k: float, n_modes: int, out: _NewtonOutcome, tol: float) -> str:
    hist = ", ".join(f"{h:.2e}" for h in out.history[:12])
    return (
        f"travelling_ripple: Newton for the {model.label} ripple at J = {model.J:.6g}, k = {k:.6g} "
        f"with n_modes = {n_modes} did not reach residual {tol:.1e} ({out.status.name.lower()}; "
        f"residual history {hist}). Move --J closer to onset, raise --modes, give a guess "
        "(a nearby travelling_ripple), or follow the family with continue_branch."
    )


def _solve_fixed(
    model: SaltationModel,
    k: float,
    n_modes: int,
    mean_height: float,
    guess,
    residual_tol: float,
    max_iterations: int,
    n_quad: int | None,
) -> TravellingRipple:
    """Newton at one resolution, from ``guess`` or from the onset continuation (then a short simulation)."""
    problem = ComovingProblem(model, k, n_modes, n_quad)
    free = _standard_free(problem.M)
    if guess is not None:
        z0 = _guess_vector(guess, n_modes, mean_height, model.J)
        out = _newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status != NewtonStatus.CONVERGED:
            raise TravellingRippleError(_failure_message(model, k, n_modes, out, residual_tol))
        return _result(problem, model, out, mean_height, residual_tol)
    onset_error: TravellingRippleError | None = None
    try:
        z0 = _onset_guess(problem, model.J, mean_height, tol=residual_tol, max_iterations=max_iterations)
        z0[2 * problem.M + 1] = model.J
        out = _newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == NewtonStatus.CONVERGED:
            return _result(problem, model, out, mean_height, residual_tol)
        onset_error = TravellingRippleError(_failure_message(model, k, n_modes, out, residual_tol))
    except TravellingRippleError as exc:
        onset_error = exc
    # The branch from the neutral curve need not reach J (it may fold back in J, or the
    # ripple may be far from onset): a short simulation of the full model finds the ripple
    # the dynamics selects at this k, and Newton polishes it.
    sim_guess = _simulation_guess(model, k, n_modes, mean_height)
    if sim_guess is not None:
        z0 = _guess_vector(sim_guess, n_modes, mean_height, model.J)
        out = _newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == NewtonStatus.CONVERGED:
            ripple = _result(problem, model, out, mean_height, residual_tol)
            if ripple.a1 > GUESS_SMALL_AMPLITUDE * SIMULATION_GUESS_MIN_AMPLITUDE:
                return dataclasses.replace(ripple, message=ripple.message + " (started from a short simulation)")
    raise TravellingRippleError(
        f"{onset_error} A short simulation at this k (t <= {SIMULATION_GUESS_T_END:g}) did not give a start either."
    )


def _simulation_guess(model: SaltationModel, k: float, n_modes: int, mean_height: float):
    """(coefficients, phase velocity) of a short simulation from a sine, or None if it decays or fails."""
    from ..simulation import simulate  # the simulator does not import this module: no cycle

    init = np.zeros(n_modes, complex)
    init[0] = mean_height
    init[1] = SIMULATION_GUESS_AMPLITUDE / 2.0
    try:
        run = simulate(model, k, n_modes=n_modes, init=init, t_end=SIMULATION_GUESS_T_END)
    except (SaltationError, FloatingPointError):
        return None
    v = run.diagnostics["phase_velocity"]
    if not (run.final_coefficients.size > 1 and abs(run.final_coefficients[1]) > 0 and np.isfinite(v)):
        return None
    return run.final_coefficients, float(v)


def resolution_error(coarse: TravellingRipple, fine: TravellingRipple) -> float:
    """Error estimate of ``coarse`` from the same ripple at a finer resolution ``fine``.

    ``ERROR_SAFETY * max(|da1| / a1, |dv| / max(|v|, 1))``, never below
    ``ERROR_FLOOR`` (round-off). With ``fine`` at twice the modes, the error of
    ``coarse`` is ``|da1|`` to within a factor ``1 - 2^-p`` for convergence of any
    order ``p >= 1`` (spectral for smooth ripples, algebraic beyond a fold), so
    the estimate bounds it with room to spare (tests/test_adaptive.py checks it
    against a run at four times the modes).
    """
    difference = relative_difference(coarse.a1, coarse.phase_velocity, fine.a1, fine.phase_velocity)
    return float(max(ERROR_SAFETY * difference, ERROR_FLOOR))


def refine(ripple: TravellingRipple, n_modes: int | None = None) -> TravellingRipple:
    """The same ripple solved at ``n_modes`` (default twice its modes), started from it."""
    n = 2 * ripple.n_modes if n_modes is None else check_integer("n_modes", n_modes, minimum=3)
    n_quad = None if ripple.n_quad in (0, quadrature_size(ripple.n_modes)) else 2 * ripple.n_quad
    return _solve_fixed(
        ripple.model, ripple.k, n, ripple.mean_height, ripple, NEWTON_TOL, NEWTON_MAX_ITERATIONS, n_quad
    )


def travelling_ripple(
    model: str | SaltationModel,
    k: float,
    *,
    J: float | None = None,
    n_modes: int | None = None,
    tol: float = DEFAULT_ACCURACY,
    max_modes: int = ADAPTIVE_MAX_MODES,
    mean_height: float = 0.0,
    guess: TravellingRipple | tuple[np.ndarray, float] | None = None,
    residual_tol: float = NEWTON_TOL,
    max_iterations: int = NEWTON_MAX_ITERATIONS,
    n_quad: int | None = None,
) -> TravellingRipple:
    """The travelling ripple of wave number ``k`` of the full model [KBH eq. 8].

    Solves :math:`\\mathrm{rhs}(C) + i\\kappa_m v C_m = 0` for the coefficients C and
    the phase velocity v by Newton's method with the exact Jacobian, the mean
    height fixed and the phase fixed by Im C_1 = 0.

    The resolution is adaptive: from ``ADAPTIVE_START_MODES`` modes, the ripple is
    solved again at twice the modes (started from the coarser one), and the
    modes are doubled until :func:`resolution_error` of the coarser solution is
    at most ``tol``; the coarser solution is returned with that
    ``error_estimate`` (so the estimate is sharp, not a bound on a better
    answer). ``n_modes`` forces the size (the estimate is then computed when
    first asked for).

    Parameters
    ----------
    model : SaltationModel or name
        Saltation relation with its flux J (a name needs ``J``).
    k : float
        Ripple wave number (1/L0), > 0; the period is 2 pi / k.
    J : float, optional
        Flux; replaces the model's.
    n_modes : int, optional
        Force this many coefficients c_0..c_{n_modes-1} (>= 3); default adaptive.
    tol : float
        Requested relative accuracy of a1 and v (see :func:`resolution_error`).
    max_modes : int
        Most modes the adaptive resolution may use.
    mean_height : float
        Mean height C_0 (units of L0/b); irrelevant for the symmetric relation.
    guess : TravellingRipple or (coefficients, phase_velocity), optional
        Newton's start (any number of modes; phase normalised). By default a
        short continuation in amplitude from the flat bed's linear mode, and if
        that does not reach J, a short simulation at this k.
    residual_tol : float
        Max-norm of the residual at which Newton stops.
    max_iterations : int
        Newton iterations before giving up.
    n_quad : int, optional
        Quadrature points in xi (only with ``n_modes``).

    Returns
    -------
    TravellingRipple
        With ``n_modes`` and ``error_estimate``; its message says whether ``tol`` was met.

    Raises
    ------
    TravellingRippleError
        If Newton does not converge; the message gives the residual history.
    """
    model = get_model(model, J) if (J is not None or not isinstance(model, SaltationModel)) else model
    k = check_positive("k", k)
    mean_height = check_finite("mean_height", mean_height)
    tol = check_positive("tol", tol)
    residual_tol = check_positive("residual_tol", residual_tol)
    max_iterations = check_integer("max_iterations", max_iterations)
    max_modes = check_integer("max_modes", max_modes, minimum=2 * ADAPTIVE_START_MODES)
    if n_modes is not None:
        n_modes = check_integer("n_modes", n_modes, minimum=3)
        return _solve_fixed(model, k, n_modes, mean_height, guess, residual_tol, max_iterations, n_quad)
    if n_quad is not None:
        raise ValueError("n_quad needs n_modes: the adaptive resolution sets the quadrature with the modes")
    n = ADAPTIVE_START_MODES
    coarse = _solve_fixed(model, k, n, mean_height, guess, residual_tol, max_iterations, None)
    while True:
        fine = _solve_fixed(model, k, 2 * n, mean_height, coarse, residual_tol, max_iterations, None)
        err = resolution_error(coarse, fine)
        if err <= tol or 4 * n > max_modes:
            break
        coarse, n = fine, 2 * n
    if err <= tol:
        note = f"; resolved with {n} modes to an estimated relative error {err:.1e} <= tol {tol:.1e}"
    else:
        note = (
            f"; NOT resolved to tol {tol:.1e}: estimated relative error {err:.1e} with {n} modes "
            f"(the most that max_modes = {max_modes} allows with its check at {2 * n}); raise --max-modes "
            "or loosen --tol"
        )
    return dataclasses.replace(coarse, message=coarse.message + note, estimate=err, tol=tol)
