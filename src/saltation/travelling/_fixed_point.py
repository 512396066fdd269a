"""The co-moving fixed point solved from a guess, which lives below the simulator (``saltation._ripple``)
so that the simulator's steady check can use it; ``saltation.travelling`` shows it beside the guess
finders, branches, drift and Bloch stability."""

from __future__ import annotations

from .._ripple import (
    ERROR_FLOOR,
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    TravellingRipple,
    TravellingRippleError,
    landing_sensitivity_coefficients,
    pack_unknowns,
    real_rows,
    refine,
    resolution_error,
    unpack_unknowns,
)
from ..diagnostics import DEFAULT_ACCURACY

__all__ = [
    "DEFAULT_ACCURACY",
    "ERROR_FLOOR",
    "ComovingProblem",
    "LandingState",
    "NewtonOutcome",
    "TravellingRipple",
    "TravellingRippleError",
    "landing_sensitivity_coefficients",
    "pack_unknowns",
    "real_rows",
    "refine",
    "resolution_error",
    "unpack_unknowns",
]
