"""A report as a list of blocks, written out as Markdown.

:class:`ReportDocument` collects headings, paragraphs, tables, lists, figures
and whole Markdown texts. Its Markdown (:meth:`ReportDocument.markdown`) is the
one source of both outputs: the HTML page (:meth:`ReportDocument.html`) is that
Markdown rendered by markdown-it-py, with the figures embedded.

Text handed to :meth:`~ReportDocument.p`, :meth:`~ReportDocument.table`,
:meth:`~ReportDocument.list` and :meth:`~ReportDocument.h` is Markdown (so
```code``` and ``**bold**`` work); text that must appear as typed (a TeX
expression, a file name with ``*`` or ``_``) goes through :func:`escape` or
:func:`code` first. Figure titles and captions are plain text and are escaped
here.
"""

from __future__ import annotations

import builtins
import re
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["Figure", "ReportDocument", "code", "escape"]

# Every ASCII punctuation character may be backslash-escaped in CommonMark; these are the ones that
# open or close inline markup anywhere in a line (emphasis, code, links, autolinks, table cells).
_SPECIAL = re.compile(r"([\\`*_\[\]<>|~])|&(?=#?\w+;)")
# The start of a line that would open a block of its own: a list item, a rule, a heading, a quote.
_BLOCK_START = re.compile(r"^(?:(\d+)([.)])(?=\s|$)|([-+>]|#(?=[\s#]|$)))")


def escape(text: str) -> str:
    """``text`` as Markdown that renders as ``text`` itself: markup characters backslash-escaped.

    Newlines become spaces (a block's text is one line of Markdown), and the
    spaces at either end, which Markdown drops, are dropped.
    """
    one_line = " ".join(str(text).split("\n")).strip()
    out = _SPECIAL.sub(lambda m: "\\" + m.group(0), one_line)
    # "1. " or "- " at the start would make a list; "1\. " and "\- " do not.
    return _BLOCK_START.sub(_escape_start, out, count=1)


def _escape_start(m: re.Match[str]) -> str:
    if m.group(1) is not None:
        return f"{m.group(1)}\\{m.group(2)}"
    return f"\\{m.group(3)}"


def code(text: str) -> str:
    """``text`` as a Markdown code span, fenced with more backticks than it holds in a row."""
    text = " ".join(str(text).split("\n"))
    longest = max((len(run) for run in re.findall(r"`+", text)), default=0)
    fence = "`" * (longest + 1)
    # A span that starts or ends with a backtick, or is all spaces, needs a space inside the fence.
    pad = " " if text[:1] == "`" or text[-1:] == "`" or not text.strip() else ""
    return f"{fence}{pad}{text}{pad}{fence}"


def _cell(text: str) -> str:
    # A "|" inside a cell would end it, and a newline the row: escaped and joined.
    return " ".join(str(text).split("\n")).replace("|", "\\|")


@dataclass(frozen=True)
class Figure:
    """A figure of a report: its title, the image file, its path as written in the Markdown, its caption."""

    title: str
    path: Path
    relative: str
    caption: str = ""

    def markdown(self) -> str:
        """The image and, under it, the caption in italics (both escaped: they are plain text)."""
        # A path with spaces or brackets is written in angle brackets, which CommonMark reads whole.
        target = f"<{self.relative}>" if re.search(r"[\s()<>]", self.relative) else self.relative
        out = f"![{escape(self.title)}]({target})"
        if self.caption:
            out += f"\n\n*{escape(self.caption)}*"
        return out


