"""The step-size controller: step doubling, one rule for every scheme, given the scheme's order."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .._errors import SaltationError

__all__ = ["StepSizeError", "doubling_error", "step_factor"]


class StepSizeError(SaltationError):
    """The step-size controller could not meet the tolerance above the step floor ``dt_min``."""


def doubling_error(
    full: np.ndarray, two: np.ndarray, speed: float | np.ndarray, dt: float, order: int, options: Any
) -> float:
    """Local error of a step by step doubling, in units of the tolerance (accept if <= 1).

    ``full`` is one step of ``dt``, ``two`` two steps of ``dt/2``, both with the
    modes along the last axis and the conserved mean first (it is exact and not
    measured); a leading axis holds independent beds, each measured against its
    own scale, and the result is the largest. Two half steps of an order-p
    scheme err by about ``|two - full| / (2^p - 1)``. Errors are measured against
    the state (``rtol``) or against the change of the state over the step
    (``change_tol * dt * speed``, ``speed`` the largest rate of change of each
    bed): the transient need not be resolved to ``rtol``, because a travelling
    ripple is a fixed point of the exponential integrators in its co-moving
    frame for every dt, so the steady state is exact however it is approached;
    the second tolerance shrinks with the distance from it, which keeps the
    approach free of step noise.
    """
    size = np.max(np.abs(two[..., 1:]), axis=-1, initial=0.0)
    scale = options.atol + np.maximum(options.rtol * size, options.change_tol * dt * np.asarray(speed))
    error = np.max(np.abs(two[..., 1:] - full[..., 1:]), axis=-1, initial=0.0)
    return float(np.max(error / (2.0**order - 1.0) / scale))


def step_factor(err: float, order: int, options: Any) -> float:
    """Factor on the step after a trial with :func:`doubling_error` ``err`` (``inf``: a stage failed).

    ``safety * err**(-1/(p+1))`` (the error scales as ``dt^(p+1)``), clipped to
    ``[min_factor, max_factor]``; a failed stage shrinks the step by ``min_factor``.
    """
    if err == 0:
        factor = options.max_factor
    elif math.isfinite(err):
        factor = options.safety * err ** (-1.0 / (order + 1.0))
    else:
        factor = options.min_factor
    return min(options.max_factor, max(options.min_factor, factor))
