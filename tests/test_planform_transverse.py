"""Transverse Floquet–Bloch stability of straight ripples: reduction to 1D, bending against a 2D simulation."""

from __future__ import annotations

import math

import numpy as np
import pytest

import saltation as st
from saltation.planform import simulate_planform, transverse_spectrum, transverse_stability
from saltation.planform._layout import coefficients_from_rows, rows_from_coefficients
from saltation.simulation import SpectralOptions
from saltation.travelling import bloch_stability, travelling_ripple

K_C = 4.4934


def _distance(a: np.ndarray, b: np.ndarray) -> float:
    """Largest distance from an eigenvalue of one set to the nearest of the other (both ways)."""
    d = np.abs(a[:, None] - b[None, :])
    return float(max(d.min(axis=1).max(), d.min(axis=0).max()))


@pytest.fixture(scope="module", params=["no", "symmetric"])
def ripple(request):
    return travelling_ripple(st.get_model(request.param, 4.7), K_C, n_modes=16)


def test_ell_zero_is_the_1d_bloch_spectrum(ripple):
    s1 = bloch_stability(ripple)
    lam = transverse_spectrum(ripple, s1.mu, 0.0, s1.n_bloch_modes)
    scale = np.abs(s1.spectrum).max()
    for a, b in zip(lam, s1.spectrum, strict=True):
        assert _distance(a, b) < 1e-12 * scale
    ts = transverse_stability(ripple)
    assert np.array_equal(ts.growth[:, 0], s1.growth)
    assert ts.stable == s1.stable
    assert math.isclose(ts.max_growth, max(s1.max_growth, float(ts.growth.max())), rel_tol=0, abs_tol=0)


def test_transverse_operator_adds_the_creep_in_y(ripple):
    # Within a row the perturbation is the 1D one times e^{i ell y}: B(mu, ell) = B(mu) - ell^2
    # for both relations, so the spectrum shifts rigidly.
    s1 = bloch_stability(ripple)
    mu = s1.mu[[0, 5, -1]]
    base = transverse_spectrum(ripple, mu, 0.0, s1.n_bloch_modes)
    ell = 0.7
    shifted = transverse_spectrum(ripple, mu, ell, s1.n_bloch_modes)
    scale = np.abs(base).max()
    for a, b in zip(base, shifted, strict=True):
        assert _distance(b, a - ell**2) < 1e-12 * scale


def test_growth_at_every_ell_is_the_top_of_its_own_spectrum(ripple):
    # transverse_stability solves B(mu) once and shifts it by -ell^2 (the y-part is a multiple of the
    # identity); each column equals the top of B(mu, ell)'s own spectrum to the eigenvalues' round-off.
    ts = transverse_stability(ripple)
    nb = ts.bloch_1d.n_bloch_modes
    scale = float(np.abs(ts.bloch_1d.spectrum).max())
    for j, ell in enumerate(ts.ell[1:], start=1):
        direct = transverse_spectrum(ripple, ts.mu, float(ell), nb)[:, 0].real
        assert np.abs(ts.growth[:, j] - direct).max() < 1e-12 * scale


def test_results_and_keys(ripple):
    ts = transverse_stability(ripple)
    d = ts.to_dict()
    for key in ("stable", "transverse_stable", "max_growth", "max_transverse_growth"):
        assert key in d
    # k_c lies inside the Eckhaus band at J = 4.7, and bending relaxes by creep.
    assert ts.stable and ts.transverse_stable
    assert ts.max_transverse_growth < 0
    assert math.isclose(ts.d_perp, 1.0, rel_tol=1e-6)
    with pytest.raises(ValueError, match="ell"):
        transverse_stability(ripple, ell=[-1.0])
    with pytest.raises(TypeError, match="ripple"):
        transverse_stability("ripple")


def _bend(c: np.ndarray, n: int, k: float, length_y: float) -> complex:
    """Amplitude of the crest displacement's first y harmonic (L0)."""
    rows = rows_from_coefficients(c)
    shift = -np.unwrap(np.angle(rows[:, n])) / k
    shift -= shift.mean()
    return complex(2.0 * np.mean(shift * np.exp(-2j * np.pi * np.arange(shift.size) / shift.size)))


@pytest.mark.slow
@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_small_ell_growth_matches_a_bent_ripple_simulation(name):
    model = st.get_model(name, 4.7)
    r = travelling_ripple(model, K_C, n_modes=16)
    wavelengths, lam_y = 2, 4
    length_x, length_y = wavelengths * r.length, lam_y * r.length
    ell = 2 * np.pi / length_y
    # Finite difference in ell of the neutral Bloch eigenvalue, and the eigenvalue at this ell.
    ts = transverse_stability(r, n_ell=4)
    predicted_fd = -ts.d_perp * ell**2
    lam = transverse_spectrum(r, np.array([0.0]), ell, ts.bloch_1d.n_bloch_modes)[0]
    lam_bloch = float(lam[np.argmin(np.abs(lam - predicted_fd))].real)
    # A slightly bent ripple H(x - eps cos(ell y)) on a domain of a few wavelengths.
    ny, m = 16, wavelengths * 16
    eps = 1e-3 * r.length
    y = np.arange(ny) * length_y / ny
    C = np.zeros(m, dtype=complex)
    C[::wavelengths] = r.coefficients
    kappa = 2 * np.pi * np.arange(m) / length_x
    rows = C[None, :] * np.exp(-1j * kappa[None, :] * eps * np.cos(ell * y)[:, None])
    c0 = coefficients_from_rows(rows)
    times = (0.25, 0.5, 1.0)
    # Co-moving with the ripple's fundamental, so that the step control sees the small bend.
    run = simulate_planform(
        model,
        (length_x, length_y),
        (m, ny),
        init=c0,
        t_end=times[-1],
        snapshot_times=times,
        measure_defects=False,
        fundamental=(0, wavelengths),
        options=SpectralOptions(co_moving=True, change_tol=1e-4),
    )
    snaps = dict(zip(np.round(run.snapshot_times, 12), run.snapshots, strict=True))
    b = [abs(_bend(snaps[t], wavelengths, r.k, length_y)) for t in times]
    rates = [math.log(b[i + 1] / b[i]) / (times[i + 1] - times[i]) for i in range(2)]
    assert abs(rates[0] / rates[1] - 1) < 5e-4  # a pure exponential
    assert abs(rates[1] / lam_bloch - 1) < 5e-4
    assert abs(lam_bloch / predicted_fd - 1) < 1e-3
