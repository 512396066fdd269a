"""``saltation simulate --size`` (2D), ``stability --transverse`` and the report's 2D section."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from saltation.cli import main


def _json(capsys) -> dict:
    return json.loads(capsys.readouterr().out)


def test_simulate_2d_json_and_files(tmp_path, capsys):
    out, plot, anim = tmp_path / "r.nc", tmp_path / "r.png", tmp_path / "r.gif"
    args = ["simulate", "--J", "4.8", "--size", "8", "6", "--modes", "24", "12", "--t-end", "6", "--seed", "3"]
    status = main([*args, "--json", "--out", str(out), "--plot", str(plot), "--animate", str(anim), "--quiet"])
    assert status == 0
    d = _json(capsys)
    for key in ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "status", "message"):
        assert key in d  # the 1D keys
    for key in ("wavelength", "orientation", "defects"):
        assert key in d
    assert d["modes"] == [24, 12] and d["size"] == [8.0, 6.0]
    with xr.open_dataset(out, engine="h5netcdf") as ds:
        assert set(ds["h"].dims) == {"snapshot_time", "y", "x"} and "time" in ds.coords
        assert ds.attrs["Conventions"] == "CF-1.10"
    assert plot.read_bytes()[:4] == b"\x89PNG" and anim.read_bytes()[:4] == b"GIF8"
    # the 1D command is unchanged
    assert main(["simulate", "--J", "4.8", "--t-end", "1", "--json", "--quiet"]) == 0
    assert "wavelength" not in _json(capsys)


def test_eckhaus_check_says_why_outside(capsys):
    # 8 L0 along the wind: its wave numbers 2 pi m / 8 miss the narrow band at J = 4.8.
    assert main(["simulate", "--J", "4.8", "--size", "8", "3", "--t-end", "3", "--eckhaus", "--json", "--quiet"]) == 0
    d = _json(capsys)
    assert d["in_eckhaus_band"] is False and "no wave number" in d["eckhaus_note"]


def test_simulate_2d_bad_input_is_one_line(tmp_path, capsys):
    assert main(["simulate", "--J", "4.8", "--size", "8", "-1", "--t-end", "1"]) == 2
    err = capsys.readouterr().err
    assert "'--size': must lie in" in err and err.count("\n") == 1
    assert main(["simulate", "--J", "4.8", "--size", "8", "6", "--out", str(tmp_path / "x.txt")]) == 2
    assert "--out" in capsys.readouterr().err
    # a file of another kind is kept unless --overwrite
    foreign = tmp_path / "foreign.nc"
    foreign.write_bytes(b"not a netcdf file")
    short = ["simulate", "--J", "4.8", "--size", "8", "6", "--modes", "16", "8", "--t-end", "1", "--quiet"]
    assert main([*short, "--out", str(foreign)]) == 2
    assert foreign.read_bytes() == b"not a netcdf file"
    assert main([*short, "--out", str(foreign), "--overwrite"]) == 0
    assert foreign.read_bytes()[:4] == b"\x89HDF"


@pytest.mark.slow
def test_2d_run_at_j470_from_noise_is_inside_the_eckhaus_band(capsys):
    # 12 critical wavelengths along the wind (6 across): the domain's wave numbers 2 pi m / L_x are
    # 0.37 apart, so the neighbours of k_c (4.12, 4.87) are linearly unstable but outside the band.
    L = 12 * 2 * np.pi / 4.4934
    args = ["simulate", "--J", "4.70", "--size", f"{L}", f"{L / 2}", "--modes", "96", "48", "--init", "noise"]
    assert main([*args, "--seed", "1", "--t-end", "40", "--eckhaus", "--json", "--quiet"]) == 0
    d = _json(capsys)
    assert d["eckhaus_k_low"] < d["dominant_k"] < d["eckhaus_k_high"]
    assert d["in_eckhaus_band"] is True and d["eckhaus_note"] == ""
    assert abs(d["orientation"]) < 10 and d["amplitude"] > 0.05


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_stability_transverse_json(name, capsys):
    assert main(["stability", "--model", name, "--J", "4.7", "--k", "4.4934", "--modes", "16", "--transverse",
                 "--json"]) == 0  # fmt: skip
    d = _json(capsys)
    t = d["transverse"]
    for key in ("stable", "max_growth"):
        assert key in d and key in t
    assert d["stable"] is True and t["transverse_stable"] is True
    assert t["max_transverse_growth"] < 0
    assert main(["stability", "--model", name, "--J", "4.7", "--k", "4.4934", "--modes", "16", "--transverse"]) == 0
    assert "transvers" in capsys.readouterr().out


@pytest.mark.slow
def test_report_section_from_small_runs(tmp_path):
    from saltation.report import ReportDocument, ReportOutput
    from saltation.reproduce.sections.planform import PLANFORM_SECTION, planform_report_data, write_planform_section
    from saltation.sweeps._jobstore import TaskStore

    data = planform_report_data(("no",), (4.8,), t_end=8.0, wavelengths={"no": 4}, region_fluxes=(4.7,))
    doc = ReportDocument()
    write_planform_section(data, doc, ReportOutput(tmp_path))
    text = doc.markdown()
    # the body of "Ripples in two dimensions" (its heading is the render function's)
    assert "The 2D bed" in text and "Eckhaus band" in text and "D⊥" in text
    for name in ("planform_fields", "planform_defects", "planform_stability"):
        assert (tmp_path / "figures" / f"{name}.png").read_bytes()[:4] == b"\x89PNG"
    region = data["regions"][0]
    assert region["eckhaus_low"][0] < region["eckhaus_high"][0]
    assert abs(region["transverse_low"][0] - region["eckhaus_low"][0]) < 1e-2
    # quick runs have no 2D task and name the command instead
    assert PLANFORM_SECTION.tasks(True) == ()
    doc = ReportDocument()
    PLANFORM_SECTION.render(TaskStore(tmp_path / "sweeps", "planform", ()), doc, ReportOutput(tmp_path, quick=True))
    assert "--quick" in doc.markdown()


def test_planform_sweep_task_in_a_grid(tmp_path):
    from saltation.sweeps import PLANFORM_TASK, SweepGrid, run_sweep

    grid = SweepGrid(
        models=("no",),
        J=(4.8,),
        k=(4.4934,),
        tasks=(PLANFORM_TASK,),
        options={"wavelengths_x": 3, "wavelengths_y": 2, "t_end": 6.0},
    )
    result = run_sweep(grid, tmp_path, workers=1, progress=False)
    ds = result.dataset
    assert float(ds["planform_wavelength"].values.ravel()[0]) == pytest.approx(2 * np.pi / 4.4934, rel=1e-12)
    assert float(ds["planform_t_end"].values.ravel()[0]) == 6.0
