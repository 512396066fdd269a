"""Eckhaus boundary [KBH Appendix]: the Appendix as printed, the program's sideband analysis, and the
full model's Bloch stability deciding between them."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from _independent import steady_ripple_by_scipy
from _printed import agrees
from saltation._status import Outcome
from saltation.cli import app
from saltation.linear import critical_point
from saltation.models import get_model
from saltation.weakly_nonlinear import (
    GinzburgLandau,
    appendix_constants,
    eckhaus_printed,
    eckhaus_rederived,
    ripple_prediction,
    sideband_growth,
)
from saltation.weakly_nonlinear._appendix import appendix_a4, appendix_a11_sides
from saltation.weakly_nonlinear._eckhaus import SIDEBAND_POINTS
from saltation.weakly_nonlinear._mean_mode import mean_mode_coupling

CRIT = critical_point("no")
Q0 = np.sqrt(2 / CRIT.J_c)


@pytest.fixture(scope="module")
def printed_no():
    return eckhaus_printed("no")


@pytest.fixture(scope="module")
def rederived():
    return {name: eckhaus_rederived(name) for name in ("no", "symmetric")}


# ------------------------------------------------------------------ as printed
def test_appendix_constants_agree_with_print(printed_no):
    c = printed_no.constants
    assert agrees(c.alpha0, "1.98183")
    assert agrees(c.alpha0_without_second_harmonic, "2.58559")
    assert agrees(c.beta, "0.834132")  # 1 - 4 lambda / k_c^4 ...
    assert abs(c.beta_as_printed - 0.834132) > 3  # ... not the printed 1 - 4 lambda / k_c^2


def test_appendix_a13_results_agree_with_print(printed_no):
    assert printed_no.status is Outcome.DEFINED
    assert agrees(printed_no.a13_max, "0.04484")
    assert agrees(printed_no.stable_fraction, "0.9095")
    assert agrees(printed_no.edge_amplitude_ratio, "0.4157")
    assert agrees(printed_no.band_coefficient, "1.654")
    lo, hi = printed_no.existence_band(4.62)
    assert (hi - lo) / 2 == pytest.approx(np.sqrt(2 * (4.62 / CRIT.J_c - 1)), rel=1e-6)


def test_symmetric_printed_appendix_is_not_reproducible_from_its_formulas():
    """(A-4) is Nishimori–Ouchi-specific: with the symmetric alpha0 and beta, (A-13) changes sign."""
    p = eckhaus_printed("symmetric")
    assert p.status is Outcome.UNDEFINED and np.isnan(p.stable_fraction)


def _rounding_interval(printed: str) -> tuple[float, float]:
    """The values that round to the printed decimal string."""
    half = 0.5 * 10.0 ** -len(printed.split(".")[1])
    return float(printed) - half, float(printed) + half


def _overlap(a: tuple[float, float], b: tuple[float, float]) -> bool:
    return min(a) <= max(b) and min(b) <= max(a)


def test_printed_symmetric_edge_numbers_follow_from_the_printed_fraction_by_the_programs_theory(rederived):
    """The paper's 0.6533 (amplitude ratio at the Eckhaus edge) and 1.1465 (band coefficient) of the
    symmetric relation follow from its printed fraction 0.7571 by the program's own weakly nonlinear
    theory of that relation: the ripple amplitude at k_c +- f eps q0 over that at k_c, and
    c = f^2 q0^2 J_c with the program's q0 and J_c. Every f that rounds to 0.7571 is tried."""
    r = rederived["symmetric"]
    cp = critical_point("symmetric")
    eps = 1e-3  # eps^2 = J - J_c; the mean of the two sides removes the O(eps) asymmetry, O(eps^2) << 5e-5
    model = get_model("symmetric", cp.J_c + eps**2)
    centre = ripple_prediction(model, cp.k_c).a1

    def edge_ratio(f: float) -> float:
        sides = [ripple_prediction(model, cp.k_c + s * f * eps * r.q0).a1 for s in (-1.0, 1.0)]
        return float(np.mean(sides)) / centre

    fractions = _rounding_interval("0.7571")
    ratios = tuple(edge_ratio(f) for f in fractions)
    assert ratios[1] < ratios[0]  # a wider stable band ends at a lower amplitude
    assert _overlap(ratios, _rounding_interval("0.6533")), ratios
    coefficients = tuple(dataclasses.replace(r, stable_fraction=f).band_coefficient for f in fractions)
    assert _overlap(coefficients, _rounding_interval("1.1465")), coefficients
    # ... and the program's own fraction is not the printed one
    assert not _overlap((r.stable_fraction, r.stable_fraction), fractions)


