"""Every file kind is CF-style (long_name, UDUNITS units, axes, integer flags, provenance) and round-trips.

Each command that writes a NetCDF file writes one here (tiny runs), the file is
opened with cf-xarray and checked by :func:`_cf.check_cf_file`; the files of
``--physical`` agree with :mod:`saltation.field`'s conversions.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from _cf import check_cf_file
from saltation import field, get_model, io
from saltation.cli import main
from saltation.sweeps import SweepGrid, run_sweep
from saltation.travelling import bloch_stability, travelling_ripple

#: Relative agreement of a converted value with saltation.field's conversion: both are one or two
#: products of the value with the preset's units, so they differ by a few roundings.
PHYSICAL_RTOL = 1e-12

SIMULATE = ["simulate", "--J", "4.7", "--modes", "8", "--t-end", "2", "--snapshots", "11"]
PLANFORM = ["simulate", "--J", "4.8", "--size", "2.8", "2", "--modes", "8", "4", "--t-end", "0.5", "--seed", "1"]
TRAVELLING = ["travelling", "--J", "4.8", "--k", "4.5", "--modes", "12"]
BRANCH = ["branch", "--J", "4.8", "--n-points", "4", "--modes", "12", "-q"]
DRIFT = ["drift", "--law", "slope-ejection", "--vary", "alpha", "--range", "0", "0.05", "--J", "4.8"]
DRIFT += ["--points", "2", "--modes", "12", "--no-eckhaus", "-q"]
LATTICE_1D = ["lattice", "--size", "64", "--L0", "3", "--b", "1", "--q", "0.1", "--D", "0.1", "--steps", "20"]
LATTICE_2D = ["lattice", "--size", "16", "16", "--L0", "3", "--b", "1", "--q", "0.1", "--D", "0.1", "--steps", "8"]


def _write(tmp_path, capsys, args, name="out.nc", extra=()):
    path = tmp_path / name
    assert main([*args, "--out", str(path), *extra]) == 0
    capsys.readouterr()
    return path


def _close(converted, expected):
    expected = np.asarray(expected, dtype=float)
    converted = np.asarray(converted, dtype=float)
    ok = np.isfinite(expected)
    assert np.array_equal(ok, np.isfinite(converted))
    scale = np.abs(expected[ok]).max()
    assert np.abs(converted[ok] - expected[ok]).max() <= PHYSICAL_RTOL * scale


# The conversions of saltation.field (cm, minutes) to SI.
def _m(cm):
    return cm / 100.0


def _length(x, sand=field.FINE_SAND):
    return [_m(field.length_cm(v, sand)) for v in np.ravel(x)]


def _height(h, sand=field.FINE_SAND):
    return np.reshape([_m(field.height_cm(v, sand)) for v in np.ravel(h)], np.shape(h))


def _time(t, sand=field.FINE_SAND):
    return [field.time_min(v, sand) * 60.0 for v in np.ravel(t)]


def _speed(v, sand=field.FINE_SAND):
    return [_m(field.speed_cm_per_min(u, sand)) / 60.0 for u in np.ravel(v)]


def _wavenumber(k, sand=field.FINE_SAND):
    return [q / _m(field.length_cm(1.0, sand)) for q in np.ravel(k)]


def test_simulation_file(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, SIMULATE), "simulate")
    # real coordinates as dimensions, found as CF axes
    assert ds.cf.axes["X"] == ["x"] and set(ds.cf.axes["T"]) == {"time", "snapshot_time"}
    assert ds.h.dims == ("snapshot_time", "x") and ds.h.attrs["scale"] == "L0/b"
    assert ds.h.attrs["long_name"] == "bed height h / (L0/b)" and ds.h.attrs["units"] == "1"
    assert ds.x.attrs["scale"] == "L0" and ds.time.attrs["scale"] == "L0^2/D"
    assert ds.h.cf["X"].name == "x" and ds.h.cf["T"].name == "snapshot_time" and ds.a1.cf["T"].name == "time"
    np.testing.assert_allclose(np.diff(ds.snapshot_time.values[:-1]), 0.2, rtol=1e-9)
    assert bool(ds.status.cf == "not_steady") and ds.attrs["J"] == 4.7 and ds.attrs["n_modes"] == 8
    assert ds.attrs["model"] == "no" and ds.attrs["law_parameters"] == "{}"
    assert ds.attrs["source"].endswith(" ".join(["saltation", *SIMULATE, "--out", str(tmp_path / "out.nc")]))
    assert "standard_name" not in ds.time.attrs  # a time in units of L0^2/D is not CF's time


def test_simulation_file_in_physical_units_agrees_with_the_field_conversions(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, SIMULATE, "model.nc"), "simulate")
    phys = check_cf_file(
        _write(tmp_path, capsys, SIMULATE, "physical.nc", ["--physical", "fine_sand"]), "simulate", physical=True
    )
    assert phys.attrs["physical_units"] == field.FINE_SAND.name
    assert (phys.x.attrs["units"], phys.h.attrs["units"], phys.time.attrs["units"]) == ("m", "m", "s")
    assert phys.phase_velocity.attrs["units"] == "m s-1" and phys.h.attrs["long_name"] == "bed height h"
    assert phys.time.attrs["standard_name"] == "time" and phys.h.attrs["model_scale"] == "L0/b"
    _close(phys.x, _length(ds.x))
    _close(phys.h, _height(ds.h))
    _close(phys.time, _time(ds.time))
    _close(phys.snapshot_time, _time(ds.snapshot_time))
    _close(phys.phase_velocity, _speed(ds.phase_velocity))
    _close(phys.a1, _height(ds.a1))
    np.testing.assert_array_equal(phys.phase.values, ds.phase.values)  # radians stay radians
    assert phys.phase.attrs["units"] == "radian"


def test_planform_file_and_its_physical_units(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, PLANFORM), "planform")
    assert ds.cf["X"].name == "x" and ds.cf["Y"].name == "y" and set(ds.cf.axes) == {"X", "Y", "T"}
    assert ds.h.dims == ("snapshot_time", "y", "x") and ds.h.attrs["long_name"] == "bed height h / (L0/b)"
    phys = check_cf_file(_write(tmp_path, capsys, PLANFORM, "p.nc", ["--physical"]), "planform", physical=True)
    _close(phys.y, _length(ds.y))
    _close(phys.h, _height(ds.h))
    _close(phys.wavelength, _length(ds.wavelength))
    assert phys.orientation.attrs["units"] == ds.orientation.attrs["units"] == "degree"


def test_travelling_file_and_its_physical_units(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, TRAVELLING), "travelling")
    assert ds.cf["X"].name == "x" and ds.h.dims == ("x",) and ds.growth.dims == ("mu",)
    assert ds.attrs["stable"] in (0, 1) and ds.attrs["model"] == "no"
    ripple = travelling_ripple(get_model("no", 4.8), 4.5, n_modes=12)
    np.testing.assert_allclose(ds.h.values, ripple.profile(ds.x.values), rtol=0, atol=1e-10 * ripple.a1)
    phys = check_cf_file(_write(tmp_path, capsys, TRAVELLING, "p.nc", ["--physical"]), "travelling", physical=True)
    _close(phys.x, _length(ds.x))
    _close(phys.h, _height(ds.h))
    _close(phys.mu, _wavenumber(ds.mu))
    assert phys.attrs["phase_velocity"] == ds.attrs["phase_velocity"]  # attributes stay in the model's units


def test_branch_file_and_its_physical_units(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, BRANCH), "branch")
    assert ds.k.dims == ("point",) and ds.k.attrs["scale"] == "1/L0"
    assert ds.stable.dtype == np.int8 and set(np.unique(ds.stable.values)) <= {0, 1}
    assert ((ds.stable.cf == "stable") == (ds.stable == 1)).all()
    assert ds.attrs["parameter"] == "k" and ds.sizes["point"] == 4
    phys = check_cf_file(_write(tmp_path, capsys, BRANCH, "p.nc", ["--physical"]), "branch", physical=True)
    _close(phys.k, _wavenumber(ds.k))
    _close(phys.phase_velocity, _speed(ds.phase_velocity))
    _close(phys.a1, _height(ds.a1))
    assert phys.k.attrs["units"] == "m-1" and phys.max_growth.attrs["units"] == "s-1"


def test_drift_file_and_its_physical_units(tmp_path, capsys):
    ds = check_cf_file(_write(tmp_path, capsys, DRIFT), "drift")
    assert ds.phase_velocity.dims == ("point",) and ds.attrs["model"] == "slope-ejection"
    phys = check_cf_file(_write(tmp_path, capsys, DRIFT, "p.nc", ["--physical"]), "drift", physical=True)
    _close(phys.phase_velocity, _speed(ds.phase_velocity))
    _close(phys.linear_phase_velocity, _speed(ds.linear_phase_velocity))
    _close(phys.k_fastest, _wavenumber(ds.k_fastest))
    xr.testing.assert_equal(phys.value, ds.value)  # the law parameter is a pure number


@pytest.mark.parametrize("args", [LATTICE_1D, LATTICE_2D], ids=["1d", "2d"])
def test_lattice_file(tmp_path, capsys, args):
    ds = check_cf_file(_write(tmp_path, capsys, [*args, "--seed", "1"]), "lattice")
    assert ds.cf["X"].name == "x" and ds.x.attrs["long_name"].endswith("/ (lattice cells)")
    if "y" in ds.dims:
        assert ds.cf["Y"].name == "y"
    # cells and steps are not the model's units: there is nothing to convert
    with pytest.raises(ValueError, match="lattice"):
        io.to_physical(ds)


def test_physical_needs_an_out_file_and_a_known_preset(tmp_path, capsys):
    assert main([*SIMULATE, "--physical", "fine_sand"]) == 2
    assert "--out" in capsys.readouterr().err
    assert main([*SIMULATE, "--out", str(tmp_path / "a.nc"), "--physical", "coarse"]) == 2
    assert "fine_sand" in capsys.readouterr().err
    assert not (tmp_path / "a.nc").exists()


def test_sweep_file(tmp_path):
    grid = SweepGrid(models=("no",), J=(4.7,), band_fractions=(0.25, 0.75))
    res = run_sweep(grid, tmp_path, workers=1, progress=False)
    ds = check_cf_file(res.netcdf, "sweep")
    assert ds.linear_sigma.dims == ("model", "J", "band_fraction")
    assert ds.wavenumber.attrs["long_name"] == "wave number k / (1/L0)" and ds.linear_sigma.attrs["scale"] == "D/L0^2"
    assert ds.model.attrs["units"] == "1" and ds.error.attrs["units"] == "1"  # text: a label, no unit
    assert bool((ds.status.cf == "done").all())


def test_ripple_and_bloch_datasets_round_trip(tmp_path):
    ripple = travelling_ripple(get_model("symmetric", 4.75), 4.5, n_modes=12)
    for name, ds, kind in (
        ("ripple", ripple.to_dataset(), "travelling"),
        ("bloch", bloch_stability(ripple, n_mu=6).to_dataset(), "branch"),
    ):
        path = ripple.to_netcdf(tmp_path / "r.nc") if name == "ripple" else io.write_dataset(ds, tmp_path / "b.nc")
        back = check_cf_file(path, kind, law=name == "ripple")
        xr.testing.assert_allclose(back, ds)
        assert io.open_dataset(path).identical(back)
    assert back.growth.dims == ("mu",) and back.attrs["stable"] in (0, 1)


def test_to_physical_refuses_a_converted_dataset_and_keeps_its_input():
    ds = travelling_ripple(get_model("no", 4.8), 4.5, n_modes=12).to_dataset()
    before = ds.copy(deep=True)
    phys = io.to_physical(ds, field.FINE_SAND)
    xr.testing.assert_identical(ds, before)
    assert phys.x.attrs["units"] == "m"
    with pytest.raises(ValueError, match="already in physical units"):
        io.to_physical(phys)
    with pytest.raises(ValueError, match="fine_sand"):
        io.to_physical(ds, "no such sand")
    with pytest.raises(TypeError, match="sand"):
        io.to_physical(ds, 3.0)
