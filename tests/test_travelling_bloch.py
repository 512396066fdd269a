"""Floquet–Bloch stability of travelling ripples and the exact Eckhaus boundary."""

from __future__ import annotations

import numpy as np
import pytest

from saltation.linear import critical_point, unstable_bands
from saltation.models import get_model
from saltation.simulation import Resolution, simulate
from saltation.travelling import ComovingProblem, bloch_stability, eckhaus_boundary, travelling_ripple
from saltation.travelling._bloch import bloch_matrices
from saltation.travelling._fixed_point import real_rows

MODELS = ("no", "symmetric")


@pytest.mark.parametrize(("name", "k"), [("no", 4.43), ("symmetric", 4.43), ("no", 4.55)])
def test_bloch_spectrum_equals_long_domain_jacobian(name, k):
    """Bloch at mu = j k / n is the spectrum of the ordinary Jacobian on n wavelengths."""
    model = get_model(name, 4.62)
    r = travelling_ripple(model, k, n_modes=10)
    n, m = 4, 9
    c_long = np.zeros(n * m + 1, complex)
    c_long[::n] = r.coefficients
    problem = ComovingProblem(model, k / n, n * m + 1)
    d_c, _, _ = problem.jacobian(problem.state(c_long), r.phase_velocity, model.J)
    lam_long = np.linalg.eigvals(real_rows(d_c))
    top_long = lam_long[np.argsort(-lam_long.real)][:8]
    mus = np.arange(-1, 3) * k / n
    lam = np.linalg.eigvals(bloch_matrices(r, mus, n_bloch_modes=m)).ravel()
    # Every leading eigenvalue on the long domain is a Bloch eigenvalue at some mu = j k / n.
    dist = np.abs(top_long[:, None] - lam[None, :]).min(axis=1)
    assert np.max(dist) < 1e-9
    assert top_long[0].real == pytest.approx(0.0, abs=1e-10)  # translation


@pytest.mark.parametrize("name", MODELS)
def test_bloch_symmetries_and_neutral_modes(name):
    r = travelling_ripple(name, 4.5, J=4.7, n_modes=16)
    mu = np.array([0.3, -0.3])
    lam = np.linalg.eigvals(bloch_matrices(r, mu))
    assert np.max(np.abs(np.sort_complex(lam[0]) - np.sort_complex(lam[1].conj()))) < 1e-9
    s = bloch_stability(r)
    # Translation and mean-height modes at mu = 0 vanish to the discretisation error.
    assert s.neutral_defect < 1e-8
    assert s.stable and s.max_growth <= s.growth_tol
    assert s.mu[0] == 0.0 and s.mu[-1] == pytest.approx(r.k / 2)


def _edge_fractions(name, deltas, n_modes=12):
    cp = critical_point(name)
    out = []
    for d in deltas:
        e = eckhaus_boundary(name, cp.J_c * (1 + d), n_modes=n_modes)
        w = np.sqrt(2 * d)
        out.append(((cp.k_c - e.k_low) / w, (e.k_high - cp.k_c) / w))
    return np.array(out)


#: (J/J_c - 1) values of the near-onset sequence.
DELTAS = (0.004, 0.002, 0.001)


@pytest.mark.parametrize("name", MODELS)
def test_near_onset_eckhaus_converges_to_weakly_nonlinear(name):
    """(k_E - k_c)/sqrt(2(J/J_c - 1)), averaged over the edges, tends to the CGLE value."""
    from saltation.weakly_nonlinear import eckhaus_rederived

    fr = _edge_fractions(name, DELTAS)
    avg = fr.mean(axis=1)
    wnl = eckhaus_rederived(name).stable_fraction
    err = np.abs(avg - wnl)
    # Converges: the error falls with J -> J_c, roughly like J/J_c - 1.
    assert err[0] > err[1] > err[2]
    assert err[2] < 2e-3
    extrapolated = 2 * avg[2] - avg[1]  # Richardson in J/J_c - 1
    assert extrapolated == pytest.approx(wnl, abs=3e-4)
    # The edges are lopsided at O(epsilon) but the lopsidedness shrinks.
    lop = np.abs(fr[:, 0] - fr[:, 1])
    assert lop[-1] < lop[0] or lop.max() < 0.02
    # The Appendix's printed fractions [KBH eqs.] are not the limit.
    printed = {"no": 0.9095, "symmetric": 0.7571}[name]
    assert abs(extrapolated - printed) > 0.2


def _perturbed_long_domain(model, k, wavelengths, modes_per_wavelength, rel):
    r = travelling_ripple(model, k, n_modes=modes_per_wavelength + 1)
    n_modes = wavelengths * modes_per_wavelength + 1
    c = np.zeros(n_modes, complex)
    c[::wavelengths] = r.coefficients
    # The sideband pair at Bloch wave number mu = k / wavelengths.
    c[wavelengths - 1] += rel * r.coefficients[1]
    c[wavelengths + 1] += rel * r.coefficients[1]
    return r, c


