"""The general saltation law: every registered law, by a loop over the registry.

No law is named here except the reference relation it reduces to: each law's
test strength is computed from its own parameter ranges.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

import saltation.linear as lin
from _laws import STRENGTH, at_strength
from saltation import SaltationError
from saltation.cli import main
from saltation.models import (
    LAWS,
    LandingCoefficients,
    NishimoriOuchi,
    SaltationLaw,
    Symmetric,
    check_law,
    describe_laws,
    get_law,
)
from saltation.simulation import InitialBed, PaperOptions, Resolution, simulate
from saltation.travelling import ComovingProblem, bloch_stability, travelling_ripple
from saltation.travelling._fixed_point import pack_unknowns, unpack_unknowns

GENERAL = sorted(name for name, cls in LAWS.items() if cls.parameters)
ALL = sorted(LAWS)
EPS = float(np.finfo(float).eps)


def strong(name: str, J: float = 4.8):
    """The law a tenth of the way from its default towards the far end of each range."""
    return at_strength(name, STRENGTH, J)


def near_onset(law, factor: float = 1.04):
    cp = lin.critical_point(law)
    return law.with_flux(factor * cp.J_c), cp.k_c


def random_bed(n_modes: int, amplitude: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = np.zeros(n_modes, complex)
    c[1:] = amplitude * (rng.standard_normal(n_modes - 1) + 1j * rng.standard_normal(n_modes - 1))
    c[1:] /= np.arange(1, n_modes) ** 3
    return c


def test_registry_holds_the_paper_relations_as_the_same_objects():
    assert LAWS["no"] is NishimoriOuchi and LAWS["symmetric"] is Symmetric
    assert len(GENERAL) >= 4
    described = describe_laws()
    for name in ALL:
        entry = described[name]
        assert entry["label"] and entry["equation"]
        for spec in entry["parameters"].values():
            assert spec["min"] <= spec["default"] <= spec["max"] and spec["units"]


@pytest.mark.parametrize("name", ALL)
def test_check_law_symbol_sensitivities_mass(name):
    result = check_law(strong(name))
    assert result.passed, result.message
    assert result.symbol_error <= 1e-8 and result.mass_error <= 1e-12


@pytest.mark.parametrize("name", GENERAL)
def test_check_law_passes_at_the_ends_of_every_range(name):
    for key, p in LAWS[name].parameters.items():
        for value in (p.min, p.max):
            result = check_law(get_law(name, 4.8, **{key: value}))
            assert result.passed, result.message


def test_check_law_fails_a_wrong_symbol():
    @dataclasses.dataclass(frozen=True)
    class Wrong(NishimoriOuchi):
        def saltation_symbol(self, k):
            return 1.01 * super().saltation_symbol(k)

    assert not check_law(Wrong(J=4.7)).passed


@pytest.mark.parametrize("name", GENERAL)
def test_zero_strength_is_nishimori_ouchi_to_round_off(name):
    law = get_law(name, 4.8)
    ref = NishimoriOuchi(4.8)
    length = 2 * np.pi / 4.4
    c = random_bed(24, 0.1, 3)
    scale = float(np.abs(ref.rhs(c, length)).max())
    assert np.abs(law.rhs(c, length) - ref.rhs(c, length)).max() <= 1e-13 * scale
    ks = np.linspace(0.1, 20, 50)
    # 100 ulp of the symbol's terms, k^2 (up to 400) and J k
    assert np.all(np.abs(law.linear_symbol(ks) - ref.linear_symbol(ks)) <= 100 * EPS * (ks**2 + law.J * ks))
    r, rn = travelling_ripple(law, 4.4934, n_modes=24), travelling_ripple(ref, 4.4934, n_modes=24)
    assert abs(r.a1 - rn.a1) <= 1e-12 and abs(r.phase_velocity - rn.phase_velocity) <= 1e-12


@pytest.mark.parametrize("name", ALL)
def test_exact_jacobian_equals_central_differences(name):
    law, k = near_onset(strong(name))
    ripple = travelling_ripple(law, k, n_modes=16)
    problem = ComovingProblem(law, k, 16)
    c, v = ripple.coefficients, ripple.phase_velocity
    d_c, _d_v, _d_J = problem.jacobian(problem.state(c), v, law.J)
    z = pack_unknowns(c, v, law.J)
    h = 1e-6
    fd = np.zeros_like(d_c)
    for i in range(2 * problem.M):
        zp, zm = z.copy(), z.copy()
        zp[i] += h
        zm[i] -= h
        rp = problem.residual(problem.state(unpack_unknowns(zp, 0.0)[0]), v, law.J)
        rm = problem.residual(problem.state(unpack_unknowns(zm, 0.0)[0]), v, law.J)
        fd[:, i] = (rp - rm) / (2 * h)
    assert np.abs(fd - d_c).max() <= 1e-8 * np.abs(d_c).max()
    # the k-derivative too (continuation in k)
    hk = 1e-5
    up, down = ComovingProblem(law, k + hk, 16), ComovingProblem(law, k - hk, 16)
    fdk = (up.residual(up.state(c), v, law.J) - down.residual(down.state(c), v, law.J)) / (2 * hk)
    exact = problem.k_derivative(problem.state(c), v, law.J)
    assert np.abs(fdk - exact).max() <= 1e-7 * np.abs(exact).max()


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_simulation_reaches_the_newton_ripple_and_conserves_mass(name):
    law, k = near_onset(strong(name), 1.06)
    ripple = travelling_ripple(law, k)
    run = simulate(law, k, t_end=4000.0)
    d = run.diagnostics
    assert abs(d["a1"] - ripple.a1) <= 1e-8 * ripple.a1 + 1e-10
    assert abs(d["phase_velocity"] - ripple.phase_velocity) <= 1e-8 * max(abs(ripple.phase_velocity), 1.0)
    assert abs(run.final_coefficients[0]) <= 1e-12


@pytest.mark.parametrize("name", ALL)
def test_bloch_runs_for_every_law_with_two_neutral_modes(name):
    law, k = near_onset(strong(name))
    ripple = travelling_ripple(law, k, n_modes=24)
    stability = bloch_stability(ripple)
    assert np.isfinite(stability.max_growth)
    assert stability.neutral_defect < 1e-8


@pytest.mark.parametrize("name", ALL)
def test_paper_scheme_runs_or_refuses_explicitly(name):
    law, k = near_onset(strong(name))
    refusal = law.paper_scheme_refusal
    if refusal is None:
        run = simulate(
            law, k, method="paper", t_end=0.02, options=PaperOptions(n_sites=32), resolution=Resolution(n_modes=8)
        )
        assert np.isfinite(run.diagnostics["a1"])
    else:
        with pytest.raises(SaltationError, match=r"spectral method \(`method`\)") as info:
            simulate(
                law, k, method="paper", t_end=0.02, options=PaperOptions(n_sites=32), resolution=Resolution(n_modes=8)
            )
        assert isinstance(info.value, ValueError)  # a refusal: the CLI exits 2


def test_cli_paper_scheme_refusal_exits_2(capsys):
    name = next(n for n in GENERAL if "hop_distribution" in LAWS[n].implements)
    code = main(["simulate", "--law", name, "--J", "6", "--k", "4.4", "--method", "paper", "--t-end", "0.01"])
    _, err = capsys.readouterr()
    assert code == 2 and "spectral method (--method)" in err


def test_slope_ejection_is_a_rescaled_nishimori_ouchi_law_drifting_downwind():
    # N = 1 + alpha h' pushed forward by x = xi + 1 + h(xi): gain - loss =
    # J (1 - alpha) (dxi/dx - 1) - J alpha h_x exactly, so the ripple is the NO ripple at
    # J (1 - alpha), advected downwind at J alpha. An independent check of the generic path.
    name = next(n for n in GENERAL if "takeoff_rate" in LAWS[n].implements)
    cls = LAWS[name]
    (key,) = cls.parameters
    alpha = 0.3
    law = get_law(name, 6.8, **{key: alpha})
    k = 4.4934
    r = travelling_ripple(law, k, n_modes=32)
    ref = travelling_ripple(NishimoriOuchi(6.8 * (1 - alpha)), k, n_modes=32)
    assert r.a1 == pytest.approx(ref.a1, rel=1e-11)
    assert r.phase_velocity == pytest.approx(ref.phase_velocity + 6.8 * alpha, rel=1e-11)
    assert r.phase_velocity > 0  # downwind


def test_shadowing_at_45_degrees_is_the_symmetric_relation():
    name = next(n for n in GENERAL if "implicit_landing" in LAWS[n].implements)
    (key,) = LAWS[name].parameters
    law = get_law(name, 4.8, **{key: 45.0})
    c = random_bed(16, 0.1, 5)
    length = 2 * np.pi / 4.4
    ref = Symmetric(4.8)
    assert np.abs(law.rhs(c, length) - ref.rhs(c, length)).max() < 1e-12


def test_biased_creep_shifts_every_phase_velocity_by_the_bias():
    name = next(n for n in GENERAL if "creep_symbol" in LAWS[n].implements)
    (key,) = LAWS[name].parameters
    law = get_law(name, 4.8, **{key: 0.7})
    r = travelling_ripple(law, 4.4934, n_modes=24)
    ref = travelling_ripple(NishimoriOuchi(4.8), 4.4934, n_modes=24)
    assert r.a1 == pytest.approx(ref.a1, rel=1e-11)
    assert r.phase_velocity == pytest.approx(ref.phase_velocity + 0.7, abs=1e-10)


def test_bad_parameters_name_the_argument():
    name = GENERAL[0]
    (key, spec), *_ = LAWS[name].parameters.items()
    with pytest.raises(ValueError, match=key):
        get_law(name, 4.7, **{key: spec.max + 1.0})
    with pytest.raises(ValueError, match="nonsense"):
        get_law(name, 4.7, nonsense=1.0)


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_laws_lists_every_law(capsys):
    code, out, _ = run(capsys, "laws", "--json")
    assert code == 0
    data = json.loads(out)
    assert set(data) == set(LAWS)
    for name in GENERAL:
        assert set(data[name]["parameters"]) == set(LAWS[name].parameters)
    code, out, _ = run(capsys, "laws")
    assert code == 0 and all(name in out for name in LAWS)


@pytest.mark.parametrize("name", GENERAL)
def test_cli_law_and_param_reach_the_solvers(capsys, name):
    law = strong(name)
    params = [f"--param={key}={value!r}" for key, value in law.parameter_values.items()]
    J = 1.04 * lin.critical_point(law).J_c
    k = lin.critical_point(law).k_c
    code, out, err = run(capsys, "travelling", "--law", name, *params, "--J", repr(J), "--k", repr(k), "--json")
    assert code == 0, err
    data = json.loads(out)
    ripple = travelling_ripple(law.with_flux(J), k)
    assert data["model"] == name
    assert data["a1"] == pytest.approx(ripple.a1, rel=1e-9)
    code, out, err = run(capsys, "linear", "--law", name, *params, "--json")
    assert code == 0, err
    assert json.loads(out)["J_c"] == pytest.approx(lin.critical_point(law).J_c, rel=1e-9)


def test_cli_bad_law_parameters_exit_2_before_work(capsys):
    name = GENERAL[0]
    (key, spec), *_ = LAWS[name].parameters.items()
    code, _, err = run(capsys, "linear", "--law", name, f"--param={key}={spec.max + 1}")
    assert code == 2 and key in err and err.count("\n") == 1
    code, _, err = run(capsys, "linear", "--law", name, "--param", "nonsense=1")
    assert code == 2 and "nonsense" in err
    code, _, err = run(capsys, "linear", "--law", name, "--param", "novalue")
    assert code == 2 and "KEY=VALUE" in err
    code, _, err = run(capsys, "linear", "--model", "no", "--param", f"{key}=1")
    assert code == 2 and key in err


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_weakly_nonlinear_theory_deviates_at_the_next_order(name):
    from saltation.weakly_nonlinear import ripple_prediction

    law = strong(name)
    cp = lin.critical_point(law)
    dev_a, dev_v = [], []
    for eps2 in (0.02, 0.01, 0.005):
        model = law.with_flux(cp.J_c * (1 + eps2))
        p = ripple_prediction(model, cp.k_c)
        r = travelling_ripple(model, cp.k_c, n_modes=32)
        dev_a.append(abs(r.a1 - p.a1))
        dev_v.append(abs(r.phase_velocity - p.phase_velocity))
    # the same power of eps at each halving of eps^2: the ratios of successive deviations agree
    for dev in (dev_a, dev_v):
        ratios = [dev[0] / dev[1], dev[1] / dev[2]]
        assert ratios[0] > 1.9 and ratios[1] > 1.9  # at least O(eps^2) beyond the prediction
        assert ratios[0] == pytest.approx(ratios[1], rel=0.1)


def test_sweep_grid_takes_laws_with_parameters(tmp_path):
    from saltation.sweeps import SweepGrid, run_sweep

    name = GENERAL[0]
    ((key, spec),) = LAWS[name].parameters.items()
    value = spec.default + 0.1 * ((spec.max if spec.max > spec.default else spec.min) - spec.default)
    entry = f"{name}:{key}={value!r}"
    law = get_law(name, 1.0, **{key: value})
    J = 1.04 * lin.critical_point(law).J_c
    grid = SweepGrid(models=(entry, "no"), J=(J,), band_fractions=(0.5,))
    ds = run_sweep(grid, tmp_path, workers=1, progress=False).dataset
    band = max(lin.unstable_bands(law.with_flux(J)), key=lambda b: b.sigma_max)
    k = 0.5 * (band.k_low + band.k_high)
    got = ds.sel(model=entry, J=J).linear_phase_velocity.values
    np.testing.assert_allclose(got, lin.phase_velocity(law.with_flux(J), k), rtol=1e-13)
    with pytest.raises(ValueError, match=key):
        SweepGrid(models=(f"{name}:{key}=1e9",), J=(J,), band_fractions=(0.5,))


@dataclasses.dataclass(frozen=True)
class _SlopeLanding(SaltationLaw):
    """Test-only law with every slope coefficient: x = xi + 1 + h(xi) + s h'(xi) - r h'(x) (not registered)."""

    s: float = 0.0
    r: float = 0.0
    name = "test-slope-landing"
    label = "test slope landing"
    implements = frozenset({"slope_landing"})

    def landing_points(self, xi, h_xi, profile, guess=None):
        # fixed point of x = xi + 1 + h(xi) + s h'(xi) - r h'(x), contracting for small r h''
        x = xi + 1.0 + h_xi + self.s * profile(xi, 1)
        base = x.copy()
        for _ in range(60):
            x = base - self.r * profile(x, 1)
        return x

    def landing_coefficients(self, xi, landing, profile):
        denominator = 1.0 + self.r * profile(landing, 2)
        return LandingCoefficients(a=1.0 / denominator, a1=self.s / denominator, b=0.0, b1=-self.r / denominator)


def test_slope_coefficients_a1_b1_jacobian_bloch_and_check():
    law = _SlopeLanding(J=4.8, s=0.05, r=0.03)
    assert check_law(law).passed, check_law(law).message
    cp = lin.critical_point(law)
    law = law.with_flux(1.04 * cp.J_c)
    ripple = travelling_ripple(law, cp.k_c, n_modes=16)
    problem = ComovingProblem(law, cp.k_c, 16)
    assert problem.general
    c, v = ripple.coefficients, ripple.phase_velocity
    d_c, _, _ = problem.jacobian(problem.state(c), v, law.J)
    z = pack_unknowns(c, v, law.J)
    # fourth-order central differences, step 1e-5 (the top modes need it: 1e-4 leaves 4e-6 truncation)
    fd = np.zeros_like(d_c)

    def res(i: int, t: float) -> np.ndarray:
        zz = z.copy()
        zz[i] += t
        return problem.residual(problem.state(unpack_unknowns(zz, 0.0)[0]), v, law.J)

    h = 1e-5
    for i in range(2 * problem.M):
        fd[:, i] = (8 * (res(i, h) - res(i, -h)) - (res(i, 2 * h) - res(i, -2 * h))) / (12 * h)
    assert np.abs(fd - d_c).max() <= 1e-8 * np.abs(d_c).max()
    # the two neutral Bloch eigenvalues converge to 0 spectrally (2.7e-7, 8.8e-9, 3.4e-12 at 16, 24, 32 modes)
    assert bloch_stability(travelling_ripple(law, cp.k_c, n_modes=32)).neutral_defect < 1e-10


@pytest.mark.parametrize("name", GENERAL)
def test_planform_y_independent_bed_reproduces_the_1d_run(name):
    from saltation.planform import simulate_planform

    law, k = near_onset(strong(name), 1.1)
    r1 = simulate(law, k, t_end=2.0, init=InitialBed("sine", amplitude=0.1), resolution=Resolution(n_modes=16))
    r2 = simulate_planform(
        law,
        (2 * np.pi / k, 3.0),
        (16, 4),
        init=r1.snapshots[0],
        t_end=r1.t_end,
        snapshot_times=(),
        fundamental=(0, 1),
        measure_defects=False,
    )
    c2 = r2.final_coefficients
    scale = np.abs(r1.final_coefficients).max()
    assert r2.steps == r1.steps
    assert np.abs(c2[0] - r1.final_coefficients).max() <= 1e-12 * scale
    assert np.abs(c2[1:]).max() <= 100 * EPS * scale  # identical rows: y-modes vanish to round-off (0.0 measured)
