"""Floquet–Bloch stability of travelling ripples in the comoving frame.

A perturbation of a ripple H of period l is :math:`\\delta h = e^{\\lambda t}
e^{i\\mu x} p(x)` with p l-periodic, :math:`\\mu` in the Brillouin zone
:math:`(-k/2, k/2]`. In Fourier modes :math:`K_n = \\kappa_n + \\mu`,
:math:`n = -N..N`, the linearised comoving operator is

.. math:: B_{mn}(\\mu) = \\delta_{mn}\\,[C(K_m) + i K_m v]
   + \\frac{J}{N_q}\\sum_j (-iK_m)\\, e^{-iK_m T_j}\\, \\delta T_j^{(n)},

with C the creep symbol and :math:`\\delta T^{(n)}` the landing-point change
(:meth:`SaltationModel.landing_sensitivity`) for the complex direction
:math:`\\delta h = e^{iK_n x}`, evaluated at the takeoff points and at the landing
points. The gain is the density of landing points, so this is the exact
linearisation of [KBH eq. 8] on the whole line; the integrand is l-periodic and
the trapezoid rule in :math:`\\xi` stays spectral. At :math:`\\mu = 0` two
eigenvalues vanish: translation (eigenvector H') and the mean height (mass
conservation); they are excluded from the growth rate.

The spectrum at :math:`-\\mu` is the conjugate of that at :math:`\\mu`, so
:math:`\\mu \\in [0, k/2]` suffices. This replaces the leading-order sideband
analysis of the paper's Appendix [KBH eqs. A-2 to A-13] by the full problem.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.polynomial import chebyshev
from scipy import linalg, optimize

from .._ripple import ComovingProblem, LandingState, TravellingRipple
from .._validation import check_integer, check_positive
from ..limits import bloch_memory, check_count, check_memory
from ._result import BlochStability

__all__ = ["bloch_matrices", "bloch_stability", "mu_grid"]

#: Safety factor on the neutral-mode defect: growth rates below it times the
#: defect (how far the translation and mean eigenvalues at mu = 0 are from 0,
#: the discretisation error of the operator) count as zero.
DEFECT_FACTOR = 10.0
#: Default number of Bloch wave numbers on [0, k/2]: 0 and a geometric grid.
N_MU = 24
#: The geometric mu grid starts at this times a1 k: near onset the sideband
#: instability lives at mu = O(a1 k) [KBH eq. A-13, Q = 2 q'^2 / (k_c M)^2].
MU_MIN_FACTOR = 1e-2
#: Growth rates below this count as zero (eigenvalue round-off).
GROWTH_TOL = 1e-9
#: Relative tolerance in mu of the refinement of the most unstable mu.
MU_XTOL = 1e-5
#: Chebyshev nodes in mu of the Taylor coefficients of B(mu) about mu = 0 (even: no node at 0).
N_TAYLOR = 24
#: Their half-width, a fraction of k: B(mu) is entire in mu, and over this interval a polynomial of
#: degree N_TAYLOR - 1 reproduces it to round-off (the error is estimated at half the width).
TAYLOR_RADIUS = 0.1
#: Bloch matrices built and solved at once: their memory (limits.bloch_memory) is that of
#: a few, whatever n_mu, and a progress bar or a time limit is consulted after each batch.
SPECTRUM_BATCH = 4


class BlochOperator:
    """Precomputed pieces of B(mu) for one ripple.

    With :math:`\\delta T_j = a_j\\,\\delta h(\\xi_j) + b_j\\,\\delta h(T_j)`
    (``landing_sensitivity_coefficients``) and :math:`K_n = \\kappa_n + \\mu`,
    the gain part of :math:`B_{mn}` is :math:`(J/N_q)(-iK_m)` times

    .. math:: \\sum_j e^{-i\\kappa_m T_j}\\,a_j e^{i\\mu(\\xi_j - T_j)}\\,e^{i\\kappa_n \\xi_j}
       + \\sum_j e^{-i\\kappa_m T_j}\\,b_j\\,e^{i\\kappa_n T_j}:

    the second sum does not depend on mu and is computed once; the first is one
    matrix product per mu with the phases on the takeoff grid.
    """

    def __init__(self, ripple: TravellingRipple, n_bloch_modes: int, state: LandingState | None = None) -> None:
        problem = ComovingProblem(ripple.model, ripple.k, ripple.n_modes, ripple.n_quad or None)
        # A solver that has the ripple's landing map (a continuation) passes it in.
        s = problem.state(ripple.coefficients) if state is None else state
        nb = min(n_bloch_modes, problem.M)
        n = np.arange(-nb, nb + 1)
        self.nb = nb
        self.on_batch: Callable[[int], None] | None = None
        self.model = ripple.model
        self.J = ripple.model.J
        self.v = ripple.phase_velocity
        self.k = ripple.k
        self.problem = problem
        self.state = s
        self.kappa = n * ripple.k
        idx = np.abs(n)
        # e^{i kappa_n x} at the takeoff and landing points for n = -N..N, points by modes.
        xi_powers = problem.xi_powers[idx].T
        self.p_xi = np.where(n >= 0, xi_powers, xi_powers.conj())
        t_powers = s.powers[idx].T
        self.p_t = np.where(n >= 0, t_powers, t_powers.conj())
        self._p_t_adjoint = np.ascontiguousarray(self.p_t.conj().T)  # (modes, points)
        self._general = problem.general
        self._creep = None
        if s.creep is not None:
            # A creep flux q(h, h'): (1/N_q) sum_j e^{-i kappa_m xi_j} (q_h, q_p)_j e^{i kappa_n xi_j}, fixed in mu.
            adjoint = self.p_xi.conj().T
            nq = problem.n_quad
            self._creep = (
                adjoint @ (s.creep.q_h[:, None] * self.p_xi) / nq,
                adjoint @ (s.creep.q_p[:, None] * self.p_xi) / nq,
            )
        if self._general:
            # A general law (takeoff rate, slopes, hop distribution): the whole sum per mu.
            self._xi = problem.xi
            self._landing = s.landing
            self._diag = np.arange(self.kappa.size)
            return
        a, b = problem.sensitivity(s)
        self._a = a
        self._drift = problem.xi - s.landing
        self._fixed = self._p_t_adjoint @ (b[:, None] * self.p_t) if np.any(b) else None
        self._diag = np.arange(self.kappa.size)

    def _general_matrix(self, mu: float) -> np.ndarray:
        r"""B(mu) of a general law: with :math:`K_n = \kappa_n + \mu`,

        .. math:: B_{mn} = \delta_{mn}[C(K_m) + iK_m v] + \frac{J}{N_q}\sum_j
           \Big[N_j e^{-iK_m\xi_j}\chi_L(K_m, L_j)\,\delta L_j^{(n)}
           + e^{-iK_m\xi_j}(\chi(K_m, L_j) - 1)\,\delta N_j^{(n)}\Big],

        :math:`\delta L^{(n)} = (a + ia_1K_n)e^{iK_n\xi} + (b + ib_1K_n)e^{iK_nT}`,
        :math:`\delta N^{(n)} = (n_0 + in_1K_n)e^{iK_n\xi}` (the law's coefficients).
        """
        t = self.state.law
        assert t is not None
        model = self.model
        wave = self.kappa + mu
        xi, landing = self._xi, self._landing
        back = np.exp(-1j * np.multiply.outer(wave, xi))  # e^{-i K_m xi_j}, (N, nq)
        chi, chi_l = model.hop_characteristic(wave[:, None], (landing - xi)[None, :])  # type: ignore[attr-defined]
        fwd_xi = back.conj().T  # e^{i K_n xi_j}, (nq, N)
        fwd_t = np.exp(1j * np.multiply.outer(landing, wave))
        d_landing = (t.a[:, None] + 1j * t.a1[:, None] * wave[None, :]) * fwd_xi
        if np.any(t.b) or np.any(t.b1):
            d_landing = d_landing + (t.b[:, None] + 1j * t.b1[:, None] * wave[None, :]) * fwd_t
        out = (back * chi_l * t.rate[None, :]) @ d_landing
        if np.any(t.n0) or np.any(t.n1):
            d_rate = (t.n0[:, None] + 1j * t.n1[:, None] * wave[None, :]) * fwd_xi
            out += (back * (chi - 1.0)) @ d_rate
        out *= self.J / self.problem.n_quad
        out[self._diag, self._diag] += model.creep_symbol(wave) + 1j * self.v * wave
        if self._creep is not None:
            out += self._creep_matrix(wave[None, :])[0]
        return out

    def _creep_matrix(self, wave: np.ndarray) -> np.ndarray:
        r"""The creep flux's part of B(mu), ``wave`` = :math:`K` of shape (n_mu, N): (n_mu, N, N).

        :math:`\delta(-\partial_x q) = -\partial_x(q_h\,\delta h + q_p\,\delta h')`; for
        :math:`\delta h = e^{iK_n x}` its :math:`e^{iK_m x}` component is
        :math:`-iK_m (1/N_q)\sum_j e^{-i(\kappa_m - \kappa_n)\xi_j}(q_h + iK_n q_p)_j`
        (mu cancels in the phase: the sum is mu-independent, the factors are not).
        """
        assert self._creep is not None
        q_h, q_p = self._creep
        return (-1j * wave)[:, :, None] * (q_h[None] + 1j * q_p[None] * wave[:, None, :])

    def matrices(self, mu: np.ndarray) -> np.ndarray:
        mu = np.atleast_1d(np.asarray(mu, dtype=float))
        if self._general:
            return np.stack([self._general_matrix(float(x)) for x in mu])
        nq = self.problem.n_quad
        weight = self._a * np.exp(1j * np.multiply.outer(mu, self._drift))  # (n_mu, nq)
        sums = self._p_t_adjoint @ (weight[:, :, None] * self.p_xi)  # (n_mu, N, N)
        if self._fixed is not None:
            sums += self._fixed
        wave = self.kappa[None, :] + mu[:, None]  # (n_mu, N)
        gain = ((-1j * self.J / nq) * wave)[:, :, None] * sums
        gain[:, self._diag, self._diag] += self.model.creep_symbol(wave) + 1j * self.v * wave
        if self._creep is not None:
            gain += self._creep_matrix(wave)
        return gain

    def spectrum(self, mu: np.ndarray) -> np.ndarray:
        """Eigenvalues at each mu, sorted by decreasing real part.

        The matrices are built and solved :data:`SPECTRUM_BATCH` at a time (the memory of a
        few matrices, whatever the number of mu); ``on_batch`` (if set) is called after each.
        """
        mu = np.atleast_1d(np.asarray(mu, dtype=float))
        parts = []
        for start in range(0, mu.size, SPECTRUM_BATCH):
            lam = np.linalg.eigvals(self.matrices(mu[start : start + SPECTRUM_BATCH]))
            order = np.argsort(-lam.real, axis=-1)
            parts.append(np.take_along_axis(lam, order, axis=-1))
            if self.on_batch is not None:
                self.on_batch(lam.shape[0])
        return np.concatenate(parts) if parts else np.zeros((0, 2 * self.nb + 1), complex)

    def taylor(self, radius: float, n: int = N_TAYLOR) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        r"""Taylor coefficients :math:`A_0, A_1, A_2` of :math:`A(\mu) = D^{-1} B(\mu) D` about mu = 0.

        :math:`D = \mathrm{diag}(1, .., \mu, .., 1)` scales the mean mode (n = 0): its row of B
        carries the factor :math:`K_0 = \mu` (mass conservation) and is divided by it, its column
        multiplied. At mu = 0, B has a Jordan block (a change of the mean height changes the
        ripple's speed, so it feeds the translation mode); A has a semisimple double zero
        instead, and the same eigenvalues for mu != 0. The coefficients come from the
        Chebyshev interpolant of A on [-radius, radius] at ``n`` nodes (none at 0): B is entire
        in mu, so the interpolant's only error is round-off, amplified by radius^-order.
        """
        x = np.cos(np.pi * (np.arange(n) + 0.5) / n)
        mu = radius * x
        a = self.matrices(mu)
        c0 = self.nb  # the mean mode n = 0
        a[:, c0, :] /= mu[:, None]
        a[:, :, c0] *= mu[:, None]
        size = a.shape[1]
        coef = chebyshev.chebfit(x, a.reshape(n, -1), n - 1)
        out = [chebyshev.chebval(0.0, chebyshev.chebder(coef, j) if j else coef) / radius**j for j in range(3)]
        return out[0].reshape(size, size), out[1].reshape(size, size), 0.5 * out[2].reshape(size, size)

    def long_wave(self, radius: float, n: int = N_TAYLOR) -> tuple[np.ndarray, np.ndarray, float]:
        r"""The two neutral eigenvalues' expansion :math:`\lambda = \nu\mu + \lambda_2\mu^2 + O(\mu^3)`.

        Degenerate perturbation theory of :meth:`taylor`'s A about its double zero: with R, L
        the right and left bases of the zero eigenspace (LR = I) and S the reduced resolvent
        of :math:`A_0` on its complement, the 2x2 effective operator is
        :math:`\mu L A_1 R + \mu^2 (L A_2 R - L A_1 S A_1 R)`; :math:`\nu` are the
        eigenvalues of :math:`M_1 = L A_1 R` and :math:`\lambda_2 = \ell M_2 r / \ell r`
        with :math:`\ell, r` its left and right eigenvectors. Returns ``(nu, lambda2, defect)``,
        ``defect`` the larger of the two zero eigenvalues' distance from 0 (the operator's
        discretisation error).
        """
        a0, a1, a2 = self.taylor(radius, n)
        w, vr = linalg.eig(a0)
        zero = np.argsort(np.abs(w))[:2]
        rest = np.setdiff1d(np.arange(w.size), zero)
        vl = np.linalg.inv(vr)  # rows: the left eigenvectors, normalised against vr
        right, left = vr[:, zero], vl[zero]
        resolvent = vr[:, rest] @ (vl[rest] / w[rest, None])
        m1 = left @ a1 @ right
        m2 = left @ a2 @ right - left @ a1 @ resolvent @ a1 @ right
        nu, ell, r = linalg.eig(m1, left=True, right=True)
        lam2 = np.einsum("ij,ik,kj->j", ell.conj(), m2, r) / np.einsum("ij,ij->j", ell.conj(), r)
        return nu, lam2, float(np.abs(w[zero]).max())

    @staticmethod
    def growth(mu: np.ndarray, lam: np.ndarray) -> tuple[np.ndarray, float]:
        """Largest Re(lambda) without the two neutral modes at mu = 0, and their defect."""
        out = lam.real.max(axis=-1)
        defect = 0.0
        for i in np.flatnonzero(np.asarray(mu) == 0.0):
            order = np.argsort(np.abs(lam[i]))
            out[i] = lam[i, order[2:]].real.max()
            defect = max(defect, float(np.abs(lam[i, order[:2]]).max()))
        return out, defect


def mu_grid(ripple: TravellingRipple, n_mu: int = N_MU) -> np.ndarray:
    """Bloch wave numbers of :func:`bloch_stability`: 0 and a geometric grid up to k/2."""
    n_mu = check_count("n_mu", n_mu)
    top = 0.5 * ripple.k
    low = min(MU_MIN_FACTOR * max(ripple.a1, 1e-6) * ripple.k, 1e-2 * top)
    return np.concatenate([[0.0], np.geomspace(low, top, n_mu - 1)])


def _top(op: BlochOperator, mu: float) -> float:
    """Largest Re(lambda) at one mu > 0."""
    return float(op.spectrum(np.array([mu]))[0, 0].real)


def _max_scaled(
    op: BlochOperator, mu: np.ndarray, growth: np.ndarray, k: float, refine: bool
) -> tuple[float, float, bool]:
    """Largest growth / mu^2 over the grid, refined between its neighbours: ``(mu, value, refined)``.

    growth / mu^2 stays finite as mu -> 0 on the phase and mean branches, so its
    sign decides long-wave (Eckhaus) and finite-mu sideband instability alike.
    """
    scaled = growth[1:] / mu[1:] ** 2
    j = int(np.argmax(scaled)) + 1
    mu_s, s_best = float(mu[j]), float(scaled[j - 1])
    # The limit mu -> 0 exactly (the grid's smallest mu only approaches it, to O(mu^2)).
    limit = long_wave_rate(op, k)[0]
    if limit >= s_best:
        return 0.0, limit, False
    if not refine:
        return mu_s, s_best, False
    res = optimize.minimize_scalar(
        lambda m: -_top(op, m) / m**2,
        bounds=(mu[j - 1] if j > 1 else 0.5 * mu[1], mu[min(j + 1, mu.size - 1)]),
        method="bounded",
        options={"xatol": MU_XTOL * k},
    )
    if -res.fun > s_best:
        return float(res.x), float(-res.fun), True
    return mu_s, s_best, False


def long_wave_rate(op: BlochOperator, k: float) -> tuple[float, float]:
    r"""Exact :math:`\lim_{\mu\to 0} \max \mathrm{Re}\,\lambda/\mu^2` of the two neutral branches, and its error.

    The larger real part of :meth:`BlochOperator.long_wave`'s :math:`\lambda_2` (the phase
    and mean-height modes; :math:`\nu` is imaginary, so each grows as
    :math:`\mathrm{Re}\,\lambda_2\,\mu^2`): negative is Eckhaus stability of the long
    waves. The error is the change when the Taylor interval is halved (round-off amplified
    by the interpolation); the truncations of the ripple and of the operator are
    :func:`saltation.travelling._long_wave.long_wave_growth`'s to estimate.
    """
    radius = TAYLOR_RADIUS * k
    full = float(op.long_wave(radius)[1].real.max())
    half = float(op.long_wave(0.5 * radius)[1].real.max())
    return full, abs(full - half)


def max_scaled_growth(
    ripple: TravellingRipple,
    *,
    n_mu: int = N_MU,
    n_bloch_modes: int | None = None,
    refine: bool = True,
    state: LandingState | None = None,
) -> float:
    """:attr:`BlochStability.max_scaled_growth` of :func:`bloch_stability`, without the rest.

    The same grid and the same refinement of growth / mu^2, so the same number; it skips
    the refinement of the largest growth rate, which an Eckhaus edge (a root of this
    function in k) does not need. Its mu -> 0 end is exact: the largest of the grid's growth /
    mu^2 and of the limit :func:`long_wave_rate` (mu = 0), so a ripple is stable iff the
    long waves are (Re lambda2 < 0) and no finite mu grows: half the eigenvalue problems of a full analysis. This is
    the stability criterion of :func:`eckhaus_boundary` and of the stability changes along
    a branch. ``n_bloch_modes`` (default the ripple's n_modes - 1) truncates the operator,
    ``refine=False`` keeps the grid's value, ``state`` is the ripple's landing map if known.
    """
    nb = ripple.n_modes - 1 if n_bloch_modes is None else min(int(n_bloch_modes), ripple.n_modes - 1)
    op = BlochOperator(ripple, nb, state)
    mu = mu_grid(ripple, n_mu)
    growth, _ = op.growth(mu, op.spectrum(mu))
    return _max_scaled(op, mu, growth, ripple.k, refine)[1]


#: Bloch wave numbers per eigenvalue batch of :func:`scaled_growth_sign`, from the longest waves.
SIGN_CHUNK = 4


def scaled_growth_sign(ripple: TravellingRipple, *, n_mu: int = N_MU) -> float:
    """A number with the sign of :func:`max_scaled_growth`, from as few eigenvalue problems as it takes.

    The grid's wave numbers mu > 0 are taken a few at a time from the longest waves, where
    Eckhaus sidebands grow first; the first positive growth rate proves the ripple unstable
    (the refined maximum of growth / mu^2 only exceeds the grid's) and its growth / mu^2 is
    returned. A ripple stable on the whole grid gets the full :func:`max_scaled_growth`.
    """
    op = BlochOperator(ripple, ripple.n_modes - 1)
    mu = mu_grid(ripple, n_mu)[1:]
    for start in range(0, mu.size, SIGN_CHUNK):
        part = mu[start : start + SIGN_CHUNK]
        scaled = op.spectrum(part)[:, 0].real / part**2
        if np.any(scaled > 0):
            return float(scaled.max())
    return max_scaled_growth(ripple, n_mu=n_mu)


def _checked_sizes(ripple: TravellingRipple, n_mu: object, n_bloch_modes: object, mu_label: str = "n_mu") -> int:
    """``n_bloch_modes`` (default the ripple's n_modes - 1, and capped there), its memory with ``n_mu`` checked."""
    nb = ripple.n_modes - 1 if n_bloch_modes is None else check_integer("n_bloch_modes", n_bloch_modes)
    nb = min(nb, ripple.n_modes - 1)
    assert isinstance(n_mu, int)
    need = bloch_memory(n_mu if mu_label == "mu" else min(n_mu, SPECTRUM_BATCH), nb, ripple.n_modes)
    label, value = (mu_label, n_mu) if n_bloch_modes is None else ("n_bloch_modes", n_bloch_modes)
    check_memory(need, label=label, value=value, what=f"the Bloch analysis ({n_mu} matrices of {2 * nb + 1} modes)")
    return nb


def bloch_matrices(ripple: TravellingRipple, mu: np.ndarray, *, n_bloch_modes: int | None = None) -> np.ndarray:
    """The Bloch operators B(mu), shape (len(mu), 2N+1, 2N+1), modes n = -N..N."""
    if not isinstance(ripple, TravellingRipple):
        raise TypeError(f"ripple must be a TravellingRipple, got {type(ripple).__name__}")
    mu = np.atleast_1d(np.asarray(mu, dtype=float))
    if not np.all(np.isfinite(mu)):
        raise ValueError("mu must be finite everywhere")
    nb = _checked_sizes(ripple, int(mu.size), n_bloch_modes, mu_label="mu")
    return BlochOperator(ripple, nb).matrices(mu)


def bloch_stability(
    ripple: TravellingRipple,
    *,
    n_mu: int = N_MU,
    n_bloch_modes: int | None = None,
    refine: bool = True,
    growth_tol: float = GROWTH_TOL,
    state: LandingState | None = None,
    progress: bool = False,
) -> BlochStability:
    """Floquet–Bloch spectrum and stability of a travelling ripple.

    Parameters
    ----------
    ripple : TravellingRipple
        A converged ripple (:func:`travelling_ripple`).
    n_mu : int
        Bloch wave numbers on [0, k/2]: 0 and a geometric grid from
        ``MU_MIN_FACTOR * a1 * k``, which resolves the sideband instabilities of
        near-onset ripples (mu = O(a1 k)) and the whole zone alike.
    n_bloch_modes : int, optional
        Fourier modes per sign, N; default (and cap) the ripple's n_modes - 1.
        Fewer is cheaper but the NO ripples' broad gain kernel makes truncation
        errors visible as a spurious translation eigenvalue.
    refine : bool
        Refine the most unstable mu by bounded maximisation between its grid neighbours.
    growth_tol : float
        ``stable`` means max growth <= max(growth_tol, DEFECT_FACTOR * defect), with
        defect the distance of the two neutral eigenvalues at mu = 0 from 0
        (units of D/L0^2).
    state : LandingState, optional
        The ripple's landing map (:meth:`ComovingProblem.state` of its
        coefficients), when the caller has it (a continuation does): saves one
        landing map. By default it is computed from the ripple.
    progress : bool
        Show a tqdm progress bar of the eigenvalue problems (one per mu; a ripple of
        hundreds of modes takes ~0.5 s each).

    Returns
    -------
    BlochStability
    """
    if not isinstance(ripple, TravellingRipple):
        raise TypeError(f"ripple must be a TravellingRipple, got {type(ripple).__name__}")
    n_mu = check_count("n_mu", n_mu)
    n_bloch_modes = _checked_sizes(ripple, n_mu, n_bloch_modes)  # before any matrix is built
    growth_tol = check_positive("growth_tol", growth_tol)
    op = BlochOperator(ripple, n_bloch_modes, state)
    mu = mu_grid(ripple, n_mu)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        # the refinement's eigenvalue problems (one per trial mu) come after the grid's: no total then
        bar = tqdm(total=None if refine else n_mu, desc=f"Bloch spectra ({2 * op.nb + 1} modes)", leave=False)
        op.on_batch = bar.update
    try:
        return _stability(ripple, op, mu, refine, growth_tol)
    finally:
        if bar is not None:
            bar.close()


def _stability(
    ripple: TravellingRipple, op: BlochOperator, mu: np.ndarray, refine: bool, growth_tol: float
) -> BlochStability:
    lam = op.spectrum(mu)
    growth, defect = op.growth(mu, lam)
    i = int(np.argmax(growth))
    mu_best, g_best = float(mu[i]), float(growth[i])
    extra_mu: list[float] = []
    if refine and i > 0:
        res = optimize.minimize_scalar(
            lambda m: -_top(op, m),
            bounds=(mu[i - 1], mu[min(i + 1, mu.size - 1)]),
            method="bounded",
            options={"xatol": MU_XTOL * ripple.k},
        )
        if -res.fun > g_best:
            mu_best, g_best = float(res.x), float(-res.fun)
            extra_mu.append(mu_best)
    mu_s, s_best, refined = _max_scaled(op, mu, growth, ripple.k, refine)
    if refined:
        extra_mu.append(mu_s)
    if extra_mu:
        add = np.array(sorted(set(extra_mu)))
        lam_add = op.spectrum(add)
        mu = np.concatenate([mu, add])
        lam = np.concatenate([lam, lam_add])
        growth = np.concatenate([growth, lam_add[:, 0].real])
        order = np.argsort(mu, kind="stable")
        mu, lam, growth = mu[order], lam[order], growth[order]
    tol_eff = max(growth_tol, DEFECT_FACTOR * defect)
    stable = g_best <= tol_eff
    msg = (
        f"stable: largest growth rate {g_best:.3e} <= {tol_eff:.1e}"
        if stable
        else f"unstable: growth rate {g_best:.3e} at Bloch wave number mu = {mu_best:.5g}"
    )
    return BlochStability(
        mu=mu,
        growth=growth,
        spectrum=lam,
        max_growth=g_best,
        mu_max=mu_best,
        stable=bool(stable),
        growth_tol=tol_eff,
        n_bloch_modes=op.nb,
        neutral_defect=defect,
        max_scaled_growth=s_best,
        mu_scaled=mu_s,
        message=msg,
    )
