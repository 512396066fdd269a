"""Weakly nonlinear theory [KBH Sec. IV]: engine, printed values, and agreement with the full model."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np
import pytest
from click.testing import CliRunner
from hypothesis import given
from hypothesis import strategies as st

from _independent import steady_ripple_by_scipy
from _printed import agrees
from saltation.cli import app
from saltation.linear import critical_point
from saltation.models import NishimoriOuchi, SaltationModel, Symmetric, get_model
from saltation.weakly_nonlinear import harmonic_coefficients, ripple_interactions, ripple_prediction, series
from saltation.weakly_nonlinear._amplitude import landau_constant
from saltation.weakly_nonlinear._interactions import interaction_coefficient

CRIT = critical_point("no")


@pytest.fixture(scope="module")
def no_series():
    return series("no")


@pytest.fixture(scope="module")
def sym_series():
    return series("symmetric")


# --------------------------------------------------------------------------- engine
@dataclass(frozen=True)
class SlopeLaw(SaltationModel):
    """A toy saltation law no paper has worked out: x = xi + 1 + h(xi) + s h'(xi)."""

    s: float = 0.1
    name: ClassVar[str] = "slope"

    def saltation_symbol(self, k):
        k = np.asarray(k, dtype=float)
        return -1j * k * (1 + 1j * self.s * k) * np.exp(-1j * k)

    def landing_points(self, xi, h_xi, profile):
        return xi + 1.0 + h_xi + self.s * profile(xi, 1)

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):  # pragma: no cover - unused
        raise NotImplementedError


@pytest.mark.parametrize("model_cls", [NishimoriOuchi, Symmetric])
def test_linear_coefficient_is_the_saltation_symbol(model_cls):
    m = model_cls(J=CRIT.J_c)
    for k in (3.0, CRIT.k_c, 6.0):
        c = interaction_coefficient(m, 2 * np.pi / k, (1,), (1,), 1)
        assert c == pytest.approx(m.J * complex(m.saltation_symbol(k)), rel=1e-11)


def test_toy_law_linear_and_quadratic_coefficients():
    m = SlopeLaw(J=3.0, s=0.2)
    k = 2.5
    length = 2 * np.pi / k
    assert interaction_coefficient(m, length, (1,), (1,), 1) == pytest.approx(
        m.J * complex(m.saltation_symbol(k)), rel=1e-11
    )
    # Hand derivation: G_m = J e^{-i kappa} <exp(-i kappa g)>, g = h + s h', quadratic part
    # -J kappa^2 e^{-i kappa}/2 [g^2]_kappa.
    g1, g2 = 1 + 1j * m.s * k, 1 + 2j * m.s * k
    kap = 2 * k
    assert interaction_coefficient(m, length, (1,), (2,), 2) == pytest.approx(
        -m.J * kap**2 / 2 * np.exp(-1j * kap) * g1**2, rel=1e-10
    )
    kap = 3 * k
    assert interaction_coefficient(m, length, (1, 2), (1, 1), 3) == pytest.approx(
        -m.J * kap**2 * np.exp(-1j * kap) * g1 * g2, rel=1e-10
    )
    # The whole theory runs for the new law without new algebra.
    kc = critical_point(m).k_c
    p = ripple_prediction(m.with_flux(critical_point(m).J_c * 1.01), kc)
    assert np.isfinite([p.landau, p.r2, p.theta2, p.r3, p.phase_velocity, p.group_velocity]).all()


def test_cauchy_coefficients_match_the_models_own_gain():
    # Independent code path: SaltationModel.gain_coefficients on a real profile c = [0, A].
    m = NishimoriOuchi(J=CRIT.J_c)
    k = CRIT.k_c
    q11 = ripple_interactions(m, k).q11

    def ratio(a):
        c = np.array([0, a, 0, 0], dtype=complex)
        return m.gain_coefficients(c, 2 * np.pi / k, n_quad=64)[2] / a**2

    a = 1e-3
    richardson = (4 * ratio(a / 2) - ratio(a)) / 3  # error O(a^2) of the quartic term removed
    assert richardson == pytest.approx(q11, rel=1e-7)


