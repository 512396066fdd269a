"""``saltation reproduce``: the paper's Section V and Figures 2–6 in one command."""

from __future__ import annotations

import time

import click

from ._common import note, overwrite_option, quiet_option


@click.command()
@click.option(
    "--out", "out", type=str, default="reproduction", metavar="DIR", show_default=True,
    help="Output directory (dataset, figures, report); re-running resumes its sweeps.",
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
    "--paper", "paper", type=str, default=None, metavar="FILE",
    help="A TeX source of the paper to read the printed expansions of the report from "
    "[default: $SALTATION_PAPER if set, else the printed values shipped with saltation].",
)  # fmt: skip
@click.option("--no-progress", "no_progress", is_flag=True, help="No progress bars (they show only on a terminal).")
@overwrite_option
@quiet_option
def reproduce(
    out: str,
    quick: bool,
    workers: int | None,
    scheduler: str | None,
    paper: str | None,
    no_progress: bool,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Rerun the paper's numerical study: sweeps, theory, Figures 2–6, report.

    Both saltation relations at J = 4.62 ... 4.80 with wave numbers spanning each
    unstable band, integrated to steady state from a sinusoid and cross-checked
    against the travelling-ripple solver; writes OUT/reproduction.nc,
    OUT/figures/*.png|pdf and OUT/report.md|html. A --scheduler that does not
    answer within 5 s is a connection error (exit status 1) before anything is
    written; Ctrl-C keeps the finished points (exit status 130; re-run to resume).
    A second run into an OUT that another run is using is refused at once (exit
    status 2, naming the other run's pid); a re-run computes again the points
    whose stored chunks cannot be read and removes a killed run's temporary files.
    """
    from ..reproduce import check_outputs, read_paper
    from ..reproduce import reproduce as run

    start = time.perf_counter()
    if paper is not None:
        read_paper(paper, name="--paper")  # a file without the printed expansions is bad input: refused first
    if scheduler is not None and not scheduler.strip():
        raise ValueError("--scheduler must be a Dask scheduler address such as tcp://host:8786, got ''")
    try:
        check_outputs(out, quick=quick, overwrite=overwrite)
    except ValueError as exc:
        raise ValueError(str(exc).replace("out ", "--out ", 1)) from exc
    # Bars appear only on a terminal (SweepProgress decides); the one-line summaries unless quiet.
    progress = not (quiet or no_progress)
    result = run(
        out, quick=quick, workers=workers, scheduler=scheduler, paper=paper, progress=progress, overwrite=overwrite
    )
    wall = time.perf_counter() - start
    for name in ("dataset", "report.md", "report.html"):
        note(f"wrote {result.files[name]}", quiet)
    n_fig = sum(1 for k in result.files if k.endswith((".png", ".pdf")))
    if n_fig:
        folder = result.files[next(k for k in result.files if k.endswith(".png"))].parent
        note(f"wrote {n_fig} figure files in {folder}", quiet)
    note(f"reproduction {result.status} in {wall:.1f} s", quiet)
    if result.status != "complete":
        click.echo("some points failed; see the report's 'Points that failed'", err=True)
