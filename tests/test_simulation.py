"""Physics of the simulator: linear regime, invariants, convergence, paper values [KBH Sec. V]."""

from __future__ import annotations

import numpy as np
import pytest

from saltation import get_model
from saltation._status import Outcome
from saltation.linear import critical_point
from saltation.simulation import (
    METHODS,
    InitialBed,
    PaperOptions,
    Resolution,
    SpectralOptions,
    SteadyStateCriterion,
    simulate,
)

K_C = critical_point("no").k_c
J_C = critical_point("no").J_c
EPS = float(np.finfo(float).eps)


def _linear_rates(result):
    """Growth rate and drift speed of the fundamental between the first and last sample."""
    T = result.times[-1] - result.times[0]
    growth = np.log(result.a1[-1] / result.a1[0]) / T
    drift = (result.phase[-1] - result.phase[0]) / (result.k * T)
    return growth, drift


@pytest.mark.parametrize("name", ["no", "symmetric"])
@pytest.mark.parametrize(
    ("J", "k"),
    [(4.8, K_C), (4.62, 2.0), (4.62, 8.0), (4.8, 4.0)],
    ids=["in-band", "below-band", "above-band", "band-edge-side"],
)
def test_small_amplitude_growth_and_drift_match_linear_theory(name, J, k):
    model = get_model(name, J)
    L = complex(model.linear_symbol(k))
    sigma, omega = L.real, -L.imag
    t_end = min(2.0, 1.0 / abs(sigma))
    result = simulate(
        model,
        k,
        t_end=t_end,
        init=InitialBed("sine", amplitude=1e-6),
        resolution=Resolution(n_modes=8),
        steady=SteadyStateCriterion(flat_tol=0.0),
    )
    growth, drift = _linear_rates(result)
    assert result.t_end == pytest.approx(t_end, rel=100 * EPS)  # the last step lands on t_end: ~1 ulp
    assert growth == pytest.approx(sigma, rel=1e-6)
    assert drift == pytest.approx(omega / k, rel=1e-6)


def test_band_classification_of_the_cases():
    # The parametrised cases above really are inside and outside the unstable band.
    m = get_model("no", 4.8)
    assert np.real(m.linear_symbol(K_C)) > 0
    assert np.real(m.linear_symbol(4.0)) < 0
    assert np.real(get_model("no", 4.62).linear_symbol(np.array([2.0, 8.0]))).max() < 0


@pytest.mark.parametrize(("name", "tol"), [("spectral", 1e-6), ("paper", 5e-2)])
def test_every_method_reproduces_the_linear_solution(name, tol):
    assert set(METHODS) == {"spectral", "paper"}
    model = get_model("no", 4.62)
    k = 2.0
    L = complex(model.linear_symbol(k))
    options = PaperOptions(n_sites=128) if name == "paper" else None
    result = simulate(
        model,
        k,
        method=METHODS[name],
        options=options,
        t_end=0.1,
        init=InitialBed("sine", amplitude=1e-6),
        steady=SteadyStateCriterion(flat_tol=0.0),
    )
    growth, drift = _linear_rates(result)
    assert growth == pytest.approx(L.real, rel=tol)
    assert drift == pytest.approx(-L.imag / k, rel=tol)


def test_paper_scheme_drifts_the_mean_while_spectral_conserves_it():
    model = get_model("no", 4.7)
    paper = simulate(model, K_C, method="paper", options=PaperOptions(n_sites=32), t_end=2.0)
    assert abs(paper.mean_height[-1]) > 1e-6  # the artifact of KBH Sec. V


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_mean_height_conserved_over_a_long_run(name):
    c0 = np.zeros(32, dtype=complex)
    c0[0], c0[1], c0[2] = 0.03, 0.05, 0.01j
    result = simulate(get_model(name, 4.7), K_C, init=c0, steady=SteadyStateCriterion(steady_tol=1e-10))
    assert result.converged and result.t_end > 10
    assert np.max(np.abs(result.mean_height - 0.03)) <= 1e-12
    assert abs(result.final_coefficients[0] - 0.03) <= 1e-12


