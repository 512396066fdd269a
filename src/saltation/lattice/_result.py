"""The result of a lattice run: time series of the measurements, snapshots, final bed."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, default_message, plain, status_fields
from .._status import Outcome
from ._model import LatticeParameters

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["LatticeResult", "DIRECTIONS"]

#: Words for the sign of the drift velocity (positive downwind).
DIRECTIONS = ("upwind", "downwind", "undetermined")


@dataclass(frozen=True)
class LatticeResult(NetCDFResult):
    """A lattice run.

    Attributes
    ----------
    status : Outcome
        How it ended; ``message`` says it in words.
    message : str
    parameters : LatticeParameters
    shape : tuple of int
        Bed shape, ``(nx,)`` or ``(ny, nx)``.
    steps : int
        Steps taken (fewer than requested if interrupted).
    times : array
        Sample times (steps).
    wavelength, wavelength_peak : arrays
        First-moment and peak wavelength of the structure factor (cells).
    drift_velocity : array
        Pattern displacement by cross-correlation over ``drift_lag`` steps
        ending at each sample, divided by the lag (cells/step, positive downwind).
    rms, mass, crest_count : arrays
        R.m.s. height, total height (sum over sites), number of crests.
    orientation, orientation_order, y_junctions, crest_ends : arrays
        2D only (NaN in 1D): crest orientation (radians from transverse),
        its order parameter, Y-junctions and crest ends of the crest skeleton.
    k, structure_factor : arrays
        Wave numbers (radians per cell) and ``S(k)`` at every sample, shape (time, k).
    snapshot_times, snapshots : arrays
        Beds at a subset of the sample times, shape ``(n, *shape)``.
    initial, final : arrays
        The bed at the start and at the end.
    drift_lag : int
        Steps between the two beds of each drift measurement.
    creep_only_rms : float
        The rms height that creep alone would have left of the initial bed
        (the run is ``RIPPLED`` when its final rms exceeds twice this).
    wall_time : float
        Seconds.
    """

    status: Outcome
    message: str
    parameters: LatticeParameters
    shape: tuple[int, ...]
    steps: int
    seed: int | None
    amplitude: float
    times: np.ndarray
    wavelength: np.ndarray
    wavelength_peak: np.ndarray
    drift_velocity: np.ndarray
    rms: np.ndarray
    mass: np.ndarray
    crest_count: np.ndarray
    orientation: np.ndarray
    orientation_order: np.ndarray
    y_junctions: np.ndarray
    crest_ends: np.ndarray
    k: np.ndarray
    structure_factor: np.ndarray
    snapshot_times: np.ndarray
    snapshots: np.ndarray
    initial: np.ndarray
    final: np.ndarray
    drift_lag: int
    steps_requested: int
    creep_only_rms: float = math.nan
    wall_time: float = field(default=math.nan, compare=False)

    def __post_init__(self) -> None:
        default_message(self)

    # ------------------------------------------------------------- summaries
    @property
    def ndim(self) -> int:
        return len(self.shape)

    def _window(self) -> np.ndarray:
        # The measurement window: the second half of the samples (the pattern has formed).
        n = self.times.size
        return np.arange(n // 2, n)

    @property
    def mean_drift_velocity(self) -> tuple[float, float]:
        """Drift velocity over the second half of the run and its standard error (cells/step).

        The standard error is that of the mean of the per-sample velocities,
        :math:`s/\\sqrt{n}` (samples are treated as independent).
        """
        v = self.drift_velocity[self._window()]
        v = v[np.isfinite(v)]
        if v.size == 0:
            return math.nan, math.nan
        err = float(np.std(v, ddof=1) / np.sqrt(v.size)) if v.size > 1 else math.nan
        return float(np.mean(v)), err

    @property
    def direction(self) -> str:
        """``"upwind"`` or ``"downwind"`` when the mean drift is more than twice its error
        away from zero and ripples stand, else ``"undetermined"``."""
        v, err = self.mean_drift_velocity
        if self.status == Outcome.FLAT or not math.isfinite(v) or not (abs(v) > 2.0 * err):
            return "undetermined"
        return "downwind" if v > 0 else "upwind"

    @property
    def mass_drift(self) -> float:
        """Change of the mean height over the run (final minus initial total, per site)."""
        return float((self.mass[-1] - self.mass[0]) / math.prod(self.shape)) if self.mass.size else math.nan

    def to_dict(self) -> dict[str, Any]:
        """The run's summary; the keys of ``saltation lattice --json``."""
        v, err = self.mean_drift_velocity
        from ._linear import continuum_map

        out: dict[str, Any] = {
            # A flattened bed has no ripples: the wavelength of its remnant noise would mislead.
            "wavelength": (
                float(self.wavelength[-1]) if self.wavelength.size and self.status != Outcome.FLAT else math.nan
            ),
            "drift_velocity": v,
            "drift_velocity_error": err,
            "rms": float(self.rms[-1]) if self.rms.size else math.nan,
            "steps": int(self.steps),
            "mass_drift": self.mass_drift,
            "creep_only_rms": self.creep_only_rms,
            "direction": self.direction,
            **status_fields(self.status, self.message),
            "shape": list(self.shape),
            **self.parameters.to_dict(),
            "seed": self.seed,
            "wall_time": self.wall_time,
        }
        if self.parameters.b > 0 and self.parameters.D > 0:
            cmap = continuum_map(self.parameters, ndim=self.ndim)
            out["J"] = cmap.J
            out["drift_velocity_continuum"] = v / cmap.velocity_unit
            out["wavelength_continuum"] = out["wavelength"] / cmap.length_unit
        if self.ndim == 2 and self.times.size:
            out.update(
                crest_count=float(self.crest_count[-1]),
                orientation=float(self.orientation[-1]),
                y_junctions=float(self.y_junctions[-1]),
                crest_ends=float(self.crest_ends[-1]),
            )
        from ._measure import coarsening_time

        t_c, stopped = coarsening_time(self.times, self.wavelength)
        out.update(coarsening_time=t_c, coarsening_stopped=stopped)
        return plain(out)

    def to_dataset(self) -> xr.Dataset:
        """The run as a CF-style :class:`xarray.Dataset` (see ``result_to_dataset``)."""
        from ._io import result_to_dataset

        return result_to_dataset(self)

    def to_netcdf(
        self,
        path: str | os.PathLike[str],
        *,
        command: str | None = None,
        physical: Any = None,
        overwrite: bool = False,
    ) -> Path:
        """Write :meth:`to_dataset` to ``path`` atomically (CF NetCDF-4, :func:`saltation.io.to_netcdf`).

        ``command`` is recorded as the file's source. A lattice run is measured
        in cells and steps, not in the model's units, so ``physical`` is refused
        (ValueError); ``overwrite`` replaces a file that another program wrote.
        """
        from ..io import to_netcdf
        from ._io import result_to_dataset

        ds = result_to_dataset(self, command=command or "saltation.lattice.run_lattice")
        return to_netcdf(ds, path, physical=physical, overwrite=overwrite)