def test_symmetric_quadratic_and_eq43_missing_sign():
    """Eq. (43): the quadratic term reproduces the engine; the cubic needs a minus before J/2."""
    m = Symmetric(J=CRIT.J_c)
    k = CRIT.k_c
    inter = ripple_interactions(m, k)
    assert inter.q11 == pytest.approx(-2 * k**2 * m.J * (np.exp(-2j * k) - np.exp(-1j * k)), rel=1e-10)
    # Cubic part of (43) on h = 2a cos kx: coefficient of e^{ikx} over a^3 is c11m1.
    n = 64
    x = np.arange(n) * (2 * np.pi / k) / n
    kk = k * np.fft.fftfreq(n, 1 / n)

    def d(f, order=1):
        return np.fft.ifft((1j * kk) ** order * np.fft.fft(f))

    def cubic(sign):
        h1, hx1, hxx1 = (np.exp(1j * k * (x - 1)) * (1j * k) ** j for j in range(3))
        h0 = np.exp(1j * k * x)
        hm = [np.conj(v) for v in (h1, hx1, hxx1)]
        full = [a + b for a, b in zip((h1, hx1, hxx1), hm, strict=True)]
        diff = full[0] - (h0 + np.conj(h0))
        expr = sign * m.J / 2 * d(diff**2 * full[2]) - m.J * d(diff * full[1] ** 2)
        return np.fft.fft(expr)[1] / n

    assert cubic(-1) == pytest.approx(inter.c11m1, rel=1e-10)
    assert abs(cubic(+1) - inter.c11m1) > 0.1 * abs(inter.c11m1)


@given(st.floats(max_value=0.0, allow_nan=False))
def test_bad_wavenumber_is_rejected(k):
    with pytest.raises(ValueError, match="k"):
        ripple_prediction(NishimoriOuchi(J=4.62), k)


def test_bad_powers_are_rejected():
    m = NishimoriOuchi(J=4.62)
    with pytest.raises(ValueError, match="powers"):
        interaction_coefficient(m, 1.4, (1,), (20,), 1)
    with pytest.raises(ValueError, match="modes and powers"):
        interaction_coefficient(m, 1.4, (1, 2), (1,), 1)


# ------------------------------------------------------------------ printed values
NO_PRINTED = {  # (series name, eps power, q power): printed string  [KBH eqs. 37-42]
    ("landau", 0, 0): "16.905",
    ("landau", 1, 1): "64.680",
    ("amplitude_squared", 0, 0): "0.25946",
    ("amplitude_squared", 0, 2): "-0.59719",
    ("amplitude_squared", 1, 1): "-0.87725",
    ("amplitude_squared", 1, 3): "2.10774",
    ("phase_velocity", 0, 0): "-1",
    ("phase_velocity", 1, 1): "4.4934",
    ("phase_velocity", 2, 0): "1.877",
    ("phase_velocity", 2, 2): "-4.320",
    ("phase_velocity", 3, 1): "-3.439",
    ("phase_velocity", 3, 3): "10.128",
    ("group_velocity", 0, 0): "19.1907",
    ("group_velocity", 1, 1): "13.4802",
    ("group_velocity", 2, 0): "18.241",
    ("group_velocity", 2, 2): "-40.984",
    ("group_velocity", 3, 1): "-43.198",
    ("group_velocity", 3, 3): "107.23",
    ("r2", 0, 0): "0.908115",
    ("r2", 1, 1): "0.50118",
    ("theta2_over_pi", 0, 0): "0.22916",
    ("theta2_over_pi", 1, 1): "-0.36189",
    ("r3", 0, 0): "1.52273",
    ("r3", 1, 1): "1.89385",
    ("theta3_over_pi", 0, 0): "0.4309",
    ("theta3_over_pi", 1, 1): "-0.6024",
}
SYM_PRINTED = {  # [KBH eqs. 48-53]; "x0.4443" in (52) read as 0.4443
    ("landau", 0, 0): "151.26",
    ("landau", 1, 1): "88.014",
    ("amplitude_squared", 0, 0): "0.0289975",
    ("amplitude_squared", 0, 2): "-0.066743",
    ("amplitude_squared", 1, 1): "-0.003966",
    ("amplitude_squared", 1, 3): "0.0190315",
    ("phase_velocity", 0, 0): "-5.6033",
    ("phase_velocity", 1, 1): "4.4934",
    ("phase_velocity", 2, 0): "-1.506",
    ("phase_velocity", 2, 2): "1.16475",
    ("phase_velocity", 3, 1): "-0.197",
    ("phase_velocity", 3, 3): "1.853",
    ("group_velocity", 0, 0): "14.5874",
    ("group_velocity", 1, 1): "13.4802",
    ("group_velocity", 2, 0): "-2.569",
    ("group_velocity", 2, 2): "4.612",
    ("group_velocity", 3, 1): "-8.152",
    ("group_velocity", 3, 3): "19.799",
    ("r2", 0, 0): "1.41691",
    ("r2", 1, 1): "0.213856",
    ("theta2_over_pi", 0, 0): "0.4443",
    ("theta2_over_pi", 1, 1): "-0.2027",
    ("r3", 0, 0): "2.89266",
    ("r3", 1, 1): "1.57014",
    ("theta3_over_pi", 1, 1): "-0.3952",
}


