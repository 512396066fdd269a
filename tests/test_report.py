"""saltation.report: the document's Markdown, and its HTML from markdown-it-py (lists, tables, anchors, figures)."""

from __future__ import annotations

import html
import re
from html.parser import HTMLParser

import pytest
from hypothesis import given
from hypothesis import strategies as st

from saltation.report import ReportDocument, render_markdown
from saltation.report._document import code, escape
from saltation.report._html import markdown_parser, shift_headings, slugify
from saltation.reproduce import errata_text

VOID = {"img", "br", "hr", "meta", "link", "input"}


class _Tags(HTMLParser):
    """Every element closed, in order: the page is well formed."""

    def __init__(self) -> None:
        super().__init__()
        self.stack: list[str] = []
        self.ids: list[str] = []

    def handle_starttag(self, tag, attrs):
        self.ids += [v for k, v in attrs if k == "id"]
        if tag not in VOID:
            self.stack.append(tag)

    def handle_startendtag(self, tag, attrs):
        self.ids += [v for k, v in attrs if k == "id"]

    def handle_endtag(self, tag):
        assert self.stack and self.stack[-1] == tag, f"</{tag}> closes <{self.stack[-1] if self.stack else None}>"
        self.stack.pop()


def _check_page(page: str) -> _Tags:
    tags = _Tags()
    tags.feed(page)
    tags.close()
    assert tags.stack == [], tags.stack
    assert len(tags.ids) == len(set(tags.ids)), "an id used twice"
    return tags


def _text(fragment: str) -> str:
    return html.unescape(re.sub(r"<[^>]+>", "", fragment))


@pytest.fixture
def png(tmp_path):
    from matplotlib.figure import Figure

    from saltation.figures import save_figure

    fig = Figure(figsize=(1, 1))
    fig.subplots().plot([0, 1], [0, 1])
    return save_figure(fig, tmp_path / "figures" / "line.png")


def test_errata_notes_are_a_numbered_list_and_tables_are_tables():
    doc = ReportDocument()
    doc.h(1, "Report")
    doc.h(2, "Errata")
    doc.markdown_text(errata_text(), shift=1, drop_title=True)
    page = doc.html("report")
    _check_page(page)
    notes = page.split('id="notes-on-the-disagreements-and-conventions"', 1)[1].split("<h3", 1)[0]
    items = re.findall(r"<li>(.*?)</li>", notes, re.DOTALL)
    numbered = re.findall(
        r"^\d+\. ", errata_text().split("## Notes on the disagreements", 1)[1].split("\n## ")[0], re.M
    )
    assert notes.split("</h3>", 1)[1].lstrip().startswith("<ol>")
    assert len(items) == len(numbered) == 8
    assert items[0].startswith("<strong>v_gr,c (symmetric)")
    # no paragraph runs one note into the next
    assert not [p for p in re.findall(r"<p>(.*?)</p>", page, re.DOTALL) if re.search(r"\b1\. .*\b2\. ", p, re.DOTALL)]
    # the file's own title gave way to the section's heading; its sections are one level deeper
    assert "Errata: KBH" not in page and page.count("<h3") == errata_text().count("\n## ")
    assert page.count("<table>") == len(re.findall(r"^\|---", errata_text(), re.M)) == 4
    assert '<td class="num">4.493409</td>' in page and "<td>k_c</td>" in page


def test_headings_give_anchors_and_the_table_of_contents():
    doc = ReportDocument()
    doc.h(1, "Surface instability")
    doc.p("Introduction.")
    for name in ("Run", "Nishimori–Ouchi: εM = a₁", "Run"):
        doc.h(2, name)
        doc.h(3, f"{name} details")
        doc.p("text")
    page = doc.html("title of the page")
    tags = _check_page(page)
    toc = page.split('<nav class="toc"', 1)[1].split("</nav>", 1)[0]
    anchors = re.findall(r'href="#([^"]+)"', toc)
    assert anchors == [
        "run", "run-details", "nishimori-ouchi-m-a1", "nishimori-ouchi-m-a1-details", "run-1", "run-details-1",
    ]  # fmt: skip
    assert set(anchors) <= set(tags.ids)
    # the introduction comes before the contents, the sections after; one visible title
    assert page.index("Introduction.") < page.index('<nav class="toc"') < page.index('<h2 id="run">')
    assert page.count("<h1") == 1 and "<title>title of the page</title>" in page


