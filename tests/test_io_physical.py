"""``saltation.io.to_physical`` converts saltation's own datasets, once: never another program's, never twice."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from saltation import field, io
from saltation._output import KIND_ATTRIBUTE


def _bed(**attrs: object) -> xr.Dataset:
    """A bed profile named as saltation names it (h over x), with the given global attributes."""
    x = np.linspace(0.0, 1.4, 8, endpoint=False)
    return xr.Dataset({"h": ("x", np.cos(2 * np.pi * x / 1.4))}, coords={"x": x}, attrs=dict(attrs))


def test_a_dataset_of_saltation_is_converted_with_the_presets_flight_length():
    ds = _bed(**{KIND_ATTRIBUTE: "simulate"})
    phys = io.to_physical(ds, field.FINE_SAND)
    # x is in L0; the preset gives L0 in cm.
    np.testing.assert_allclose(phys.x.values, ds.x.values * field.FINE_SAND.L0 * 1e-2, rtol=1e-15)
    assert phys.x.attrs["units"] == "m" and phys.x.attrs["model_scale"] == "L0"
    assert phys.attrs[io.PHYSICAL_ATTRIBUTE] == field.FINE_SAND.name


def test_another_programs_dataset_is_refused_whatever_its_names(tmp_path):
    # Names alone (h, x) would give it the model's scales: the file kind is what says it is saltation's.
    foreign = _bed(title="a bed survey, in metres")
    with pytest.raises(ValueError, match=rf"ds has no global attribute '{KIND_ATTRIBUTE}'.*dataset of saltation"):
        io.to_physical(foreign)
    # The same from a file another program wrote.
    path = tmp_path / "survey.nc"
    foreign.to_netcdf(path, engine="h5netcdf")
    with pytest.raises(ValueError, match=KIND_ATTRIBUTE):
        io.to_physical(io.open_dataset(path))


def test_nothing_is_converted_twice_even_without_the_global_mark():
    phys = io.to_physical(_bed(**{KIND_ATTRIBUTE: "simulate"}))
    with pytest.raises(ValueError, match="already in physical units"):
        io.to_physical(phys)
    stripped = phys.copy()
    del stripped.attrs[io.PHYSICAL_ATTRIBUTE]  # merged or edited: the variables still say what they are
    with pytest.raises(ValueError, match=r"variable 'h' is already in physical units \(model_scale = 'L0/b'"):
        io.to_physical(stripped)


def test_a_scale_with_si_units_is_refused():
    ds = _bed(**{KIND_ATTRIBUTE: "simulate"})
    ds.x.attrs.update(scale="L0", units="m")
    with pytest.raises(ValueError, match=r"variable 'x' has scale 'L0' but units 'm'"):
        io.to_physical(ds)


def test_not_a_dataset_is_a_type_error():
    with pytest.raises(TypeError, match=r"ds must be an xarray\.Dataset"):
        io.to_physical({"h": [1.0]})  # type: ignore[arg-type]
