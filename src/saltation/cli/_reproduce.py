"""``saltation reproduce``: the paper's Section V and Figures 2–6 in one command."""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator

import click

from ..sweeps import SCHEDULER_TIMEOUT
from ._common import note, overwrite_option, quiet_option


def _command_start(process_start) -> float:
    """When the command started: the process's start when this process is ``saltation``
    (so the Run table's total is the command's wall time, start-up included), else now."""
    import sys
    import time
    from pathlib import Path

    program = Path(sys.argv[0]).name if sys.argv and sys.argv[0] else ""
    return process_start() if program in ("saltation", "__main__.py") else time.perf_counter()


@contextlib.contextmanager
def _cluster_logs_silenced(active: bool) -> Iterator[None]:
    """No log records while the command talks to a Dask cluster.

    distributed logs a lost scheduler, or a worker's trouble, as tracebacks on stderr
    before the client gives up; the command says what happened in its own one line
    (saltation itself does not log).
    """
    if not active:
        yield
        return
    before = logging.root.manager.disable
    logging.disable(logging.CRITICAL)
    try:
        yield
    finally:
        logging.disable(before)


@click.command()
@click.option(
    "--out", "out", type=str, default="reproduction", metavar="DIR", show_default=True,
    help="Output directory (datasets, figures, report, the tasks' store); "
    "re-running computes only what is missing or failed.",
)  # fmt: skip
@click.option("--quick", is_flag=True, help="Small grid (2 fluxes x 3 wave numbers) for smoke tests.")
@click.option(
    "--workers", type=click.IntRange(min=1), default=None,
    help="Local worker processes [default: the machine's cores]; 1 runs in this process.",
)  # fmt: skip
@click.option(
    "--scheduler", "scheduler", default=None, metavar="ADDRESS",
    help="Run the sweeps on this Dask distributed scheduler (e.g. tcp://host:8786) instead of a local pool.",
)  # fmt: skip
@click.option(
    "--scheduler-timeout", "scheduler_timeout", type=float, default=SCHEDULER_TIMEOUT, metavar="SECONDS",
    show_default=True, help="Seconds to wait for the --scheduler to answer.",
)  # fmt: skip
@click.option(
    "--paper", "paper", type=str, default=None, metavar="FILE",
    help="A TeX source of the paper to read the printed expansions of the report from "
    "[default: $SALTATION_PAPER if set, else the printed values shipped with saltation].",
)  # fmt: skip
@click.option(
    "--sections", "sections", type=str, default=None, metavar="NAMES",
    help="Compute and report only these sections, comma-separated, of: paper, planform, field, lattice, dynamics; "
    "or all [default: all but dynamics, whose long-bed runs take hours of worker time].",
)  # fmt: skip
@click.option("--no-progress", "no_progress", is_flag=True, help="No progress bars (they show only on a terminal).")
@overwrite_option
@quiet_option
def reproduce(
    out: str,
    quick: bool,
    workers: int | None,
    scheduler: str | None,
    scheduler_timeout: float,
    paper: str | None,
    sections: str | None,
    no_progress: bool,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Rerun the paper's numerical study: sweeps, theory, Figures 2–6, report.

    Both saltation relations at J = 4.62 ... 4.80 with wave numbers spanning each
    unstable band, integrated to steady state from a sinusoid and cross-checked
    against the travelling-ripple solver, then the 2D model, the laws' drift in
    physical units and the lattice model (the sections; --sections picks some).
    Every task is stored in OUT/sweeps as it finishes, on a local pool or a Dask
    cluster; the report is then drawn from the store: OUT/reproduction.nc and the
    other datasets, OUT/figures/*.png|pdf and OUT/report.md|html. A re-run over a
    finished folder computes nothing. A --scheduler that does not
    answer as a Dask scheduler within --scheduler-timeout seconds is a connection error
    (exit status 1) before anything is written; one lost mid-run is a connection error
    after every finished task is stored, and Ctrl-C keeps the finished points (exit
    status 130): re-run, with or without --scheduler, to resume.
    A run in which some task failed still writes the report, then exits with status 1.
    A second run into an OUT that another run is using is refused at once (exit
    status 2, naming the other run's pid); a re-run computes again the points
    whose stored chunks cannot be read and removes a killed run's temporary files.
    """
    from ..reproduce import read_paper, select_sections
    from ..reproduce import reproduce as run
    from ..reproduce._study import process_start

    start = _command_start(process_start)
    try:
        chosen = select_sections(sections)
    except ValueError as exc:
        raise ValueError(str(exc).replace("sections ", "--sections ", 1)) from exc
    if paper is not None:
        read_paper(paper, name="--paper")  # a file without the printed expansions is bad input: refused first
    if scheduler is not None and not scheduler.strip():
        raise ValueError("--scheduler must be a Dask scheduler address such as tcp://host:8786, got ''")
    # Bars appear only on a terminal and not with --no-progress; the one-line summaries unless quiet.
    try:
        with _cluster_logs_silenced(scheduler is not None):
            result = run(
                out, quick=quick, workers=workers, scheduler=scheduler, scheduler_timeout=scheduler_timeout,
                paper=paper, progress=not quiet,
                bars=not (quiet or no_progress), overwrite=overwrite, sections=[s.name for s in chosen], started=start,
            )  # fmt: skip
    except ValueError as exc:
        # the folder's checks (before any work) name the API's argument; here it is the option
        if str(exc).startswith("out "):
            raise ValueError("--" + str(exc)) from exc
        raise
    figures = [path for name, path in result.files.items() if name.endswith((".png", ".pdf"))]
    for name, path in result.files.items():
        if not name.endswith((".png", ".pdf")):
            note(f"wrote {path}", quiet)
    if figures:
        folder = figures[0].parent
        note(f"figures in {folder} ({len(figures)} files): {', '.join(p.name for p in figures)}", quiet)
    note(f"the tasks' results are stored in {out}/sweeps (a re-run computes only what is missing or failed)", quiet)
    note(f"reproduction {result.status} in {result.timings['total']:.1f} s", quiet)
    if result.status != "complete":
        # The report is written, but it is not the paper's study: exit status 1, one line saying where to look.
        failed = sum(c.failed + c.stored_failed for c in result.counts.values())
        report = result.files.get("report.md", f"{out}/report.md")
        click.echo(
            f"saltation: {failed} task{'s' if failed != 1 else ''} failed; their errors are in {report} "
            f"('Points that failed' and each section) and in the store {out}/sweeps",
            err=True,
        )
        raise click.exceptions.Exit(1)
