"""Integrate a long bed and sample it at even times: the driver of the dynamics experiments.

:func:`run_bed` advances the spectral ETDRK4 scheme of
:mod:`saltation.simulation` (:class:`~saltation.simulation.SpectralETDRK4`, the
scheme :func:`~saltation.simulation.simulate` uses) from given coefficients and
keeps the state at ``t = 0, dt, 2 dt, ...`` (the steps are shortened to land on
those times). Unlike :func:`~saltation.simulation.simulate` it never stops at
a steady ripple: a long bed is watched for its whole course, or until a
caller's ``stop`` rule holds. The phase of the dominant mode is what the
co-moving frame follows, so the dominant mode is re-chosen at each sample.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._status import Outcome
from .._validation import check_integer, check_positive
from ..models import SaltationModel
from ..simulation import SpectralETDRK4, SpectralOptions

__all__ = ["BedRun", "run_bed", "spread_ripple"]

#: Another mode becomes the one the frame follows when it exceeds the current one by this factor.
SWITCH_RATIO = 1.5


@dataclass(frozen=True)
class BedRun:
    """Samples of a bed at even times.

    Attributes
    ----------
    times : array, shape (n_t,)
    coefficients : complex array, shape (n_t, M)
        The state (normalised rfft coefficients, lab frame) at each time.
    length : float
        Period (L0).
    steps, evaluations : int
        Accepted steps and right-hand sides of the scheme.
    wall_time : float
        Seconds.
    status : Outcome
    message : str
    """

    times: np.ndarray
    coefficients: np.ndarray
    length: float
    steps: int
    evaluations: int
    wall_time: float
    status: Outcome = Outcome.T_END
    message: str = ""
    parameters: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if not self.message:
            object.__setattr__(self, "message", self.status.message)

    @property
    def success(self) -> bool:
        return self.status.success


def spread_ripple(coefficients: np.ndarray, wavelengths: int, n_modes: int) -> np.ndarray:
    """Coefficients of ``wavelengths`` copies of one ripple on ``n_modes`` modes of the long domain.

    Harmonic ``j`` of the ripple is mode ``j * wavelengths`` of the domain; the
    harmonics beyond ``n_modes`` are dropped.
    """
    c = np.asarray(coefficients, dtype=complex)
    out = np.zeros(n_modes, dtype=complex)
    j = np.arange(c.size)
    keep = j * wavelengths < n_modes
    out[j[keep] * wavelengths] = c[keep]
    return out


def run_bed(
    model: SaltationModel,
    length: float,
    coefficients: np.ndarray,
    *,
    t_end: float,
    sample_interval: float,
    fundamental: int,
    options: SpectralOptions | None = None,
    stop: Callable[[float, np.ndarray], bool] | None = None,
    max_samples: int = 100_000,
    max_time: float | None = None,
    progress: bool = False,
) -> BedRun:
    """Integrate ``h_t = h_xx + J (dxi/dx - 1)`` on a domain of ``length`` and sample it every ``sample_interval``.

    Parameters
    ----------
    model : SaltationModel
    length : float
        Period of the domain (L0).
    coefficients : complex array, shape (M,)
        Initial state.
    t_end : float
        Last time (L0^2/D).
    sample_interval : float
        Time between samples (L0^2/D).
    fundamental : int
        Mode index whose phase the co-moving frame follows at the start.
    options : SpectralOptions, optional
        Scheme options (default: those of :func:`~saltation.simulation.simulate`).
    stop : callable, optional
        ``stop(t, c) -> bool`` at each sample: end the run early (status ``STOPPED``).
    max_samples : int
        Most samples kept (ValueError beforehand if ``t_end / sample_interval`` exceeds it).
    max_time : float, optional
        Wall-clock seconds the integration may take: checked at each sample, it
        then stops with status ``TIME_LIMIT`` and keeps the samples so far
        (default: no limit).
    progress : bool
        Draw a progress bar over the model time on stderr (tqdm).

    Returns
    -------
    BedRun

    Raises
    ------
    SaltationError
        A blow-up or a step size below the floor (``StepSizeError``).
    """
    if not isinstance(model, SaltationModel):
        raise TypeError(f"model must be a SaltationModel, got {type(model).__name__}")
    length = check_positive("length", length)
    t_end = check_positive("t_end", t_end)
    sample_interval = check_positive("sample_interval", sample_interval)
    c0 = np.asarray(coefficients, dtype=complex)
    if c0.ndim != 1 or c0.size < 4:
        raise ValueError(f"coefficients must be a 1-D array of at least 4 modes, got shape {c0.shape}")
    fundamental = check_integer("fundamental", fundamental)
    if fundamental >= c0.size:
        raise ValueError(f"fundamental must be < {c0.size} (the modes), got {fundamental}")
    n_samples = math.floor(t_end / sample_interval + 1e-9) + 1
    if n_samples > check_integer("max_samples", max_samples, minimum=2):
        raise ValueError(
            f"sample_interval = {sample_interval:g} gives {n_samples} samples up to t_end = {t_end:g}, "
            f"more than max_samples = {max_samples}"
        )
    if max_time is not None:
        max_time = check_positive("max_time", max_time)
    start = time.perf_counter()
    with np.errstate(under="ignore"):
        scheme = SpectralETDRK4(model, length, c0.size, options, fundamental=fundamental)
    scheme.start(c0)
    times = [0.0]
    samples = [c0.copy()]
    status = Outcome.T_END
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=t_end, unit="t", desc=f"bed {model.name} J={model.J:g}, {c0.size} modes", leave=False)
    try:
        for i in range(1, n_samples):
            target = i * sample_interval
            while scheme.t < target * (1.0 - 1e-13):
                scheme.advance(target)
            c = scheme.coefficients()
            times.append(scheme.t)
            samples.append(c)
            if bar is not None:
                bar.update(scheme.t - bar.n)
            dominant = 1 + int(np.argmax(np.abs(c[1:])))
            if dominant != scheme.fundamental and abs(c[dominant]) > SWITCH_RATIO * abs(c[scheme.fundamental]):
                scheme.track_mode(dominant)
            if stop is not None and stop(scheme.t, c):
                status = Outcome.STOPPED
                break
            if max_time is not None and time.perf_counter() - start > max_time and i < n_samples - 1:
                status = Outcome.TIME_LIMIT
                break
    except KeyboardInterrupt:
        status = Outcome.INTERRUPTED
    finally:
        if bar is not None:
            bar.close()
    message = f"{status.message}: t = {times[-1]:.6g}, {scheme.steps} steps, {scheme.evaluations} right-hand sides"
    return BedRun(
        times=np.asarray(times),
        coefficients=np.asarray(samples),
        length=length,
        steps=scheme.steps,
        evaluations=scheme.evaluations,
        wall_time=time.perf_counter() - start,
        status=status,
        message=message,
        parameters={"t_end": t_end, "sample_interval": sample_interval, "n_modes": c0.size},
    )
