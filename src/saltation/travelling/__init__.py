"""Travelling ripples of the full model: Newton, continuation and Floquet–Bloch stability."""

from __future__ import annotations

from .._ripple import (
    ERROR_FLOOR,
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    NewtonStatus,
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
from ._bloch import bloch_matrices, bloch_stability
from ._branch import EVENTS, PARAMETERS, Branch, BranchEvent, BranchStatus, branch_to_dataset
from ._continuation import continue_branch
from ._drift import DriftPoint, DriftResult, DriftStatus, drift_reversal
from ._eckhaus import EckhausEdges, EckhausStatus, eckhaus_boundary, eckhaus_curve
from ._result import BlochStability, ripple_dataset
from ._solve import travelling_ripple

__all__ = [
    "ripple_dataset",
    "PARAMETERS",
    "EVENTS",
    "BlochStability",
    "Branch",
    "BranchEvent",
    "BranchStatus",
    "DriftPoint",
    "DriftResult",
    "DriftStatus",
    "drift_reversal",
    "EckhausEdges",
    "EckhausStatus",
    "bloch_matrices",
    "eckhaus_boundary",
    "eckhaus_curve",
    "bloch_stability",
    "branch_to_dataset",
    "continue_branch",
    "ComovingProblem",
    "LandingState",
    "NewtonOutcome",
    "landing_sensitivity_coefficients",
    "pack_unknowns",
    "real_rows",
    "unpack_unknowns",
    "NewtonStatus",
    "TravellingRipple",
    "TravellingRippleError",
    "travelling_ripple",
    "DEFAULT_ACCURACY",
    "ERROR_FLOOR",
    "refine",
    "resolution_error",
]
