# The public names of ``saltation.continuation``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._loop import continue_curve
from ._types import FOLD, ContinuationProblem, Curve, CurveEvent, CurvePoint, EvaluationError, Observable

__all__ = [
    "ContinuationProblem",
    "Curve",
    "CurvePoint",
    "CurveEvent",
    "FOLD",
    "Observable",
    "continue_curve",
    "EvaluationError",
]
