"""A creep law with a nonlinear flux: the flux, its derivatives, and every method derived from it.

The registered critical-slope creep (Roering-type, q = -h_x / (1 - (s h_x)^2)) and two test-only laws
whose effect is known in closed form: a linear flux q = -alpha h_x (creep 1 + alpha: a time rescaling
of NO) and q = beta h (a Galilean shift by beta), both given as *nonlinear* fluxes so that they go
through the flux path (rhs, linear symbol, Newton, Jacobian, Bloch) and not the symbol.
"""

from __future__ import annotations

import dataclasses
import itertools
from typing import ClassVar

import numpy as np
import pytest

import saltation.linear as lin
from saltation import SaltationError
from saltation._fourier import to_grid, wavenumbers
from saltation._ripple._comoving import ComovingProblem, pack_unknowns, unpack_unknowns
from saltation.models import (
    LAWS,
    CriticalSlopeCreep,
    CriticalSlopeError,
    LandingCoefficients,
    NishimoriOuchi,
    SaltationLaw,
    check_law,
)
from saltation.simulation import Resolution, simulate
from saltation.travelling import bloch_stability, travelling_ripple
from saltation.travelling._bloch import bloch_matrices

TYPICAL = CriticalSlopeCreep.parameters["inverse_critical_slope"].typical
EPS = float(np.finfo(float).eps)


class _NOLanding:
    """Nishimori-Ouchi landing for the test laws."""

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)


@dataclasses.dataclass(frozen=True)
class _SlopeFlux(_NOLanding, SaltationLaw):
    """Test-only: q_nl = -alpha h_x, i.e. creep (1 + alpha) h_xx (not registered)."""

    alpha: float = 0.0
    name: ClassVar[str] = "test-slope-flux"
    label: ClassVar[str] = "test slope flux"
    implements: ClassVar[frozenset[str]] = frozenset({"creep_flux"})

    def creep_flux(self, h, h_x):
        q = -self.alpha * np.asarray(h_x)
        return q, np.zeros_like(q), np.full_like(q, -self.alpha)


@dataclasses.dataclass(frozen=True)
class _HeightFlux(_NOLanding, SaltationLaw):
    """Test-only: q_nl = beta h + gamma h^2 (beta alone: a Galilean shift by beta; not registered)."""

    beta: float = 0.0
    gamma: float = 0.0
    name: ClassVar[str] = "test-height-flux"
    label: ClassVar[str] = "test height flux"
    implements: ClassVar[frozenset[str]] = frozenset({"creep_flux"})

    def creep_flux(self, h, h_x):
        h = np.asarray(h)
        return self.beta * h + self.gamma * h**2, self.beta + 2.0 * self.gamma * h, np.zeros_like(h)


def bed(n_modes: int, amplitude: float, seed: int, decay: float = 3.0) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = np.zeros(n_modes, complex)
    c[1:] = amplitude * (rng.standard_normal(n_modes - 1) + 1j * rng.standard_normal(n_modes - 1))
    c[1:] /= np.arange(1, n_modes) ** decay
    return c


def test_registered_and_zero_strength_costs_nothing():
    assert LAWS["critical-slope-creep"] is CriticalSlopeCreep
    assert CriticalSlopeCreep.nonlinear_creep and not NishimoriOuchi.__dict__.get("nonlinear_creep", False)
    # laws without a flux carry no creep terms anywhere
    other = next(c for c in LAWS.values() if c.parameters and not c.nonlinear_creep)
    problem = ComovingProblem(other(J=4.8), 4.4, 8)
    assert not problem.creep_flux and problem.state(bed(8, 0.1, 0)).creep is None
    assert not np.any(other(J=4.8).creep_flux_coefficients(bed(8, 0.1, 0), 1.4))


def test_typical_value_is_the_field_presets_critical_slope():
    from saltation.field import FINE_SAND

    assert TYPICAL == pytest.approx(1.0 / (FINE_SAND.b * np.tan(np.radians(FINE_SAND.repose_angle))), rel=1e-12)


