"""Every file kind is CF-style (long_name, UDUNITS units, integer flags, provenance) and round-trips."""

from __future__ import annotations

import numpy as np
import xarray as xr

from _cf import check_cf_file
from saltation import get_model
from saltation._output import write_dataset
from saltation.cli import main
from saltation.sweeps import SweepGrid, run_sweep
from saltation.travelling import bloch_stability, travelling_ripple


def test_simulation_file(tmp_path, capsys):
    path = tmp_path / "run.nc"
    assert (
        main(["simulate", "--J", "4.7", "--modes", "8", "--t-end", "2", "--snapshots", "11", "--out", str(path)]) == 0
    )
    capsys.readouterr()
    ds = check_cf_file(path, "simulate")
    # real coordinates as dimensions, found as CF axes
    assert ds.cf.axes["X"] == ["x"] and set(ds.cf.axes["T"]) == {"time", "snapshot_time"}
    assert ds.h.dims == ("snapshot_time", "x") and ds.h.attrs["scale"] == "L0/b"
    assert ds.x.attrs["scale"] == "L0" and ds.time.attrs["scale"] == "L0^2/D"
    np.testing.assert_allclose(np.diff(ds.snapshot_time.values[:-1]), 0.2, rtol=1e-9)
    assert bool(ds.status.cf == "t_end") and ds.attrs["J"] == 4.7 and ds.attrs["n_modes"] == 8


def test_branch_file(tmp_path, capsys):
    path = tmp_path / "branch.nc"
    assert main(["branch", "--J", "4.8", "--n-points", "6", "--out", str(path), "-q"]) == 0
    capsys.readouterr()
    ds = check_cf_file(path, "branch")
    assert ds.k.dims == ("point",) and ds.k.attrs["scale"] == "1/L0"
    assert ds.stable.dtype == np.int8 and set(np.unique(ds.stable.values)) <= {0, 1}
    assert ((ds.stable.cf == "stable") == (ds.stable == 1)).all()
    assert ds.attrs["parameter"] == "k" and ds.sizes["point"] == 6


def test_sweep_file(tmp_path):
    grid = SweepGrid(models=("no",), J=(4.7,), band_fractions=(0.25, 0.75))
    res = run_sweep(grid, tmp_path, workers=1, progress=False)
    ds = check_cf_file(res.netcdf, "sweep")
    assert ds.linear_sigma.dims == ("model", "J", "band_fraction")
    assert ds.wavenumber.attrs["long_name"] == "wave number k" and ds.linear_sigma.attrs["scale"] == "D/L0^2"
    assert bool((ds.status.cf == "done").all())


def test_ripple_and_bloch_datasets_round_trip(tmp_path):
    ripple = travelling_ripple(get_model("symmetric", 4.75), 4.5, n_modes=12)
    for name, ds in (("ripple", ripple.to_dataset()), ("bloch", bloch_stability(ripple, n_mu=6).to_dataset())):
        path = write_dataset(ds, tmp_path / f"{name}.nc")
        back = check_cf_file(path, "branch")
        xr.testing.assert_allclose(back, ds)
    assert back.growth.dims == ("mu",) and back.attrs["stable"] in (0, 1)