@pytest.mark.parametrize("key", sorted(NO_PRINTED))
def test_nishimori_ouchi_series_agree_with_print(no_series, key):
    name, n, m = key
    assert agrees(getattr(no_series, name).coefficient(n, m), NO_PRINTED[key]), (key, NO_PRINTED[key])


@pytest.mark.parametrize("key", sorted(SYM_PRINTED))
def test_symmetric_series_agree_with_print(sym_series, key):
    name, n, m = key
    assert agrees(getattr(sym_series, name).coefficient(n, m), SYM_PRINTED[key]), (key, SYM_PRINTED[key])


def test_symmetric_theta3_differs_from_print_by_pi(sym_series):
    """Printed theta3/pi = -0.1426 [KBH eq. 53] is the program's value minus 1 (M3 -> -M3)."""
    value = sym_series.theta3_over_pi.coefficient(0, 0)
    assert not agrees(value, "-0.1426")
    assert agrees(value - 1.0, "-0.1426")


def test_symmetric_theta3_sign_confirmed_by_full_model():
    """The full model's travelling ripple near onset has theta3/pi ~ +0.857, not -0.143."""
    from saltation.travelling import travelling_ripple

    m = get_model("symmetric", 4.61)
    r = travelling_ripple(m, CRIT.k_c, n_modes=12)
    assert r.diagnostics["theta3"] / np.pi == pytest.approx(ripple_prediction(m, CRIT.k_c).theta3 / np.pi, abs=5e-3)
    assert abs(r.diagnostics["theta3"] / np.pi - (-0.1426)) > 0.9


def test_series_reproduce_the_theory_they_expand(no_series):
    # The expansion in eps, eps*q matches the direct theory to the next order.
    eps, q = 0.05, 0.3
    m = NishimoriOuchi(J=CRIT.J_c + eps**2)
    p = ripple_prediction(m, CRIT.k_c + eps * q)
    assert p.a1**2 / eps**2 == pytest.approx(no_series.amplitude_squared(eps, q), abs=5 * eps**2)
    assert p.phase_velocity == pytest.approx(no_series.phase_velocity(eps, q), abs=50 * eps**4)
    assert p.r2 == pytest.approx(no_series.r2(eps, q), abs=5 * eps**2)
    assert landau_constant(m, CRIT.k_c + eps * q) == pytest.approx(no_series.landau(eps, q), abs=100 * eps**2)


def test_theta2_convention_is_the_diagnostics_convention():
    """theta2 = arg(B/A^2): a profile built with it returns it through saltation.diagnostics."""
    from saltation.diagnostics import ripple_shape

    m = NishimoriOuchi(J=4.62)
    coef = harmonic_coefficients(m, CRIT.k_c)
    A = 0.03 * np.exp(-0.7j)
    c = np.array([0, A, coef.second * A**2, coef.third * A**3, 0], dtype=complex)
    shape = ripple_shape(c)
    assert shape.phases[1] == pytest.approx(coef.theta2, abs=1e-12)
    assert shape.ratio(2) == pytest.approx(coef.r2, rel=1e-12)
    assert shape.phases[2] == pytest.approx(coef.theta3, abs=1e-12)


# ------------------------------------------------------------- theory vs full model
@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_theory_error_shrinks_like_J_minus_Jc(name):
    """a1, r2, theta2 differ from the exact travelling ripple by O(eps^2), v by O(eps^4)."""
    from saltation.travelling import travelling_ripple

    q0 = np.sqrt(2 / CRIT.J_c)
    for frac in (-0.5, 0.0, 0.5):
        scaled = []
        for J in (4.61, 4.62, 4.64):
            e2 = J - CRIT.J_c
            k = CRIT.k_c + np.sqrt(e2) * frac * q0
            m = get_model(name, J)
            exact = travelling_ripple(m, k, n_modes=12).diagnostics
            p = ripple_prediction(m, k)
            scaled.append(
                [
                    abs(exact["a1"] / p.a1 - 1) / e2,
                    abs(exact["r2"] / p.r2 - 1) / e2,
                    abs(exact["theta2"] - p.theta2) / e2,
                    abs(exact["phase_velocity"] - p.phase_velocity) / e2**2,
                ]
            )
        s = np.array(scaled)
        assert np.all(s < 5.0), s  # each error is O(1) in units of (J - J_c) (or its square for v)
        assert np.all(s[-1] / s[0] < 1.6) and np.all(s[-1] / s[0] > 0.6), s