class ReportDocument:
    """A report as blocks (headings, paragraphs, tables, lists, figures, Markdown texts).

    Build it with :meth:`h`, :meth:`p`, :meth:`table`, :meth:`list`,
    :meth:`image` (alias :meth:`figure`) and :meth:`markdown_text`; write it with
    :meth:`markdown` and :meth:`html`.

    Attributes
    ----------
    blocks : list of tuple
        ``("h", level, text)``, ``("p", text)``, ``("table", header, rows)``,
        ``("list", items, ordered)``, ``("img", Figure)``, ``("md", text)``, in order.
    """

    def __init__(self) -> None:
        self.blocks: builtins.list[tuple] = []

    # ----------------------------------------------------------- building
    def h(self, level: int, text: str) -> None:
        """A heading of ``level`` 1–6 (2 and 3 appear in the HTML page's table of contents)."""
        if isinstance(level, bool) or not isinstance(level, int) or not 1 <= level <= 6:
            raise ValueError(f"level must be an integer from 1 to 6; got {level!r}")
        self.blocks.append(("h", level, " ".join(str(text).split())))

    def p(self, text: str) -> None:
        """A paragraph (Markdown inline text)."""
        self.blocks.append(("p", str(text)))

    def table(self, header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
        """A table: ``header`` cells and rows of cells (Markdown inline text); every row as long as the header."""
        header = [str(c) for c in header]
        if not header:
            raise ValueError("header must name at least one column; got none")
        rows = [[str(c) for c in r] for r in rows]
        for i, r in enumerate(rows):
            if len(r) != len(header):
                raise ValueError(f"rows[{i}] must have {len(header)} cells, as the header; got {len(r)}")
        self.blocks.append(("table", header, rows))

    def list(self, items: Iterable[str], *, ordered: bool = False) -> None:
        """A bulleted list (``ordered=True``: numbered 1, 2, ...) of Markdown inline items."""
        self.blocks.append(("list", [str(i) for i in items], bool(ordered)))

    def image(self, title: str, path: Path, relative: str, caption: str = "") -> None:
        """A figure: the image file ``path``, written as ``relative`` in the Markdown, and its caption.

        ``title`` and ``caption`` are plain text. The HTML page embeds the file
        (read when the page is written).
        """
        self.blocks.append(("img", Figure(str(title), Path(path), str(relative), str(caption))))

    #: The same as :meth:`image`.
    figure = image

    def markdown_text(self, text: str, *, shift: int = 0, drop_title: bool = False) -> None:
        """Add a Markdown text as it is, its headings ``shift`` levels deeper (at most level 6).

        ``drop_title``: leave out a level-1 heading that opens the text (the
        heading of the section it is put in stands for it).
        """
        from ._html import shift_headings

        if isinstance(shift, bool) or not isinstance(shift, int) or shift < 0:
            raise ValueError(f"shift must be a non-negative integer; got {shift!r}")
        self.blocks.append(("md", shift_headings(str(text), shift, drop_title=drop_title)))

    # ------------------------------------------------------------ writing
    def markdown(self) -> str:
        """The report as Markdown (CommonMark with pipe tables)."""
        out: list[str] = []
        for b in self.blocks:
            kind = b[0]
            if kind == "h":
                out.append("#" * b[1] + " " + b[2])
            elif kind == "p":
                out.append(" ".join(b[1].split("\n")))
            elif kind == "table":
                out.append("| " + " | ".join(_cell(c) for c in b[1]) + " |")
                out.append("|" + "|".join("---" for _ in b[1]) + "|")
                out.extend("| " + " | ".join(_cell(c) for c in r) + " |" for r in b[2])
            elif kind == "list":
                out.extend((f"{n}. " if b[2] else "- ") + " ".join(item.split("\n")) for n, item in enumerate(b[1], 1))
            elif kind == "img":
                out.append(b[1].markdown())
            elif kind == "md":
                out.append(b[1].strip("\n"))
            out.append("")
        return "\n".join(out)

    def figures(self) -> builtins.list[Figure]:
        """The figures, in order."""
        return [b[1] for b in self.blocks if b[0] == "img"]

    def html(self, title: str) -> str:
        """The standalone page: the Markdown rendered, figures embedded, a table of contents (the template's)."""
        from ._html import render_page

        return render_page(self.markdown(), title, self.figures())
