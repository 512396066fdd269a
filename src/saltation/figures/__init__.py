"""Figures. Plot functions take ``ax=`` and return it; none calls ``plt.show()``.

Figures are built with :class:`matplotlib.figure.Figure` directly, not through
pyplot, so no global figure registry fills up in long sweeps or tests.
"""

from __future__ import annotations

from ._captions import FIGURE_CAPTIONS, FigureCaption, figure_caption
from ._common import new_figure, save_figure
from ._drift import plot_drift
from ._paper import (
    figure6,
    jk_curves,
    jk_diagram,
    paper_figures,
    plot_a11_sides,
    plot_jk_diagram,
    plot_sweep_quantity,
    save_paper_figures,
)
from ._simulation import (
    animate_simulation,
    plot_final_profile,
    plot_kymograph,
    save_simulation_animation,
    simulation_figure,
)
from ._stability import plot_frequency, plot_growth_map, plot_growth_rate, plot_neutral_curve, stability_diagram
from ._travelling import branch_figure, plot_branch_profiles, plot_eckhaus_diagram, travelling_diagram

__all__ = [
    "new_figure",
    "plot_drift",
    "plot_final_profile",
    "plot_growth_rate",
    "plot_kymograph",
    "plot_neutral_curve",
    "save_figure",
    "simulation_figure",
    "stability_diagram",
]
__all__ += [
    "figure6",
    "jk_curves",
    "jk_diagram",
    "paper_figures",
    "plot_a11_sides",
    "plot_jk_diagram",
    "plot_sweep_quantity",
]
__all__ += [
    "save_paper_figures",
    "animate_simulation",
    "save_simulation_animation",
    "plot_frequency",
    "plot_growth_map",
]
__all__ += ["branch_figure", "plot_branch_profiles", "plot_eckhaus_diagram", "travelling_diagram"]
__all__ += ["FIGURE_CAPTIONS", "FigureCaption", "figure_caption"]
