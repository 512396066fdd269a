"""CF-style NetCDF output of a lattice run."""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from .._metadata import annotate
from .._output import attribute_value, provenance_attributes, write_dataset

if TYPE_CHECKING:
    import xarray as xr

    from ._result import LatticeResult

__all__ = ["FILE_KIND", "result_to_dataset", "write_result"]

#: The file kind (saltation_file_kind) of lattice runs, checked before a file is replaced.
FILE_KIND = "lattice"
_CELLS = {"units": "1", "scale": "lattice cells"}
_STEPS = {"units": "1", "scale": "lattice steps"}
_HEIGHT = {"units": "1", "scale": "lattice height unit (the unit of q; flight length L0 + b h in cells)"}


def result_to_dataset(result: LatticeResult, *, command: str = "saltation.lattice.run_lattice") -> xr.Dataset:
    """The run as an :class:`xarray.Dataset`: time series on ``time``, ``S(time, k)``, beds, CF attributes."""
    import xarray as xr

    r = result
    space = ("x",) if r.ndim == 1 else ("y", "x")
    coords: dict = {
        "time": ("time", r.times, {"long_name": "time of the sample", **_STEPS}),
        "k": ("k", r.k, {"long_name": "wave number along the wind", "units": "1", "scale": "radians per cell"}),
        "snapshot_time": ("snapshot_time", r.snapshot_times, {"long_name": "time of the stored bed", **_STEPS}),
        "x": (
            "x",
            np.arange(r.shape[-1], dtype=float),
            {"long_name": "position along the wind (+x downwind)", **_CELLS},
        ),
    }
    if r.ndim == 2:
        coords["y"] = ("y", np.arange(r.shape[0], dtype=float), {"long_name": "position across the wind", **_CELLS})
    data = {
        "wavelength": (
            ("time",),
            r.wavelength,
            {"long_name": "dominant wavelength (first moment of S(k) over k_peak/2 <= k <= 3 k_peak/2)", **_CELLS},
        ),
        "wavelength_peak": (("time",), r.wavelength_peak, {"long_name": "wavelength of the peak of S(k)", **_CELLS}),
        "drift_velocity": (
            ("time",),
            r.drift_velocity,
            {
                "long_name": f"pattern drift velocity by cross-correlation over the last {r.drift_lag} steps",
                "units": "1",
                "scale": "cells per step",
                "positive": "downwind (+x); negative values drift upwind",
            },
        ),
        "rms": (("time",), r.rms, {"long_name": "root-mean-square height about the mean", **_HEIGHT}),
        "mass": (("time",), r.mass, {"long_name": "total height (sum over sites)", **_HEIGHT}),
        "crest_count": (("time",), r.crest_count, {"long_name": "number of crests", "units": "1", "scale": "count"}),
        "structure_factor": (
            ("time", "k"),
            r.structure_factor,
            {"long_name": "structure factor along the wind, row mean of |FFT_x h|^2 / nx^2", **_HEIGHT},
        ),
        "h_initial": (space, r.initial, {"long_name": "initial bed height", **_HEIGHT}),
        "h_final": (space, r.final, {"long_name": "final bed height", **_HEIGHT}),
        "h": (("snapshot_time", *space), r.snapshots, {"long_name": "bed height (float32 snapshots)", **_HEIGHT}),
    }
    if r.ndim == 2:
        data.update(
            orientation=(
                ("time",),
                r.orientation,
                {"long_name": "mean crest orientation: angle of the wave vector from the wind", "units": "radian"},
            ),
            orientation_order=(
                ("time",),
                r.orientation_order,
                {
                    "long_name": "crest orientation order parameter (1 straight parallel crests)",
                    "units": "1",
                    "scale": "fraction",
                },
            ),
            y_junctions=(
                ("time",),
                r.y_junctions,
                {"long_name": "Y-junctions of the crest skeleton", "units": "1", "scale": "count"},
            ),
            crest_ends=(
                ("time",),
                r.crest_ends,
                {"long_name": "crest ends of the crest skeleton", "units": "1", "scale": "count"},
            ),
            defects=(
                ("time",),
                r.y_junctions + r.crest_ends,
                {"long_name": "pattern defects: Y-junctions plus crest ends", "units": "1", "scale": "count"},
            ),
        )
    data["status"] = r.status.variable("how the lattice run ended")  # type: ignore[assignment]
    ds = xr.Dataset(data, coords=coords)
    summary = r.to_dict()
    params = {
        **r.parameters.to_dict(),
        "size": list(reversed(r.shape)),
        "steps_requested": r.steps_requested,
        "seed": r.seed,
        "amplitude": r.amplitude,
        "drift_lag": r.drift_lag,
    }
    attrs = provenance_attributes(command, params, kind=FILE_KIND)
    for key, value in summary.items():
        if key not in params:
            attrs[f"result_{key}"] = attribute_value(None if isinstance(value, float) and math.isnan(value) else value)
    attrs["wind_direction"] = "+x (last axis); velocities positive downwind"
    attrs.update(status=r.status.name.lower(), message=r.message or r.status.message)
    ds.attrs.update(attrs)
    return annotate(ds)


def write_result(result: LatticeResult, path: str | Path, *, command: str | None = None) -> Path:
    """Write :func:`result_to_dataset` to ``path`` atomically (NetCDF-4, h5netcdf)."""
    ds = result_to_dataset(result, command=command or "saltation.lattice.run_lattice")
    return write_dataset(ds, path)
