# The public names of ``saltation.figures``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._common import new_figure, save_figure
from ._drift import plot_drift
from ._paper import figure6, paper_figures, plot_jk_diagram, save_paper_figures
from ._simulation import animate_simulation, plot_final_profile, plot_kymograph, simulation_figure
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
