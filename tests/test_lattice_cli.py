"""``saltation lattice``: JSON keys, outputs checked before work, CF files, figures, Ctrl-C."""

from __future__ import annotations

import json

import pytest
import xarray as xr

import saltation.lattice._run as run_module
from saltation.cli import main

BASE = ["lattice", "--L0", "10.5", "--b", "2", "--q", "0.1", "--D", "0.8", "--seed", "1"]


def test_json_keys_and_signed_drift(capsys):
    assert main([*BASE, "--size", "512", "--steps", "3000", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"wavelength", "drift_velocity", "rms", "steps", "mass_drift", "direction"} <= set(d)
    assert d["steps"] == 3000 and d["direction"] == "upwind" and d["drift_velocity"] < 0
    assert abs(d["mass_drift"]) < 1e-12 and d["J"] == pytest.approx(5.25)


def test_2d_run_writes_cf_netcdf_plot_and_animation(tmp_path, capsys):
    out, plot, gif = tmp_path / "run.nc", tmp_path / "run.png", tmp_path / "run.gif"
    args = [*BASE, "--size", "64", "48", "--steps", "400", "--samples", "8", "--snapshots", "4"]
    assert main([*args, "--out", str(out), "--plot", str(plot), "--animate", str(gif), "--quiet"]) == 0
    text = capsys.readouterr().out
    assert "wavelength" in text and "drift_velocity" in text
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert ds.h_final.shape == (48, 64)
        assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["saltation_file_kind"] == "lattice"
        assert "history" in ds.attrs and "source" in ds.attrs and ds.attrs["L0"] == 10.5
        for name, var in {**ds.data_vars, **ds.coords}.items():
            assert "long_name" in var.attrs and "units" in var.attrs, name
    assert plot.read_bytes().startswith(b"\x89PNG") and gif.read_bytes().startswith(b"GIF8")
    # The same file may be rewritten by the same command; a simulate file may not.
    assert main([*args, "--out", str(out), "--quiet"]) == 0


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--size", "64", "--steps", "10", "--D", "2"], "D must be in [0, 1]"),
        (["--size", "64", "32", "16", "--steps", "10"], "--size takes one or two numbers"),
        (["--size", "2", "--steps", "10"], "size"),
        (["--size", "64", "--steps", "10", "--jump", "nearest"], "jump"),
        (["--size", "64", "--steps", "10", "--out", "/nonexistent-folder/run.nc"], "does not exist"),
        (["--size", "64", "--steps", "10", "--plot", "run.txt"], "--plot"),
    ],
)
def test_bad_input_is_one_line_and_exit_2(extra, message, capsys):
    assert main([*BASE, *extra]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and message in err


def test_outputs_checked_before_any_work(tmp_path, monkeypatch, capsys):
    def fail(*args, **kwargs):
        raise AssertionError("the run started before the outputs were checked")

    monkeypatch.setattr("saltation.lattice.run_lattice", fail)
    (tmp_path / "x.nc").write_text("not netcdf")
    assert main([*BASE, "--size", "64", "--steps", "10", "--out", str(tmp_path / "x.nc")]) == 2
    assert "--out" in capsys.readouterr().err


def test_ctrl_c_writes_the_partial_run_and_exits_130(tmp_path, monkeypatch, capsys):
    calls = {"n": 0}
    real = run_module.bed_steps

    def interrupting(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 6:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(run_module, "bed_steps", interrupting)
    out = tmp_path / "part.nc"
    assert main([*BASE, "--size", "256", "--steps", "5000", "--samples", "50", "--json", "--out", str(out)]) == 130
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "INTERRUPTED" and 0 < d["steps"] < 5000
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert float(ds.time[-1]) == d["steps"]
