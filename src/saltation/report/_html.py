"""Markdown to HTML with markdown-it-py: the report's page, its anchors and table of contents.

The parser is CommonMark with pipe tables and raw HTML switched off (text is
never markup by accident). Headings get ids from their text (mdit-py-plugins'
anchors, with an ASCII slug); table cells that hold one number get
``class="num"`` (right-aligned, tabular figures); a paragraph that is one of the
document's figures becomes a ``<figure>`` with the image embedded as a data URI
and the italic paragraph under it as its ``<figcaption>``. The page itself is
the Jinja2 template ``templates/report.html.j2``.
"""

from __future__ import annotations

import base64
import html
import re
import unicodedata
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any, cast

if TYPE_CHECKING:
    from markdown_it import MarkdownIt
    from markdown_it.renderer import RendererHTML
    from markdown_it.rules_core import StateCore
    from markdown_it.token import Token

    from ._document import Figure

__all__ = ["markdown_parser", "render_markdown", "render_page", "shift_headings", "slugify", "table_of_contents"]

#: Heading levels listed in the page's table of contents.
TOC_LEVELS = (2, 3)
#: A table cell that is one number (or the missing-value dash): set right-aligned.
_NUMBER = re.compile(r"^[−+-]?(\d+\.?\d*|\.\d+)([eE][−+-]?\d+)?$|^—$")
#: Image types the page can embed, by file suffix.
_MIME = {".png": "image/png", ".svg": "image/svg+xml", ".jpg": "image/jpeg", ".jpeg": "image/jpeg"}


def slugify(text: str) -> str:
    """A heading's anchor: its letters and digits in ASCII, lower case, joined by hyphens ("section" if none).

    Accents are dropped ("é" gives "e"); a character with no ASCII form (a dash, a
    Greek letter) separates words.
    """
    chars = (c if c.isascii() else " " for c in unicodedata.normalize("NFKD", text) if not unicodedata.combining(c))
    return re.sub(r"[^a-z0-9]+", "-", "".join(chars).lower()).strip("-") or "section"


def markdown_parser() -> MarkdownIt:
    """The report's Markdown parser: CommonMark, pipe tables, no raw HTML, heading anchors, number cells."""
    from markdown_it import MarkdownIt
    from mdit_py_plugins.anchors import anchors_plugin

    md = MarkdownIt("commonmark", {"html": False}).enable("table")
    md.use(anchors_plugin, min_level=1, max_level=6, slug_func=slugify)
    md.core.ruler.push("number_cells", _number_cells)
    md.core.ruler.push("figures", _figures)
    return md


def render_markdown(text: str) -> str:
    """``text`` (Markdown) as an HTML fragment, as the report's page renders it (figures not embedded)."""
    return markdown_parser().render(text)


def _inline_text(token: Token) -> str:
    """The plain text of an inline token (its text and code, without the marks)."""
    return "".join(c.content for c in token.children or () if c.type in ("text", "code_inline"))


def _number_cells(state: StateCore) -> None:
    tokens = state.tokens
    for i, tok in enumerate(tokens[:-1]):
        if tok.type == "td_open" and _NUMBER.match(tokens[i + 1].content.replace(" ", "")):
            tok.attrSet("class", "num")


def _figure_html(state: StateCore, figure: Figure, caption: Token | None) -> str:
    e = html.escape
    suffix = figure.path.suffix.lower()
    mime = _MIME.get(suffix)
    if mime is None:
        raise ValueError(f"figure must be one of {', '.join(_MIME)}; got {str(figure.path)!r}")
    data = base64.b64encode(figure.path.read_bytes()).decode("ascii")
    label = f"<strong>{e(figure.title)}.</strong>" if caption is not None else f"<strong>{e(figure.title)}</strong>"
    if caption is not None:
        # The caption's own Markdown, without the italics that mark it as a caption.
        inner = (caption.children or [])[1:-1]
        renderer = cast("RendererHTML", state.md.renderer)
        label += " " + renderer.renderInline(inner, state.md.options, state.env)
    return (
        f'<figure><img alt="{e(figure.title)}" src="data:{mime};base64,{data}"/>'
        f"<figcaption>{label}</figcaption></figure>\n"
    )


def _is_caption(tokens: list[Token], i: int) -> bool:
    """Whether tokens[i:i+3] are a paragraph that is one italic span (a figure's caption)."""
    if i + 2 >= len(tokens) or tokens[i].type != "paragraph_open":
        return False
    children = tokens[i + 1].children or []
    return (
        len(children) >= 2
        and children[0].type == "em_open"
        and children[-1].type == "em_close"
        and all(c.level >= 1 for c in children[1:-1])
    )