def test_a_page_without_a_level_one_heading_takes_the_title():
    doc = ReportDocument()
    doc.h(2, "Only")
    page = doc.html("My <report>")
    _check_page(page)
    assert '<h1 id="top">My &lt;report&gt;</h1>' in page


def test_tables_lists_and_figures(png, tmp_path):
    doc = ReportDocument()
    doc.table(["quantity", "value"], [["`a|b`", "1.5e-3"], ["k_c", "—"], ["two\nlines", "−4.2"]])
    doc.list(["first **one**", "second"])
    doc.list(["one", "two"], ordered=True)
    doc.image("A line", png, "figures/line.png", "Its caption: *not* italic, a_b_c, [x](y) and <b>.")
    doc.image("Bare", png, "figures/line.png")
    md = doc.markdown()
    assert "| `a\\|b` | 1.5e-3 |" in md and "| two lines | −4.2 |" in md
    assert "- first **one**\n- second" in md and "1. one\n2. two" in md
    assert "![A line](figures/line.png)" in md
    page = doc.html("t")
    _check_page(page)
    assert "<td><code>a|b</code></td>" in page and '<td class="num">1.5e-3</td>' in page
    assert '<td class="num">—</td>' in page and '<td class="num">−4.2</td>' in page and "<td>k_c</td>" in page
    assert "<ul>\n<li>first <strong>one</strong></li>" in page and "<ol>\n<li>one</li>" in page
    figures = re.findall(r"<figure>(.*?)</figure>", page, re.DOTALL)
    assert len(figures) == 2 and all('src="data:image/png;base64,iVBOR' in f for f in figures)
    caption = re.search(r"<figcaption>(.*?)</figcaption>", figures[0]).group(1)
    assert _text(caption) == "A line. Its caption: *not* italic, a_b_c, [x](y) and <b>."
    assert "<figcaption><strong>Bare</strong></figcaption>" in figures[1]
    # the caption is not left over as a paragraph of its own
    assert page.count("Its caption") == 1


def test_a_missing_figure_file_names_itself(tmp_path):
    doc = ReportDocument()
    doc.image("Gone", tmp_path / "gone.png", "gone.png", "caption")
    with pytest.raises(OSError, match=r"gone\.png"):
        doc.html("t")


def test_bad_arguments_name_themselves():
    doc = ReportDocument()
    with pytest.raises(ValueError, match="level must be an integer from 1 to 6; got 7"):
        doc.h(7, "x")
    with pytest.raises(ValueError, match=r"rows\[1\] must have 2 cells"):
        doc.table(["a", "b"], [["1", "2"], ["3"]])
    with pytest.raises(ValueError, match="shift must be a non-negative integer; got -1"):
        doc.markdown_text("# x", shift=-1)


def test_shift_headings_moves_headings_only():
    text = "# Title\n\nIntro\n\n## Part\n\nSetext\n------\n\n```\n# not a heading\n```\n\n| # | x |\n|---|---|\n"
    out = shift_headings(text, 1, drop_title=True)
    assert "Title" not in out and "### Part" in out and "### Setext" in out
    assert "# not a heading" in out and "## # not" not in out and "| # | x |" in out
    assert shift_headings("###### deep", 3) == "###### deep"
    tokens = markdown_parser().parse(out)
    assert [t.tag for t in tokens if t.type == "heading_open"] == ["h3", "h3"]


@given(st.text(alphabet=st.sampled_from(list("ab1 .-+#>*_`\\[]()<>!|~&;{}=")), max_size=40))
def test_escaped_text_renders_as_itself(text):
    text = " ".join(text.split())
    assert _text(render_markdown(escape(text))).strip() == text
    assert _text(render_markdown(code(text))).strip() == text


def test_slugs_are_ascii():
    assert slugify("Section IV, Nishimori–Ouchi (eqs. 37–42)") == "section-iv-nishimori-ouchi-eqs-37-42"
    assert slugify("Café θ₂") == "cafe-2" and slugify("???") == "section"
