# The public names of ``saltation.report``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._document import Figure, ReportDocument
from ._format import fmt, fmt_dev
from ._html import render_markdown, render_page
from ._section import ReportOutput, Section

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
