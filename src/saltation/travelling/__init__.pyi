# The public names of ``saltation.travelling``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._bloch import bloch_stability
from ._branch import EVENTS, PARAMETERS, Branch, BranchEvent
from ._continuation import continue_branch
from ._drift import DriftPoint, DriftResult, drift_reversal
from ._eckhaus import EckhausEdges, eckhaus_boundary, eckhaus_curve
from ._fixed_point import ComovingProblem, TravellingRipple, TravellingRippleError, refine, resolution_error
from ._result import BlochStability
from ._solve import travelling_ripple

__all__ = [
    "travelling_ripple",
    "TravellingRipple",
    "TravellingRippleError",
    "continue_branch",
    "Branch",
    "BranchEvent",
    "PARAMETERS",
    "EVENTS",
    "bloch_stability",
    "BlochStability",
    "eckhaus_boundary",
    "EckhausEdges",
    "eckhaus_curve",
    "drift_reversal",
    "DriftResult",
    "DriftPoint",
    "refine",
    "resolution_error",
    "ComovingProblem",
]
