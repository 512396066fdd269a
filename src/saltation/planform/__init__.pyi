# The public names of ``saltation.planform``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._figures import animate_planform, planform_figure, plot_top_view, stability_region_figure
from ._figures import defects_figure as defects_figure
from ._figures import fields_figure as fields_figure
from ._figures import plot_series as plot_series
from ._figures import plot_stability_region as plot_stability_region
from ._figures import plot_wind_profile as plot_wind_profile
from ._figures import save_planform_animation as save_planform_animation
from ._figures import wavelength_figure as wavelength_figure
from ._gain import GAIN_METHODS as GAIN_METHODS
from ._gain import PlanformGain
from ._layout import coefficients_from_grid as coefficients_from_grid
from ._layout import coefficients_from_rows as coefficients_from_rows
from ._layout import grid_from_coefficients as grid_from_coefficients
from ._layout import mean_square as mean_square
from ._layout import rows_from_coefficients as rows_from_coefficients
from ._layout import x_wavenumbers as x_wavenumbers
from ._layout import y_wavenumbers as y_wavenumbers
from ._measure import StructurePeak, coarsening_rate, count_defects, straightness, structure_peak
from ._measure import crest_skeleton as crest_skeleton
from ._result import FILE_KIND as FILE_KIND
from ._result import SERIES as SERIES
from ._result import PlanformResult

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._run import DEFAULT_T_END as DEFAULT_T_END
from ._run import PLANFORM_INITS as PLANFORM_INITS
from ._run import planform_initial as planform_initial
from ._run import simulate_planform
from ._scheme import PlanformETDRK4
from ._scheme import PlanformStepError as PlanformStepError
from ._transverse import (
    TransverseStability,
    stability_region,
    transverse_boundary,
    transverse_spectrum,
    transverse_stability,
)
from ._transverse import ell_grid as ell_grid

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
