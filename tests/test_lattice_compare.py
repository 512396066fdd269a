"""Lattice sweeps through the sweep engine, and the comparison with the continuum model."""

from __future__ import annotations

import numpy as np
import pytest

from saltation.lattice import comparison_figure, comparison_table
from saltation.lattice._compare import travelling_convergence
from saltation.sweeps import compare_with_continuum, lattice_sweep

SMALL = {"size": 512, "steps": 4000, "b": 2.0, "D": 0.8, "seed": 1}


def test_lattice_sweep_is_a_resumable_grid(tmp_path):
    options = {**SMALL, "L0": (10.5,), "q": (0.05, 0.12), "jump": ("split", "floor"), "amplitude": 1.0}
    ds = lattice_sweep(options, directory=tmp_path, workers=1)
    assert dict(ds.sizes) == {"L0": 1, "q": 2, "jump": 2}
    assert np.all(ds.status == 1)
    # q = 0.05 maps to J = 2.6 < J_c: flat; q = 0.12 maps to J = 6.3: ripples, upwind.
    assert ds.J.sel(q=0.05, jump="split").item() < 4.6 < ds.J.sel(q=0.12, jump="split").item()
    assert ds.rippled.sel(L0=10.5, q=0.05, jump="split").item() == 0
    assert ds.rippled.sel(L0=10.5, q=0.12, jump="split").item() == 1
    assert ds.direction.sel(L0=10.5, q=0.12, jump="split").item() == -1
    assert ds.wavelength.attrs["scale"] == "cells" and "long_name" in ds.drift_velocity.attrs
    again = lattice_sweep(options, directory=tmp_path, workers=1)
    np.testing.assert_array_equal(again.elapsed.values, ds.elapsed.values)  # resumed, not recomputed


@pytest.fixture(scope="module")
def comparison():
    grid = {"L0": (10.5,), "flux": (6.5,), "jump": ("split", "floor"), "amplitude": (0.1, 1.0), **SMALL}
    grid.pop("b"), grid.pop("D"), grid.pop("seed")
    return compare_with_continuum(grid, workers=1)


def test_comparison_with_the_continuum(comparison):
    ds = comparison
    split = ds.sel(L0=10.5, flux=6.5, jump="split", amplitude=1.0)
    assert split.rippled.item() == 1 and split.direction.item() == -1
    assert split.travelling_phase_velocity.item() < 0  # the continuum ripple drifts upwind too
    assert 4.6 < split.lattice_J_c.item() < 5.2 and abs(split.continuum_J_c.item() - 4.6033) < 1e-3
    # A small bed never moves a grain by a cell under the floor rule: flat.
    assert ds.rippled.sel(L0=10.5, flux=6.5, jump="floor", amplitude=0.1).item() == 0
    statement = ds.attrs["statement"]
    assert "split:" in statement and "floor:" in statement and "upwind" in statement
    rows = comparison_table(ds)
    assert len(rows) == 4 and {"v lattice", "v travelling", "direction"} <= set(rows[0])
    fig = comparison_figure(ds)
    assert len(fig.axes) == 2


@pytest.mark.slow
def test_lattice_ripple_converges_to_the_kbh_travelling_ripple_at_second_order():
    # Same J and k (fixed by the period): the lattice's drift and rms tend to KBH's travelling
    # ripple as L0 doubles (n + 1/2 flight lengths), at second order like the linear theory.
    ds = travelling_convergence(J=5.5, wavelength=1.43, L0=(10.5, 20.5, 40.5))
    dv = np.abs(ds.v_relative_difference.values)
    dr = np.abs(ds.rms_relative_difference.values)
    assert np.all(ds.v_lattice < 0) and np.all(ds.v_travelling < 0)  # both upwind
    assert np.all(np.abs(np.log2(dv[:-1] / dv[1:]) - 2.0) < 0.3), dv
    assert dv[-1] < 0.04 and dr[-1] < 0.02


def test_report_section(tmp_path, comparison):
    import xarray as xr

    from saltation.report import ReportDocument, ReportOutput
    from saltation.reproduce.sections.lattice import write_lattice_section

    data = {
        "comparison": comparison,
        "convergence": travelling_convergence(L0=(10.5,), ripples=20, time_units=10.0),
    }
    doc = ReportDocument()
    write_lattice_section(data, doc, ReportOutput(tmp_path))
    text = doc.markdown()
    assert "## Lattice model" in text and "drift upwind" in text and "| split | 10.5 |" in text
    assert (tmp_path / "figures" / "lattice_comparison.png").is_file()
    assert xr.open_dataset(tmp_path / "lattice_comparison.nc", engine="h5netcdf").attrs["Conventions"] == "CF-1.10"
