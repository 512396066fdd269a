"""The travelling ripple as a fixed point of the comoving problem, solved by Newton from a given start.

Below the simulator: nothing here runs a simulation. The simulator's steady check
(:func:`saltation.simulation.check_steady`) solves the fixed point from the simulated
state with :func:`solve_ripple`; :func:`saltation.travelling.travelling_ripple`, above
the simulator, finds a start where none is given (the onset continuation, the branch
from the neutral curve, a short simulation) and hands it to the same solver. The
public names are those of :mod:`saltation.travelling`.
"""

from __future__ import annotations

from ._comoving import (
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    amplitude_free,
    landing_sensitivity_coefficients,
    pack_unknowns,
    real_rows,
    standard_free,
    unpack_unknowns,
)
from ._newton import (
    FLAT_AMPLITUDE,
    NEWTON_MAX_ITERATIONS,
    NEWTON_TOL,
    TravellingRippleError,
    failure_message,
    guess_vector,
    newton,
    solve_from_guess,
)
from ._resolution import (
    ADAPTIVE_MAX_MODES,
    ADAPTIVE_START_MODES,
    ERROR_FLOOR,
    RippleStart,
    refine,
    resolution_error,
    solve_ripple,
)
from ._result import TravellingRipple, html_table

__all__ = [
    "ADAPTIVE_MAX_MODES",
    "ADAPTIVE_START_MODES",
    "ERROR_FLOOR",
    "FLAT_AMPLITUDE",
    "NEWTON_MAX_ITERATIONS",
    "NEWTON_TOL",
    "ComovingProblem",
    "LandingState",
    "NewtonOutcome",
    "RippleStart",
    "TravellingRipple",
    "TravellingRippleError",
    "amplitude_free",
    "failure_message",
    "guess_vector",
    "html_table",
    "landing_sensitivity_coefficients",
    "newton",
    "pack_unknowns",
    "real_rows",
    "refine",
    "resolution_error",
    "solve_from_guess",
    "solve_ripple",
    "standard_free",
    "unpack_unknowns",
]