def _figures(state: StateCore) -> None:
    """Replace each of the document's figure paragraphs (and the caption under it) by a ``<figure>``."""
    from markdown_it.token import Token

    # Figures by image address, each list in document order (one file may be shown twice).
    figures: dict[str, list[Figure]] = state.env.get("figures", {})
    if not figures:
        return
    out: list[Token] = []
    tokens = state.tokens
    i = 0
    while i < len(tokens):
        tok = tokens[i]
        children = tokens[i + 1].children if tok.type == "paragraph_open" and i + 1 < len(tokens) else None
        image = children[0] if children and len(children) == 1 and children[0].type == "image" else None
        waiting = figures.get(str(image.attrGet("src")), []) if image is not None else []
        figure = waiting.pop(0) if waiting else None
        if figure is None:
            out.append(tok)
            i += 1
            continue
        caption = None
        if figure.caption and _is_caption(tokens, i + 3):
            caption = tokens[i + 4]
        block = Token("html_block", "", 0, content=_figure_html(state, figure, caption), block=True)
        block.map = tok.map
        out.append(block)
        i += 3 + (3 if caption is not None else 0)
    state.tokens = out


def table_of_contents(tokens: Sequence[Token], levels: Sequence[int] = TOC_LEVELS) -> list[dict[str, Any]]:
    """The headings of ``levels`` as ``[{"id", "text", "children": [...]}]`` (the second level under the first)."""
    top, sub = levels[0], levels[1] if len(levels) > 1 else None
    toc: list[dict[str, Any]] = []
    for i, tok in enumerate(tokens):
        if tok.type != "heading_open" or not tok.attrGet("id"):
            continue
        level = int(tok.tag[1])
        entry = {"id": str(tok.attrGet("id")), "text": _inline_text(tokens[i + 1]), "children": []}
        if level == top:
            toc.append(entry)
        elif level == sub and toc:
            toc[-1]["children"].append(entry)
    return toc


def shift_headings(text: str, shift: int, *, drop_title: bool = False) -> str:
    """``text`` (Markdown) with its headings ``shift`` levels deeper (at most 6), as ATX headings.

    ``drop_title``: leave out a level-1 heading that opens the text. Headings are
    found by the parser (so a ``#`` in a code block or a table stays as it is).
    """
    lines = text.split("\n")
    tokens = markdown_parser().parse(text)
    edits: dict[int, tuple[int, str | None]] = {}  # first line -> (lines replaced, new text or None)
    for n, tok in enumerate(tokens):
        if tok.type != "heading_open" or tok.level != 0 or tok.map is None:
            continue
        start, end = tok.map
        level = int(tok.tag[1])
        if drop_title and n == 0 and level == 1:
            edits[start] = (end - start, None)
            continue
        if shift == 0 and tok.markup.startswith("#"):
            continue
        new = min(6, level + shift)
        edits[start] = (end - start, "#" * new + " " + tokens[n + 1].content.strip())
    out: list[str] = []
    i = 0
    while i < len(lines):
        if i in edits:
            count, new_text = edits[i]
            if new_text is not None:
                out.append(new_text)
            i += count
            continue
        out.append(lines[i])
        i += 1
    return "\n".join(out)


def render_page(markdown: str, title: str, figures: Sequence[Figure] = ()) -> str:
    """The standalone HTML page of ``markdown``: contents after the introduction, ``figures`` embedded.

    The introduction is what comes before the first level-2 heading; a level-1
    heading that opens the text is the page's visible title (else ``title`` is).
    """
    import jinja2
    from markupsafe import Markup

    md = markdown_parser()
    by_address: dict[str, list[Figure]] = {}
    for f in figures:
        by_address.setdefault(md.normalizeLink(f.relative), []).append(f)
    env: dict[str, Any] = {"figures": by_address}
    tokens = md.parse(markdown, env)
    first = next(
        (i for i, t in enumerate(tokens) if t.type == "heading_open" and t.tag == f"h{TOC_LEVELS[0]}"), len(tokens)
    )
    has_title = bool(tokens) and tokens[0].type == "heading_open" and tokens[0].tag == "h1"
    intro = md.renderer.render(tokens[:first], md.options, env)
    body = md.renderer.render(tokens[first:], md.options, env)
    loader = jinja2.PackageLoader("saltation.report", "templates")
    jenv = jinja2.Environment(loader=loader, autoescape=True, undefined=jinja2.StrictUndefined)
    return jenv.get_template("report.html.j2").render(
        title=title,
        show_title=not has_title,
        toc=table_of_contents(tokens),
        # markdown-it's output is HTML already, and its input can hold no raw HTML (switched off)
        intro=Markup(intro),
        body=Markup(body),
    )
