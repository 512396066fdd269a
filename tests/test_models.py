"""The model abstraction: the full nonlocal gain term and its invariants [KBH Sec. II]."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from saltation import (
    MODELS,
    NishimoriOuchi,
    PeriodicProfile,
    PhysicalParameters,
    Symmetric,
    flat_bed_rescaling,
    get_model,
)
from saltation._fourier import from_grid, to_grid
from saltation.models import LandingPointError

K = 4.5
LENGTH = 2 * np.pi / K
EPS = float(np.finfo(float).eps)


def ripple(n_modes: int = 16, amplitude: float = 0.08) -> np.ndarray:
    """A smooth, skewed test ripple."""
    c = np.zeros(n_modes, complex)
    c[1] = amplitude / 2
    c[2] = 0.3 * amplitude**2 * np.exp(0.7j)
    c[3] = 0.2 * amplitude**3 * np.exp(-1.1j)
    return c


@pytest.mark.parametrize("cls", [NishimoriOuchi, Symmetric])
def test_mean_height_is_conserved_exactly(cls):
    rhs = cls(4.7).rhs(ripple(), LENGTH)
    # exact by construction: the landing density's m = 0 entry is set to 1, so gain and loss cancel exactly
    assert rhs[0] == 0.0


@pytest.mark.parametrize("cls", [NishimoriOuchi, Symmetric])
def test_translation_equivariance(cls):
    """Shifting the profile by s shifts the time derivative by s."""
    model = cls(4.7)
    c = ripple()
    shift = 0.37 * LENGTH
    phase = np.exp(-1j * 2 * np.pi * np.arange(c.size) * shift / LENGTH)
    assert np.allclose(model.rhs(c * phase, LENGTH), model.rhs(c, LENGTH) * phase, atol=1e-12)


def test_symmetric_relation_ignores_a_height_shift_but_no_does_not():
    c = ripple()
    lifted = c.copy()
    lifted[0] += 0.3
    sym, no = Symmetric(4.7), NishimoriOuchi(4.7)
    assert np.allclose(sym.rhs(lifted, LENGTH), sym.rhs(c, LENGTH), atol=1e-13)
    assert not np.allclose(no.rhs(lifted, LENGTH), no.rhs(c, LENGTH), atol=1e-3)


@pytest.mark.parametrize(("cls", "sizes"), [(NishimoriOuchi, (32, 40, 48)), (Symmetric, (64, 128, 256))])
def test_quadrature_converges_spectrally(cls, sizes):
    """The trapezoid rule in xi: the error falls by orders of magnitude as points grow.

    The symmetric relation distorts the landing map more (T' = (1 + h'(xi))/(1 + h'(T))),
    so its integrand is wider in spectrum and needs more points.
    """
    model = cls(4.7)
    c = ripple(amplitude=0.15)
    reference = model.gain_coefficients(c, LENGTH, n_quad=1024)
    errors = [np.max(np.abs(model.gain_coefficients(c, LENGTH, n_quad=n) - reference)) for n in sizes]
    assert errors[0] > errors[1] > errors[2]
    assert errors[0] > 1e6 * errors[2]
    assert errors[2] < 1e-10


def test_symmetric_landing_points_solve_the_relation():
    model = Symmetric(4.7)
    xi, landing, profile = model.landing_map(ripple(amplitude=0.15), LENGTH, n_quad=256)
    target = xi + 1 + profile(xi)
    residual = landing + profile(landing) - target
    # Newton stops within landing_tol (1 + max|target|) of the root; the residual is that times the
    # slope 1 + h'(x), plus 100 ulp of the landing points (measured 9e-16, bound 7e-14)
    slope = np.max(np.abs(1 + profile(landing, 1)))
    bound = slope * model.landing_tol * (1 + np.max(np.abs(target))) + 100 * EPS * np.max(np.abs(landing))
    assert np.max(np.abs(residual)) <= bound


def test_symmetric_rows_of_a_2d_bed_agree_with_the_row_by_row_solver(rng):
    """The compiled solver of many rows finds the roots of the array solver, row by row, to the tolerance."""
    model = Symmetric(5.0)
    rows, modes, n = 6, 12, 64
    c = np.zeros((rows, modes), complex)
    c[:, 1:5] = 0.03 * (rng.normal(size=(rows, 4)) + 1j * rng.normal(size=(rows, 4)))
    c[:, 0] = rng.normal(size=rows)
    c[-1] = ripple(modes, amplitude=0.5)  # folded: 1 + h' < 0, solved by the row-by-row fallback
    xi = np.arange(n) * LENGTH / n
    h = to_grid(c, n)
    for guess in (None, xi + 1.0 + 0.01 * rng.normal(size=(rows, n))):
        fast = model.landing_points_rows(xi, h, c, LENGTH, guess)
        slow = np.array([
            model.landing_points(xi, h[j], PeriodicProfile(c[j], LENGTH), None if guess is None else guess[j])
            for j in range(rows)
        ])  # fmt: skip
        # Both stop within landing_tol (1 + max|target|) of the same root (the slopes 1 + h' are
        # of order one): twice that, plus 100 ulp of the landing points.
        target = xi + 1.0 + h
        bound = 2 * model.landing_tol * (1 + np.abs(target).max()) + 100 * EPS * np.abs(slow).max()
        assert np.abs(fast - slow).max() <= bound
        assert np.array_equal(fast[-1], slow[-1])  # the folded row goes through the same solver
    with pytest.raises(LandingPointError, match="landing_max_iterations = 1"):
        Symmetric(5.0, landing_max_iterations=1).landing_points_rows(xi, h[:2], c[:2], LENGTH)


def test_nishimori_ouchi_gain_equals_the_all_orders_series():
    """KBH eq. 29: d xi/dx = sum_k (-1)^k/k! d^k[h^k(x - 1)]/dx^k, checked in Fourier space."""
    model = NishimoriOuchi(4.7)
    n_modes, n_grid = 16, 256
    c = ripple(n_modes, amplitude=0.08)
    h = to_grid(c, n_grid)
    kappa = 2 * np.pi * np.arange(n_grid // 2 + 1) / LENGTH
    series = np.zeros(n_grid // 2 + 1, complex)
    for order in range(30):
        term = np.fft.rfft(h**order) / n_grid
        series += (-1) ** order / math.factorial(order) * (1j * kappa) ** order * np.exp(-1j * kappa) * term
    gain = model.gain_coefficients(c, LENGTH, n_quad=n_grid) / model.J
    assert np.allclose(gain[:8], series[:8], atol=1e-13)


def test_fold_detection():
    """1 + h' < 0 somewhere folds the Nishimori–Ouchi landing map."""
    model = NishimoriOuchi(4.7)
    gentle, steep = ripple(amplitude=0.1), ripple(amplitude=0.5)
    assert model.min_landing_slope(gentle, LENGTH) > 0
    assert model.min_landing_slope(steep, LENGTH) < 0
    # For NO the landing slope is exactly 1 + h'(xi).
    slope = 1 + PeriodicProfile(steep, LENGTH).on_grid(256, derivative=1)
    assert model.min_landing_slope(steep, LENGTH, n_quad=256) == pytest.approx(slope.min(), abs=1e-12)


def test_fourier_round_trip_and_off_grid_evaluation(rng):
    c = rng.normal(size=9) + 1j * rng.normal(size=9)
    c[0] = c[0].real
    assert np.allclose(from_grid(to_grid(c, 32), 9), c, atol=1e-15)
    profile = PeriodicProfile(c, 2.0)
    x = np.arange(32) * 2.0 / 32
    assert np.allclose(profile(x), to_grid(c, 32), atol=1e-13)
    assert np.allclose(profile(x, 1), profile.on_grid(32, 1), atol=1e-12)


def test_physical_units_round_trip():
    p = PhysicalParameters(L0=0.02, b=3.0, D=1e-6, A=2e-4, N=0.5)
    assert p.J == pytest.approx(2e-4 * 3.0 * 0.02 * 0.5 / 1e-6)
    q = PhysicalParameters.from_dimensionless(p.J, L0=p.L0, b=p.b, D=p.D, A=p.A)
    assert q.N == pytest.approx(p.N)
    assert p.time_unit == pytest.approx(p.L0**2 / p.D)
    assert p.velocity_unit * p.time_unit == pytest.approx(p.length_unit)
    assert p.model(NishimoriOuchi).J == pytest.approx(p.J)


def test_flat_bed_rescaling_maps_linear_growth():
    """A NO bed at h0 behaves as a bed at 0 with J(1 + h0) in units L0(1 + h0) [KBH Sec. III]."""
    J, h0, k = 4.7, 0.2, 4.1
    model = NishimoriOuchi(J)
    c = np.zeros(8, complex)
    c[0] = h0
    delta = 1e-7
    c[1] = delta
    rate = model.rhs(c, 2 * np.pi / k)[1] / delta
    scale = flat_bed_rescaling(J, h0)
    rescaled = NishimoriOuchi(scale.J).linear_symbol(scale.wavenumber(k))
    assert rate == pytest.approx(rescaled / scale.time_factor, rel=1e-6)


@given(h0=st.one_of(st.floats(max_value=-1.0), st.just(float("nan"))))
def test_flat_bed_rescaling_rejects_bad_height(h0):
    with pytest.raises(ValueError, match="h0"):
        flat_bed_rescaling(4.7, h0)


@given(J=st.one_of(st.floats(max_value=0.0), st.just(float("inf")), st.just(float("nan"))))
@pytest.mark.parametrize("cls", [NishimoriOuchi, Symmetric])
def test_bad_flux_is_rejected(cls, J):
    with pytest.raises(ValueError, match=r"J must (be finite, in|lie in) \(0, 10000\]"):
        cls(J)


@pytest.mark.parametrize("J", [1e4 * (1 + 1e-15), 1e5, 1e308])
def test_flux_beyond_its_domain_is_rejected(J):
    with pytest.raises(ValueError, match=r"J must lie in \(0, 10000\]"):
        NishimoriOuchi(J)


def test_flux_must_be_a_number():
    with pytest.raises(TypeError, match="J must be a real number"):
        NishimoriOuchi("4.7")  # type: ignore[arg-type]


def test_registry():
    assert set(MODELS) == {"no", "symmetric"}
    assert get_model("symmetric", 5.0) == Symmetric(5.0)
    assert get_model(NishimoriOuchi, 5.0) == NishimoriOuchi(5.0)
    assert get_model(Symmetric(4.0), 5.0).J == 5.0
    with pytest.raises(ValueError, match=r"model must be one of 'no', 'symmetric', .*; got 'dune'"):
        get_model("dune", 5.0)
