"""The comoving problem of a travelling ripple :math:`h = H(x - vt)`: state, unknowns, residual, exact Jacobian.

In the comoving frame a ripple is a fixed point: with :math:`h = H(x - vt)` every
coefficient rotates as :math:`\\dot c_m = -i\\kappa_m v c_m`, so (C, v) solves

.. math:: R_m(C, v) = \\mathrm{rhs}_m(C) + i\\kappa_m v C_m = 0, \\qquad m = 1..M,

where rhs is the model's right-hand side of [KBH eq. 8] (creep symbol plus the
gain :math:`(J/N_q)\\sum_j e^{-i\\kappa_m T_j}` minus J). The unknowns are the
real vector z = [Re C_1..C_M, Im C_1..C_M, v, J] (:func:`pack_unknowns`,
:func:`unpack_unknowns`); the mean :math:`C_0` is fixed (it is conserved), and a
solve frees a subset of z (:func:`standard_free`: the phase fixed by
:math:`\\mathrm{Im}\\,C_1 = 0` and J fixed; :func:`amplitude_free`: Re C_1
prescribed and J free), as many unknowns as the real equations
(:func:`real_rows`).

The Jacobian is exact: a change :math:`\\delta c` moves the landing points by
:meth:`SaltationModel.landing_sensitivity` (NO: :math:`\\delta T = \\delta h(\\xi)`;
symmetric: :math:`(\\delta h(\\xi) - \\delta h(T))/(1 + h'(T))`), and
:math:`\\delta G_m = (J/N_q)\\sum_j (-i\\kappa_m) e^{-i\\kappa_m T_j}\\,\\delta T_j`; all
2M Fourier directions are handled at once as matrices. A general law
(:class:`~saltation.models.SaltationLaw` with a takeoff rate, slopes or a hop
distribution) takes :meth:`ComovingProblem.general_jacobian`, built from the
law's coefficients.

The landing points come from the model's own :meth:`SaltationModel.landing_points`
on a :class:`~saltation.PeriodicProfile` (whose phases at the landing points the
state keeps), and an implicit relation (``model.implicit_landing``) is
warm-started from the previous iterate's landing points
(:meth:`ComovingProblem.state`). The Newton solver (``_newton.py`` here), and in
:mod:`saltation.travelling` the continuation and the Floquet-Bloch operator, all
consume this module. ``tests/test_travelling.py`` checks that
:meth:`ComovingProblem.residual` equals ``model.rhs + i kappa v C`` and that warm
and cold landing maps agree.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import cast

import numpy as np

from .._fourier import PeriodicProfile, wavenumbers
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..models import LandingPointError, SaltationLaw, SaltationModel
from ..models._base import min_landing_slope, quadrature_size
from ._result import TravellingRipple

__all__ = [
    "ComovingProblem",
    "CreepTerms",
    "LandingState",
    "LawTerms",
    "NewtonOutcome",
    "amplitude_free",
    "grid_phases",
    "landing_sensitivity_coefficients",
    "pack_unknowns",
    "real_rows",
    "standard_free",
    "unpack_unknowns",
]


@functools.lru_cache(maxsize=32)
def grid_phases(n_modes: int, n_quad: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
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


def _landing_pair_sums(p: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    r"""``p.real @ D`` and ``p.imag @ D`` for :math:`D_{jm'} = b_j\,(2\cos\theta_{m'j}, -2\sin\theta_{m'j})`.

    ``p`` are the powers :math:`e^{i\theta_{mj}}` at the landing points (n_modes, n_quad),
    m = 0..M, with :math:`\theta_{mj}` linear in m; ``b`` the landing points' response to
    the height there. A product of two powers is the power of the sum or difference of
    their orders, so every entry is a half-sum of two of the weighted sums
    :math:`S_q = \sum_j b_j e^{i\theta_{qj}}`, q = -2M..2M. Computing the 4M + 1 sums is
    O(M N_q) instead of the product's O(M^2 N_q): measured, the symmetric relation's
    Jacobian at 256 modes 17.8 ms -> 5 ms.
    """
    n = p.shape[0]
    # S_q for q = 0..2M: the powers themselves, then e^{i theta_{M+r}} = p_M p_r for r = 1..M
    s_pos = np.concatenate([p @ b, (p[1:] * p[n - 1]) @ b])
    s_all = np.concatenate([s_pos[:0:-1].conj(), s_pos])  # q = -2M..2M; S_{-q} = conj(S_q)
    m = np.arange(n)[:, None]
    mp = np.arange(1, n)[None, :]
    plus = s_all[m + mp + 2 * (n - 1)]
    minus = s_all[m - mp + 2 * (n - 1)]  # S_{m - m'}; S_{m' - m} is its conjugate
    # 2 cos cos, -2 cos sin, 2 sin cos, -2 sin sin, each from the sums of the order's sum and difference
    re = np.concatenate([(plus + minus).real, -(plus.imag - minus.imag)], axis=1)
    im = np.concatenate([(plus + minus).imag, -(minus.real - plus.real)], axis=1)
    return re, im


@dataclass
class LawTerms:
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
class CreepTerms:
    """A law's nonlinear creep flux on the takeoff grid (:meth:`~saltation.models.SaltationLaw.creep_flux`).

    ``h_x`` the slope, ``q_h``, ``q_p`` the flux's partial derivatives by h and
    h_x at the grid points, ``flux`` the Fourier coefficients of
    :math:`-\\partial_x q_{nl}` (m = 0..M), pseudo-spectral on that grid.
    """

    h_x: np.ndarray
    q_h: np.ndarray
    q_p: np.ndarray
    flux: np.ndarray


@dataclass
class LandingState:
    """Landing map of one profile, shared by the residual and the Jacobian."""

    c: np.ndarray
    landing: np.ndarray
    profile: PeriodicProfile
    powers: np.ndarray  # e^{+i kappa_m T_j}, modes-major, shape (n_modes, n_quad)
    xi: np.ndarray
    k: float
    h_xi: np.ndarray
    _density: np.ndarray | None = None
    _sensitivity: tuple[np.ndarray, np.ndarray] | None = None
    law: LawTerms | None = None
    creep: CreepTerms | None = None

    @property
    def phases(self) -> np.ndarray:
        """:math:`e^{-i\\kappa_m T_j}`, points-major, shape (n_quad, n_modes)."""
        return self.powers.T.conj()

    @property
    def min_landing_slope(self) -> float:
        """Minimum of dT/dxi over the takeoff points (``min_landing_slope``)."""
        return min_landing_slope(self.xi, self.landing, 2.0 * np.pi / self.k)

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
        Quadrature points in xi (default ``quadrature_size``).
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
        self.xi_phases, self.xi_powers, self.xi_directions = grid_phases(self.n_modes, self.n_quad)
        self._rows = np.arange(1, self.n_modes)
        self._warm = model.implicit_landing
        # A general law that needs more than the pushforward of a uniform takeoff by a
        # landing map with (a, b) response takes the generic Jacobian (general_jacobian).
        self.general = not (model.uniform_takeoff and model.deterministic and not model.slope_dependent)
        #: Whether the law has a nonlinear creep flux (then every state carries its CreepTerms).
        self.creep_flux = model.nonlinear_creep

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
        profile = PeriodicProfile(c, self.length)
        h_xi = (profile.weights(0) @ self.xi_powers).real
        landing = None
        if guess is not None and self._warm and guess.landing.shape == self.xi.shape and guess.c.shape == c.shape:
            # First-order prediction from the nearby state (at this k or another): its error is
            # second order in the change, so one safeguarded Newton step usually meets the tolerance.
            start = self._predict_landing(guess, profile, h_xi)

            try:
                landing = self.model.landing_points(self.xi, h_xi, profile, guess=start)
            except (LandingPointError, FloatingPointError):
                profile = PeriodicProfile(c, self.length)
        if landing is None:
            landing = self.model.landing_points(self.xi, h_xi, profile)
        powers = profile.powers(landing)
        state = LandingState(c=c, landing=landing, profile=profile, powers=powers, xi=self.xi, k=self.k, h_xi=h_xi)
        if self.general:
            state.law = self._law_terms(state)
        if self.creep_flux:
            state.creep = self._creep_terms(state)
        return state

    def _creep_terms(self, s: LandingState) -> CreepTerms:
        """The law's creep flux at the state ``s``, on the takeoff grid (see :class:`CreepTerms`)."""
        model = cast(SaltationLaw, self.model)  # only a law declares a creep flux
        h_x = (s.profile.weights(1) @ self.xi_powers).real
        q, q_h, q_p = (np.broadcast_to(np.asarray(v, float), h_x.shape) for v in model.creep_flux(s.h_xi, h_x))
        # -d/dx q: the trapezoid rule on the grid, exact up to aliasing (SaltationLaw.creep_flux_coefficients)
        flux = (-1j / self.n_quad) * self.kappa * np.fft.rfft(q)[: self.n_modes]
        return CreepTerms(h_x=h_x, q_h=q_h, q_p=q_p, flux=flux)

    def creep_jacobian(self, s: LandingState) -> np.ndarray:
        r"""Exact derivative of the creep flux's coefficients by the real directions, (n_modes, 2M).

        :math:`\delta F_m = -i\kappa_m (1/N_q)\sum_j e^{-i\kappa_m\xi_j}
        (q_h\,\delta h + q_p\,\delta h')(\xi_j)`, with the directions' values and
        slopes on the takeoff grid.
        """
        t = s.creep
        assert t is not None
        d_q = t.q_h[:, None] * self.xi_directions + t.q_p[:, None] * self._xi_slope_directions
        # sum_j e^{-i kappa_m xi_j} d_q[j] for every direction at once: an FFT down the grid (measured, state
        # and Jacobian of the critical-slope creep at 128 modes: 4.9 ms with the phase matrix, 3.0 ms so; NO 2.7 ms)
        return (-1j / self.n_quad) * self.kappa[:, None] * np.fft.rfft(d_q, axis=0)[: self.n_modes]

    def creep_k_derivative(self, s: LandingState) -> np.ndarray:
        r"""Exact derivative of the creep flux's coefficients by k at fixed C.

        On the takeoff grid :math:`\kappa_m\xi_j = 2\pi mj/N_q` and h do not
        depend on k, the slope does (:math:`h' \propto k`), so with
        :math:`F_m = -i\kappa_m\hat q_m`:
        :math:`\partial_k F_m = F_m/k - i\kappa_m (1/N_q)\sum_j e^{-i\kappa_m\xi_j} q_p h'_j/k`.
        """
        t = s.creep
        assert t is not None
        dq = np.fft.rfft(t.q_p * t.h_x)[: self.n_modes] / self.n_quad
        return (t.flux - 1j * self.kappa * dq) / self.k

    def _law_terms(self, s: LandingState) -> LawTerms:
        """The general law's pieces at the state ``s`` (see :class:`LawTerms`)."""
        model = cast(SaltationLaw, self.model)  # only a law declares the parts that make it general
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
        return LawTerms(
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

    def _grid_product(self, w: np.ndarray) -> np.ndarray:
        r"""``w @ self.xi_directions`` for real rows ``w`` (.., n_quad), by a real FFT along the grid.

        On the takeoff grid the directions are :math:`2\cos(2\pi mj/N_q)` and
        :math:`-2\sin(2\pi mj/N_q)`, twice the real and imaginary parts of the DFT's
        kernel: O(N_q log N_q) per row instead of O(N_q M).
        """
        f = np.fft.rfft(w, axis=-1)[..., 1 : self.n_modes]
        return np.concatenate([2.0 * f.real, 2.0 * f.imag], axis=-1)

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

    def _predict_landing(self, guess: LandingState, profile: PeriodicProfile, h_xi: np.ndarray) -> np.ndarray:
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
        start = guess.landing + a * (h_xi - guess.h_xi) + b * dh_t
        if self.k == guess.k:
            return start
        dk_rel = (self.k - guess.k) / guess.k
        slope_t = guess.profile(guess.landing, 1)
        return start + dk_rel * (-guess.xi + b * slope_t * excess)

    def residual(self, s: LandingState, v: float, J: float) -> np.ndarray:
        """:math:`\\mathrm{rhs}(C) + i\\kappa v C` (complex, m = 0..M) [KBH eq. 8]."""
        out = self.creep * s.c + J * s.density + 1j * v * self.kappa * s.c
        if s.creep is not None:
            out += s.creep.flux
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
        # dT for every real direction: a dh(xi) on the grid, plus b dh(T) at the landing points
        # (Re c_m -> 2 cos(kappa_m T), Im c_m -> -2 sin(kappa_m T)); then
        # sum_j (-i kappa_m) e^{-i kappa_m T_j} dT_j, in real arithmetic (dT is real).
        # The grid part is an FFT down the grid (_grid_product), not a product with the
        # (n_quad, 2M) directions: measured, the NO Jacobian at 512 modes 104 ms -> 18 ms.
        re = self._grid_product(p.real * a)
        im = self._grid_product(p.imag * a)
        if np.any(b):
            re_b, im_b = _landing_pair_sums(p, b)
            re += re_b
            im += im_b
        scale = (J / self.n_quad) * self.kappa[:, None]
        d_c = scale * (-im - 1j * re)
        return self._finish_jacobian(s, d_c, v)

    def _finish_jacobian(self, s: LandingState, d_c: np.ndarray, v: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Add the creep and comoving diagonal to the gain part ``d_c``; the v and J columns."""
        diagonal = self.creep[1:] + 1j * v * self.kappa[1:]
        if s.creep is not None:
            d_c = d_c + self.creep_jacobian(s)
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
        out = self._creep_slope * m * s.c + 1j * v * m * s.c + gain
        return out + self.creep_k_derivative(s) if s.creep is not None else out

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


def pack_unknowns(c: np.ndarray, v: float, J: float) -> np.ndarray:
    """The real unknowns z = [Re c_1..c_M, Im c_1..c_M, v, J] of coefficients ``c`` (c_0 is dropped: it is fixed)."""
    return np.concatenate([c[1:].real, c[1:].imag, [v, J]])


def unpack_unknowns(z: np.ndarray, mean_height: float) -> tuple[np.ndarray, float, float]:
    """(c, v, J) from the real unknowns ``z`` of :func:`pack_unknowns`, with c_0 = ``mean_height``."""
    m = (z.size - 2) // 2
    c = np.empty(m + 1, complex)
    c[0] = mean_height
    c[1:] = z[:m] + 1j * z[m : 2 * m]
    return c, float(z[2 * m]), float(z[2 * m + 1])


def real_rows(r: np.ndarray) -> np.ndarray:
    """Re and Im of the equations m = 1..M (m = 0 holds identically: mass is conserved)."""
    return np.concatenate([r[1:].real, r[1:].imag], axis=0)


@functools.lru_cache(maxsize=64)
def standard_free(m: int) -> np.ndarray:
    """Re c_1..c_M, Im c_2..c_M, v (phase condition Im c_1 = 0; J fixed); read-only (cached)."""
    out = np.concatenate([np.arange(m), np.arange(m + 1, 2 * m), [2 * m]])
    out.flags.writeable = False
    return out


def amplitude_free(m: int) -> np.ndarray:
    """Re c_2..c_M, Im c_2..c_M, v, J (Re c_1 = a1/2 prescribed)."""
    return np.concatenate([np.arange(1, m), np.arange(m + 1, 2 * m), [2 * m, 2 * m + 1]])


@dataclass
class NewtonOutcome:
    """The end of a Newton solve of the comoving problem (the Newton solver's, or a continuation corrector's).

    Attributes
    ----------
    z : ndarray
        The real unknowns (:func:`pack_unknowns`) at the last iterate.
    history : list of float
        Max-norm of the residual at each iterate.
    status : Outcome
    state : LandingState or None
        The landing map at ``z`` (None when the landing map failed).
    iterations : int
    """

    z: np.ndarray
    history: list[float]
    status: Outcome
    state: LandingState | None
    iterations: int

    def to_ripple(
        self, problem: ComovingProblem, model: SaltationModel, mean_height: float, tol: float
    ) -> TravellingRipple:
        """The :class:`TravellingRipple` of this outcome (``tol``: the Newton tolerance, for the message)."""
        c, v, _ = unpack_unknowns(self.z, mean_height)
        slope = self.state.min_landing_slope if self.state is not None else float("nan")
        res = self.history[-1] if self.history else float("inf")
        if self.status == Outcome.CONVERGED:
            msg = f"converged in {self.iterations} Newton iterations to residual {res:.2e}"
        else:
            msg = f"Newton {self.status.name.lower().replace('_', ' ')}: residual {res:.2e} > tol {tol:.1e}"
        return TravellingRipple(
            model=model,
            k=problem.k,
            coefficients=c,
            phase_velocity=v,
            residual=res,
            iterations=self.iterations,
            status=self.status,
            message=msg,
            residual_history=tuple(self.history),
            min_landing_slope=slope,
            n_quad=problem.n_quad,
        )
