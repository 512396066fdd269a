# The public names of ``saltation.report``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._document import Figure, ReportDocument
from ._document import code as code
from ._document import escape as escape

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._format import DEVIATION_DIGITS as DEVIATION_DIGITS
from ._format import DIGITS as DIGITS
from ._format import fmt, fmt_dev
from ._html import markdown_parser as markdown_parser
from ._html import render_markdown, render_page
from ._html import shift_headings as shift_headings
from ._html import slugify as slugify
from ._html import table_of_contents as table_of_contents
from ._section import FIGURE_MANIFEST as FIGURE_MANIFEST
from ._section import ReportOutput, Section
from ._section import digest as digest

__all__ = [
    "ReportDocument",
    "Section",
    "Figure",
    "ReportOutput",
    "render_markdown",
    "render_page",
    "fmt",
    "fmt_dev",
]
