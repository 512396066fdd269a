"""Linear stability of the flat bed [KBH Sec. III]: paper values and independent checks."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import optimize

from saltation import (
    NishimoriOuchi,
    Symmetric,
    critical_point,
    frequency,
    get_model,
    group_velocity,
    growth_rate,
    linear_stability,
    neutral_flux,
    phase_velocity,
    unstable_bands,
)

MODELS = ("no", "symmetric")
EPS = float(np.finfo(float).eps)


def printed(value: float, digits: int) -> float:
    """``value`` rounded to the printed number of decimals."""
    return round(value, digits)


def truncated(value: float, digits: int) -> float:
    """``value`` truncated (not rounded) to the printed number of decimals."""
    return math.trunc(value * 10**digits) / 10**digits


@pytest.mark.parametrize("name", MODELS)
def test_critical_point_matches_paper(name):
    """k_c = 4.493, J_c = 4.603, lambda_c = 1.398 [KBH eqs. 15-17]."""
    crit = critical_point(name)
    assert printed(crit.k_c, 3) == 4.493
    assert printed(crit.J_c, 3) == 4.603
    assert printed(crit.wavelength_c, 3) == 1.398


def test_onset_velocities_match_paper():
    """Phase velocity -1 (NO) and -5.60 (symmetric); group velocity 19.19 and 14.58 [KBH Sec. III]."""
    no, sym = critical_point("no"), critical_point("symmetric")
    assert no.phase_velocity_c == pytest.approx(-1.0, abs=1e-9)
    assert printed(sym.phase_velocity_c, 2) == -5.60
    assert printed(no.group_velocity_c, 2) == 19.19
    # The paper prints 14.58 for 14.5874...: truncated, not rounded.
    assert printed(sym.group_velocity_c, 2) == 14.59
    assert truncated(sym.group_velocity_c, 2) == 14.58


def test_critical_point_independent_route():
    """The paper's route tan k_c = k_c, J_c = -1/cos k_c [KBH eqs. 16-17] against the program's minimisation."""
    k_c = optimize.brentq(lambda k: math.tan(k) - k, math.pi + 0.1, 1.5 * math.pi - 1e-9, xtol=1e-15)
    J_c = -1.0 / math.cos(k_c)
    crit = critical_point("no")
    assert crit.k_c == pytest.approx(k_c, rel=1e-11)
    assert crit.J_c == pytest.approx(J_c, rel=1e-13)
    # Closed forms at onset: v = -1 and v = -(1 + J_c); v_g = k_c^2 - 1 and k_c^2 - 1 - J_c.
    assert critical_point("symmetric").phase_velocity_c == pytest.approx(-(1 + J_c), rel=1e-9)
    assert crit.group_velocity_c == pytest.approx(k_c**2 - 1, rel=1e-9)
    assert critical_point("symmetric").group_velocity_c == pytest.approx(k_c**2 - 1 - J_c, rel=1e-9)


@pytest.mark.parametrize("name", MODELS)
def test_growth_rate_vanishes_at_critical_point(name):
    crit = critical_point(name)
    model = get_model(name, crit.J_c)
    # sigma = -k^2 - J k sin k: two terms of size k_c^2 ~ 20 cancel; 100 ulp of them
    assert abs(growth_rate(model, crit.k_c)) < 100 * EPS * crit.k_c**2
    # ... and is a maximum in k there: sigma < 0 on both sides.
    assert np.all(growth_rate(model, [crit.k_c - 1e-3, crit.k_c + 1e-3]) < 0)


@pytest.mark.parametrize("k", [1.0, 3.0, 4.4934, 5.5, 11.0])
def test_symbols_match_paper_formulae(k):
    """sigma = -k^2 - J k sin k, omega = J k cos k (NO), -J k (1 - cos k) (symmetric) [KBH eqs. 13-14]."""
    J = 4.7
    no, sym = NishimoriOuchi(J), Symmetric(J)
    # 100 ulp of the terms (k^2 and J k), which cancel near the band: the result itself may be small
    tol = 100 * EPS * (k**2 + J * k)
    assert growth_rate(no, k) == pytest.approx(-(k**2) - J * k * math.sin(k), rel=0, abs=tol)
    assert growth_rate(sym, k) == pytest.approx(growth_rate(no, k), rel=0, abs=tol)
    assert frequency(no, k) == pytest.approx(J * k * math.cos(k), rel=0, abs=tol)
    assert frequency(sym, k) == pytest.approx(-J * k * (1 - math.cos(k)), rel=0, abs=tol)
    assert phase_velocity(no, k) == pytest.approx(J * math.cos(k), rel=0, abs=tol / k)


@pytest.mark.parametrize("k", [2.0, 4.4934, 5.1])
def test_group_velocity_against_closed_form(k):
    """d omega/dk = J(cos k - k sin k) for NO; lower by J for the symmetric relation."""
    J = 4.65
    vg_no = J * (math.cos(k) - k * math.sin(k))
    assert group_velocity(NishimoriOuchi(J), k) == pytest.approx(vg_no, rel=1e-10)
    assert group_velocity(Symmetric(J), k) == pytest.approx(vg_no - J, rel=1e-10)


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("k", [1.3, 4.4, 4.6, 7.9])
def test_linear_symbol_is_the_linearisation_of_the_full_gain(name, k):
    """Two independent routes: the analytic symbol and the Fréchet derivative of the nonlocal RHS."""
    model = get_model(name, 4.7)
    length = 2 * np.pi / k
    c = np.zeros(8, complex)
    delta = 1e-6
    c[1] = delta
    plus = model.rhs(c, length)[1]
    c[1] = -delta
    minus = model.rhs(c, length)[1]
    derivative = (plus - minus) / (2 * delta)
    assert derivative == pytest.approx(model.linear_symbol(k), rel=1e-8)


def test_two_dimensional_rate_is_largest_at_zero_ky():
    """sigma(k, ky) = -k^2 - ky^2 - J k sin k < sigma(k, 0) for ky != 0 [KBH eq. 20]."""
    model = NishimoriOuchi(4.7)
    k = np.linspace(3.5, 5.5, 41)[:, None]
    ky = np.linspace(-2.0, 2.0, 41)[None, :]
    sigma = growth_rate(model, k, ky)
    assert np.all(np.argmax(sigma, axis=1) == 20)
    assert np.allclose(sigma[:, 20], growth_rate(model, k[:, 0]))
    assert np.allclose(sigma, growth_rate(model, k[:, 0])[:, None] - ky**2)


@pytest.mark.parametrize("name", MODELS)
def test_band_edges_and_fastest_mode(name):
    model = get_model(name, 4.7)
    (band,) = unstable_bands(model)
    assert abs(growth_rate(model, band.k_low)) < 1e-12
    assert abs(growth_rate(model, band.k_high)) < 1e-12
    assert band.k_low < critical_point(name).k_c < band.k_high
    # Neutral flux at the edges is J itself: the band sits on the neutral curve.
    assert neutral_flux(name, [band.k_low, band.k_high]) == pytest.approx([4.7, 4.7], rel=1e-10)
    # The fastest mode is a maximum: a slight step either way lowers sigma.
    for dk in (-1e-4, 1e-4):
        assert growth_rate(model, band.k_max + dk) < band.sigma_max
    # Near onset the band half-width follows sqrt(2 (J/J_c - 1)) to leading order.
    J_c = critical_point(name).J_c
    for J in (J_c + 1e-4, J_c + 1e-6):
        (b,) = unstable_bands(get_model(name, J))
        half = 0.5 * (b.k_high - b.k_low)
        assert half / math.sqrt(2 * (J / J_c - 1)) == pytest.approx(1.0, rel=2 * math.sqrt(J - J_c))


def test_no_band_below_onset_and_several_far_above():
    assert unstable_bands(NishimoriOuchi(4.6)) == []
    assert linear_stability(NishimoriOuchi(4.6)).stable
    bands = unstable_bands(NishimoriOuchi(30.0))
    assert len(bands) >= 4
    assert all(b1.k_high < b2.k_low for b1, b2 in itertools.pairwise(bands))
    # Each band of NO sits where sin k < 0, i.e. inside ((2n+1) pi, (2n+2) pi).
    for b in bands:
        n = math.floor(b.k_low / math.pi)
        assert n % 2 == 1 and b.k_high < (n + 1) * math.pi


def test_linear_stability_summary():
    stab = linear_stability(Symmetric(4.7))
    d = stab.to_dict()
    for key in ("k_c", "J_c", "wavelength_c", "phase_velocity_c", "group_velocity_c", "band", "k_max", "sigma_max"):
        assert key in d
    assert d["band"][0][0] < d["k_max"] < d["band"][0][1]
    assert d["sigma_max"] == pytest.approx(float(growth_rate(Symmetric(4.7), d["k_max"])))


@given(k=st.one_of(st.floats(max_value=0.0), st.just(float("nan")), st.just(float("inf"))))
def test_bad_wavenumber_is_rejected(k):
    with pytest.raises(ValueError, match="k must be finite and > 0"):
        growth_rate(NishimoriOuchi(4.7), k)
