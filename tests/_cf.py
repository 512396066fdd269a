"""Shared check of saltation's NetCDF files against the CF conventions (with cf-xarray)."""

from __future__ import annotations

from pathlib import Path

import cf_xarray  # noqa: F401  (registers the .cf accessor)
import numpy as np
import xarray as xr
from cf_xarray.units import units as cf_units

#: Coordinates that are CF axes in saltation's files, by name.
AXES = {"x": "X", "y": "Y", "time": "T", "snapshot_time": "T"}
#: The only CF standard name that applies to a quantity of the model (a time in seconds).
STANDARD_NAMES = {"time"}
#: Pure numbers: dimensionless (the model's units say their scale), counts and flags.
DIMENSIONLESS = "1"


def _units_parse(name: str, units: str) -> None:
    assert isinstance(units, str) and units.strip(), f"{name}: empty units"
    cf_units.Unit(units)  # UDUNITS syntax, parsed by pint with cf-xarray's definitions


def check_cf_file(path: Path, kind: str, *, physical: bool = False, law: bool = True) -> xr.Dataset:
    """Open ``path`` and assert it is CF-style; return the loaded dataset.

    Every variable, coordinates included, has a ``long_name`` and UDUNITS
    ``units``; a quantity in the model's units has ``units = "1"`` and its
    ``scale`` in the long name (``physical``: none is left, every converted one
    has SI units and its ``model_scale``); flags are integers; the global
    attributes carry the provenance and the law with its parameters; ``x``,
    ``y``, ``time`` are CF axes that cf-xarray resolves. ``law=False``: a
    dataset of the API that knows no law (a Bloch spectrum by itself).
    """
    with xr.open_dataset(path, engine="h5netcdf") as ds:
        ds = ds.load()
    a = ds.attrs
    assert a["Conventions"] == "CF-1.10"
    assert a["saltation_file_kind"] == kind
    assert a["source"].startswith(f"saltation {a['saltation_version']}: ") and len(a["source"]) > 20, a["source"]
    assert "saltation" in a["history"] and a["history"][:4].isdigit()
    assert "Kurtze" in a["references"]
    if kind == "lattice":
        assert {"L0", "b", "q", "D", "jump", "update"} <= set(a), "the lattice rule and its parameters"
    elif law:
        assert ("model" in a and "law_parameters" in a) or "model" in ds.coords, "the law and its parameters"
    for name, var in ds.variables.items():
        attrs = var.attrs
        assert attrs.get("long_name"), f"{name} has no long_name"
        assert "units" in attrs, f"{name} has no units"
        _units_parse(str(name), attrs["units"])
        if "standard_name" in attrs:
            assert attrs["standard_name"] in STANDARD_NAMES, f"{name}: standard_name {attrs['standard_name']!r}"
            assert attrs["units"] == "s", f"{name}: a time in {attrs['units']!r}"
        scale = attrs.get("scale")
        if scale is not None and scale not in ("count", "fraction"):
            assert attrs["units"] == DIMENSIONLESS, f"{name}: units {attrs['units']!r} with scale {scale!r}"
            assert scale in attrs["long_name"], f"{name}: long_name {attrs['long_name']!r} omits scale {scale!r}"
        if physical:
            assert "scale" not in attrs or any(w in str(scale) for w in ("cell", "step", "count", "fraction")), (
                f"{name} still in the model's units ({scale!r})"
            )
            if "model_scale" in attrs:
                assert attrs["units"] != DIMENSIONLESS, f"{name}: converted from {attrs['model_scale']!r} to '1'"
        if "flag_meanings" in attrs:
            assert var.dtype.kind == "i", f"flag {name} is {var.dtype}"
            values = np.atleast_1d(attrs["flag_values"])
            assert len(values) == len(attrs["flag_meanings"].split())
            assert set(np.unique(var.values)) <= set(values.tolist())
    if physical:
        assert a["physical_units"] and a["physical_L0"] > 0 and a["physical_D"] > 0
    _check_axes(ds)
    return ds


def _check_axes(ds: xr.Dataset) -> None:
    """The space and time dimensions are CF axes, found by cf-xarray for the file and for each variable."""
    present = {name: axis for name, axis in AXES.items() if name in ds.dims}
    for name, axis in present.items():
        assert ds[name].attrs.get("axis") == axis, f"{name}: axis {ds[name].attrs.get('axis')!r}"
    found = ds.cf.axes
    for axis in sorted(set(present.values())):
        names = sorted(n for n, a in present.items() if a == axis)
        assert sorted(found.get(axis, [])) == names, (axis, found)
        if len(names) == 1:
            assert ds.cf[axis].name == names[0]
        else:
            # Two time axes (the series and the stored profiles): each variable resolves its own.
            assert set(names) <= set(ds.cf[[axis]].coords)
            for var in ds.data_vars.values():
                mine = [d for d in var.dims if d in names]
                if mine:
                    assert var.cf[axis].name == mine[0]
