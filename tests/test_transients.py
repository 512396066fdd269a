"""Transients you can trust: output times do not move the run, --rtol sets the step, a run stopped at
t_end reports its time error, a flat 2D bed reports no ripple."""

from __future__ import annotations

import json

import numpy as np
import pytest

from saltation import get_model
from saltation.cli import main
from saltation.planform import simulate_planform
from saltation.simulation import Output, PaperOptions, Resolution, SpectralOptions, simulate

MODEL = get_model("no", 4.7)
K = 4.49


def _run(change_tol=1e-2, t_end=2.0, **output):
    return simulate(
        MODEL,
        K,
        t_end=t_end,
        options=SpectralOptions(change_tol=change_tol),
        resolution=Resolution(n_modes=16),
        output=Output(**output),
    )


def _relative(a, b, scale):
    return float(np.max(np.abs(a[..., 1:] - b[..., 1:]))) / scale


def test_snapshots_do_not_change_the_steps_or_the_answer():
    plain = _run()
    stored = _run(snapshot_interval=2.0 / 9, max_snapshots=10)
    assert stored.steps == plain.steps
    assert np.array_equal(stored.final_coefficients, plain.final_coefficients)
    assert stored.diagnostics["a1"] == plain.diagnostics["a1"]
    assert stored.diagnostics["phase_velocity"] == plain.diagnostics["phase_velocity"]
    # The profiles lie exactly on the requested times, not on the run's steps.
    assert np.allclose(stored.snapshot_times, np.arange(10) * 2.0 / 9, rtol=1e-12, atol=0)


def test_the_cli_answer_is_the_same_with_snapshots(capsys):
    answers = []
    for extra in ([], ["--snapshots", "10"], ["--snapshots", "200"]):
        assert main(["simulate", "--J", "4.7", "--k", "4.49", "--t-end", "2", "--modes", "16", "--json", *extra]) == 0
        d = json.loads(capsys.readouterr().out)
        answers.append((d["a1"], d["phase_velocity"], d["steps"]))
    assert answers[0] == answers[1] == answers[2]


def test_the_paper_scheme_is_not_moved_by_snapshots():
    kwargs = dict(method="paper", options=PaperOptions(n_sites=32), t_end=0.3)
    plain = simulate(MODEL, K, **kwargs)
    stored = simulate(MODEL, K, output=Output(snapshot_interval=0.3 / 7, max_snapshots=8), **kwargs)
    assert stored.steps == plain.steps
    assert np.array_equal(stored.final_coefficients, plain.final_coefficients)
    # Landed on the requested times (the scheme's own last step may end just past t_end: then the final
    # bed follows them).
    assert np.allclose(stored.snapshot_times[:8], np.arange(8) * 0.3 / 7, rtol=1e-12, atol=0)


@pytest.fixture(scope="module")
def reference():
    """A run 10^3 times tighter than the default, with the same output times."""
    return _run(change_tol=1e-5, snapshot_interval=0.5)


@pytest.mark.parametrize("change_tol", [1e-2, 1e-3])
def test_time_error_bounds_the_error_of_the_final_bed_and_of_the_snapshots(reference, change_tol):
    run = _run(change_tol=change_tol, snapshot_interval=0.5)
    scale = float(np.max(np.abs(run.final_coefficients[1:])))
    final = _relative(run.final_coefficients, reference.final_coefficients, scale)
    snapshots = _relative(run.snapshots, reference.snapshots, scale)
    estimate = run.diagnostics["time_error"]
    assert np.array_equal(run.snapshot_times, reference.snapshot_times)
    assert final <= estimate <= 100 * max(final, snapshots)
    assert snapshots <= estimate
    assert "time-discretisation error" in run.message


def test_rtol_sets_the_step_and_the_error(reference, capsys):
    results = []
    for rtol in ("1e-2", "1e-4"):
        assert (
            main(["simulate", "--J", "4.7", "--k", "4.49", "--t-end", "2", "--modes", "16", "--json", "--rtol", rtol])
            == 0
        )
        d = json.loads(capsys.readouterr().out)
        results.append((d["steps"], abs(d["a1"] - reference.diagnostics["a1"]), d["time_error"]))
    (steps_loose, err_loose, est_loose), (steps_tight, err_tight, est_tight) = results
    assert steps_tight > 2 * steps_loose
    assert err_tight < err_loose / 10
    assert est_tight < est_loose / 10


def test_time_error_is_printed_for_a_run_stopped_at_t_end(capsys):
    assert main(["simulate", "--J", "4.7", "--k", "4.49", "--t-end", "1", "--modes", "16"]) == 0
    out = capsys.readouterr().out
    assert "estimated time-discretisation error" in out and "nan" not in out


def test_2d_snapshots_do_not_change_the_run():
    kwargs = dict(init="sine", k=K, t_end=1.0, measure_defects=False)
    plain = simulate_planform(MODEL, (2 * np.pi / K, 1.0), (8, 2), snapshot_times=(), **kwargs)
    stored = simulate_planform(MODEL, (2 * np.pi / K, 1.0), (8, 2), snapshot_times=(0.3, 0.55), **kwargs)
    assert stored.steps == plain.steps
    assert np.array_equal(stored.final_coefficients, plain.final_coefficients)
    assert list(stored.snapshot_times[:2]) == [0.3, 0.55]


def test_a_2d_bed_below_onset_has_no_wavelength_or_speed(tmp_path, capsys):
    result = simulate_planform(get_model("no", 1.0), (6.0, 6.0), (8, 8), t_end=1.0, seed=1, measure_defects=False)
    assert result.flat and result.parameters["below_onset"]
    d = result.to_dict()
    assert d["flat"] is True
    for key in ("wavelength", "phase_velocity", "orientation", "mean_wavelength"):
        assert np.isnan(d[key])
    out = tmp_path / "flat.nc"
    args = ["simulate", "--J", "1", "--size", "6", "6", "--modes", "8", "8", "--t-end", "1", "--seed", "1"]
    assert main([*args, "--json", "--out", str(out)]) == 0
    j = json.loads(capsys.readouterr().out)
    assert j["flat"] is True and j["wavelength"] is None and j["phase_velocity"] is None
    import xarray as xr

    with xr.open_dataset(out) as ds:
        assert int(ds.attrs["flat"]) == 1
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "flat" in text and "wavelength =" not in text and "phase velocity =" not in text
