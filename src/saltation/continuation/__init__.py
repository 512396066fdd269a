"""Continuation of steady solutions in one parameter: pseudo-arclength, folds, located events, adaptive modes.

:func:`continue_curve` follows the solutions of F(y, p) = 0 of a
:class:`Discretisation` (the problem at every number of Fourier modes) in the
scalar parameter p, through folds, with an error estimate at every point and
the resolution doubled where a point misses its tolerance. Folds and sign
changes of chosen observables are located on the curve and extrapolated in the
resolution (:func:`richardson`), each with its own error estimate. The
travelling ripples of :mod:`saltation.travelling` are one such problem
(:func:`~saltation.travelling.continue_branch`,
:func:`~saltation.travelling.drift_reversal`); this package knows nothing of them.
"""

from __future__ import annotations

from ._loop import continue_curve
from ._richardson import Extrapolation, richardson
from ._types import (
    FOLD,
    ContinuationProblem,
    Curve,
    CurveEvent,
    CurvePoint,
    CurveStatus,
    Discretisation,
    EvaluationError,
    Observable,
)

__all__ = [
    "FOLD",
    "ContinuationProblem",
    "Curve",
    "CurveEvent",
    "CurvePoint",
    "CurveStatus",
    "Discretisation",
    "EvaluationError",
    "Extrapolation",
    "Observable",
    "continue_curve",
    "richardson",
]
