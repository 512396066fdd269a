# The public names of ``saltation.figures``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._captions import FIGURE_CAPTIONS as FIGURE_CAPTIONS
from ._captions import FigureCaption as FigureCaption
from ._captions import figure_caption as figure_caption
from ._common import new_figure as new_figure
from ._common import save_figure
from ._drift import plot_drift
from ._paper import figure6, paper_figures, plot_jk_diagram, save_paper_figures
from ._paper import jk_curves as jk_curves
from ._paper import jk_diagram as jk_diagram
from ._paper import plot_a11_sides as plot_a11_sides
from ._paper import plot_sweep_quantity as plot_sweep_quantity
from ._simulation import animate_simulation, plot_final_profile, plot_kymograph, simulation_figure
from ._simulation import save_simulation_animation as save_simulation_animation
from ._stability import (
    plot_frequency,
    plot_growth_map,
    plot_growth_rate,
    plot_neutral_curve,
    stability_diagram,
)
from ._travelling import branch_figure, plot_branch_profiles, plot_eckhaus_diagram, travelling_diagram

__all__ = [
    "plot_drift",
    "plot_final_profile",
    "plot_growth_rate",
    "plot_kymograph",
    "plot_neutral_curve",
    "save_figure",
    "simulation_figure",
    "stability_diagram",
    "figure6",
    "plot_jk_diagram",
    "paper_figures",
    "save_paper_figures",
    "animate_simulation",
    "plot_frequency",
    "plot_growth_map",
    "branch_figure",
    "plot_branch_profiles",
    "plot_eckhaus_diagram",
    "travelling_diagram",
]
