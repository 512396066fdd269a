"""Drift reversal by continuation in a law parameter, against time integration and exact identities."""

from __future__ import annotations

import json

import numpy as np
import pytest

from saltation._status import Outcome
from saltation.cli import main
from saltation.models import LAWS, NishimoriOuchi
from saltation.travelling import drift_reversal, travelling_ripple

CREEP = next(n for n, c in LAWS.items() if "creep_symbol" in c.implements)
(CREEP_PARAM,) = LAWS[CREEP].parameters


@pytest.mark.slow
def test_creep_bias_reversal_two_methods_and_galilean_identity():
    result = drift_reversal(CREEP, CREEP_PARAM, (0.0, 1.5), 4.8, n_points=4, eckhaus=False)
    assert result.status == Outcome.REVERSAL
    # branch continuation and bisection-safeguarded root finding on time integration, at the same modes
    assert result.simulation_modes in result.reversal_modes
    assert abs(result.reversal_at_simulation_modes - result.reversal_simulation) <= 1e-6
    # near onset the ripple is smooth: the located reversal converges spectrally in the modes
    assert result.reversal_error <= 1e-9
    # exact: the bias shifts v by itself, so the reversal is at -v of the NO ripple
    ref = travelling_ripple(NishimoriOuchi(4.8), result.k, n_modes=32)
    assert result.reversal == pytest.approx(-ref.phase_velocity, abs=1e-8)
    assert result.linear_reversal is not None and result.linear_reversal > 0
    d = result.to_dict()
    assert {"parameter", "reversal", "linear_reversal", "points"} <= set(d)


def test_no_reversal_reports_null_and_direction():
    name = next(n for n, c in LAWS.items() if "hop_distribution" in c.implements)
    (key,) = LAWS[name].parameters
    result = drift_reversal(name, key, (0.0, 0.004), 4.8, n_points=3, eckhaus=False, simulation_check=False)
    assert result.status == Outcome.NO_REVERSAL and result.reversal is None
    assert all(p.phase_velocity < 0 for p in result.points)
    assert "upwind" in result.message
    # the hop spread raises the onset: the branch ends where the ripple vanishes
    ended = drift_reversal(name, key, (0.0, 0.05), 4.8, n_points=8, eckhaus=False, simulation_check=False)
    assert ended.status == Outcome.BRANCH_ENDED and ended.reversal is None and len(ended.points) < 8


def test_cli_drift_json(capsys):
    code = main(
        ["drift", "--law", CREEP, "--vary", CREEP_PARAM, "--range", "0", "0.4", "--J", "4.8", "--points", "2",
         "--json"]
    )  # fmt: skip
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["parameter"] == CREEP_PARAM and data["reversal"] is None
    assert len(data["points"]) == 2 and np.isfinite(data["points"][0]["eckhaus_low"])


def test_cli_drift_bad_parameter_exits_2(capsys):
    code = main(["drift", "--law", CREEP, "--vary", "nonsense", "--range", "0", "1", "--J", "4.8"])
    _, err = capsys.readouterr()
    assert code == 2 and "nonsense" in err


