"""The onset of the linear theory where it is not a finite-wavelength minimum of the neutral curve.

Each answer of :func:`saltation.critical_point` is checked two independent ways:
against the saltation symbol's closed form (the laws' symbols are elementary
functions, derived in the comments) and against a dense scan of
:func:`saltation.growth_rate` over k and J, which knows nothing of the neutral curve.
"""

from __future__ import annotations

import json
import pickle

import numpy as np
import pytest
from scipy import optimize

import saltation as st
from saltation.cli import main as cli_main
from saltation.limits import J_MAX
from saltation.linear import LongWaveOnsetError, NoOnsetError, OnsetError, critical_point, linear_stability
from saltation.models import get_law

#: Wave numbers of the independent scans: the band of the paper's relations and two of its repeats.
K_SCAN = np.linspace(0.01, 40.0, 8001)

#: The paper's critical point in closed form: tan k_c = k_c on (pi, 3 pi / 2), J_c = -k_c / sin k_c.
K_C_NO = optimize.brentq(lambda k: np.sin(k) - k * np.cos(k), np.pi + 0.1, 1.5 * np.pi - 1e-9, xtol=1e-15)
J_C_NO = -K_C_NO / np.sin(K_C_NO)


def _max_growth(model, J: float) -> float:
    return float(np.max(st.growth_rate(model, K_SCAN, J=J)))


# ------------------------------------------------------------------ no onset


@pytest.mark.parametrize(("law", "params"), [("slope-ejection", {"alpha": 1.0}), ("gamma-hops", {"spread": 1.0}),
                                             ("gamma-hops", {"spread": 2.0})])  # fmt: skip
def test_a_law_stable_at_every_flux_has_no_onset(law, params):
    m = get_law(law, 1.0, **params)
    # Closed forms of Re S (hop 1): slope ejection (alpha - 1) k sin k, zero at alpha = 1; gamma hops
    # -k r^-p sin(p phi) with r e^{i phi} = 1 + i k spread, p = 1 + 1/spread: p phi < pi for spread >= 1.
    salt = np.real(m.saltation_symbol(K_SCAN))
    if law == "slope-ejection":
        expected = (params["alpha"] - 1.0) * K_SCAN * np.sin(K_SCAN)
    else:
        theta = params["spread"]
        p = 1.0 + 1.0 / theta
        expected = -K_SCAN * np.hypot(1.0, K_SCAN * theta) ** -p * np.sin(p * np.arctan(K_SCAN * theta))
    np.testing.assert_allclose(salt, expected, rtol=1e-12, atol=1e-14 * K_SCAN.max())
    assert np.all(expected <= 0.0)
    # Independently: no mode of the scan grows, even at the largest flux the program takes.
    for J in (1.0, 100.0, J_MAX):
        assert _max_growth(m, J) < 0.0
    with pytest.raises(NoOnsetError) as info:
        critical_point(m)
    text = str(info.value)
    assert f"the flat bed of the {law} law" in text and "is stable at every flux J" in text
    assert "\n" not in text and "np.float64" not in text
    assert isinstance(info.value, ValueError) and info.value.model == law
    assert info.value.law_parameters == params


def test_no_onset_gives_a_stable_linear_stability_without_critical_point():
    m = get_law("slope-ejection", 6.0, alpha=1.0)
    ls = linear_stability(m)
    assert ls.stable and ls.bands == [] and ls.critical is None and ls.onset is None and ls.J_c is None
    d = ls.to_dict()
    assert d["onset"] is None and d["k_c"] is None and d["J_c"] is None and d["band"] == []
    assert "stable at every flux" in d["message"]
    ds = ls.to_dataset()
    assert np.isnan(float(ds["k_c"])) and ds.attrs.get("onset", "none") == "none"


def test_an_onset_beyond_the_flux_range_is_no_onset_in_it():
    # spread 0.9: p phi > pi needs k spread > tan(pi / p) ~ 12, where Re S ~ r^-p is tiny: J_n >> J_MAX.
    m = get_law("gamma-hops", 1.0, spread=0.9)
    assert _max_growth(m, J_MAX) < 0.0
    with pytest.raises(NoOnsetError, match=r"stable at every flux J <= 10000"):
        critical_point(m)