@pytest.mark.parametrize("s", [0.2, TYPICAL, 1.0])
def test_flux_derivatives_against_central_differences(s):
    law = CriticalSlopeCreep(J=4.8, inverse_critical_slope=s)
    rng = np.random.default_rng(7)
    h, p = rng.uniform(-1.0, 1.0, (2, 200))
    p *= 0.8 / s  # up to 80 % of the critical slope, where the flux is strongly nonlinear
    q, q_h, q_p = law.creep_flux(h, p)
    step = 1e-5 / s

    def fd(f):
        return (8 * (f(step) - f(-step)) - (f(2 * step) - f(-2 * step))) / (12 * step)

    assert np.abs(fd(lambda t: law.creep_flux(h, p + t)[0]) - q_p).max() <= 1e-8 * np.abs(q_p).max()
    # exact: the Roering flux depends on h_x only, so q(h + t) is q(h) bit for bit and q_h is 0
    assert np.abs(fd(lambda t: law.creep_flux(h + t, p)[0]) - q_h).max() == 0.0
    # q + (-h_x) is the whole Roering flux
    np.testing.assert_allclose(q - p, -p / (1 - (s * p) ** 2), rtol=1e-13)
    assert check_law(law).passed, check_law(law).message


def test_check_law_catches_a_wrong_flux_derivative():
    @dataclasses.dataclass(frozen=True)
    class Wrong(CriticalSlopeCreep):
        def creep_flux(self, h, h_x):
            q, q_h, q_p = super().creep_flux(h, h_x)
            return q, q_h, 1.01 * q_p

    result = check_law(Wrong(J=4.8, inverse_critical_slope=0.5))
    assert not result.passed and result.sensitivity_error > 1e-4, result.message


def test_a_bed_at_the_critical_slope_raises_naming_options():
    law = CriticalSlopeCreep(J=4.8, inverse_critical_slope=1.0)
    c = np.zeros(4, complex)
    c[1] = 1.2 / (2 * 4.4)  # slope amplitude 1.2 > S_c = 1
    with pytest.raises(CriticalSlopeError, match="`amplitude`") as info:
        law.rhs(c, 2 * np.pi / 4.4)
    assert isinstance(info.value, SaltationError)


def test_rhs_converges_spectrally_in_the_quadrature():
    # the flux term on N points differs from the exact coefficients only by aliases (N - M and beyond):
    # geometric decay with N for the analytic Roering flux of a band-limited bed with slopes to S_c / 2
    law = CriticalSlopeCreep(J=4.8, inverse_critical_slope=TYPICAL)
    n = 16
    length = 2 * np.pi / 4.4
    c = bed(n, 1.0, 1, decay=4.0)
    c *= 0.5 / TYPICAL / np.abs(to_grid(1j * wavenumbers(n, length) * c, 64 * n)).max()
    exact = law.creep_flux_coefficients(c, length, 64 * n)
    scale = np.abs(exact).max()
    errors = [
        np.abs(law.creep_flux_coefficients(c, length, q) - exact).max() / scale for q in (2 * n, 3 * n, 4 * n, 6 * n)
    ]
    # measured: 6e-3, 1e-6, 6e-10, 2e-15: each step in N gains three or more digits
    assert errors[0] > 1e-4 and all(b < 1e-2 * a for a, b in itertools.pairwise(errors))
    assert errors[-1] <= 1e-13
    # a difference of two right-hand sides (5x the flux here): 100 ulp of them
    total = law.rhs(c, length)
    np.testing.assert_allclose(
        total - NishimoriOuchi(4.8).rhs(c, length),
        law.creep_flux_coefficients(c, length),
        rtol=0,
        atol=100 * EPS * np.abs(total).max(),
    )