def test_independent_newton_of_rhs_agrees_with_theory():
    """Own check, no saltation.travelling: solve rhs(c) + i kappa v c = 0 by scipy."""
    m = NishimoriOuchi(J=4.615)
    k = CRIT.k_c + 0.01
    p = ripple_prediction(m, k)
    c, v, residual = steady_ripple_by_scipy(m, k, n=10)
    assert residual < 1e-12
    e2 = m.J - CRIT.J_c
    assert 2 * abs(c[1]) == pytest.approx(p.a1, rel=3 * e2)
    assert v == pytest.approx(p.phase_velocity, abs=5 * e2**2)
    assert abs(c[2]) / (2 * abs(c[1]) ** 2) == pytest.approx(p.r2, rel=1 * e2)


# ---------------------------------------------------------------------------- CLI
def test_cli_theory_json():
    import json

    res = CliRunner().invoke(app, ["theory", "--model", "no", "--J", "4.62", "--k", "4.5", "--json"])
    assert res.exit_code == 0, res.output
    d = json.loads(res.output)
    for key in ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "group_velocity", "landau", "series"):
        assert key in d
    assert d["a1"] == pytest.approx(ripple_prediction(NishimoriOuchi(J=4.62), 4.5).a1, rel=1e-12)
    assert agrees(d["series"]["landau"]["eps^0"][0], "16.905")


def test_cli_theory_text_and_errors(sym_series):
    from saltation.cli import main

    # sym_series: the command reuses the expansion computed for the fixture (series() caches per relation)
    res = CliRunner().invoke(app, ["theory", "--model", "symmetric"])
    assert res.exit_code == 0 and "landau" in res.output
    assert main(["theory", "--k", "4.5"]) == 2
    assert main(["theory", "--J", "4.62", "--k", "-1"]) == 2


# ------------------------------------------------------------ theory vs simulation
@pytest.fixture(scope="module")
def simulated():
    """Steady states of the simulator (saltation.simulation) from a sinusoid of the predicted amplitude."""
    from saltation.simulation import InitialBed, Resolution, simulate

    q0 = np.sqrt(2 / CRIT.J_c)
    out = {}
    for J, frac in ((4.62, -0.5), (4.62, 0.0), (4.62, 0.5), (4.61, 0.0), (4.64, 0.0)):
        m = NishimoriOuchi(J=J)
        k = CRIT.k_c + np.sqrt(J - CRIT.J_c) * frac * q0
        p = ripple_prediction(m, k)
        res = simulate(m, k, init=InitialBed("sine", amplitude=p.a1), resolution=Resolution(n_modes=12))
        assert res.converged, res.message
        out[J, frac] = (res.diagnostics, p)
    return out


def test_simulation_agrees_with_theory_in_the_band(simulated):
    for (J, _), (d, p) in simulated.items():
        e2 = J - CRIT.J_c
        assert d["a1"] == pytest.approx(p.a1, rel=2 * e2)
        assert d["r2"] == pytest.approx(p.r2, rel=0.5 * e2)
        assert d["theta2"] == pytest.approx(p.theta2, abs=1 * e2)
        assert d["phase_velocity"] == pytest.approx(p.phase_velocity, abs=0.2 * e2)
        assert d["mean_height"] == pytest.approx(0.0, abs=1e-12)


def test_simulation_difference_shrinks_like_J_minus_Jc(simulated):
    scaled = []
    for J in (4.61, 4.62, 4.64):
        d, p = simulated[J, 0.0]
        e2 = J - CRIT.J_c
        scaled.append([abs(d["a1"] / p.a1 - 1) / e2, abs(d["r2"] / p.r2 - 1) / e2, abs(d["theta2"] - p.theta2) / e2])
    s = np.array(scaled)
    assert np.all(s[-1] / s[0] < 1.5) and np.all(s[-1] / s[0] > 0.67), s


@given(n=st.integers(max_value=3), which=st.sampled_from((0, 1)))
def test_series_node_counts_are_validated(n, which):
    nodes = [7, 17]
    nodes[which] = n
    with pytest.raises(ValueError, match=rf"nodes must be an integer >= 4, got {n}"):
        series("no", nodes=tuple(nodes))


@given(w=st.one_of(st.floats(max_value=0.0), st.just(float("nan")), st.just(float("inf"))))
def test_series_half_widths_are_validated(w):
    with pytest.raises(ValueError, match="half_width must be finite and > 0"):
        series("symmetric", half_width=(0.1, w))


def test_series_of_a_relation_is_computed_once_and_read_only(no_series):
    assert series("no") is no_series
    with pytest.raises(ValueError, match="read-only"):
        no_series.landau.terms[0][0] = 0.0
    # an instance is not cached (its fields may differ from the registry's defaults)
    fresh = series(NishimoriOuchi(J=4.62))
    assert fresh is not no_series
    assert fresh.landau.coefficient(0, 0) == pytest.approx(no_series.landau.coefficient(0, 0), rel=1e-12)
