"""Figures. Plot functions take ``ax=`` and return it; none calls ``plt.show()``.

Figures are built with :class:`matplotlib.figure.Figure` directly, not through
pyplot, so no global figure registry fills up in long sweeps or tests.
"""

from __future__ import annotations

from ._common import new_figure, save_figure
from ._stability import plot_growth_rate, plot_neutral_curve, stability_diagram

__all__ = ["new_figure", "plot_growth_rate", "plot_neutral_curve", "save_figure", "stability_diagram"]