def test_quadratic_flux_is_exact_and_does_no_work_on_the_height_variance():
    # q = gamma h^2 has modes up to 2M: exact (no aliasing) once N >= 3M, and
    # int h d/dx(h^2) = (2/3) int d/dx(h^3) = 0, so the flux leaves int h^2 unchanged
    law = _HeightFlux(J=4.8, gamma=0.7)
    n = 12
    c = bed(n, 0.3, 2, decay=1.0)
    length = 2 * np.pi / 4.4
    f = law.creep_flux_coefficients(c, length)
    # two FFT sizes: each coefficient carries O(eps log N) of the largest (measured 5 ulp); 100 ulp of it
    fine = law.creep_flux_coefficients(c, length, 3 * n)
    np.testing.assert_allclose(fine, f, rtol=0, atol=100 * EPS * np.abs(f).max())
    work = c[0] * f[0] + 2 * np.sum(np.conj(c[1:]) * f[1:]).real
    # zero up to the round-off of f (100 ulp of max|f|, as above) weighted by |c|;
    # f_0 = i kappa_0 (...) = 0 exactly (kappa_0 = 0)
    assert abs(work) <= 100 * EPS * np.abs(f).max() * 2 * np.abs(c).sum() and abs(f[0]) == 0.0


def test_linear_flux_is_a_time_rescaling_of_nishimori_ouchi():
    # h_t = (1 + alpha) h_xx + J (...) is NO at J / (1 + alpha) in the time t (1 + alpha)
    alpha, J, k = 0.3, 6.2, 4.4934
    law = _SlopeFlux(J=J, alpha=alpha)
    ref = NishimoriOuchi(J / (1 + alpha))
    ks = np.linspace(0.2, 12, 40)
    # 100 ulp of the symbol's terms, -(1 + alpha) k^2 and J k e^{-ik}: the symbol itself is small where they cancel
    terms = (1 + alpha) * ks**2 + J * ks
    assert np.all(np.abs(law.linear_symbol(ks) - (1 + alpha) * ref.linear_symbol(ks)) <= 100 * EPS * terms)
    assert lin.critical_point(law).J_c == pytest.approx((1 + alpha) * lin.critical_point(NishimoriOuchi).J_c, 1e-9)
    r, rn = travelling_ripple(law, k, n_modes=24), travelling_ripple(ref, k, n_modes=24)
    assert r.a1 == pytest.approx(rn.a1, rel=1e-11)
    assert r.phase_velocity == pytest.approx((1 + alpha) * rn.phase_velocity, rel=1e-11)
    growth = bloch_stability(r).max_growth, bloch_stability(rn).max_growth
    assert growth[0] == pytest.approx((1 + alpha) * growth[1], abs=1e-9)


def test_height_flux_is_a_galilean_shift():
    beta, J, k = 0.45, 4.8, 4.4934
    law = _HeightFlux(J=J, beta=beta)
    r, rn = travelling_ripple(law, k, n_modes=24), travelling_ripple(NishimoriOuchi(J), k, n_modes=24)
    assert r.a1 == pytest.approx(rn.a1, rel=1e-11)
    assert r.phase_velocity == pytest.approx(rn.phase_velocity + beta, abs=1e-11)
    # the Bloch operator in the comoving frame is the same: the flux's -i K beta cancels the frame's +i K beta
    mu = np.array([0.0, 0.3, 1.1])
    b, bn = bloch_matrices(r, mu), bloch_matrices(rn, mu)
    assert np.abs(b - bn).max() <= 1e-9 * np.abs(bn).max()


def _ripple(s: float = TYPICAL, factor: float = 1.5, n_modes: int = 24):
    law = CriticalSlopeCreep(J=1.0, inverse_critical_slope=s)
    cp = lin.critical_point(law)
    law = law.with_flux(factor * cp.J_c)
    return law, travelling_ripple(law, cp.k_c, n_modes=n_modes)


