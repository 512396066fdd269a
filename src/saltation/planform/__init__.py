"""Ripples in two dimensions: the 2D continuum model, its measurements and transverse stability.

* :func:`simulate_planform`: :math:`h_t = \\nabla^2 h + J(\\partial\\xi/\\partial x - 1)`
  with grains hopping along the wind within each row, for any saltation model,
  by the 1D simulator's exponential integrator [KBH eqs. 8, 20];
* measurements: structure-factor wavelength and orientation, drift velocity,
  crest defects, straightness, coarsening;
* :func:`transverse_stability`: Floquet–Bloch spectrum of the straight travelling
  ripple against perturbations :math:`e^{i\\mu x + i\\ell y} p(x)`.
"""

from __future__ import annotations

from ._figures import (
    animate_planform,
    defects_figure,
    fields_figure,
    planform_figure,
    plot_series,
    plot_stability_region,
    plot_top_view,
    plot_wind_profile,
    save_planform_animation,
    stability_region_figure,
    wavelength_figure,
)
from ._gain import GAIN_METHODS, PlanformGain
from ._layout import (
    coefficients_from_grid,
    coefficients_from_rows,
    grid_from_coefficients,
    mean_square,
    rows_from_coefficients,
    x_wavenumbers,
    y_wavenumbers,
)
from ._measure import StructurePeak, coarsening_rate, count_defects, crest_skeleton, straightness, structure_peak
from ._result import FILE_KIND, SERIES, PlanformResult, PlanformStatus
from ._run import DEFAULT_T_END, PLANFORM_INITS, planform_initial, simulate_planform
from ._scheme import PlanformETDRK4, PlanformStepError
from ._transverse import (
    TransverseStability,
    ell_grid,
    stability_region,
    transverse_boundary,
    transverse_spectrum,
    transverse_stability,
)

__all__ = [
    "DEFAULT_T_END",
    "FILE_KIND",
    "animate_planform",
    "defects_figure",
    "fields_figure",
    "planform_figure",
    "plot_series",
    "plot_stability_region",
    "plot_top_view",
    "plot_wind_profile",
    "save_planform_animation",
    "stability_region",
    "stability_region_figure",
    "wavelength_figure",
    "GAIN_METHODS",
    "PLANFORM_INITS",
    "SERIES",
    "PlanformETDRK4",
    "PlanformGain",
    "PlanformResult",
    "PlanformStatus",
    "PlanformStepError",
    "StructurePeak",
    "TransverseStability",
    "coarsening_rate",
    "coefficients_from_grid",
    "coefficients_from_rows",
    "count_defects",
    "crest_skeleton",
    "ell_grid",
    "grid_from_coefficients",
    "mean_square",
    "planform_initial",
    "rows_from_coefficients",
    "simulate_planform",
    "straightness",
    "structure_peak",
    "transverse_boundary",
    "transverse_spectrum",
    "transverse_stability",
    "x_wavenumbers",
    "y_wavenumbers",
]
