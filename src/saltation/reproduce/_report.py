"""The reproduction report: Markdown and a standalone HTML page (figures embedded), drawn from the store.

:func:`write_report` renders the sections (:data:`saltation.reproduce.SECTIONS`)
in order from what their tasks stored under ``out/sweeps`` and writes
``report.md`` and ``report.html``; it computes nothing. Every number in the report
is read from the stores (formatted with ``DIGITS`` significant digits,
deviations with ``DEVIATION_DIGITS``), so the report and the datasets beside
it agree. Around the sections: a summary of what each section's tasks did in
this run, the Run table (every stage with its wall time; the total is the
command's wall time) and the errata. The document is a
:class:`saltation.report.ReportDocument`: the HTML page is its Markdown rendered
by markdown-it-py, with a table of contents and captions under the figures.
The paper's printed values come from the package data
(:func:`saltation.reproduce.printed_values`); ``paper=`` names a TeX source to
read the printed expansions from instead.

Adding a section
----------------
A section is a :class:`saltation.report.Section`: a name, ``tasks(quick)`` (the
:class:`~saltation.sweeps.Job` and :class:`~saltation.sweeps.GridJob` its numbers
come from) and ``render(store, doc, out)``, which reads them from the store and
writes into the document. It joins the report by being listed in
:data:`saltation.reproduce.SECTIONS`.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

from ..report import ReportDocument, ReportOutput, Section, fmt_dev
from ..sweeps._jobstore import TaskStore
from ..sweeps._progress import TaskCounts
from ._data import errata_text, printed_values
from ._printed import PAPER_ENV, PrintedExpansion, find_paper, read_paper
from .sections._paper_analysis import deviation_orders, numerics

__all__ = ["RunStage", "deviation_orders", "numerics", "write_report"]

#: Title of the report and of its HTML page.
TITLE = "Surface instability in windblown sand: reproduction"
PAGE_TITLE = "saltation: reproduction of Kurtze, Both & Hong"
#: Stand-ins for the last two times of the Run table, replaced in the written text (they are
#: known only once the document is rendered).
_WRITE_TOKEN, _TOTAL_TOKEN = "SALTATIONWRITETIMEPENDING", "SALTATIONTOTALTIMEPENDING"


@dataclass(frozen=True)
class RunStage:
    """One row of the Run table: a stage, its wall time, and what it did.

    ``part_of_total``: whether the stage adds up to the total (a section's own
    compute time, which overlaps the others', does not).
    """

    name: str
    wall_time: float
    detail: str = ""
    worker_time: float | None = None
    part_of_total: bool = True
    cpu_time: float | None = None


def _printed_values(paper: str | Path | None) -> tuple[Mapping[str, Mapping[str, PrintedExpansion]], str]:
    """The printed expansions and where they come from, in words.

    From the TeX file ``paper`` if given, else from ``$SALTATION_PAPER`` if set,
    else the package data. A file named but holding no printed expansion is a ValueError.
    """
    if paper is not None:
        return read_paper(paper, name="paper"), f"read from {Path(paper).name}"
    path = find_paper()
    if path is not None:
        return read_paper(path, name=PAPER_ENV), f"read from {path.name} (${PAPER_ENV})"
    pv = printed_values()
    return dict(pv.expansions), pv.provenance.describe()


def _errata(errata: str | Path | None) -> str:
    if errata is None:
        return errata_text()
    errata_path = Path(errata)
    if not errata_path.is_file():
        raise ValueError(f"errata must name a Markdown file; got {str(errata)!r}, which does not exist")
    return errata_path.read_text(encoding="utf-8")


@dataclass
class _Clock:
    start: float
    stages: list[RunStage] = field(default_factory=list)


def write_report(
    out: str | Path,
    *,
    sections: Sequence[Section] | None = None,
    quick: bool | None = None,
    paper: str | Path | None = None,
    errata: str | Path | None = None,
    figures: bool = True,
    target: str | Path | None = None,
    counts: Mapping[str, TaskCounts] | None = None,
    stages: Sequence[RunStage] = (),
    executor: str = "",
    started: float | None = None,
    saver: Any = None,
    progress: bool = True,
) -> dict[str, Path]:
    """Render ``sections`` from the stores under ``out/sweeps`` into ``report.md`` and ``report.html``.

    Parameters
    ----------
    out : path
        The folder of a study (``saltation reproduce --out``) whose tasks are stored.
    sections : sequence of Section, optional
        The sections, in order (default: those of :data:`saltation.reproduce.SECTIONS` not on request).
    quick : bool, optional
        Whether the study is the quick one (default: read from the stored grids).
    paper : path, optional
        A TeX source of the paper to read the printed expansions from; default
        ``$SALTATION_PAPER`` if set, else the printed values shipped with the package.
        The other printed numbers are always the package's.
    errata : path, optional
        An errata file in the format of the shipped one (:func:`~saltation.reproduce.errata_text`); default that one.
    figures : bool
        Draw the figures (each only if what it shows changed since it was drawn).
    target : path, optional
        Write the report, its datasets and figures here instead of into ``out``.
    counts, stages, executor, started
        From the run that computed the tasks: what each section's tasks did, the
        stages before rendering (Run table), where the tasks ran, and the
        :func:`time.perf_counter` value at which the command started (the Run
        table's total runs from there; default: this call).
    saver : executor, optional
        Writes the figures side by side (``submit``, as the study's pool of workers); default here.
    progress : bool
        Print on stderr one line per figure drawn again because its file changed since it was written.

    Returns
    -------
    dict
        Name -> path of every file written: the datasets, the figures, ``report.md``, ``report.html``.

    Raises
    ------
    ValueError
        If ``paper`` (or ``$SALTATION_PAPER``) names a file that is missing or holds no printed
        expansion, or ``errata`` names no file.
    FileNotFoundError
        If a section's stores are missing (the study was not run into ``out``).
    """
    from .._output import OwnedFolder, write_text_atomic
    from ._sections import section_tasks
    from ._selection import select_sections, stored_quick

    clock = _Clock(time.perf_counter() if started is None else started, list(stages))
    out = Path(out)
    printed, source = _printed_values(paper)
    errata_md = _errata(errata)
    quick = stored_quick(out) if quick is None else bool(quick)
    chosen = select_sections(None) if sections is None else tuple(sections)
    folder = out if target is None else Path(target)
    folder.mkdir(parents=True, exist_ok=True)
    output = ReportOutput(
        folder, quick=quick, options={"printed": printed, "printed_source": source, "figures": figures}, saver=saver
    )
    doc = ReportDocument()
    doc.h(1, TITLE)
    summary_at = len(doc.blocks)
    files: dict[str, Path] = {}
    parts: dict[str, tuple[ReportDocument, RunStage, dict[str, Path]]] = {}
    # Each section renders into its own document, last section first: the figures are written by
    # the workers while this process draws the next section, and the paper section's, drawn last
    # here, are the quickest to write. The report, its Run table and the list of files keep the
    # sections' order.
    for section in reversed(chosen):
        t = time.perf_counter()
        part = ReportDocument()
        store = TaskStore(out / "sweeps", section.name, section_tasks(section, quick))
        before = set(output.files)
        written = dict(section.render(store, part, output))
        written.update({name: path for name, path in output.files.items() if name not in before})
        drawn = f"{len(output.drawn)} figures drawn" if output.drawn else ""
        where = " (written by the workers, side by side)" if drawn and saver is not None else ""
        stage = RunStage(f"render: {section.name}", time.perf_counter() - t, drawn + where)
        parts[section.name] = (part, stage, written)
        output.drawn.clear()
    for section in chosen:
        part, stage, written = parts[section.name]
        doc.blocks.extend(part.blocks)
        clock.stages.append(stage)
        files.update(written)
    if progress:
        for line in output.notes:
            print(line, file=sys.stderr)
    t = time.perf_counter()
    output.flush()  # every figure written (the page embeds them), and the manifest that says what they show
    if saver is not None:
        clock.stages.append(RunStage("render: wait for the figures", time.perf_counter() - t))
    doc.h(2, "Errata")
    if errata_md:
        # The errata file's own title is replaced by this section's heading.
        doc.markdown_text(errata_md, shift=1, drop_title=True)
    else:
        doc.p("No errata were found.")
    # The summary and the Run table go first, once every other stage is timed.
    front = ReportDocument()
    _summary(front, quick, chosen, counts or {}, executor)
    _run_table(front, clock)
    doc.blocks[summary_at:summary_at] = front.blocks
    t = time.perf_counter()
    md, page = doc.markdown(), doc.html(PAGE_TITLE)
    write = time.perf_counter() - t
    total = time.perf_counter() - clock.start
    for token, value in ((_WRITE_TOKEN, write), (_TOTAL_TOKEN, total)):
        md, page = md.replace(token, fmt_dev(value)), page.replace(token, fmt_dev(value))
    OwnedFolder(folder).claim("report.md", "report.html")
    files["report.md"] = write_text_atomic(md, folder / "report.md")
    files["report.html"] = write_text_atomic(page, folder / "report.html")
    return files


def _summary(
    doc: ReportDocument, quick: bool, sections: Sequence[Section], counts: Mapping[str, TaskCounts], executor: str
) -> None:
    from .._output import package_version

    __version__ = package_version()

    doc.p(
        f"saltation {__version__}, written {datetime.now(UTC):%Y-%m-%d %H:%M} UTC{' (quick grid)' if quick else ''}. "
        f"Sections: {', '.join(f'{s.name} ({s.title})' for s in sections)}."
    )
    for s in sections:
        if s.name in counts:
            doc.p(f"{counts[s.name].summary()}{f' — {executor}' if executor else ''}.")


def _run_table(doc: ReportDocument, clock: _Clock) -> None:
    doc.h(2, "Run")
    rows = []
    for s in clock.stages:
        worker = "" if s.worker_time is None else fmt_dev(s.worker_time)
        cpu = "" if s.cpu_time is None else fmt_dev(s.cpu_time)
        rows.append([s.name, fmt_dev(s.wall_time), worker, cpu, s.detail])
    rows.append(["write report (Markdown, HTML)", _WRITE_TOKEN, "", "", ""])
    rows.append(["total (the command's wall time)", _TOTAL_TOKEN, "", "", ""])
    doc.table(["stage", "wall time [s]", "worker time [s]", "worker CPU [s]", "what"], rows)
    doc.p(
        "The sections' tasks run side by side on the same workers (longest first): the time of a section's "
        "compute is when its last task finished, counted from the start of the compute stage; its worker "
        "time and worker CPU are the wall and processor seconds its tasks took on the workers, summed. The "
        "stages without a worker time add up to the total: the command's wall time from the start of its "
        "process to the writing of this report (the interpreter's exit after it is not counted)."
    )