def test_spectral_convergence_as_modes_double():
    model = get_model("no", 4.8)
    a1 = {
        n: simulate(
            model, K_C, resolution=Resolution(n_modes=n), steady=SteadyStateCriterion(steady_tol=1e-12)
        ).diagnostics["a1"]
        for n in (4, 8, 16, 48)
    }
    errors = [abs(a1[n] / a1[48] - 1) for n in (4, 8, 16)]
    assert errors[0] > 1e-3
    assert errors[1] < 1e-2 * errors[0]
    assert errors[2] < 1e-2 * errors[1]
    assert errors[2] < 1e-7


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_translating_the_initial_profile_translates_the_solution(name):
    rng = np.random.default_rng(7)
    n_modes, shift = 16, 0.3172
    c0 = np.zeros(n_modes, dtype=complex)
    c0[1:4] = (rng.standard_normal(3) + 1j * rng.standard_normal(3)) * np.array([0.04, 0.01, 0.003])
    model = get_model(name, 4.7)
    length = 2 * np.pi / K_C
    kappa = 2 * np.pi * np.arange(n_modes) / length
    a = simulate(model, K_C, t_end=3.0, init=c0, resolution=Resolution(n_modes=n_modes))
    b = simulate(model, K_C, t_end=3.0, init=c0 * np.exp(-1j * kappa * shift), resolution=Resolution(n_modes=n_modes))
    expected = a.final_coefficients * np.exp(-1j * kappa * shift)
    assert np.max(np.abs(b.final_coefficients - expected)) < 1e-11


def test_symmetric_relation_ignores_a_constant_height():
    c0 = np.zeros(16, dtype=complex)
    c0[1], c0[2] = 0.05, 0.004 - 0.002j
    model = get_model("symmetric", 4.7)
    a = simulate(model, K_C, t_end=5.0, init=c0, resolution=Resolution(n_modes=16))
    lifted = c0.copy()
    lifted[0] += 0.37
    b = simulate(model, K_C, t_end=5.0, init=lifted, resolution=Resolution(n_modes=16))
    assert np.max(np.abs(b.final_coefficients[1:] - a.final_coefficients[1:])) < 1e-12
    # exact by construction: the m = 0 mode has E = exp(0) = 1 and a remainder of exactly 0
    assert b.final_coefficients[0] == 0.37
    assert b.diagnostics["phase_velocity"] == pytest.approx(a.diagnostics["phase_velocity"], rel=1e-12)


def test_nishimori_ouchi_does_depend_on_a_constant_height():
    c0 = np.zeros(16, dtype=complex)
    c0[1] = 0.05
    lifted = c0.copy()
    lifted[0] = 0.1
    model = get_model("no", 4.7)
    a = simulate(model, K_C, t_end=2.0, init=c0, resolution=Resolution(n_modes=16))
    b = simulate(model, K_C, t_end=2.0, init=lifted, resolution=Resolution(n_modes=16))
    assert abs(abs(a.final_coefficients[1]) - abs(b.final_coefficients[1])) > 1e-4


def test_nishimori_ouchi_steady_ripple_matches_eq38_near_onset():
    J = 4.62
    result = simulate(get_model("no", J), K_C)
    d = result.diagnostics
    assert result.status == Outcome.STEADY and d["converged"] and not d["folded"]
    eps2 = J - 4.603  # [KBH eq. 38]: a1^2 = 0.25946 eps^2, J_c = 4.603
    assert d["a1"] ** 2 == pytest.approx(0.25946 * eps2, rel=0.06)
    assert d["a1"] ** 2 == pytest.approx(0.25946 * (J - J_C), rel=0.05)
    assert d["phase_velocity"] == pytest.approx(-1.0, abs=0.05)


def test_symmetric_steady_ripple_phase_velocity_near_onset():
    result = simulate(get_model("symmetric", 4.62), K_C)
    assert result.status == Outcome.STEADY
    assert result.diagnostics["phase_velocity"] == pytest.approx(-5.6, abs=0.06)


