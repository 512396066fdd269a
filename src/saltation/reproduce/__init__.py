"""The paper's numerical study in one call: sweeps, theory, figures and report [KBH Sec. V].

:func:`reproduce` runs both saltation relations at the paper's fluxes with wave
numbers spanning each unstable band (time integration to steady state from a
sinusoid, cross-checked against the travelling-ripple solver), adds the weakly
nonlinear expansions, draws Figures 2–6 and the J–k stability diagram and writes
a Markdown and an HTML report that sets the paper's printed values
(:func:`printed_values`, package data) beside the program's. ``saltation
reproduce`` is its command line.
"""

from __future__ import annotations

from ._data import PrintedNumber, PrintedProvenance, PrintedValues, errata_text, printed_values
from ._printed import PrintedExpansion, PrintedTerm, find_paper, printed_expansions, read_paper
from ._report import (
    SECTIONS,
    ReportContext,
    ReportDocument,
    ReportSection,
    deviation_orders,
    fmt,
    register_section,
    write_report,
)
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
    "SECTIONS",
    "ReportContext",
    "ReportDocument",
    "ReportSection",
    "errata_text",
    "fmt",
    "register_section",
    "PAPER_FLUXES",
    "QUICK_FLUXES",
    "PrintedExpansion",
    "PrintedNumber",
    "PrintedProvenance",
    "PrintedTerm",
    "PrintedValues",
    "Reproduction",
    "check_outputs",
    "deviation_orders",
    "eckhaus_grid",
    "find_paper",
    "points_grid",
    "printed_expansions",
    "printed_values",
    "read_paper",
    "reproduce",
    "theory_at_points",
    "write_report",
]

# The 2D model's section ("Ripples in two dimensions", saltation.planform) joins the report before the errata.
from ..planform import register_report_section as _register_planform_section

_register_planform_section()

# The laws' drift in physical units beside the field speeds (saltation.field) joins it, before the errata too.
from ..field import register_report_section as _register_field_section  # noqa: E402

_register_field_section()