def test_onset_errors_survive_pickling():
    for exc in (NoOnsetError("m", "slope-ejection", {"alpha": 1.0}), LongWaveOnsetError("m", "x", {}, 1.5)):
        back = pickle.loads(pickle.dumps(exc))
        assert type(back) is type(exc) and str(back) == "m" and back.model == exc.model
    assert pickle.loads(pickle.dumps(LongWaveOnsetError("m", "x", {}, 1.5))).J_c == 1.5
    assert issubclass(NoOnsetError, OnsetError) and issubclass(LongWaveOnsetError, OnsetError)
    assert st.NoOnsetError is NoOnsetError and st.LongWaveOnsetError is LongWaveOnsetError


# ------------------------------------------------------------------ long-wave onset


@pytest.mark.parametrize("alpha", [1.5, 2.0, 4.0])
def test_slope_ejection_above_one_has_a_long_wave_onset(alpha):
    # sigma = -k^2 + J (alpha - 1) k sin k, so J_n(k) = k / ((alpha - 1) sin k) on (0, pi): increasing
    # (its derivative has the sign of sin k - k cos k > 0), with infimum 1 / (alpha - 1) at k -> 0;
    # the later bands (2 pi, 3 pi), ... have J_n > 2 pi / (alpha - 1).
    J_c = 1.0 / (alpha - 1.0)
    m = get_law("slope-ejection", 1.0, alpha=alpha)
    with pytest.raises(LongWaveOnsetError) as info:
        critical_point(m)
    assert info.value.J_c == pytest.approx(J_c, rel=1e-10)
    assert "long-wave" in str(info.value) and "k -> 0" in str(info.value) and "-0." not in str(info.value)
    # Small-k expansion of the symbol: sigma / k^2 = J (alpha - 1) - 1 + O(k^2).
    k = np.array([1e-3, 2e-3])
    for J in (0.5 * J_c, 2.0 * J_c):
        ratio = st.growth_rate(m, k, J=J) / k**2
        # the next term is -J (alpha - 1) k^2 / 6 (from sin k = k - k^3 / 6): half of it at most
        # is left after taking it out, were the symbol's expansion wrong at k^4
        leading = J * (alpha - 1.0) - 1.0 - J * (alpha - 1.0) * k**2 / 6.0
        np.testing.assert_allclose(ratio, leading, rtol=0, atol=J * (alpha - 1.0) * float(k.max()) ** 2 / 12.0)
        assert not np.allclose(ratio, leading + J * (alpha - 1.0) * k**2 / 6.0, rtol=0, atol=1e-9)
    # The dense scan: stable just below J_c, long waves grow just above it.
    assert _max_growth(m, 0.99 * J_c) < 0.0
    assert float(st.growth_rate(m, 0.05, J=1.01 * J_c)) > 0.0


def test_long_wave_band_reaches_zero_and_matches_the_closed_form():
    m = get_law("slope-ejection", 6.0, alpha=2.0)
    ls = linear_stability(m)
    assert ls.critical is None and ls.onset == "long-wave" and ls.J_c == pytest.approx(1.0, rel=1e-10)
    band = ls.bands[0]
    # k_high: k / sin k = 6 on (0, pi); the fastest mode maximises -k^2 + 6 k sin k there.
    k_high = optimize.brentq(lambda k: k - 6.0 * np.sin(k), 1.0, np.pi, xtol=1e-14)
    assert band.k_low == 0.0 and band.k_high == pytest.approx(k_high, abs=1e-10)
    res = optimize.minimize_scalar(lambda k: k * k - 6.0 * k * np.sin(k), bounds=(0.1, 3.0), method="bounded",
                                   options={"xatol": 1e-12})  # fmt: skip
    assert band.k_max == pytest.approx(res.x, abs=1e-6)
    assert band.sigma_max == pytest.approx(-res.fun, rel=1e-10)
    assert all(b.k_low >= 0.0 for b in ls.bands)


