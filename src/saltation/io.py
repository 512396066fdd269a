"""NetCDF files of saltation: write, open, and convert to physical units.

Every result of saltation has ``to_dataset()`` (an :class:`xarray.Dataset` that
follows the CF conventions) and ``to_netcdf(path)``; this module is what they
use, for datasets built or changed by hand too:

* :func:`write_dataset` writes a dataset as NetCDF-4 (engine h5netcdf, no
  netCDF C library needed), atomically: a failed or interrupted write leaves
  the old file as it was. Every variable gets its CF description on the way
  (``long_name``, UDUNITS ``units``, ``axis`` of the coordinates; see
  :func:`annotate`).
* :func:`to_netcdf` does the same for a dataset or any result, optionally in
  physical units.
* :func:`open_dataset` reads a file back into memory (the file is closed).
* :func:`to_physical` converts the model's dimensionless quantities to SI
  units with a sand preset of :mod:`saltation.field`: lengths to m, times to
  s, speeds to m s-1 (``saltation simulate --physical fine_sand`` on the
  command line).

The model measures horizontal lengths in the flight length L0, heights in
L0/b, times in L0²/D and velocities in D/L0 [KBH Sec. II]. A quantity in these
units has ``units = "1"``, its unit in the long name (``"bed height h /
(L0/b)"``) and in the attribute ``scale`` (``"L0/b"``); :func:`to_physical`
reads ``scale``.

Examples
--------
>>> import saltation as st
>>> from saltation import io
>>> from saltation.simulation import Resolution, simulate
>>> run = simulate(st.get_model("no", 4.8), 4.5, t_end=1.0, resolution=Resolution(n_modes=8))  # doctest: +SKIP
>>> ds = io.to_physical(run.to_dataset(), "fine_sand")  # doctest: +SKIP
>>> ds.h.attrs["units"], ds.x.attrs["units"], ds.time.attrs["units"]  # doctest: +SKIP
('m', 'm', 's')
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

from . import _output
from ._metadata import annotate, physical_scale, scaled_name
from ._output import KIND_ATTRIBUTE, NETCDF_ENGINE, check_output_path

if TYPE_CHECKING:
    import xarray as xr

    from ._sand import SandPreset

__all__ = [
    "annotate",
    "open_dataset",
    "to_netcdf",
    "to_physical",
    "write_dataset",
]

#: Global attribute of a converted dataset: the name of the sand preset its units come from.
PHYSICAL_ATTRIBUTE = "physical_units"
#: cm -> m, and cm^2/min -> m^2/s (the presets of saltation.field are in cm and minutes).
_M_PER_CM = 1e-2
_M2_S_PER_CM2_MIN = 1e-4 / 60.0


def write_dataset(ds: xr.Dataset, path: str | os.PathLike[str], *, overwrite: bool = False) -> Path:
    """Write ``ds`` as NetCDF-4 to ``path``, CF-described and atomically; return the path.

    Parameters
    ----------
    ds : xarray.Dataset
        The dataset; it is not changed (the file's copy is annotated, see :func:`annotate`).
    path : str or path-like
        A ``.nc`` file in an existing, writable folder.
    overwrite : bool
        Replace an existing file that another program (or another saltation
        command, by its ``saltation_file_kind``) wrote.

    Raises
    ------
    ValueError
        For a bad path, before anything is written.
    OSError
        If the write fails; the old file, if any, is left as it was.
    """
    kind = ds.attrs.get(KIND_ATTRIBUTE)
    target = check_output_path(path, option="path", overwrite=overwrite, kind=str(kind) if kind else None)
    return _output.write_dataset(annotate(ds.copy()), target)


def to_netcdf(
    obj: Any,
    path: str | os.PathLike[str],
    *,
    physical: str | SandPreset | None = None,
    overwrite: bool = False,
) -> Path:
    """Write a dataset, or a result's ``to_dataset()``, to ``path`` (see :func:`write_dataset`).

    Parameters
    ----------
    obj : xarray.Dataset or result
        A dataset, or any saltation result (it has ``to_dataset()``).
    path : str or path-like
        A ``.nc`` file.
    physical : str or SandPreset, optional
        Convert to SI units first with this sand preset (:func:`to_physical`).
    overwrite : bool
        Replace a file that another program or command wrote.
    """
    import xarray as xr

    if isinstance(obj, xr.Dataset):
        ds = obj
    elif callable(getattr(obj, "to_dataset", None)):
        ds = obj.to_dataset()
    else:
        raise TypeError(f"obj must be an xarray.Dataset or a result with to_dataset(), got {type(obj).__name__}")
    if physical is not None:
        ds = to_physical(ds, physical)
    return write_dataset(ds, path, overwrite=overwrite)


def open_dataset(path: str | os.PathLike[str]) -> xr.Dataset:
    """Read a NetCDF file (of saltation or not) into memory and close it.

    Raises
    ------
    FileNotFoundError
        If there is no such file.
    """
    import xarray as xr

    p = Path(path)
    if not p.is_file():
        raise FileNotFoundError(f"path {str(p)!r} is not a file")
    with xr.open_dataset(p, engine=NETCDF_ENGINE) as ds:
        return ds.load()


def _preset(sand: str | SandPreset) -> SandPreset:
    from ._sand import SandPreset, get_sand_preset

    if isinstance(sand, str):
        return get_sand_preset(sand)
    if not isinstance(sand, SandPreset):
        raise TypeError(f"sand must be a SandPreset or a preset name, got {type(sand).__name__}")
    return sand


def _check_model_units(ds: xr.Dataset) -> None:
    """Refuse a dataset that saltation did not write, or one whose quantities are no longer in the model's units.

    The conversion trusts the ``scale`` attributes, and :func:`annotate` gives
    them to variables by name alone (``h``, ``x``, ``time``): on another
    program's dataset that would rescale numbers that were never in L0, b and
    D. So the dataset must carry the file kind that every saltation result and
    file has, and nothing in it may be converted already (no double conversion).
    """
    kind = ds.attrs.get(KIND_ATTRIBUTE)
    if not isinstance(kind, str) or not kind:
        raise ValueError(
            f"ds has no global attribute {KIND_ATTRIBUTE!r}: to_physical expects a dataset of saltation "
            "(a result's to_dataset() or a file it wrote), in the model's units"
        )
    if PHYSICAL_ATTRIBUTE in ds.attrs:
        raise ValueError(
            f"ds is already in physical units ({PHYSICAL_ATTRIBUTE} = {ds.attrs[PHYSICAL_ATTRIBUTE]!r}); "
            "to_physical expects a dataset in the model's units"
        )
    for name in ds.variables:
        attrs = ds.variables[name].attrs
        if "model_scale" in attrs:
            raise ValueError(
                f"ds variable {str(name)!r} is already in physical units (model_scale = {attrs['model_scale']!r}, "
                f"units = {attrs.get('units')!r}); to_physical expects a dataset in the model's units"
            )
        units = attrs.get("units")
        if isinstance(attrs.get("scale"), str) and units is not None and str(units) != "1":
            raise ValueError(
                f"ds variable {str(name)!r} has scale {attrs['scale']!r} but units {str(units)!r}: "
                "to_physical expects quantities in the model's units (units = '1')"
            )


def to_physical(ds: xr.Dataset, sand: str | SandPreset = "fine_sand") -> xr.Dataset:
    """``ds`` with every quantity in the model's units converted to SI units.

    Each variable and coordinate with a ``scale`` of the model (a product of
    powers of L0, b and D, such as ``"L0/b"`` or ``"L0^2/D"``) is multiplied by
    that unit's value for ``sand`` (:class:`saltation.field.SandPreset`: L0 and
    L0/b in m, L0²/D in s, D/L0 in m s-1) and gets the SI ``units``; its long
    name loses the model unit and its ``scale`` becomes ``model_scale``. A time
    coordinate (axis T) gets the CF standard name ``time``. Everything else
    (radians, the flux J, counts, flags) is kept, and so are the global
    attributes (the run parameters, in the model's units). The global
    attributes record the preset (``physical_units``) and its L0 [m], b and D
    [m2 s-1].

    Parameters
    ----------
    ds : xarray.Dataset
        A dataset of saltation in the model's units (``to_dataset()`` or an opened file).
    sand : str or SandPreset
        A preset of :data:`saltation.field.SAND_PRESETS` by name (``"fine_sand"``) or a preset.

    Returns
    -------
    xarray.Dataset
        A new dataset; ``ds`` is not changed.

    Raises
    ------
    ValueError
        If ``ds`` is not a dataset of saltation (no ``saltation_file_kind``
        global attribute: another program's numbers are not in L0, b and D
        whatever their names), is already in physical units (wholly, or a
        variable with ``model_scale`` or SI ``units``: nothing is converted
        twice), or holds no quantity in the model's units (a lattice run
        measures in cells and steps, not L0, b, D).
    TypeError
        If ``ds`` is not an :class:`xarray.Dataset`, or ``sand`` not a preset.
    """
    import xarray as xr

    if not isinstance(ds, xr.Dataset):
        raise TypeError(f"ds must be an xarray.Dataset of saltation, got {type(ds).__name__}")
    sand = _preset(sand)
    _check_model_units(ds)
    L0, b, D = sand.L0 * _M_PER_CM, sand.b, sand.D * _M2_S_PER_CM2_MIN
    out = annotate(ds.copy())
    converted: list[str] = []
    for name in list(out.variables):
        var = out.variables[name]
        scale = var.attrs.get("scale")
        if not isinstance(scale, str) or var.dtype.kind not in "fc":
            continue
        try:
            factor, units = physical_scale(scale, L0, b, D)
        except ValueError:  # not the model's unit (lattice cells): kept as it is
            continue
        attrs = dict(var.attrs)
        del attrs["scale"]
        long_name = str(attrs.get("long_name", name))
        attrs["long_name"] = long_name.replace(scaled_name("", scale), "")
        attrs.update(units=units, model_scale=scale)
        if attrs.get("axis") == "T" and units == "s":
            attrs["standard_name"] = "time"
        new = (var.dims, var.values * factor, attrs)
        if name in out.coords:
            out = out.assign_coords({name: new})
        else:
            out[name] = new
        converted.append(str(name))
    if not converted:
        raise ValueError(
            "ds holds no quantity in the model's units (a scale of L0, b and D); "
            "a lattice run is measured in cells and steps and has no physical conversion"
        )
    out.attrs.update(
        {
            PHYSICAL_ATTRIBUTE: sand.name,
            "physical_L0": L0,
            "physical_b": b,
            "physical_D": D,
            "physical_comment": (
                "quantities in the model's units (model_scale) converted to SI with L0 [m], b and D [m2 s-1] "
                "of the sand preset (saltation.field)"
            ),
        }
    )
    if "history" in out.attrs:
        out.attrs["history"] = f"{out.attrs['history']}; converted to SI units ({sand.name})"
    return out
