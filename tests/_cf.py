"""Shared check of saltation's NetCDF files against the CF conventions (with cf-xarray)."""

from __future__ import annotations

from pathlib import Path

import cf_xarray  # noqa: F401  (registers the .cf accessor)
import numpy as np
import xarray as xr
from cf_xarray.units import units as cf_units

#: The UDUNITS units saltation uses: dimensionless (with a ``scale``), radians, seconds.
UNITS = {"1", "radian", "s"}


def check_cf_file(path: Path, kind: str) -> xr.Dataset:
    """Open ``path`` and assert it is CF-style; return the loaded dataset."""
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    a = ds.attrs
    assert a["Conventions"] == "CF-1.10"
    assert a["saltation_file_kind"] == kind
    assert a["source"].startswith("saltation ") and a["saltation_version"]
    assert "saltation" in a["history"] and a["history"][:4].isdigit()
    assert "Kurtze" in a["references"]
    for name, var in ds.variables.items():
        assert "long_name" in var.attrs, f"{name} has no long_name"
        if var.dtype.kind in "OUS":
            continue  # text: no units
        units = var.attrs.get("units")
        assert units in UNITS, f"{name}: units {units!r}"
        cf_units.Unit(units)  # parses as a unit
        if "flag_meanings" in var.attrs:
            assert var.dtype.kind == "i", f"flag {name} is {var.dtype}"
            values = np.atleast_1d(var.attrs["flag_values"])
            assert len(values) == len(var.attrs["flag_meanings"].split())
            assert set(np.unique(var.values)) <= set(values.tolist())
    return ds
