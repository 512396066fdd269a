"""The paper's numerical study in one call: tasks, a resumable store, figures and report [KBH Sec. V].

:func:`reproduce` computes the tasks of every section of :data:`SECTIONS` into a
resumable store (``out/sweeps``) on a local pool or a Dask cluster, then renders
the report from the store: both saltation relations at the paper's fluxes with
wave numbers spanning each unstable band (time integration to steady state from
a sinusoid, cross-checked against the travelling-ripple solver), the weakly
nonlinear expansions, Figures 2–6 and the J–k stability diagram, the 2D model,
the laws' drift in physical units and the lattice model, in a Markdown and an
HTML report that sets the paper's printed values (:func:`printed_values`,
package data) beside the program's. ``saltation reproduce`` is its command line.
The report's building blocks (sections, documents, number formats) are in
:mod:`saltation.report`.
"""

from __future__ import annotations

from ..report import ReportDocument
from ._data import PrintedNumber, PrintedProvenance, PrintedValues, errata_text, printed_values
from ._printed import PrintedExpansion, PrintedTerm, find_paper, printed_expansions, read_paper
from ._report import RunStage, write_report
from ._sections import SECTIONS, section_names
from ._study import (
    PAPER_FLUXES,
    QUICK_FLUXES,
    Reproduction,
    check_outputs,
    eckhaus_grid,
    points_grid,
    process_start,
    reproduce,
    select_sections,
    stored_quick,
    theory_at_points,
)
from .sections.paper import PAPER_SECTION, deviation_orders, numerics, paper_tasks, render_paper

__all__ = [
    "PAPER_FLUXES",
    "PAPER_SECTION",
    "QUICK_FLUXES",
    "SECTIONS",
    "PrintedExpansion",
    "PrintedNumber",
    "PrintedProvenance",
    "PrintedTerm",
    "PrintedValues",
    "ReportDocument",
    "Reproduction",
    "RunStage",
    "check_outputs",
    "deviation_orders",
    "eckhaus_grid",
    "errata_text",
    "find_paper",
    "numerics",
    "paper_tasks",
    "points_grid",
    "printed_expansions",
    "printed_values",
    "process_start",
    "read_paper",
    "render_paper",
    "reproduce",
    "section_names",
    "select_sections",
    "stored_quick",
    "theory_at_points",
    "write_report",
]
