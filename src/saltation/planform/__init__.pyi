# The public names of ``saltation.planform``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._figures import animate_planform, planform_figure, plot_top_view, stability_region_figure
from ._gain import PlanformGain
from ._measure import StructurePeak, coarsening_rate, count_defects, straightness, structure_peak
from ._result import PlanformResult
from ._run import simulate_planform
from ._scheme import PlanformETDRK4
from ._transverse import (
    TransverseStability,
    stability_region,
    transverse_boundary,
    transverse_spectrum,
    transverse_stability,
)

__all__ = [
    "simulate_planform",
    "PlanformResult",
    "PlanformETDRK4",
    "transverse_stability",
    "TransverseStability",
    "transverse_boundary",
    "transverse_spectrum",
    "stability_region",
    "planform_figure",
    "animate_planform",
    "stability_region_figure",
    "plot_top_view",
    "structure_peak",
    "StructurePeak",
    "count_defects",
    "straightness",
    "coarsening_rate",
    "PlanformGain",
]
