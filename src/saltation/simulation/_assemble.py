"""The record of a run: its parameters and the :class:`SimulationResult` built from its parts."""

from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .._status import Outcome
from ..models import SaltationModel
from ._options import InitialBed, Resolution, SteadyStateCriterion
from ._result import SimulationResult
from ._schemes import Scheme
from ._snapshots import Series, Snapshots

__all__ = ["assemble", "run_parameters"]


def run_parameters(
    model: SaltationModel,
    k: float,
    *,
    wavelengths: int,
    n_modes: int,
    adaptive: bool,
    resolution: Resolution,
    max_modes: int,
    scheme: Scheme,
    init: str | np.ndarray | InitialBed,
    t_end: float | None,
    criterion: SteadyStateCriterion,
) -> dict[str, Any]:
    """Every parameter of a run, for the result's attributes (names as in the files saltation wrote before)."""
    bed = init if isinstance(init, InitialBed) else None
    parameters: dict[str, Any] = {
        "model": model.name,
        "law_parameters": dict(model.parameter_values),
        "J": model.J,
        "k": k,
        "wavelengths": wavelengths,
        "n_modes": n_modes,
        "adaptive": adaptive,
        "verify": resolution.verify,
        "tol": resolution.tol,
        "max_modes": max_modes,
        "method": scheme.name,
        "init": bed.kind if bed is not None else "array",
        "amplitude": bed.a1 if bed is not None else math.nan,
        "seed": bed.seed if bed is not None else None,
        "t_end_requested": t_end,
        "steady_tol": criterion.steady_tol,
        "check_interval": criterion.check_interval,
        "flat_tol": criterion.flat_tol,
        "max_time": criterion.max_time,
        "max_steps": criterion.max_steps,
    }
    parameters.update(scheme.parameters())
    for name, value in vars(model).items():
        parameters.setdefault(f"model_{name}", value)
    return parameters


def assemble(
    status: Outcome,
    message: str,
    parameters: dict[str, Any],
    *,
    length: float,
    wavelengths: int,
    series: Series,
    snapshots: Snapshots,
    final: tuple[np.ndarray, float, int],
    steps: int,
    evaluations: int,
    notes: list[str],
    error_estimate: float,
    wall_time: float,
    time_error: float = math.nan,
) -> SimulationResult:
    """The result: the message gets the landing map's fold and the resolution changes appended."""
    coefficients, t_final, fundamental = final
    snapshot_times, profiles = snapshots.finish(t_final, coefficients)
    min_slope = series.min_slope
    if min_slope < 0:
        message += (
            f"; the landing map folded (min dT/dxi = {min_slope:.3g}): several takeoff points land at "
            "one point, the gain is still exact but convergence in the modes is algebraic, not spectral"
        )
    if notes:
        message += "; " + "; ".join(notes)
    result = SimulationResult(
        status=status,
        message=message,
        parameters=dict(parameters, n_modes_final=coefficients.size),
        length=length,
        wavelengths=wavelengths,
        times=np.asarray(series.times),
        a1=np.asarray(series.a1),
        phase=np.asarray(series.phases),
        phase_velocity=np.asarray(series.velocities),
        mean_height=np.asarray(series.means),
        snapshot_times=snapshot_times,
        snapshots=profiles,
        final_coefficients=coefficients,
        t_end=t_final,
        steps=steps,
        evaluations=evaluations,
        min_landing_slope=float(min_slope) if math.isfinite(min_slope) else math.nan,
        wall_time=wall_time,
        error_estimate=error_estimate,
        time_error=time_error,
        fundamental=fundamental,
    )
    if result.stopped_early:
        # No verified steady state: say what the series measured, settled or not, with the numbers.
        result = dataclasses.replace(result, message=f"{result.message}; {result.settling.describe()}")
    return result
