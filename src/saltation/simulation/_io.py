"""xarray / NetCDF output of simulation results."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

import numpy as np

from .._fourier import to_grid

if TYPE_CHECKING:
    import xarray as xr

    from ._result import SimulationResult

__all__ = ["result_to_dataset", "write_netcdf", "open_simulation"]

#: NetCDF engine; h5netcdf needs no netCDF C library.
ENGINE: Literal["h5netcdf"] = "h5netcdf"
#: ``saltation_file_kind`` of a simulation's file.
FILE_KIND = "simulate"


def result_to_dataset(result: SimulationResult, n_points: int | None = None) -> xr.Dataset:
    """Profiles ``h(snapshot_time, x)``, diagnostics over ``time`` and all parameters, CF-style.

    Every variable has ``long_name`` and ``units`` (``"1"`` with a ``scale``
    attribute for the model's units, see :mod:`saltation._metadata`); the
    status is an integer with ``flag_values``/``flag_meanings``; the global
    attributes carry the provenance and every run parameter.
    """
    import xarray as xr

    from .._metadata import annotate
    from .._output import attribute_value, provenance_attributes

    n_modes = result.final_coefficients.size
    n = 2 * n_modes if n_points is None else int(n_points)
    x = np.arange(n) * (result.length / n)
    h = to_grid(result.snapshots, n) if result.snapshots.size else np.zeros((0, n))
    ds = xr.Dataset(
        {
            "h": (("snapshot_time", "x"), h),
            "a1": (("time",), result.a1),
            "phase": (("time",), result.phase),
            "phase_velocity": (
                ("time",),
                result.phase_velocity,
                {"long_name": "phase velocity v of the ripple over the window ending here (positive downwind)"},
            ),
            "mean_height": (("time",), result.mean_height),
            "final_real": (("mode",), result.final_coefficients.real),
            "final_imag": (("mode",), result.final_coefficients.imag),
            "status": result.status.variable("how the run ended"),
        },
        coords={
            "time": ("time", result.times),
            "snapshot_time": ("snapshot_time", result.snapshot_times),
            "x": ("x", x),
            "mode": ("mode", np.arange(n_modes)),
        },
    )
    annotate(ds)
    parameters = dict(result.parameters)
    parameters.update({f"diag_{key}": value for key, value in result.diagnostics.items()})
    attrs = provenance_attributes("saltation.simulation.simulate", parameters, kind=FILE_KIND)
    attrs.update(
        title=f"saltation: simulation of the {result.parameters.get('model')} model",
        status=result.status.name.lower(),
        message=result.message or result.status.message,
        length=result.length,
        evaluations=result.evaluations,
        min_landing_slope=attribute_value(result.min_landing_slope),
        wall_time=result.wall_time,
    )
    ds.attrs.update(attrs)
    return ds


def write_netcdf(result: SimulationResult, path: str | Path, n_points: int | None = None) -> Path:
    """Write the result's dataset to ``path`` (NetCDF-4 via h5netcdf), atomically.

    The folder must exist (see :func:`saltation._output.check_output_path`).
    """
    from .._output import write_dataset

    return write_dataset(result_to_dataset(result, n_points), Path(path))


def open_simulation(path: str | Path) -> xr.Dataset:
    """Read a dataset written by :func:`write_netcdf` (loaded into memory, file closed)."""
    import xarray as xr

    with xr.open_dataset(path, engine=ENGINE) as ds:
        return ds.load()
