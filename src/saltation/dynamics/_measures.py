"""Local measures of a long bed in space and time, as one result with a CF dataset.

:func:`local_measures` demodulates sampled beds (:mod:`._demodulation`): the
local wave number ``k(x, t)``, the amplitude envelope ``A(x, t)``, the slowly
varying mean height, the crest count ``N(t)`` and the phase slips
(:mod:`._slips`), with time series of their spatial means and variances.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, build_dataset, plain, status_fields
from .._status import Outcome
from .._validation import check_positive
from ._demodulation import DEFAULT_BAND, demodulate, dominant_index
from ._slips import PhaseSlip, find_slips

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["LocalMeasures", "local_measures", "measure_simulation"]


#: Envelope amplitudes below this fraction of the largest coefficient's round-off count as a flat bed.
_FLAT_FACTOR = 100.0


@dataclass(frozen=True)
class LocalMeasures(NetCDFResult):
    """Local wave number, amplitude, mean height, crest count and phase slips of a sampled bed.

    Attributes
    ----------
    times : array, shape (n_t,)
        Sample times (L0^2/D).
    x : array, shape (n_x,)
        Grid of the periodic domain (L0).
    length : float
        Period (L0).
    m0 : int
        Carrier mode index (wave number ``2 pi m0 / length``).
    band : float
        Relative half width of the ripple band.
    height, amplitude, wavenumber, mean_height : arrays, shape (n_t, n_x)
        ``h``, ``A``, ``k = d phi/dx`` (NaN where ``A = 0``) and the slowly varying mean height.
    phase : array, shape (n_t, n_x)
        Wrapped phase of the envelope (radian).
    crests : int array, shape (n_t,)
        Crest count ``N(t)``.
    slips : list of PhaseSlip
    parameters : dict
        What produced the bed (law, J, run parameters), for the file's attributes.
    status : Outcome
    message : str
    """

    times: np.ndarray
    x: np.ndarray
    length: float
    m0: int
    band: float
    height: np.ndarray
    amplitude: np.ndarray
    wavenumber: np.ndarray
    mean_height: np.ndarray
    phase: np.ndarray
    crests: np.ndarray
    slips: list[PhaseSlip]
    parameters: dict[str, Any] = field(default_factory=dict)
    status: Outcome = Outcome.COMPUTED
    message: str = ""

    def __post_init__(self) -> None:
        if not self.message:
            object.__setattr__(self, "message", self.status.message)

    @property
    def success(self) -> bool:
        return self.status.success

    # ----------------------------------------------------------- time series
    @property
    def mean_wavenumber(self) -> np.ndarray:
        """Wave number of the crest count, ``2 pi N(t) / length`` (1/L0)."""
        return 2.0 * np.pi * self.crests / self.length

    @property
    def mean_wavelength(self) -> np.ndarray:
        """``length / N(t)`` (L0); NaN where there are no crests."""
        with np.errstate(divide="ignore"):
            return np.where(self.crests > 0, self.length / np.maximum(self.crests, 1), np.nan)

    @property
    def amplitude_mean(self) -> np.ndarray:
        """Spatial mean of ``A`` at each time (L0/b)."""
        return self.amplitude.mean(axis=1)

    @property
    def amplitude_variance(self) -> np.ndarray:
        """Spatial variance of ``A`` at each time ((L0/b)^2)."""
        return self.amplitude.var(axis=1)

    @property
    def mean_height_variance(self) -> np.ndarray:
        """Spatial variance of the slowly varying mean height at each time ((L0/b)^2)."""
        return self.mean_height.var(axis=1)

    @property
    def wavenumber_spread(self) -> np.ndarray:
        """Amplitude-weighted r.m.s. deviation of ``k(x, t)`` from the crest count's wave number (1/L0).

        Weighted by ``A^2``, so the cores of slips (``A -> 0``, ``k`` unbounded) do not dominate.
        """
        w = self.amplitude**2
        total = w.sum(axis=1)
        k = np.where(np.isfinite(self.wavenumber), self.wavenumber, 0.0)
        dev = (k - self.mean_wavenumber[:, None]) ** 2
        out = np.full(self.times.shape, np.nan)
        np.divide((w * dev).sum(axis=1), total, out=out, where=total > 0)
        return np.sqrt(out)

    @property
    def first_slip_time(self) -> float:
        """Time of the first phase slip (NaN if none)."""
        return min((s.time for s in self.slips), default=float("nan"))

    # ------------------------------------------------------------------ output
    def to_dict(self) -> dict[str, Any]:
        """Scalars, the crest count and the slips as plain values (the fields only in :meth:`to_dataset`)."""
        return plain(
            {
                "length": self.length,
                "m0": self.m0,
                "carrier_wavenumber": 2.0 * np.pi * self.m0 / self.length,
                "times": self.times,
                "crests": self.crests,
                "slips": [s.to_dict() for s in self.slips],
                "first_slip_time": self.first_slip_time,
                "parameters": self.parameters,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "local_measures") -> xr.Dataset:
        """CF dataset: fields on (time, x), time series on time, slips on slip."""
        fields = ("time", "x")
        k_units = {"units": "1", "scale": "1/L0"}
        h_units = {"units": "1", "scale": "L0/b"}
        h2_units = {"units": "1", "scale": "(L0/b)^2"}
        data: dict[str, Any] = {
            "h": (fields, self.height),
            "envelope_amplitude": (fields, self.amplitude, {"long_name": "local ripple amplitude A", **h_units}),
            "local_wavenumber": (fields, self.wavenumber, {"long_name": "local wave number k = dphi/dx", **k_units}),
            "local_mean_height": (
                fields,
                self.mean_height,
                {"long_name": "slowly varying mean bed height (modes below the ripple band)", **h_units},
            ),
            "envelope_phase": (
                fields,
                self.phase,
                {"long_name": "phase phi of the ripple envelope", "units": "radian"},
            ),
            "crest_count": (
                ("time",),
                self.crests.astype(np.int32),
                {"long_name": "number of crests N (winding number of the envelope)", "units": "1"},
            ),
            "mean_wavenumber": (
                ("time",),
                self.mean_wavenumber,
                {"long_name": "wave number of the crest count, 2 pi N / length", **k_units},
            ),
            "wavenumber_spread": (
                ("time",),
                self.wavenumber_spread,
                {"long_name": "A^2-weighted r.m.s. deviation of the local wave number", **k_units},
            ),
            "amplitude_mean": (("time",), self.amplitude_mean, {"long_name": "spatial mean of A", **h_units}),
            "amplitude_variance": (
                ("time",),
                self.amplitude_variance,
                {"long_name": "spatial variance of A", **h2_units},
            ),
            "mean_height_variance": (
                ("time",),
                self.mean_height_variance,
                {"long_name": "spatial variance of the slowly varying mean height", **h2_units},
            ),
            "slip_time": (
                ("slip",),
                np.array([s.time for s in self.slips], dtype=float),
                {"long_name": "time of the phase slip", "units": "1", "scale": "L0^2/D"},
            ),
            "slip_x": (
                ("slip",),
                np.array([s.x for s in self.slips], dtype=float),
                {"long_name": "position of the phase slip", "units": "1", "scale": "L0"},
            ),
            "slip_sign": (
                ("slip",),
                np.array([s.sign for s in self.slips], dtype=np.int8),
                {"long_name": "crest created (+1) or annihilated (-1) by the phase slip", "units": "1"},
            ),
        }
        coords = {
            "time": ("time", self.times),
            "x": ("x", self.x),
            "slip": ("slip", np.arange(len(self.slips)), {"long_name": "index of the phase slip", "units": "1"}),
        }
        parameters = {
            **self.parameters,
            "length": self.length,
            "carrier_mode": self.m0,
            "band": self.band,
        }
        return build_dataset(
            data,
            coords,
            command=command,
            kind="local_measures",
            status=self.status,
            message=self.message,
            parameters=parameters,
            title="local measures of a long bed: k(x, t), A(x, t), mean height, crest count, phase slips",
        )


def local_measures(
    times: np.ndarray,
    coefficients: np.ndarray,
    length: float,
    *,
    m0: int | None = None,
    band: float = DEFAULT_BAND,
    n_points: int | None = None,
    parameters: dict[str, Any] | None = None,
) -> LocalMeasures:
    """Local measures of a bed sampled at ``times``.

    Parameters
    ----------
    times : array, shape (n_t,)
        Increasing sample times (L0^2/D).
    coefficients : complex array, shape (n_t, M)
        Normalised real-FFT coefficients of each sample.
    length : float
        Period of the domain (L0).
    m0 : int, optional
        Carrier mode index (default: the mode of largest mean power over the samples).
    band : float
        Relative half width of the ripple band (see :func:`demodulate`).
    n_points : int, optional
        Grid points of the fields (see :func:`demodulate`).
    parameters : dict, optional
        Provenance for the file.

    Returns
    -------
    LocalMeasures
    """
    t = np.asarray(times, dtype=float)
    c = np.asarray(coefficients)
    if t.ndim != 1 or c.ndim != 2 or c.shape[0] != t.size:
        raise ValueError(f"times must be (n_t,) and coefficients (n_t, M); got {t.shape} and {c.shape}")
    if not np.all(np.isfinite(t)):
        raise ValueError("times must be finite")
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("times must increase")
    length = check_positive("length", length)
    if m0 is None:
        m0 = dominant_index(c)
    demod = demodulate(c, length, m0=m0, band=band, n_points=n_points)
    scale = float(np.max(np.abs(c[:, 1:]), initial=0.0))
    status = Outcome.COMPUTED
    if not float(demod.amplitude.max(initial=0.0)) > _FLAT_FACTOR * np.finfo(float).eps * max(scale, 1e-300):
        status = Outcome.NO_RIPPLES
    slips = find_slips(t, demod.amplitude, demod.crests, length, demod.m0)
    n_net = int(demod.crests[-1] - demod.crests[0]) if t.size else 0
    message = (
        f"{t.size} samples, carrier mode {demod.m0} (k = {demod.carrier_wavenumber:.6g}); crests "
        f"{int(demod.crests[0]) if t.size else 0} -> {int(demod.crests[-1]) if t.size else 0} "
        f"(net {n_net:+d}), {len(slips)} phase slips"
        if status.success
        else status.message
    )
    return LocalMeasures(
        times=t,
        x=demod.x,
        length=length,
        m0=demod.m0,
        band=demod.band,
        height=demod.height,
        amplitude=demod.amplitude,
        wavenumber=demod.wavenumber,
        mean_height=demod.mean_height,
        phase=demod.phase,
        crests=demod.crests,
        slips=slips,
        parameters=dict(parameters or {}),
        status=status,
        message=message,
    )


def measure_simulation(result: Any, **kwargs: Any) -> LocalMeasures:
    """:func:`local_measures` of the stored snapshots of a :class:`~saltation.simulation.SimulationResult`.

    Ask the simulation for evenly spaced snapshots (``snapshot_interval=``)
    fine enough to resolve the slips.
    """
    times = np.asarray(result.snapshot_times, dtype=float)
    snaps = np.asarray(result.snapshots)
    keep = np.concatenate([[True], np.diff(times) > 0]) if times.size else np.zeros(0, dtype=bool)
    parameters = {k: v for k, v in dict(getattr(result, "parameters", {})).items() if not isinstance(v, dict)}
    kwargs.setdefault("parameters", parameters)
    return local_measures(times[keep], snaps[keep], float(result.length), **kwargs)