def test_steady_state_agrees_with_a_tighter_run():
    model = get_model("no", 4.7)
    loose = simulate(model, K_C).diagnostics
    tight = simulate(
        model,
        K_C,
        options=SpectralOptions(change_tol=1e-4),
        resolution=Resolution(n_modes=48),
        steady=SteadyStateCriterion(steady_tol=1e-12),
    ).diagnostics
    assert loose["a1"] == pytest.approx(tight["a1"], rel=1e-7)
    assert loose["phase_velocity"] == pytest.approx(tight["phase_velocity"], rel=1e-7)


def test_cox_matthews_variant_reaches_the_same_steady_state():
    model = get_model("no", 4.7)
    ho = simulate(
        model, K_C, resolution=Resolution(n_modes=16), steady=SteadyStateCriterion(steady_tol=1e-10)
    ).diagnostics
    cm = simulate(
        model,
        K_C,
        options=SpectralOptions(variant="cox-matthews", change_tol=1e-3),
        resolution=Resolution(n_modes=16),
        steady=SteadyStateCriterion(steady_tol=1e-10),
    ).diagnostics
    assert cm["a1"] == pytest.approx(ho["a1"], rel=1e-8)
    assert cm["phase_velocity"] == pytest.approx(ho["phase_velocity"], rel=1e-8)


def test_outside_the_band_the_bed_flattens():
    result = simulate(get_model("no", 4.62), 3.5, resolution=Resolution(n_modes=8))
    assert result.status == Outcome.FLAT and result.converged


def test_a_start_below_flat_tol_grows_where_a_mode_of_the_domain_grows():
    """Flat is an end state only where the flat bed is stable on the domain: a sine of amplitude 1e-12
    (below flat_tol = 1e-10) at J = 4.7 grows to the travelling ripple, at J = 4.5 it is flat at once,
    and an exactly flat bed is a fixed point at either J."""
    tiny = InitialBed("sine", amplitude=1e-12)
    grown = simulate(get_model("no", 4.7), K_C, init=tiny, resolution=Resolution(n_modes=16))
    reference = simulate(get_model("no", 4.7), K_C, resolution=Resolution(n_modes=16))
    assert grown.status == Outcome.STEADY, grown.message
    assert grown.diagnostics["a1"] == pytest.approx(reference.diagnostics["a1"], rel=1e-8)
    below = simulate(get_model("no", 4.5), K_C, init=tiny, resolution=Resolution(n_modes=16))
    assert below.status == Outcome.FLAT and below.steps == 0
    still = simulate(get_model("no", 4.7), K_C, init=np.zeros(16, complex), resolution=Resolution(n_modes=16))
    assert still.status == Outcome.FLAT and "fixed point" in still.message


def test_noise_start_is_reproducible_for_a_seed():
    model = get_model("no", 4.7)
    a = simulate(model, K_C, t_end=1.0, init=InitialBed("noise", seed=11), resolution=Resolution(n_modes=8))
    b = simulate(model, K_C, t_end=1.0, init=InitialBed("noise", seed=11), resolution=Resolution(n_modes=8))
    c = simulate(model, K_C, t_end=1.0, init=InitialBed("noise", seed=12), resolution=Resolution(n_modes=8))
    assert np.array_equal(a.final_coefficients, b.final_coefficients)
    assert np.array_equal(a.a1, b.a1)
    assert not np.array_equal(a.final_coefficients, c.final_coefficients)


def test_several_wavelengths_give_the_same_ripple():
    model = get_model("no", 4.7)
    one = simulate(model, K_C, resolution=Resolution(n_modes=16)).diagnostics
    two = simulate(model, K_C, wavelengths=2, resolution=Resolution(n_modes=32)).diagnostics
    assert two["a1"] == pytest.approx(one["a1"], rel=1e-7)
    assert two["phase_velocity"] == pytest.approx(one["phase_velocity"], rel=1e-7)


def test_fold_of_the_landing_map_is_reported():
    # h = A cos(kx) folds the Nishimori-Ouchi map where 1 + h' < 0, i.e. A k > 1.
    result = simulate(get_model("no", 4.7), K_C, t_end=1e-3, init=InitialBed("sine", amplitude=1.5 / K_C))
    assert result.folded and result.diagnostics["folded"]
    assert "folded" in result.message
    calm = simulate(get_model("no", 4.7), K_C, t_end=1e-3, init=InitialBed("sine", amplitude=0.5 / K_C))
    assert not calm.folded
