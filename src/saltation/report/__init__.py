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

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