# ------------------------------------------------------------------ finite onsets, checked again


def test_paper_values_are_untouched():
    for name in ("no", "symmetric"):
        cp = critical_point(name)
        assert cp.k_c == pytest.approx(K_C_NO, abs=1e-11)
        assert cp.J_c == pytest.approx(J_C_NO, rel=1e-12)
    assert round(K_C_NO, 4) == 4.4934 and round(J_C_NO, 4) == 4.6033


def test_a_scan_ending_before_the_minimum_still_finds_it():
    # Below pi saltation does not destabilise (Re S = -k sin k < 0), and at 4 the neutral curve still
    # falls: the scan goes on to the law's bound on growing modes.
    for k_scan_max in (3.0, 4.0):
        cp = critical_point("no", k_scan_max=k_scan_max)
        assert cp.k_c == pytest.approx(K_C_NO, abs=1e-11) and cp.J_c == pytest.approx(J_C_NO, rel=1e-12)


@pytest.mark.parametrize(("law", "params", "k_c", "J_c"), [
    # Re S = (alpha - 1) k sin k: the paper's neutral curve divided by 1 - alpha.
    ("slope-ejection", {"alpha": -4.0}, K_C_NO, J_C_NO / 5.0),
    # spread 1/2, y = k/2: J_n = 2 (1 + y^2)^3 / (y^2 - 3), least at y^2 = 5: k_c = 2 sqrt 5, J_c = 216.
    ("gamma-hops", {"spread": 0.5}, 2.0 * np.sqrt(5.0), 216.0),
])  # fmt: skip
def test_finite_onsets_of_the_laws_match_closed_forms(law, params, k_c, J_c):
    m = get_law(law, 1.0, **params)
    cp = critical_point(m)
    assert cp.k_c == pytest.approx(k_c, abs=1e-9) and cp.J_c == pytest.approx(J_c, rel=1e-11)
    # The dense scan of the growth rate: nothing grows 1 % below J_c, the mode at k_c grows 1 % above it.
    assert _max_growth(m, 0.99 * J_c) < 0.0
    assert float(st.growth_rate(m, k_c, J=1.01 * J_c)) > 0.0


# ------------------------------------------------------------------ the command line


class _Result:
    def __init__(self, exit_code: int, output: str, err: str) -> None:
        self.exit_code, self.output, self.err = exit_code, output, err


@pytest.fixture
def run(capsys):
    def invoke(*args: str) -> _Result:
        code = cli_main(list(args))
        out, err = capsys.readouterr()
        return _Result(code, out, err)

    return invoke


def test_cli_linear_answers_no_onset(run):
    law = ("--law", "slope-ejection", "--param", "alpha=1")
    r = run("linear", *law)
    assert r.exit_code == 0, r.output
    assert "no onset" in r.output and "stable at every flux J" in r.output
    r = run("linear", *law, "--json")
    assert r.exit_code == 0
    d = json.loads(r.output)
    assert d["onset"] is None and d["k_c"] is None and d["J_c"] is None
    r = run("linear", *law, "--J", "6", "--json")
    assert r.exit_code == 0
    d = json.loads(r.output)
    assert d["onset"] is None and d["band"] == [] and d["status"] == "STABLE"
    r = run("linear", *law, "--J", "6")
    assert r.exit_code == 0 and "no unstable band" in r.output


def test_cli_linear_answers_a_long_wave_onset(run):
    law = ("--law", "slope-ejection", "--param", "alpha=2")
    r = run("linear", *law, "--json")
    assert r.exit_code == 0, r.output
    d = json.loads(r.output)
    assert d["onset"] == "long-wave" and d["k_c"] == 0.0 and d["J_c"] == pytest.approx(1.0, rel=1e-10)
    r = run("linear", *law, "--J", "6", "--json")
    d = json.loads(r.output)
    assert r.exit_code == 0 and d["band"][0][0] == 0.0 and d["status"] == "UNSTABLE"
    r = run("linear", *law)
    assert r.exit_code == 0 and "long-wave onset: k_c -> 0, J_c = 1.000000" in r.output