def test_newton_jacobian_and_k_derivative_against_central_differences():
    law, ripple = _ripple()
    k, n = ripple.k, ripple.n_modes
    problem = ComovingProblem(law, k, n)
    c, v = ripple.coefficients, ripple.phase_velocity
    s = problem.state(c)
    assert s.creep is not None and np.abs(s.creep.flux).max() > 1e-3 * np.abs(c).max()  # the flux matters here
    d_c, _, _ = problem.jacobian(s, v, law.J)
    z = pack_unknowns(c, v, law.J)

    def res(i: int, t: float) -> np.ndarray:
        zz = z.copy()
        zz[i] += t
        return problem.residual(problem.state(unpack_unknowns(zz, 0.0)[0]), v, law.J)

    h = 1e-5
    fd = np.stack(
        [(8 * (res(i, h) - res(i, -h)) - (res(i, 2 * h) - res(i, -2 * h))) / (12 * h) for i in range(2 * problem.M)],
        axis=1,
    )
    assert np.abs(fd - d_c).max() <= 1e-9 * np.abs(d_c).max()

    # the flux's own block against differences of its own coefficients
    def flux(i: int, t: float) -> np.ndarray:
        zz = z.copy()
        zz[i] += t
        return problem.state(unpack_unknowns(zz, 0.0)[0]).creep.flux

    flux_fd = np.stack(
        [
            (8 * (flux(i, h) - flux(i, -h)) - (flux(i, 2 * h) - flux(i, -2 * h))) / (12 * h)
            for i in range(2 * problem.M)
        ],
        axis=1,
    )
    assert np.abs(flux_fd - problem.creep_jacobian(s)).max() <= 1e-8 * np.abs(problem.creep_jacobian(s)).max()

    def at_k(t: float) -> np.ndarray:
        other = ComovingProblem(law, k + t, n)
        return other.residual(other.state(c), v, law.J)

    hk = 1e-4
    fdk = (8 * (at_k(hk) - at_k(-hk)) - (at_k(2 * hk) - at_k(-2 * hk))) / (12 * hk)
    exact = problem.k_derivative(s, v, law.J)
    assert np.abs(fdk - exact).max() <= 1e-10 * np.abs(exact).max()  # measured 5e-12
    # the residual is the law's own rhs in the comoving frame
    rhs = law.rhs(c, problem.length) + 1j * v * problem.kappa * c
    assert np.abs(problem.residual(s, v, law.J) - rhs).max() <= 1e-13 * np.abs(law.rhs(c, problem.length)).max()


def test_bloch_operator_is_the_exact_linearisation():
    # mu = 0: B applied to dh = 2 cos(kappa_n x) (the Re c_n direction) is the Jacobian's column;
    # mu = k/2: B(k/2) is the mu = 0 operator of the same ripple on twice the period (modes 2m + 1).
    law, ripple = _ripple(n_modes=16)
    n = ripple.n_modes - 1
    problem = ComovingProblem(law, ripple.k, ripple.n_modes)
    d_c, _, _ = problem.jacobian(problem.state(ripple.coefficients), ripple.phase_velocity, law.J)
    b0 = bloch_matrices(ripple, np.array([0.0]))[0]  # modes -n..n
    idx = np.arange(1, n + 1)
    column = b0[n:, n + idx] + b0[n:, n - idx]  # rows m = 0..n
    assert np.abs(column[1:] - d_c[1:, idx - 1]).max() <= 1e-12 * np.abs(d_c).max()
    double_c = np.zeros(2 * n + 1, complex)
    double_c[::2] = ripple.coefficients
    double = dataclasses.replace(ripple, k=ripple.k / 2, coefficients=double_c, n_quad=2 * problem.n_quad)
    big = bloch_matrices(double, np.array([0.0]))[0]  # modes -2n..2n of k/2
    half = bloch_matrices(ripple, np.array([ripple.k / 2]), n_bloch_modes=n)[0]  # K = (j + 1/2) k
    odd = 2 * np.arange(-n, n) + 1 + 2 * n  # K = (2j + 1) k/2, j = -n..n-1, in the big matrix
    assert np.abs(big[np.ix_(odd, odd)] - half[:-1, :-1]).max() <= 1e-11 * np.abs(half).max()
    # the two neutral eigenvalues converge to 0 with the modes (measured 2e-6, 7e-8 at 16, 32 modes, 1.2 J_c)
    defects = [bloch_stability(_ripple(factor=1.2, n_modes=m)[1]).neutral_defect for m in (16, 32)]
    assert defects[1] < 1e-6 and defects[1] < 0.1 * defects[0]