def test_cli_drift_plot_and_text(capsys, tmp_path):
    path = tmp_path / "drift.png"
    args = ["drift", "--law", CREEP, "--vary", CREEP_PARAM, "--range", "0", "1", "--J", "4.8", "--points", "3"]
    code = main([*args, "--no-eckhaus", "--plot", str(path)])
    out, err = capsys.readouterr()
    assert code == 0, err
    assert path.stat().st_size > 0 and "reverses" in out and "wrote" in out
    code = main([*args, "--plot", str(tmp_path / "drift.txt")])
    _, err = capsys.readouterr()
    assert code == 2 and "--plot" in err


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(n for n, c in LAWS.items() if c.parameters))
def test_every_law_reverses_the_downwind_ripple_at_j6_two_methods_agree(name):
    # At J = 6.0 the NO ripple of the fastest mode drifts downwind (v = +0.149); within 2 % of its
    # range around zero strength each law of the Discussion reverses it, and the branch and the time
    # integrations locate the reversal to 1e-6.
    ((key, p),) = LAWS[name].parameters.items()
    width = 0.02 * (p.max - p.min)
    lo, hi = max(p.min, p.default - width), min(p.max, p.default + width)
    if p.typical is not None:
        # A law with a physically typical value (the critical-slope creep: S_c = b tan(repose)) acts only at
        # finite amplitude; it reverses the ripple between zero strength and that value, not within 2 % of it.
        lo, hi = sorted((p.default, p.typical))
    # 30 % above onset the landing map folds and the ripple converges only algebraically in the modes:
    # the reversal is located at 32, 64 and 128 modes and extrapolated, with its error estimate
    result = drift_reversal(name, key, (lo, hi), 6.0, n_points=3, eckhaus=False, max_modes=128)
    assert result.status == Outcome.REVERSAL, result.message
    assert result.reversal_modes == (32, 64, 128)
    assert 0 < result.reversal_error <= 1e-3 * max(1.0, abs(result.reversal))
    # the time integrations at 64 modes against the branch at 64 modes (the same discretisation's error)
    assert result.simulation_modes == 64
    rev = result.reversal_at_simulation_modes
    assert abs(rev - result.reversal_simulation) <= 1e-6 * max(1.0, abs(rev))


@pytest.mark.slow
def test_nishimori_ouchi_ripple_drifts_downwind_far_above_onset():
    from saltation.simulation import Resolution, simulate

    law = NishimoriOuchi(6.0)
    result = drift_reversal(
        CREEP, CREEP_PARAM, (0.0, 0.1), 6.0, n_points=2, eckhaus=False, simulation_check=False, max_modes=128
    )
    k = result.k
    run = simulate(law, k, resolution=Resolution(n_modes=64))
    assert run.diagnostics["phase_velocity"] > 0.1  # downwind, by time integration
    assert result.points[0].linear_phase_velocity < 0  # although the linear mode drifts upwind


def test_linear_reversal_of_the_creep_bias_is_minus_the_linear_velocity():
    """The bias shifts the linear phase velocity by itself and leaves the growth (so the fastest mode) alone:
    the linear reversal is exactly -v_lin of the NO law's fastest mode, in either scan order."""
    from saltation import linear as lin
    from saltation.models import get_law

    def family(x: float):
        return get_law(CREEP, 4.8, **{CREEP_PARAM: x})

    exact = -lin.fastest_mode(NishimoriOuchi(4.8)).phase_velocity
    for scan in ([0.0, 0.5, 1.0, 1.5], [1.5, 1.0, 0.5, 0.0]):
        found = lin.fastest_mode_reversal(family, scan)
        assert found is not None
        value, error = found
        assert 0 < error <= 1e-11
        # the velocity's slope in the bias is 1: the root's error in the bias is the error in v
        assert abs(value - exact) <= error + 1e-12
    # a scan that does not reach it, and one with no velocity where no mode grows
    assert lin.fastest_mode_reversal(family, [0.0, 0.5]) is None
    assert lin.fastest_mode_reversal(family, [0.0, 1.5], velocities=[float("nan"), 1.0]) is None
    with pytest.raises(ValueError, match="velocities"):
        lin.fastest_mode_reversal(family, [0.0, 1.5], velocities=[1.0])


def test_crossing_is_the_bracketed_root_with_its_error():
    from saltation.continuation._crossing import crossing

    calls = []

    def f(x: float) -> float:
        calls.append(x)
        return x**3 - 2.0

    root = 2.0 ** (1.0 / 3.0)
    for a, b, sign in ((0.0, 2.0, 1.0), (2.0, 0.0, 1.0), (0.0, 2.0, -1.0)):
        found = crossing(lambda x, s=sign: s * f(x), a, b, xtol=1e-10)
        assert abs(found.value - root) <= found.error and found.error <= 1e-10 + 1e-14
    assert all(0.0 <= x <= 2.0 for x in calls)
    # a zero at an end is that end, exactly
    assert crossing(f, 0.0, 2.0, xtol=1e-10, fa=0.0).value == 0.0
    assert crossing(f, 0.0, 2.0, xtol=1e-10, fb=0.0).value == 2.0
    with pytest.raises(ValueError, match="no sign change"):
        crossing(f, 2.0, 3.0, xtol=1e-10)
