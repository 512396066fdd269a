"""What a continuation is given and what it returns: the problem, its points, events and curve, and why it stopped."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np

from .._errors import SaltationError
from .._status import Outcome
from ._richardson import Extrapolation

__all__ = [
    "FOLD",
    "ContinuationProblem",
    "Curve",
    "CurveEvent",
    "CurvePoint",
    "Discretisation",
    "EvaluationError",
    "Observable",
]

#: The event name of a fold: the p-component of the tangent changes sign.
FOLD = "fold"


class EvaluationError(SaltationError):
    """A problem cannot be evaluated at (y, p): a parameter outside its range, a landing map that fails.

    The continuation treats it as a failed corrector (the step is shortened).
    """


class ContinuationProblem(Protocol):
    """One resolution of the problem: F(y, p) = 0, as many real equations as unknowns y."""

    @property
    def n_modes(self) -> int: ...

    def residual(self, y: np.ndarray, p: float) -> np.ndarray:
        """F(y, p) (real); raises :class:`EvaluationError` where it cannot be evaluated."""
        ...

    def jacobian(self, y: np.ndarray, p: float) -> np.ndarray:
        """[dF/dy | dF/dp] at (y, p), shape (n, n + 1)."""
        ...


class Discretisation(Protocol):
    """The problem at every resolution, and what relates two resolutions."""

    def problem(self, n_modes: int) -> ContinuationProblem:
        """The problem with ``n_modes`` Fourier modes."""
        ...

    def transfer(self, y: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        """The unknowns (or a direction in them) at ``n_from`` modes as unknowns at ``n_to`` (linear)."""
        ...

    def point_error(self, coarse: CurvePoint, fine: CurvePoint) -> float:
        """Error estimate of ``coarse`` from the same point at twice its modes, ``fine``."""
        ...


#: An observable: its value at a point (``problem`` is the point's resolution).
Observable = Callable[[ContinuationProblem, "CurvePoint"], float]


@dataclass(eq=False)
class CurvePoint:
    """A point of the curve.

    Attributes
    ----------
    y : ndarray
        The unknowns at ``n_modes`` modes.
    p : float
        The parameter.
    n_modes : int
        The resolution the point was solved at.
    tangent : ndarray or None
        Unit tangent in (y, p), oriented along the curve.
    iterations : int
        Residual evaluations of its corrector.
    residual : float
        Max-norm of F at the point.
    error_estimate : float or None
        From the point at 2 n_modes (None where not computed).
    observables : dict
        The observables at the point.
    data : dict
        Per-point data a problem caches (its own business).
    """

    y: np.ndarray
    p: float
    n_modes: int
    tangent: np.ndarray | None = None
    iterations: int = 0
    residual: float = math.nan
    error_estimate: float | None = None
    observables: dict[str, float] = field(default_factory=dict)
    data: dict[str, Any] = field(default_factory=dict)

    @property
    def u(self) -> np.ndarray:
        return np.append(self.y, self.p)


@dataclass(frozen=True, eq=False)
class CurveEvent:
    """A fold or a sign change of an observable, located on the curve.

    Attributes
    ----------
    kind : str
        :data:`FOLD` or the observable's name.
    index : int
        It lies between points ``index`` and ``index + 1``.
    location : Extrapolation or None
        The parameter value at each resolution and extrapolated, with its error
        estimate; None if it could not be located.
    direction : int
        +1 if the observable (or, at a fold, dp/ds) goes from negative to positive along the curve.
    point : CurvePoint or None
        The point at the event, at the first resolution.
    resolved : bool
        Whether the error estimate meets ``tol`` (times ``max(1, abs(p))``).
    message : str
    """

    kind: str
    index: int
    location: Extrapolation | None
    direction: int
    point: CurvePoint | None
    resolved: bool
    message: str

    @property
    def parameter(self) -> float:
        return math.nan if self.location is None else self.location.value

    @property
    def error_estimate(self) -> float:
        return math.inf if self.location is None else self.location.error_estimate


@dataclass(eq=False)
class Curve:
    """The result of :func:`continue_curve`."""

    points: list[CurvePoint]
    events: list[CurveEvent]
    samples: list[CurvePoint]
    status: Outcome
    message: str
    #: The name the stop rule gave (status STOPPED), else "".
    reason: str = ""
    #: Indices of the points whose error estimate misses tol at the most modes.
    unresolved: list[int] = field(default_factory=list)
