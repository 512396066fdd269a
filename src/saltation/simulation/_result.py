"""The result object of :func:`saltation.simulation.simulate`."""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .._fourier import to_grid
from .._results import NetCDFResult, default_message, plain, status_fields
from .._status import Outcome
from ..diagnostics import ripple_shape
from ._settling import Settling, settling

__all__ = ["SimulationResult"]


@dataclass(frozen=True)
class SimulationResult(NetCDFResult):
    """A simulated ripple: time series, snapshots and final diagnostics.

    Attributes
    ----------
    status : Outcome
        How the run ended; ``message`` says it in words.
    message : str
    parameters : dict
        Every parameter of the run (model, J, k, domain, method, options...).
    length : float
        Period of the domain, ``wavelengths * 2 pi / k`` (units of L0).
    wavelengths : int
        Ripples per period (the fundamental is coefficient ``wavelengths``).
    times, a1, phase, phase_velocity, mean_height : arrays
        Samples of the fundamental amplitude, its unwrapped phase phi, the drift
        velocity of the window ending at each sample and the mean height.
    snapshot_times, snapshots : arrays
        Profiles as coefficients, shape (n_snapshots, n_modes).
    final_coefficients : complex array
        State at the end (normalised rfft coefficients).
    t_end : float
        Time reached.
    steps, evaluations : int
        Time steps and right-hand-side evaluations.
    min_landing_slope : float
        Smallest ``dT/dxi`` seen (NaN if never checked); < 0 means a fold.
    error_estimate : float
        At a verified steady state: the estimated relative error of a1 and the
        phase velocity (time and truncation error, :func:`check_steady`); else NaN
        (a run stopped before a steady state gives :attr:`settling` instead).
    time_error : float
        For a run stopped before a steady state (``T_END``, ``MAX_STEPS``,
        ``INTERRUPTED``) by the spectral scheme: the estimated time-discretisation
        error of the final state, the sum of the local error estimates of its
        steps relative to its largest mode (``max_m |dc_m| / max_m |c_m|``,
        ``m >= 1``), which bounds the relative error of a1. It does not cover the
        truncation in the modes, nor the phase velocity, a mean over the last
        sampling window. NaN otherwise (the paper's fixed-step scheme has no estimate).
    wall_time : float
        Seconds of wall-clock time.
    """

    status: Outcome
    message: str
    parameters: dict[str, Any]
    length: float
    wavelengths: int
    times: np.ndarray
    a1: np.ndarray
    phase: np.ndarray
    phase_velocity: np.ndarray
    mean_height: np.ndarray
    snapshot_times: np.ndarray
    snapshots: np.ndarray
    final_coefficients: np.ndarray
    t_end: float
    steps: int
    evaluations: int
    min_landing_slope: float
    wall_time: float = field(default=math.nan, compare=False)
    error_estimate: float = math.nan
    fundamental: int = 0
    time_error: float = math.nan

    def __post_init__(self) -> None:
        default_message(self)

    @property
    def n_modes(self) -> int:
        """Fourier coefficients of the final state (the adaptive resolution may have raised them)."""
        return int(self.final_coefficients.size)

    @property
    def converged(self) -> bool:
        """True if the run reached a steady ripple or the flat bed."""
        return self.status in (Outcome.STEADY, Outcome.FLAT)

    @property
    def folded(self) -> bool:
        """Whether the landing map folded (several takeoff points per landing point) at a check."""
        return bool(self.min_landing_slope < 0)

    @property
    def stopped_early(self) -> bool:
        """True if the run ended before a steady state (``t_end``, ``max_steps``, Ctrl-C)."""
        return self.status in (Outcome.NOT_STEADY, Outcome.MAX_STEPS, Outcome.INTERRUPTED)

    @property
    def settling(self) -> Settling:
        """a1 and v at the end measured from the run's own samples, with their change over the
        last two sampling windows: the answers of a run stopped before a steady state, settled where
        both changed by less than 1e-3 of themselves."""
        return settling(self.times, self.a1, self.phase_velocity)

    @property
    def k(self) -> float:
        return float(self.parameters["k"])

    @property
    def diagnostics(self) -> dict[str, Any]:
        """Final ripple shape [KBH eq. 54] with the shared keys plus run facts."""
        fundamental = self.fundamental or self.wavelengths
        shape = ripple_shape(self.final_coefficients, wavelengths=fundamental)
        d: dict[str, Any] = {key: math.nan for key in ("r2", "theta2", "r3", "theta3")}
        d.update(shape.to_dict())
        v = self.phase_velocity[-1] if self.phase_velocity.size else math.nan
        if self.stopped_early:
            # The drift of the last full window: a remnant window at the end is merged into it.
            v = self.settling.phase_velocity
        d["phase_velocity"] = float(v)
        d.update(
            t_end=float(self.t_end),
            steps=int(self.steps),
            folded=self.folded,
            converged=self.converged,
            n_modes=self.n_modes,
            error_estimate=float(self.error_estimate),
            time_error=float(self.time_error),
            ripples=int(fundamental),
            ripple_k=float(2.0 * math.pi * fundamental / self.length),
        )
        if not self.parameters.get("resolvable", True):
            # A period so long that the flight length is below the round-off of x: nothing was measured.
            d.update({key: math.nan for key in ("r2", "theta2", "r3", "theta3", "phase_velocity")})
        return d

    def profile(self, n_points: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """Final profile ``(x, h)`` on ``n_points`` sites (default ``4 n_modes``)."""
        n = 4 * self.final_coefficients.size if n_points is None else int(n_points)
        x = np.arange(n) * (self.length / n)
        return x, to_grid(self.final_coefficients, n)

    def __repr__(self) -> str:
        # Short: the arrays are summarised by their sizes (the full repr ran to 25 000 characters).
        p = self.parameters
        return (
            f"SimulationResult({p.get('model')!r}, J={p.get('J'):g}, k={self.k:.6g}, {p.get('method')}: "
            f"{self.status.name}, t = {self.t_end:.4g} after {self.steps} steps, "
            f"{self.times.size} samples, {self.snapshot_times.size} snapshots, {self.final_coefficients.size} modes)"
        )

    def _repr_html_(self) -> str:
        import html

        d = {**{k: self.parameters.get(k) for k in ("model", "J", "k", "method", "n_modes")}, **self.diagnostics}
        d["status"], d["message"] = self.status.name, self.message
        rows = "".join(
            f"<tr><th style='text-align:left'>{html.escape(str(k))}</th>"
            f"<td>{html.escape(f'{v:.6g}' if isinstance(v, float) else str(v))}</td></tr>"
            for k, v in d.items()
        )
        return f"<table><caption>Simulation ({html.escape(self.status.name)})</caption>{rows}</table>"

    def to_dict(self) -> dict[str, Any]:
        """Law and its parameters, J, k, method, status, message, the final diagnostics and every run parameter."""
        p = self.parameters
        d: dict[str, Any] = {
            "model": p.get("model"),
            "law_parameters": dict(p.get("law_parameters", {})),
            "J": p.get("J"),
            "k": self.k,
            "method": p.get("method"),
        }
        d.update(status_fields(self.status, self.message))
        d.update(self.diagnostics)
        if self.stopped_early:
            # No verified steady state, so no error_estimate: the answers carry their change over the
            # last sampling window instead (null only where the series is too short; `settling` says why).
            s = self.settling
            d.update(
                a1_change=s.a1_change, phase_velocity_change=s.velocity_change, settled=s.settled,
                settling=s.describe(),
            )  # fmt: skip
        d.update(
            wall_time=float(self.wall_time),
            evaluations=int(self.evaluations),
            min_landing_slope=float(self.min_landing_slope),
            length=float(self.length),
            parameters=dict(p),
        )
        return plain(d)

    def to_dataset(self, n_points: int | None = None):
        """The run as an :class:`xarray.Dataset` (profiles, time series, parameters as attributes)."""
        from ._io import result_to_dataset

        return result_to_dataset(self, n_points)

    def to_netcdf(
        self,
        path: str | os.PathLike[str],
        n_points: int | None = None,
        *,
        physical: Any = None,
        overwrite: bool = False,
    ) -> Path:
        """Write :meth:`to_dataset` as CF NetCDF-4, atomically (:func:`saltation.io.to_netcdf`).

        ``physical`` (a sand preset or its name) converts to SI units first;
        ``overwrite`` replaces a file that another program or command wrote.
        """
        from ..io import to_netcdf

        return to_netcdf(self.to_dataset(n_points), path, physical=physical, overwrite=overwrite)
