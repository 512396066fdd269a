"""The result of :func:`saltation.planform.simulate_planform`: data + status + message."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._results import NetCDFResult, default_message, plain, status_fields
from .._status import Outcome
from ._layout import grid_from_coefficients, y_wavenumbers

__all__ = ["PlanformResult", "SERIES", "FILE_KIND"]

#: The ``saltation_file_kind`` of the NetCDF files of 2D runs.
FILE_KIND = "planform"

#: Time series of the measurements: name -> (long_name, units, scale note).
SERIES: dict[str, tuple[str, str]] = {
    "amplitude": ("root-mean-square height deviation times sqrt 2 (amplitude of an equivalent sinusoid)", "L0/b"),
    "mean_height": ("mean height (conserved)", "L0/b"),
    "wavelength": ("dominant wavelength, from the peak of the structure factor", "L0"),
    "mean_wavelength": ("structure-factor mean wavelength 2 pi / <|k|>", "L0"),
    "orientation": ("angle of the dominant crest normal from the wind (0: crests across the wind)", "degree"),
    "phase_velocity": ("drift velocity of the pattern along the wind (least squares over modes)", "D/L0"),
    "crest_ends": ("crest ends in the crest skeleton", "1"),
    "junctions": ("Y-junctions (crest branch points) in the crest skeleton", "1"),
    "defects": ("crest ends plus Y-junctions", "1"),
    "straightness": ("coherence of the gradient structure tensor over one wavelength (1: straight crests)", "1"),
}


#: The measures of a ripple pattern, undefined on a flat bed (:attr:`PlanformResult.flat`).
_RIPPLE_MEASURES = (
    "wavelength",
    "mean_wavelength",
    "orientation",
    "phase_velocity",
    "straightness",
    "r2",
    "theta2",
    "r3",
    "theta3",
)


@dataclass(frozen=True)
class PlanformResult(NetCDFResult):
    """A simulated 2D ripple field: measurement time series, snapshots, final state.

    Attributes
    ----------
    status : Outcome
    message : str
    parameters : dict
        Every parameter of the run.
    length_x, length_y : float
        Domain (L0).
    times : array
        Sample times (L0^2/D).
    series : dict of arrays
        Measurements at ``times``, keys :data:`SERIES`.
    snapshot_times, snapshots : arrays
        Beds as coefficients, shape (n_snapshots, N_y, M).
    final_coefficients : complex array (N_y, M)
    t_end : float
    steps, evaluations, rejections : int
    coarsening_rate : float
        :math:`d\\ln\\bar\\lambda/dt` over the last third of the run (D/L0^2).
    coarsening : bool
        Whether the mean wavelength still grows: rate times the last third's duration above ``coarsening_tol``.
    wall_time : float
        Seconds.
    """

    status: Outcome
    message: str
    parameters: dict[str, Any]
    length_x: float
    length_y: float
    times: np.ndarray
    series: dict[str, np.ndarray]
    snapshot_times: np.ndarray
    snapshots: np.ndarray
    final_coefficients: np.ndarray
    t_end: float
    steps: int
    evaluations: int
    rejections: int
    coarsening_rate: float
    coarsening: bool
    wall_time: float = field(default=math.nan, compare=False)

    def __post_init__(self) -> None:
        default_message(self)

    @property
    def shape(self) -> tuple[int, int]:
        """``(N_y, M)``: rows and x coefficients."""
        return tuple(self.final_coefficients.shape)  # type: ignore[return-value]

    @property
    def flat(self) -> bool:
        """Whether the run ended on a flat bed: decayed (status ``FLAT``), or below onset.

        Below onset every mode of the domain decays (growth rate < 0), so no ripple
        forms; a bed that has not yet decayed to ``flat_tol`` is still going flat.
        A flat bed has no wavelength, orientation, phase velocity or shape:
        :meth:`to_dict` gives them as NaN (``null`` in JSON).
        """
        return self.status is Outcome.FLAT or bool(self.parameters.get("below_onset", False))

    def final(self, name: str) -> float:
        """Last value of a measurement series."""
        values = self.series[name]
        return float(values[-1]) if values.size else math.nan

    @property
    def diagnostics(self) -> dict[str, Any]:
        """The 1D keys (a1, r2, theta2, r3, theta3, mean_height) of the y-averaged profile.

        The y-average is the ``q = 0`` row; its ripples are counted at the dominant
        x wave number of that row.
        """
        from ..diagnostics import ripple_shape

        row = np.asarray(self.final_coefficients[0])
        d: dict[str, Any] = {key: math.nan for key in ("a1", "r2", "theta2", "r3", "theta3")}
        d["mean_height"] = float(row[0].real)
        if row.size > 1 and np.any(row[1:] != 0):
            n = int(np.argmax(np.abs(row[1:]))) + 1
            d.update(ripple_shape(row, wavelengths=n).to_dict())
        return d

    def to_dict(self) -> dict[str, Any]:
        """Final measurements, the 1D keys (:attr:`diagnostics`), status and run facts (``--json``)."""
        p = self.parameters
        d: dict[str, Any] = {"model": p.get("model"), "law_parameters": dict(p.get("law_parameters", {}))}
        d["J"] = p.get("J")
        d.update(self.diagnostics)
        d.update({name: self.final(name) for name in SERIES})
        if self.flat:
            # No ripple: the structure factor's peak and the drift of round-off are no pattern.
            d.update({name: math.nan for name in _RIPPLE_MEASURES})
        d["flat"] = self.flat
        for name in ("crest_ends", "junctions", "defects"):
            if math.isfinite(d[name]):
                d[name] = int(d[name])
        d.update(status_fields(self.status, self.message))
        d.update(
            t_end=float(self.t_end),
            steps=int(self.steps),
            evaluations=int(self.evaluations),
            rejections=int(self.rejections),
            coarsening_rate=self.coarsening_rate,
            coarsening=bool(self.coarsening),
            size=[self.length_x, self.length_y],
            modes=[self.shape[1], self.shape[0]],
            wall_time=self.wall_time,
        )
        return plain(d)

    def grid(self, coefficients: np.ndarray | None = None, n_x: int | None = None):
        """``(x, y, h[y, x])`` of the final bed (or of ``coefficients``)."""
        c = self.final_coefficients if coefficients is None else coefficients
        h = grid_from_coefficients(c, n_x)
        x = np.arange(h.shape[1]) * (self.length_x / h.shape[1])
        y = np.arange(h.shape[0]) * (self.length_y / h.shape[0])
        return x, y, h

    def to_dataset(self, command: str = "saltation.planform.simulate_planform"):
        """CF-1.10 :class:`xarray.Dataset`: ``h(snapshot_time, y, x)``, the series over ``time``, parameters."""
        import xarray as xr

        from .._metadata import annotate
        from .._output import attribute_value, provenance_attributes

        x, y, _ = self.grid()
        h = (
            np.stack([self.grid(s)[2] for s in self.snapshots])
            if len(self.snapshots)
            else np.zeros((0, y.size, x.size))
        )
        data: dict[str, Any] = {
            "h": (
                ("snapshot_time", "y", "x"),
                h,
                {"long_name": "bed height h", "units": "1", "scale": "L0/b"},
            ),
        }
        for name, (long_name, units) in SERIES.items():
            attrs = {"long_name": long_name, "units": "1" if units not in ("degree", "1") else units}
            if units not in ("degree", "1"):
                attrs["scale"] = units
            data[name] = (("time",), np.asarray(self.series[name], dtype=float), attrs)
        ny, m = self.shape
        data["status"] = self.status.variable("how the 2D run ended")
        data["final_real"] = (
            ("ky", "mode"),
            self.final_coefficients.real,
            {"long_name": "Re c[q, m]", "units": "1", "scale": "L0/b"},
        )
        data["final_imag"] = (
            ("ky", "mode"),
            self.final_coefficients.imag,
            {"long_name": "Im c[q, m]", "units": "1", "scale": "L0/b"},
        )
        time_attrs = {"long_name": "time", "units": "1", "scale": "L0^2/D", "axis": "T"}
        ds = xr.Dataset(
            data,
            coords={
                "time": ("time", self.times, time_attrs),
                "snapshot_time": ("snapshot_time", self.snapshot_times, dict(time_attrs, long_name="snapshot time")),
                "x": ("x", x, {"long_name": "downwind distance", "units": "1", "scale": "L0", "axis": "X"}),
                "y": ("y", y, {"long_name": "cross-wind distance", "units": "1", "scale": "L0", "axis": "Y"}),
                "ky": (
                    "ky",
                    y_wavenumbers(ny, self.length_y),
                    {"long_name": "cross-wind wave number (FFT order)", "units": "1", "scale": "1/L0"},
                ),
                "mode": ("mode", np.arange(m), {"long_name": "downwind mode index m", "units": "1"}),
            },
        )
        glob: dict[str, Any] = dict(provenance_attributes(command, self.parameters, kind=FILE_KIND))
        glob.update(
            status=self.status.name.lower(),
            message=self.message or self.status.message,
            length_x=self.length_x,
            length_y=self.length_y,
            t_end=self.t_end,
            steps=self.steps,
            evaluations=self.evaluations,
            rejections=self.rejections,
            coarsening_rate=attribute_value(self.coarsening_rate),
            coarsening=int(self.coarsening),
            flat=int(self.flat),
            wall_time=attribute_value(self.wall_time),
        )
        ds.attrs.update(glob)
        return annotate(ds)

    def to_netcdf(
        self,
        path: str | os.PathLike[str],
        command: str = "saltation.planform.simulate_planform",
        *,
        physical: Any = None,
        overwrite: bool = False,
    ) -> Path:
        """Write :meth:`to_dataset` atomically (the path is checked first; ``overwrite`` replaces a foreign file).

        ``physical`` (a sand preset or its name) converts to SI units first (:func:`saltation.io.to_physical`).
        """
        from ..io import to_netcdf

        return to_netcdf(self.to_dataset(command), path, physical=physical, overwrite=overwrite)
