"""xarray / NetCDF output of simulation results."""

from __future__ import annotations

import json
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from .._fourier import to_grid

if TYPE_CHECKING:
    import xarray as xr

    from ._result import SimulationResult

__all__ = ["result_to_dataset", "write_netcdf", "open_simulation"]

#: NetCDF engine; h5netcdf needs no netCDF C library.
ENGINE: Literal["h5netcdf"] = "h5netcdf"


def _attribute(value: Any) -> Any:
    # NetCDF attributes hold numbers and strings only.
    if value is None:
        return "none"
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, int | float | str | np.integer | np.floating):
        return value
    return json.dumps(value, default=str)


def result_to_dataset(result: SimulationResult, n_points: int | None = None) -> xr.Dataset:
    """Profiles ``h(time, x)``, diagnostics over time and all parameters as attributes."""
    import xarray as xr

    n_modes = result.final_coefficients.size
    n = 2 * n_modes if n_points is None else int(n_points)
    x = np.arange(n) * (result.length / n)
    h = to_grid(result.snapshots, n) if result.snapshots.size else np.zeros((0, n))
    ds = xr.Dataset(
        {
            "h": (("snapshot_time", "x"), h, {"long_name": "height", "units": "L0/b"}),
            "a1": (("time",), result.a1, {"long_name": "fundamental amplitude", "units": "L0/b"}),
            "phase": (("time",), result.phase, {"long_name": "unwrapped phase phi of the fundamental"}),
            "phase_velocity": (
                ("time",),
                result.phase_velocity,
                {"long_name": "phase drift velocity over the window ending here", "units": "D/L0"},
            ),
            "mean_height": (("time",), result.mean_height, {"units": "L0/b"}),
            "final_real": (("mode",), result.final_coefficients.real),
            "final_imag": (("mode",), result.final_coefficients.imag),
        },
        coords={
            "time": ("time", result.times, {"units": "L0^2/D"}),
            "snapshot_time": ("snapshot_time", result.snapshot_times, {"units": "L0^2/D"}),
            "x": ("x", x, {"units": "L0"}),
            "mode": ("mode", np.arange(n_modes)),
        },
    )
    attrs = {key: _attribute(value) for key, value in result.parameters.items()}
    attrs.update({f"diag_{key}": _attribute(value) for key, value in result.diagnostics.items()})
    attrs.update(
        status=result.status.name.lower(),
        message=result.message,
        length=result.length,
        evaluations=result.evaluations,
        min_landing_slope=result.min_landing_slope,
        wall_time=result.wall_time,
    )
    ds.attrs.update(attrs)
    return ds


def write_netcdf(result: SimulationResult, path: str | Path, n_points: int | None = None) -> Path:
    """Write the result's dataset to ``path`` (NetCDF-4 via h5netcdf)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    result_to_dataset(result, n_points).to_netcdf(path, engine=ENGINE)
    return path


def open_simulation(path: str | Path) -> xr.Dataset:
    """Read a dataset written by :func:`write_netcdf` (loaded into memory, file closed)."""
    import xarray as xr

    with xr.open_dataset(path, engine=ENGINE) as ds:
        return ds.load()
