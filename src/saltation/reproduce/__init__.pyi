# The public names of ``saltation.reproduce``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._data import PrintedNumber, PrintedValues, errata_text, printed_values
from ._data import PrintedProvenance as PrintedProvenance
from ._printed import PrintedExpansion as PrintedExpansion
from ._printed import PrintedTerm as PrintedTerm
from ._printed import find_paper, read_paper
from ._printed import printed_expansions as printed_expansions
from ._report import RunStage as RunStage
from ._report import write_report as write_report
from ._sections import SECTIONS, section_names

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._study import PAPER_FLUXES as PAPER_FLUXES
from ._study import QUICK_FLUXES as QUICK_FLUXES
from ._study import Reproduction, reproduce, select_sections
from ._study import check_outputs as check_outputs
from ._study import eckhaus_grid as eckhaus_grid
from ._study import points_grid as points_grid
from ._study import process_start as process_start
from ._study import stored_quick as stored_quick
from ._study import theory_at_points as theory_at_points
from .sections.paper import PAPER_SECTION as PAPER_SECTION
from .sections.paper import deviation_orders as deviation_orders
from .sections.paper import numerics as numerics
from .sections.paper import paper_tasks as paper_tasks
from .sections.paper import render_paper as render_paper

__all__ = [
    "reproduce",
    "Reproduction",
    "SECTIONS",
    "section_names",
    "select_sections",
    "printed_values",
    "PrintedValues",
    "PrintedNumber",
    "read_paper",
    "find_paper",
    "errata_text",
]