def test_a11_sides_are_symmetric_about_the_midpoint(printed_no):
    c = printed_no.constants
    sp, sm, alpha, omega = appendix_a4(c, 0.2, 0.3, 0.2)
    mid = (sp - sm) / (2 * alpha)
    d = np.array([0.1, 0.5, 1.3])
    left = appendix_a11_sides(mid - d, sp, sm, alpha, omega)
    right = appendix_a11_sides(mid + d, sp, sm, alpha, omega)
    np.testing.assert_allclose(left[0], right[0], rtol=1e-12)
    np.testing.assert_allclose(left[1], right[1], rtol=1e-12)


# ------------------------------------------------------------------- rederived
def test_sideband_scan_matches_the_closed_form_criterion(rederived):
    """The numerical scan against Newell/Stuart-DiPrima: q_E^2 = (1 + bc)/(3 + bc + 2c^2)."""
    for e in rederived.values():
        b, c = e.ginzburg_landau.b, e.ginzburg_landau.c
        assert e.stable_fraction == pytest.approx(np.sqrt((1 + b * c) / (3 + b * c + 2 * c * c)), abs=2e-5)


def test_real_ginzburg_landau_gives_one_over_root_three():
    gl = GinzburgLandau(k_c=1.0, J_c=1.0, growth=1.0 + 0j, diffusion=1.0 + 0j, cubic=-1.0 + 0j)
    p = np.geomspace(1e-4, 2, SIDEBAND_POINTS)
    assert np.nanmax(sideband_growth(gl, 0.57, p)) < 1e-12
    assert np.nanmax(sideband_growth(gl, 0.58, p)) > 1e-6
    # The phase mode is neutral at p -> 0: zero to round-off of the O(1) sideband matrix (1e-13 ~ 450 ulp).
    assert sideband_growth(gl, 0.3, np.array([0.0]))[0] == pytest.approx(0.0, abs=1e-13)


def test_rederived_fractions_disagree_with_print(rederived):
    assert rederived["no"].stable_fraction == pytest.approx(0.4223, abs=1e-4)
    assert rederived["symmetric"].stable_fraction == pytest.approx(0.5191, abs=1e-4)
    assert not agrees(rederived["no"].stable_fraction, "0.9095")
    assert not agrees(rederived["symmetric"].stable_fraction, "0.7571")


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_mean_height_does_not_enter_at_this_order(name):
    """|F B| ~ kappa^2: the conserved mean mode changes the sideband matrix only at O(eps)."""
    order, _kappa, prod = mean_mode_coupling(get_model(name, CRIT.J_c), CRIT.k_c)
    assert order == pytest.approx(2.0, abs=0.15)
    assert prod[-1] < prod[0]


def test_corrected_a4_in_the_papers_own_a12_gives_the_rederived_fraction(rederived):
    """Cause of the disagreement: (A-4)'s M^2 terms. With Sigma = -lambda M^2 + ..., Omega = 2 mu M^2 + ...
    the paper's own decay condition (A-12) yields the program's fraction."""
    from saltation.weakly_nonlinear import harmonic_coefficients
    from saltation.weakly_nonlinear._appendix import appendix_a12_stable

    c = appendix_constants("no")
    mu = harmonic_coefficients(get_model("no", c.J_c), c.k_c).landau.imag
    k2 = c.k_c**2
    qp = c.q0 * np.geomspace(1e-5, 3, 2000)

    def stable(frac):
        q, M2 = frac * c.q0, c.amplitude_squared_q0 * (1 - frac**2)
        base = -2 * c.landau / k2 * M2 - qp**2
        sp, sm = k2 / 2 * (base - 2 * q * qp), k2 / 2 * (base + 2 * q * qp)
        return bool(np.all(appendix_a12_stable(sp, sm, c.alpha0 * k2 * M2, 2 * mu * M2 + 3 * c.k_c * qp**2)))

    f = rederived["no"].stable_fraction
    assert stable(f - 0.01) and not stable(f + 0.01)


# ------------------------------------------------- the full model decides (Bloch)
@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_full_model_bloch_boundary_confirms_rederived(name, rederived):
    from saltation.travelling import eckhaus_boundary

    J = 4.62
    eps = np.sqrt(J - CRIT.J_c)
    edges = eckhaus_boundary(get_model(name, J), J)
    half = (edges.k_high - edges.k_low) / 2 / (eps * Q0)
    assert half == pytest.approx(rederived[name].stable_fraction, abs=0.02)
    printed = {"no": 0.9095, "symmetric": 0.7571}[name]
    assert abs(half - printed) > 0.2


