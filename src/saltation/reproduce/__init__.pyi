# The public names of ``saltation.reproduce``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._data import PrintedNumber, PrintedValues, errata_text, printed_values
from ._printed import find_paper, read_paper
from ._sections import SECTIONS, section_names
from ._study import Reproduction, reproduce, select_sections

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
