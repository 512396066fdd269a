"""Interface of the simulator: validation, results, NetCDF, CLI, interruption, blow-up."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from saltation import SaltationError, get_model
from saltation._status import Outcome
from saltation.cli import main
from saltation.diagnostics import DIAGNOSTIC_KEYS
from saltation.figures import plot_final_profile, plot_kymograph, simulation_figure
from saltation.simulation import (
    InitialBed,
    Output,
    PaperOptions,
    Resolution,
    SpectralETDRK4,
    SpectralOptions,
    SteadyStateCriterion,
    open_simulation,
    simulate,
)

MODEL = get_model("no", 4.7)
K = 4.4934


@pytest.fixture(scope="module")
def short_run():
    return simulate(MODEL, K, t_end=2.0, resolution=Resolution(n_modes=8))


bad_positive = st.one_of(st.floats(max_value=0.0), st.just(math.inf), st.just(-math.inf), st.just(math.nan))


@given(k=bad_positive)
def test_bad_wavenumber_is_rejected(k):
    with pytest.raises(ValueError, match="k must be"):
        simulate(MODEL, k)


@given(t_end=bad_positive)
def test_bad_t_end_is_rejected(t_end):
    with pytest.raises(ValueError, match="t_end"):
        simulate(MODEL, K, t_end=t_end)


@given(amplitude=bad_positive)
def test_bad_amplitude_is_rejected(amplitude):
    with pytest.raises(ValueError, match="amplitude"):
        simulate(MODEL, K, init=InitialBed("sine", amplitude=amplitude))


@given(tol=bad_positive)
def test_bad_tolerances_are_rejected(tol):
    with pytest.raises(ValueError, match="steady_tol"):
        simulate(MODEL, K, steady=SteadyStateCriterion(steady_tol=tol))
    with pytest.raises(ValueError, match="rtol"):
        SpectralOptions(rtol=tol)
    with pytest.raises(ValueError, match="dt_factor"):
        PaperOptions(dt_factor=tol)


@given(wavelengths=st.integers(1, 5), deficit=st.integers(1, 3))
def test_too_few_modes_for_the_domain(wavelengths, deficit):
    with pytest.raises(ValueError, match="n_modes must be an integer >="):
        simulate(MODEL, K, wavelengths=wavelengths, resolution=Resolution(n_modes=4 * wavelengths - deficit))


def test_other_bad_arguments():
    with pytest.raises(ValueError, match="method must be one of 'spectral', 'paper'"):
        simulate(MODEL, K, method="euler")
    with pytest.raises(ValueError, match="init must be one of"):
        simulate(MODEL, K, init="square")
    with pytest.raises(TypeError, match="model must be a SaltationModel"):
        simulate("no", K)
    with pytest.raises(TypeError, match="options for method 'spectral' must be SpectralOptions"):
        simulate(MODEL, K, options=PaperOptions())
    with pytest.raises(ValueError, match="wavelengths must be an integer >= 1"):
        simulate(MODEL, K, wavelengths=0)
    with pytest.raises(ValueError, match="init must be finite"):
        simulate(MODEL, K, init=np.array([0.0, np.nan, 0.0, 0.0, 0.0, 0.0, 0.0]), resolution=Resolution(n_modes=4))
    with pytest.raises(ValueError, match="variant"):
        SpectralOptions(variant="rk4")
    with pytest.raises(ValueError, match="check_interval"):
        SteadyStateCriterion(check_interval=0.0)


def test_simulate_takes_a_few_arguments_and_validated_option_objects():
    import inspect

    assert len(inspect.signature(simulate).parameters) <= 10
    for name, value, cls in (("resolution", 16, "Resolution"), ("steady", {"steady_tol": 1e-9}, "SteadyStateCriterion"),
                             ("output", 0.5, "Output")):  # fmt: skip
        with pytest.raises(TypeError, match=f"{name} must be a {cls}"):
            simulate(MODEL, K, **{name: value})
    with pytest.raises(TypeError, match="unexpected keyword argument 'n_modes'"):
        simulate(MODEL, K, n_modes=16)
    # every field is checked where the object is made, naming it
    for make, match in (
        (lambda: Resolution(n_modes=0), "n_modes must be an integer >= 1"),
        (lambda: Resolution(max_modes=2.5), "max_modes must be an integer"),
        (lambda: Resolution(tol=-1.0), "tol must be finite and > 0"),
        (lambda: Resolution(verify="yes"), "verify must be a bool"),
        (lambda: Output(max_snapshots=1), "max_snapshots must be an integer >= 2"),
        (lambda: Output(snapshot_interval=math.inf), "snapshot_interval must be finite"),
        (lambda: Output(progress=1), "progress must be a bool"),
        (lambda: InitialBed("square"), "init must be one of"),
        (lambda: InitialBed("noise", seed=-1), "seed must be an integer >= 0"),
    ):
        with pytest.raises((ValueError, TypeError), match=match):
            make()
    assert InitialBed("noise").a1 == pytest.approx(1e-3) and InitialBed("sine", amplitude=0.2).a1 == 0.2


def test_flat_keywords_become_the_option_objects():
    from saltation.simulation._options import simulate_arguments

    args = simulate_arguments(n_modes=8, amplitude=0.05, steady_tol=1e-9, snapshot_interval=0.5, t_end=1.0)
    assert args == {
        "t_end": 1.0,
        "resolution": Resolution(n_modes=8),
        "steady": SteadyStateCriterion(steady_tol=1e-9),
        "output": Output(snapshot_interval=0.5),
        "init": InitialBed("sine", amplitude=0.05),
    }
    flat = simulate(MODEL, K, **args)
    objects = simulate(MODEL, K, t_end=1.0, init=InitialBed("sine", amplitude=0.05), resolution=Resolution(n_modes=8),
                       steady=SteadyStateCriterion(steady_tol=1e-9), output=Output(snapshot_interval=0.5))  # fmt: skip
    # the same run: identical numbers
    assert np.array_equal(flat.final_coefficients, objects.final_coefficients) and flat.steps == objects.steps
    with pytest.raises(TypeError, match=r"unknown simulate option.*'n_mode'"):
        simulate_arguments(n_mode=8)


def test_result_diagnostics_have_the_shared_keys(short_run):
    d = short_run.diagnostics
    assert set(DIAGNOSTIC_KEYS) | {"t_end", "steps", "folded", "converged"} <= set(d)
    assert short_run.status == Outcome.NOT_STEADY and not short_run.converged
    assert d["t_end"] == pytest.approx(2.0)
    assert -np.pi < d["theta2"] <= np.pi
    assert short_run.length == pytest.approx(2 * np.pi / K)


def test_netcdf_round_trip(tmp_path, short_run):
    path = short_run.to_netcdf(tmp_path / "run.nc")
    ds = open_simulation(path)
    np.testing.assert_array_equal(ds["a1"].values, short_run.a1)
    np.testing.assert_array_equal(ds["time"].values, short_run.times)
    np.testing.assert_array_equal(ds["final_real"].values + 1j * ds["final_imag"].values, short_run.final_coefficients)
    assert ds["h"].shape == (short_run.snapshot_times.size, 16)
    assert ds.attrs["J"] == 4.7 and ds.attrs["model"] == "no" and ds.attrs["method"] == "spectral"
    assert ds.attrs["status"] == "not_steady"
    assert ds.attrs["diag_a1"] == short_run.diagnostics["a1"]


def test_cli_json_keys_and_outputs(tmp_path, capsys):
    out, plot = tmp_path / "r.nc", tmp_path / "r.png"
    code = main(
        ["simulate", "--J", "4.7", "--modes", "8", "--t-end", "1", "--json", "--out", str(out), "--plot", str(plot)]
    )
    assert code == 0
    d = json.loads(capsys.readouterr().out)
    assert set(DIAGNOSTIC_KEYS) | {"t_end", "steps", "folded", "converged", "status"} <= set(d)
    assert out.exists() and plot.stat().st_size > 1000


def test_cli_bad_input_exits_2(capsys):
    assert main(["simulate", "--J", "-1"]) == 2
    err = capsys.readouterr().err
    # one line naming the option, the allowed range and the value given
    assert err.count("\n") == 1 and "'--J'" in err and "(0, " in err and "got -1.0" in err, err


def test_cli_text_output(capsys):
    assert main(["simulate", "--J", "4.7", "--modes", "8", "--t-end", "0.5", "--model", "symmetric"]) == 0
    assert "a1 =" in capsys.readouterr().out


def test_ctrl_c_keeps_the_partial_result(monkeypatch):
    calls = {"n": 0}
    advance = SpectralETDRK4.advance

    def interrupted(self, t_limit):
        calls["n"] += 1
        if calls["n"] == 5:
            raise KeyboardInterrupt
        return advance(self, t_limit)

    monkeypatch.setattr(SpectralETDRK4, "advance", interrupted)
    result = simulate(MODEL, K, resolution=Resolution(n_modes=8))
    assert result.status == Outcome.INTERRUPTED and not result.converged
    assert result.steps == 4 and result.times[-1] == result.t_end > 0
    assert "interrupted" in result.message
    assert np.all(np.isfinite(result.final_coefficients))


def test_blow_up_names_the_time_and_the_remedy():
    # dt = dx^2 is beyond forward Euler's diffusion limit dt <= dx^2 / 2.
    with pytest.raises(SaltationError, match=r"non-finite at t = .*smaller `dt_factor`"):
        simulate(MODEL, K, method="paper", options=PaperOptions(n_sites=16, dt_factor=1.0), t_end=10.0)


def test_progress_bar_runs(capsys):
    result = simulate(MODEL, K, t_end=0.5, resolution=Resolution(n_modes=8), output=Output(progress=True))
    assert result.t_end == pytest.approx(0.5)


def test_figures(short_run):
    fig = simulation_figure(short_run)
    assert len(fig.axes) >= 2
    assert plot_kymograph(short_run) is not None
    ax = plot_final_profile(short_run)
    assert ax.get_lines()
