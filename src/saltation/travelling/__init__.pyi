# The public names of ``saltation.travelling``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._bloch import bloch_matrices as bloch_matrices
from ._bloch import bloch_stability
from ._branch import EVENTS, PARAMETERS, Branch, BranchEvent
from ._branch import branch_to_dataset as branch_to_dataset
from ._continuation import continue_branch
from ._drift import DriftPoint, DriftResult, drift_reversal
from ._eckhaus import EckhausEdges, eckhaus_boundary, eckhaus_curve

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._fixed_point import DEFAULT_ACCURACY as DEFAULT_ACCURACY
from ._fixed_point import ERROR_FLOOR as ERROR_FLOOR
from ._fixed_point import ComovingProblem, TravellingRipple, TravellingRippleError, refine, resolution_error
from ._fixed_point import LandingState as LandingState
from ._fixed_point import NewtonOutcome as NewtonOutcome
from ._fixed_point import landing_sensitivity_coefficients as landing_sensitivity_coefficients
from ._fixed_point import pack_unknowns as pack_unknowns
from ._fixed_point import real_rows as real_rows
from ._fixed_point import unpack_unknowns as unpack_unknowns
from ._result import BlochStability
from ._result import ripple_dataset as ripple_dataset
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
