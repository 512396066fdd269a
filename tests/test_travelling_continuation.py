"""Continuation of ripple families, the CLI commands and the figures of travelling ripples."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from saltation._status import Outcome
from saltation.cli import main
from saltation.figures import branch_figure, plot_eckhaus_diagram, save_figure, travelling_diagram
from saltation.linear import unstable_bands
from saltation.models import get_model
from saltation.travelling import continue_branch, travelling_ripple


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_branch_in_k_crosses_the_band_and_agrees_with_newton(name):
    model = get_model(name, 4.7)
    band = unstable_bands(model)[0]
    b = continue_branch(model, n_modes=16, stability=True, n_points=400)
    assert b.status in (Outcome.REACHED_LIMIT, Outcome.FLAT), b.message
    k = b.k
    assert k[0] == pytest.approx(band.k_low, abs=0.02 * (band.k_high - band.k_low))
    assert k[-1] > band.k_high - 0.05 * (band.k_high - band.k_low)
    assert np.all(np.diff(k) > 0)  # no folds in k for these families
    assert max(r.residual for r in b.ripples) <= 1e-12
    # A branch point is the Newton solution at its k (the point nearest the middle of the band).
    i = int(np.argmin(np.abs(k - 0.5 * (band.k_low + band.k_high))))
    r = travelling_ripple(model, k[i], n_modes=16)
    assert b.a1[i] == pytest.approx(r.a1, rel=1e-10)
    assert b.phase_velocity[i] == pytest.approx(r.phase_velocity, rel=1e-10)
    # Stable in the middle, unstable near both edges of the band (Eckhaus).
    st = b.stable.astype(bool)
    assert st[i] and not st[0] and not st[-1]
    # the two stability changes, located on the branch, bound the stable points
    low, high = sorted(e.value for e in b.stability_changes)
    assert np.all((k[st] >= low - 1e-9) & (k[st] <= high + 1e-9)) and low < k[i] < high
    ds = b.to_dataset()
    assert isinstance(ds, xr.Dataset) and ds.sizes["point"] == len(b)
    assert {"a1", "phase_velocity", "theta2", "stable", "max_growth"} <= set(ds.data_vars)


def test_branch_in_J_stops_before_the_landing_fold_when_asked():
    b = continue_branch(
        "no", parameter="J", J=4.7, k=4.5, stop=7.0, n_modes=24, stability=False, stop_at_landing_fold=True
    )
    assert b.status == Outcome.LANDING_FOLD, b.message
    assert all(r.min_landing_slope >= 0 for r in b.ripples)
    assert np.all(np.diff(b.a1) > 0)
    nxt = travelling_ripple("no", 4.5, J=b.J[-1] + 0.1, n_modes=24, guess=b.ripples[-1])
    assert nxt.min_landing_slope < b.ripples[-1].min_landing_slope


def test_branch_in_J_passes_the_onset_of_folding_and_meets_a_converged_ripple():
    # From the neutral curve (J_n(4.4) = 4.62) to J = 7: min dT/dxi passes through 0 near J = 5, where the
    # convergence in the modes turns algebraic; the adaptive resolution follows it, the ripple is not lost.
    b = continue_branch("no", parameter="J", k=4.4, stop=7.0, tol=1e-5, max_modes=128, stability=False,
                        events=("fold", "landing_slope"))  # fmt: skip
    assert b.status == Outcome.REACHED_LIMIT, b.message
    assert b.J[-1] == pytest.approx(7.0, abs=1e-12) and b.J[0] < 4.7
    slopes = np.array([r.min_landing_slope for r in b.ripples])
    assert slopes[0] > 0.3 and slopes[-1] < -0.5
    (onset,) = [e for e in b.events if e.kind == "landing_slope"]
    assert 4.9 < onset.value < 5.2 and onset.direction == -1
    assert not b.folds
    errors = np.array([r.error_estimate for r in b.ripples])
    assert np.all(errors <= 1e-5) and max(r.n_modes for r in b.ripples) > b.ripples[0].n_modes
    # the last point against the ripple at J = 7 converged far beyond it (256 modes: 4x the branch's)
    last = b.ripples[-1]
    ref = travelling_ripple("no", 4.4, J=7.0, n_modes=256, guess=last)
    dv = abs(last.phase_velocity - ref.phase_velocity) / max(1.0, abs(ref.phase_velocity))
    error = max(abs(last.a1 - ref.a1) / ref.a1, dv)
    assert error <= last.error_estimate
    # and the command's own ripple there agrees with it to the sum of their estimates
    own = travelling_ripple("no", 4.4, J=7.0, tol=1e-5, max_modes=128)
    assert abs(own.a1 - last.a1) / own.a1 <= own.error_estimate + last.error_estimate


def test_branch_in_J_reaches_user_limit_symmetric():
    b = continue_branch("symmetric", parameter="J", J=4.7, k=4.5, stop=5.5, n_modes=16, stability=False)
    assert b.status == Outcome.REACHED_LIMIT
    assert b.J[-1] == pytest.approx(5.5, abs=1e-12)
    assert b.ripples[-1].residual <= 1e-12


def test_branch_validation():
    with pytest.raises(ValueError, match="parameter"):
        continue_branch("no", J=4.7, parameter="x")
    with pytest.raises(TypeError, match="k is required"):
        continue_branch("no", J=4.7, parameter="J")
    with pytest.raises(ValueError, match="J_c"):
        continue_branch("no", J=4.5)


def test_cli_travelling_json(capsys):
    assert main(["travelling", "--model", "symmetric", "--J", "4.8", "--k", "4.5", "--modes", "16", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    for key in ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "residual", "iterations"):
        assert key in d
    assert d["stable"] is True and d["residual"] <= 1e-12
    r = travelling_ripple("symmetric", 4.5, J=4.8, n_modes=16)
    assert d["a1"] == pytest.approx(r.a1, rel=1e-12)


def test_cli_stability_and_errors(capsys):
    assert main(["stability", "--model", "no", "--J", "4.8", "--k", "4.65", "--modes", "16", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["stable"] is False and d["max_growth"] > 0.1
    assert main(["travelling", "--model", "no", "--J", "4.8", "--k", "4.1"]) == 2  # refused before the solve
    assert "band of growing modes" in capsys.readouterr().err
    assert main(["travelling", "--model", "no", "--J", "4.8", "--k", "0"]) == 2


def test_cli_branch_writes_netcdf_and_plot(tmp_path, capsys):
    out, png = tmp_path / "b.nc", tmp_path / "b.png"
    args = ["branch", "--model", "no", "--J", "4.7", "--k-range", "4.45", "4.55", "--modes", "12"]
    assert main([*args, "--out", str(out), "--plot", str(png), "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "REACHED_LIMIT"
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds.sizes["point"] == d["n_points"] == len(d["points"]) and ds["k"].values[-1] == pytest.approx(4.55)
    assert {"parameter", "a1", "phase_velocity", "error_estimate", "n_modes", "max_growth"} <= set(d["points"][0])
    assert d["points"][-1]["parameter"] == pytest.approx(4.55) and "folds" in d and "reversals" in d
    assert png.stat().st_size > 1000


def test_figures(tmp_path):
    fig = travelling_diagram("symmetric", [4.62, 4.7], n_modes=10)
    save_figure(fig, tmp_path / "jk.png")
    assert (tmp_path / "jk.png").stat().st_size > 1000
    ax = plot_eckhaus_diagram("no", np.array([4.7]), np.array([4.4]), np.array([4.55]))
    assert len(ax.lines) >= 3
    b = continue_branch("no", J=4.7, start=4.45, stop=4.5, n_modes=10, n_points=10)
    save_figure(branch_figure(b), tmp_path / "branch.pdf")
