"""The paper's numerical study in one call: sweeps, theory, figures and report [KBH Sec. V].

:func:`reproduce` runs both saltation relations at the paper's fluxes with wave
numbers spanning each unstable band (time integration to steady state from a
sinusoid, cross-checked against the travelling-ripple solver), adds the weakly
nonlinear expansions, draws Figures 2–6 and the J–k stability diagram and writes
a Markdown and an HTML report. ``saltation reproduce`` is its command line.
"""

from __future__ import annotations

from ._printed import PrintedExpansion, find_paper, printed_expansions
from ._report import deviation_orders, write_report
from ._study import (
    PAPER_FLUXES,
    QUICK_FLUXES,
    Reproduction,
    check_outputs,
    eckhaus_grid,
    points_grid,
    reproduce,
    theory_at_points,
)

__all__ = [
    "PAPER_FLUXES",
    "QUICK_FLUXES",
    "PrintedExpansion",
    "Reproduction",
    "check_outputs",
    "deviation_orders",
    "eckhaus_grid",
    "find_paper",
    "points_grid",
    "printed_expansions",
    "reproduce",
    "theory_at_points",
    "write_report",
]