@pytest.mark.parametrize(
    ("name", "J", "k", "t_end"),
    [
        # Between the exact boundary and the Appendix's printed one: the paper calls these stable.
        ("no", 4.8, 4.65, 30.0),
        ("symmetric", 5.5, 4.9, 10.0),
    ],
)
def test_simulation_confirms_unstable_ripple_changes_wavelength(name, J, k, t_end):
    model = get_model(name, J)
    n = 16
    cp = critical_point(name)
    printed = {"no": 0.9095, "symmetric": 0.7571}[name] * np.sqrt(2 * (J / cp.J_c - 1))
    _lo, hi = eckhaus_boundary(model, n_modes=16)
    assert hi < k < cp.k_c + printed
    r, c = _perturbed_long_domain(model, k, n, 4, 1e-2)
    s = bloch_stability(travelling_ripple(model, k, n_modes=24))
    assert not s.stable
    growth_at_domain_mu = np.linalg.eigvals(bloch_matrices(r, [k / n]))[0].real.max()
    assert growth_at_domain_mu > 0.1
    res = simulate(model, k, wavelengths=n, t_end=t_end, init=c, resolution=Resolution(n_modes=c.size))
    f = np.abs(res.final_coefficients)
    dominant = int(np.argmax(f[1:])) + 1
    assert dominant != n
    assert f[dominant] > 3 * f[n]


@pytest.mark.parametrize(("name", "J", "k"), [("no", 4.8, 4.5), ("symmetric", 5.5, 4.5)])
def test_simulation_confirms_stable_ripple_keeps_wavelength(name, J, k):
    model = get_model(name, J)
    n = 16
    _r, c = _perturbed_long_domain(model, k, n, 4, 1e-2)
    assert bloch_stability(travelling_ripple(model, k, n_modes=24)).stable
    res = simulate(model, k, wavelengths=n, t_end=10.0, init=c, resolution=Resolution(n_modes=c.size))
    f = np.abs(res.final_coefficients)
    assert int(np.argmax(f[1:])) + 1 == n
    # The sidebands decayed from 1e-2 of the fundamental.
    assert max(f[n - 1], f[n + 1]) < 3e-3 * f[n]


def test_eckhaus_band_lies_inside_existence_band_far_from_onset():
    model = get_model("symmetric", 6.0)
    lo, hi = eckhaus_boundary(model, n_modes=24, n_scan=12)
    band = unstable_bands(model)[0]
    assert band.k_low < lo < hi < band.k_high
    mid = travelling_ripple(model, 0.5 * (lo + hi), n_modes=24)
    assert bloch_stability(mid).stable
    outside = travelling_ripple(model, hi + 0.05, n_modes=24, guess=mid)
    assert not bloch_stability(outside).stable


def test_eckhaus_below_onset_raises():
    with pytest.raises(ValueError, match="J_c"):
        eckhaus_boundary("no", 4.5)


@pytest.mark.parametrize("name", MODELS)
def test_bloch_matrices_equal_their_definition(name):
    """B(mu) equals the definition: the model's landing sensitivity for each direction e^{i K_n x}."""
    model = get_model(name, 4.8)
    r = travelling_ripple(model, 4.5, n_modes=12)
    mu = np.array([0.0, 0.013, 0.7, 2.25])
    nb = 11
    xi, landing, profile = model.landing_map(r.coefficients, r.length, r.n_quad)
    wave = np.arange(-nb, nb + 1)[None, :] * r.k + mu[:, None]  # (n_mu, N)
    expected = np.empty((mu.size, wave.shape[1], wave.shape[1]), complex)
    for i in range(mu.size):
        dh_xi = np.exp(1j * np.multiply.outer(xi, wave[i]))
        dh_t = np.exp(1j * np.multiply.outer(landing, wave[i]))
        d_landing = model.landing_sensitivity(xi, landing, profile, dh_xi, dh_t)
        gain = (model.J / xi.size) * (-1j * wave[i])[:, None] * (dh_t.conj().T @ d_landing)
        expected[i] = gain + np.diag(model.creep_symbol(wave[i]) + 1j * r.phase_velocity * wave[i])
    got = bloch_matrices(r, mu, n_bloch_modes=nb)
    assert np.max(np.abs(got - expected)) < 1e-12 * np.max(np.abs(expected))


def test_the_scan_sign_is_the_sign_of_the_refined_scaled_growth():
    # An Eckhaus edge is a root of max_scaled_growth in k; the scan needs only its sign, which a
    # growing long-wave sideband settles early. Inside the band it is the full refined number.
    from saltation.travelling._bloch import max_scaled_growth, scaled_growth_sign

    model = get_model("no", 4.7)
    for k in (4.32, 4.45, 4.62):  # below, inside and above the band [4.3616, 4.5284]
        ripple = travelling_ripple(model, k, n_modes=16)
        full, sign = max_scaled_growth(ripple), scaled_growth_sign(ripple)
        assert np.sign(sign) == np.sign(full) != 0
        if full < 0:
            assert sign == full
        else:
            assert 0 < sign <= full