def _steady(model, k, n=10):
    c, v, _ = steady_ripple_by_scipy(model, k, n)
    return c, v


def _bloch_top(model, k, c, v, mu):
    # Own Bloch operator (independent of saltation.travelling): modes e^{i(nk + mu)x}, |n| <= M.
    M = c.size - 1
    xi, T, prof = model.landing_map(c, 2 * np.pi / k, 8 * c.size)
    K = np.arange(-M, M + 1) * k + mu
    dT = model.landing_sensitivity(xi, T, prof, np.exp(1j * np.outer(xi, K)), np.exp(1j * np.outer(T, K)))
    A = model.J * np.einsum("jm,jn->mn", -1j * K * np.exp(-1j * np.outer(T, K)), dT) / xi.size
    return np.linalg.eigvals(A + np.diag(-(K**2) + 1j * K * v)).real.max()


@pytest.mark.parametrize(("name", "stable_frac", "unstable_frac"), [("no", 0.3, 0.6), ("symmetric", 0.4, 0.65)])
def test_own_bloch_check_between_printed_and_rederived(name, stable_frac, unstable_frac):
    """Ripples with rederived < q/q0 < printed are unstable in the full model."""
    J = 4.62
    eps = np.sqrt(J - CRIT.J_c)
    m = get_model(name, J)
    mus = eps * Q0 * np.array([0.05, 0.1, 0.2, 0.3])
    for frac, unstable in ((stable_frac, False), (unstable_frac, True)):
        k = CRIT.k_c + eps * frac * Q0
        c, v = _steady(m, k)
        top = max(_bloch_top(m, k, c, v, mu) for mu in mus)
        assert (top > 1e-5) if unstable else (top < -1e-6), (frac, top)


# ------------------------------------------------------------------------ CLI
def test_cli_eckhaus_json():
    res = CliRunner().invoke(app, ["eckhaus", "--model", "no", "--J", "4.62", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    assert agrees(d["printed"]["stable_fraction"], "0.9095")
    assert d["rederived"]["stable_fraction"] == pytest.approx(0.4223, abs=1e-4)
    lo, hi = d["bands"]["eckhaus_rederived"]
    assert lo < CRIT.k_c < hi
    assert d["bands"]["existence"][0] < d["bands"]["eckhaus_printed"][0] < lo


def test_cli_eckhaus_text_and_bad_flux():
    from saltation.cli import main

    res = CliRunner().invoke(app, ["eckhaus", "--model", "symmetric"])
    assert res.exit_code == 0 and "rederived" in res.output
    assert main(["eckhaus", "--J", "4.0"]) == 2


# ------------------------------------------------------------------ input validation
bad_positive = st.one_of(st.floats(max_value=0.0), st.just(float("nan")), st.just(float("inf")))


@given(n=st.integers(max_value=9))
def test_sideband_scan_size_is_validated(n):
    with pytest.raises(ValueError, match=rf"n_points must be an integer >= 10, got {n}"):
        eckhaus_rederived("no", n_points=n)


@given(x=bad_positive)
def test_scan_limits_and_tolerances_are_validated(x):
    with pytest.raises(ValueError, match="p_max must be finite and > 0"):
        eckhaus_rederived("no", p_max=x)
    with pytest.raises(ValueError, match="xtol must be finite and > 0"):
        eckhaus_rederived("no", xtol=x)
    with pytest.raises(ValueError, match="q_max must be finite and > 0"):
        eckhaus_printed("no", q_max=x)


@given(J=bad_positive)
def test_band_fluxes_are_validated(J, printed_no, rederived):
    for result in (printed_no, rederived["no"]):
        for band in (result.existence_band, result.eckhaus_band):
            with pytest.raises(ValueError, match="J must be finite and > 0"):
                band(J)


def test_bands_are_centred_on_k_c_and_nested(printed_no, rederived):
    for result in (printed_no, rederived["no"]):
        lo, hi = result.existence_band(CRIT.J_c + 0.04)
        e_lo, e_hi = result.eckhaus_band(CRIT.J_c + 0.04)
        assert (lo + hi) / 2 == pytest.approx(CRIT.k_c, abs=1e-12)
        assert hi - lo == pytest.approx(2 * 0.2 * Q0, rel=1e-6)  # 2 eps q0, eps = 0.2
        assert e_hi - e_lo == pytest.approx((hi - lo) * result.stable_fraction, rel=1e-12)
        assert result.existence_band(CRIT.J_c / 2) == (CRIT.k_c, CRIT.k_c)  # no ripples below onset
