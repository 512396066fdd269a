"""Kernels of the simulator: phi-functions, fast landing sums, the paper's dxi/dx rule."""

from __future__ import annotations

import math
from fractions import Fraction

import numpy as np
import pytest

from saltation import get_model
from saltation._fourier import PeriodicProfile
from saltation.models._base import NUFFT_MIN_MODES
from saltation.simulation import PaperFTCS, PaperOptions
from saltation.simulation._schemes import etdrk4_coefficients, phi_functions

EPS = float(np.finfo(float).eps)


def _phi_series(z: complex, j: int, terms: int = 90) -> complex:
    """sum_n z^n / (n + j)! in exact rational arithmetic: no round-off, and 90 terms leave a
    truncation below 1e-40 for |z| < 10 (a 40-term float sum was off by 6e-15 at z = -7 + 3i)."""
    re, im = Fraction(z.real), Fraction(z.imag)
    power_re, power_im = Fraction(1), Fraction(0)
    total_re, total_im = Fraction(0), Fraction(0)
    for n in range(terms):
        factorial = math.factorial(n + j)
        total_re += power_re / factorial
        total_im += power_im / factorial
        power_re, power_im = power_re * re - power_im * im, power_re * im + power_im * re
    return complex(float(total_re), float(total_im))


@pytest.mark.parametrize("z", [0.0, 1e-9, 1e-4j, 0.3 - 0.2j, -1.5, 1.99j, 2.01, -7.0 + 3.0j, -200.0])
def test_phi_functions_match_their_series(z):
    phis = phi_functions(np.array([z]))
    for j, value in enumerate(phis, start=1):
        expected = _phi_series(complex(z), j) if abs(z) < 10 else None
        if expected is None:  # far out, the closed forms do not cancel (e^z is negligible for Re z = -200)
            e = np.exp(z)
            expected = [(e - 1) / z, (e - 1 - z) / z**2, (e - 1 - z - z**2 / 2) / z**3][j - 1]
        # the condition number of phi_j at z is below |z| + j: 100 ulp of that
        assert abs(value[0] - expected) <= 100 * EPS * (abs(z) + j) * max(1.0, abs(expected))


