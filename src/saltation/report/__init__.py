"""Report documents: built block by block, written as Markdown and as a standalone HTML page.

:class:`ReportDocument` holds headings, paragraphs, tables, lists, figures and
Markdown texts; :meth:`~ReportDocument.markdown` writes them as CommonMark with
pipe tables, and :meth:`~ReportDocument.html` renders that Markdown with
markdown-it-py into the page of the template ``templates/report.html.j2``
(anchors from the headings, a table of contents, figures embedded with their
captions). :func:`escape` and :func:`code` put plain text into a block's
Markdown. ``saltation reproduce`` writes its report with it
(:mod:`saltation.reproduce`).

A report is made of :class:`Section` s: each lists the tasks its numbers come
from and renders them from the store into the document and, through
:class:`ReportOutput`, into the output folder (figures drawn only when what they
show changed). :func:`fmt` and :func:`fmt_dev` print numbers as the tables do.

Example
-------
>>> from saltation.report import ReportDocument, code
>>> doc = ReportDocument()
>>> doc.h(2, "Run")
>>> doc.list([f"{code('saltation reproduce')} writes the report", "its tables come from the dataset"], ordered=True)
>>> print(doc.markdown())
## Run
<BLANKLINE>
1. `saltation reproduce` writes the report
2. its tables come from the dataset
<BLANKLINE>
"""

from __future__ import annotations

from ._document import Figure, ReportDocument, code, escape
from ._format import DEVIATION_DIGITS, DIGITS, fmt, fmt_dev
from ._html import markdown_parser, render_markdown, render_page, shift_headings, slugify, table_of_contents
from ._section import FIGURE_MANIFEST, ReportOutput, Section, digest

__all__ = [
    "DEVIATION_DIGITS",
    "DIGITS",
    "FIGURE_MANIFEST",
    "Figure",
    "ReportDocument",
    "ReportOutput",
    "Section",
    "code",
    "digest",
    "escape",
    "fmt",
    "fmt_dev",
    "markdown_parser",
    "render_markdown",
    "render_page",
    "shift_headings",
    "slugify",
    "table_of_contents",
]
