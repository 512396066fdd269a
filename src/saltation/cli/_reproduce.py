"""``saltation reproduce``: the paper's Section V and Figures 2–6 in one command."""

from __future__ import annotations

import time
from pathlib import Path

import click


@click.command()
@click.option(
    "--out", "out", type=click.Path(file_okay=False), default="reproduction", show_default=True,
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
    "--paper", "paper", type=click.Path(dir_okay=False), default=None,
    help="The paper's TeX source, for the printed values in the report [default: $SALTATION_PAPER, "
    "else shared/paper/ beside the working directory or the checkout].",
)  # fmt: skip
@click.option("--no-progress", "no_progress", is_flag=True, help="No progress bars.")
def reproduce(
    out: str, quick: bool, workers: int | None, scheduler: str | None, paper: str | None, no_progress: bool
) -> None:
    """Rerun the paper's numerical study: sweeps, theory, Figures 2–6, report.

    Both saltation relations at J = 4.62 ... 4.80 with wave numbers spanning each
    unstable band, integrated to steady state from a sinusoid and cross-checked
    against the travelling-ripple solver; writes OUT/reproduction.nc,
    OUT/figures/*.png|pdf and OUT/report.md|html.
    """
    from ..reproduce import reproduce as run

    start = time.perf_counter()
    if paper is not None and not Path(paper).is_file():
        raise ValueError(f"--paper must name the paper's TeX file; got {paper!r}, which does not exist")
    result = run(out, quick=quick, workers=workers, scheduler=scheduler, paper=paper, progress=not no_progress)
    wall = time.perf_counter() - start
    for name in ("dataset", "report.md", "report.html"):
        click.echo(f"wrote {result.files[name]}")
    n_fig = sum(1 for k in result.files if k.endswith((".png", ".pdf")))
    if n_fig:
        click.echo(
            f"wrote {n_fig} figure files in {result.files[next(k for k in result.files if k.endswith('.png'))].parent}"
        )
    click.echo(f"reproduction {result.status} in {wall:.1f} s")
    if result.status != "complete":
        click.echo("some points failed; see the report's 'Points that failed'", err=True)