def test_cox_matthews_coefficients_are_combinations_of_phi_functions():
    rng = np.random.default_rng(3)
    L = np.concatenate([[0.0], rng.normal(size=20) * 3 + 1j * rng.normal(size=20) * 3, [-1e4 + 50j]])
    dt = 0.37
    E, _E2, Q, f1, f2, f3 = etdrk4_coefficients(L, dt)
    p1, p2, p3 = phi_functions(L * dt)
    h1, _, _ = phi_functions(L * dt / 2)
    with np.errstate(under="ignore"):
        np.testing.assert_allclose(E, np.exp(L * dt), rtol=100 * EPS)
    np.testing.assert_allclose(Q, dt / 2 * h1, rtol=1e-13, atol=1e-16)
    np.testing.assert_allclose(f1, dt * (p1 - 3 * p2 + 4 * p3), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(f2, dt * (p2 - 2 * p3), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(f3, dt * (4 * p3 - p2), rtol=1e-12, atol=1e-15)
    assert E[0] == 1.0  # the mean mode is left exactly alone


@pytest.mark.parametrize("name", ["no", "symmetric"])
@pytest.mark.parametrize("n_modes", [12, 32, NUFFT_MIN_MODES + 8])
def test_fast_gain_matches_direct_sum_to_round_off(name, n_modes):
    rng = np.random.default_rng(n_modes)
    c = np.zeros(n_modes, dtype=complex)
    c[0] = 0.2
    c[1:6] = (rng.standard_normal(5) + 1j * rng.standard_normal(5)) * 0.02 / np.arange(1, 6) ** 2
    model = get_model(name, 4.7)
    fast = model.gain_coefficients(c, 1.4)
    direct = model.gain_coefficients_direct(c, 1.4)
    assert np.max(np.abs(fast - direct)) < 1e-13 * model.J
    assert fast[0] == model.J  # mean height conserved exactly


def test_periodic_profile_fast_evaluation_matches_direct_sum():
    rng = np.random.default_rng(5)
    c = (rng.standard_normal(40) + 1j * rng.standard_normal(40)) / np.arange(1, 41) ** 2
    profile = PeriodicProfile(c, 2.3)
    x = rng.uniform(-3, 6, 77)
    for derivative in (0, 1, 2):
        fast, direct = profile(x, derivative), profile.direct(x, derivative)
        assert np.max(np.abs(fast - direct)) < 1e-13 * np.max(np.abs(direct))
    # The cached powers must not be reused for other points.
    y = x + 0.1
    assert np.allclose(profile(y), profile.direct(y), rtol=0, atol=1e-13)


def _dxi_dx_reference(h, dx, symmetric):
    """The rule of KBH Sec. V, site by site, walking upwind."""
    n = h.size
    out = np.empty(n)
    for i in range(n):
        base = h[i] if symmetric else 0.0

        def f(p, i=i, base=base):
            return 1.0 + h[(i - p) % n] - base - p * dx

        p = 0
        while not (f(p) > 0) != (f(p + 1) > 0):
            p += 1
        slope = dx / (f(p) - f(p + 1))
        if symmetric:
            slope *= 1.0 + (h[(i + 1) % n] - h[(i - 1) % n]) / (2 * dx)
        out[i] = slope
    return out


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_paper_dxi_dx_matches_a_site_by_site_search(name):
    model = get_model(name, 4.7)
    n_sites, length = 64, 1.4
    scheme = PaperFTCS(model, length, 8, PaperOptions(n_sites=n_sites))
    x = np.arange(n_sites) * length / n_sites
    k = 2 * np.pi / length
    h = 0.15 * np.cos(k * x) + 0.05 * np.sin(2 * k * x + 0.3)
    scheme.start(np.fft.rfft(h)[:8] / n_sites)
    np.testing.assert_allclose(scheme.dxi_dx(h), _dxi_dx_reference(h, length / n_sites, model.height_shift_invariant))


@pytest.mark.parametrize("name", ["no", "symmetric", "slope-ejection:alpha=0.3"])
def test_a_looser_nufft_is_asked_for_and_keeps_its_accuracy(name):
    # nufft_eps reaches finufft: the landing sums move off the size's floor, by no more than asked for.
    n_modes = 4 * NUFFT_MIN_MODES
    rng = np.random.default_rng(7)
    c = np.zeros(n_modes, dtype=complex)
    c[1:40] = (rng.standard_normal(39) + 1j * rng.standard_normal(39)) * 0.02 / np.arange(1, 40)
    model = get_model(name, 4.7)
    exact = model.gain_coefficients(c, 30.0)  # at the size's floor, ~1e-13 (the test above)
    scale = float(np.max(np.abs(exact)))
    loose = np.max(np.abs(model.gain_coefficients(c, 30.0, nufft_eps=1e-9) - exact)) / scale
    assert 1e-12 < loose <= 10 * 1e-9  # finufft's eps is a relative l2 target: 10x for the max norm
    a, b = model.rhs(c, 30.0), model.rhs(c, 30.0, nufft_eps=1e-9)
    assert 0 < np.max(np.abs(a - b)) <= 10 * 1e-9 * scale


def test_the_spectral_scheme_passes_nufft_eps_to_the_landing_sums(monkeypatch):
    import saltation.models._base as base
    from saltation.simulation import Resolution, SpectralOptions, simulate

    asked = []
    original = base.planned_nufft

    def spy(*args, requested=0.0, **kwargs):
        asked.append(requested)
        return original(*args, requested=requested, **kwargs)

    monkeypatch.setattr(base, "planned_nufft", spy)
    model = get_model("no", 4.7)
    run = simulate(
        model, 4.5, wavelengths=8, t_end=0.5, resolution=Resolution(n_modes=2 * NUFFT_MIN_MODES, verify=False),
        options=SpectralOptions(nufft_eps=1e-9),
    )  # fmt: skip
    assert run.status.name == "NOT_STEADY" and asked and set(asked) == {1e-9}
    with pytest.raises(ValueError, match=r"nufft_eps must lie in \(0, 0.001\] .*, got 0.01"):
        SpectralOptions(nufft_eps=1e-2)
    with pytest.raises(ValueError, match="nufft_eps"):
        SpectralOptions(nufft_eps=0.0)
