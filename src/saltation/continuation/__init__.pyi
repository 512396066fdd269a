# The public names of ``saltation.continuation``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._loop import continue_curve
from ._richardson import Extrapolation as Extrapolation
from ._richardson import richardson as richardson
from ._types import (
    FOLD,
    ContinuationProblem,
    Curve,
    CurveEvent,
    CurvePoint,
    EvaluationError,
    Observable,
)

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._types import Discretisation as Discretisation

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