def test_weakly_nonlinear_cubic_coefficient_has_the_flux_in_closed_form():
    # q_nl = -s^2 h_x^3 + O(h_x^5): for h = A e^{ikx} + c.c. it adds -3 s^2 k^4 to the A^2 conj(A) -> k coefficient
    from saltation.weakly_nonlinear import ripple_interactions

    s, k = 0.4, 4.4
    a = ripple_interactions(CriticalSlopeCreep(J=4.8, inverse_critical_slope=s), k)
    b = ripple_interactions(NishimoriOuchi(4.8), k)
    assert a.c11m1 - b.c11m1 == pytest.approx(-3 * s**2 * k**4, rel=1e-9)
    for key in ("q11", "q2m1", "q12"):  # the flux is odd in h_x: no quadratic couplings
        assert getattr(a, key) == pytest.approx(getattr(b, key), rel=1e-10)


def test_mass_conserved_and_simulation_reaches_the_newton_ripple():
    law, _ = _ripple(factor=1.3)
    k = lin.critical_point(law).k_c
    ripple = travelling_ripple(law, k)
    run = simulate(law, k, t_end=4000.0)
    d = run.diagnostics
    assert abs(d["a1"] - ripple.a1) <= 1e-8 * ripple.a1
    assert abs(d["phase_velocity"] - ripple.phase_velocity) <= 1e-8 * max(abs(ripple.phase_velocity), 1.0)
    assert abs(run.final_coefficients[0]) <= 1e-12
    # the mean of the rhs vanishes exactly on any bed, at a non-zero mean height too
    c = bed(32, 0.2, 4)
    c[0] = 0.4
    # exact by construction: the landing density's m = 0 entry is set to 1, kappa_0 = 0 in the flux's derivative
    assert law.rhs(c, 2 * np.pi / ripple.k)[0] == 0.0
    assert law.creep_flux_coefficients(c, 2 * np.pi / ripple.k)[0] == 0.0
    # the flux changes the ripple: slower and further upwind than NO's at the same J
    ref = travelling_ripple(NishimoriOuchi(law.J), ripple.k, n_modes=32)
    assert ripple.a1 < ref.a1 and ripple.phase_velocity < ref.phase_velocity


def test_paper_scheme_refuses_and_planform_fast_path_keeps_the_flux():
    from saltation.planform._gain import PlanformGain
    from saltation.planform._layout import coefficients_from_rows

    law = CriticalSlopeCreep(J=4.8, inverse_critical_slope=TYPICAL)
    assert (
        "nonlinear creep flux" in law.paper_scheme_refusal and "spectral method (`method`)" in law.paper_scheme_refusal
    )
    with pytest.raises(ValueError, match=r"spectral method \(`method`\)"):
        simulate(law, 4.4, method="paper", t_end=0.01, resolution=Resolution(n_modes=8))
    rows = np.stack([bed(16, 0.05, 10 + j) for j in range(4)])
    c = coefficients_from_rows(rows)
    a = PlanformGain(law, 2 * np.pi / 4.4, 3.0, 16, 4, 64, method="rows").remainder(c)
    b = PlanformGain(law, 2 * np.pi / 4.4, 3.0, 16, 4, 64, method="nufft2d").remainder(c)
    assert np.abs(a - b).max() <= 1e-10 * np.abs(a).max()
