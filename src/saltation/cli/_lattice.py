"""``saltation lattice``: the Nishimori–Ouchi lattice model in 1D or 2D."""

from __future__ import annotations

import click

from ..lattice import JUMPS, UPDATES
from ..lattice._io import FILE_KIND
from ._common import (
    animate_option,
    check_outputs,
    cli_text,
    emit_json,
    json_option,
    note,
    out_option,
    overwrite_option,
    plot_option,
    quiet_option,
    show_progress,
)
from ._physical import command_line


@click.command(name="lattice")
@click.option(
    "--size",
    "size",
    type=int,
    required=True,
    metavar="NX [NY]",
    help="Cells along the wind; a second number after it (--size 512 512) makes a 2D bed, NY across.",
)
@click.argument("size_across", nargs=-1, type=int, metavar="")
@click.option("--L0", "L0", type=float, required=True, help="Flight length from h = 0 (cells, > 0).")
@click.option("--b", "b", type=float, required=True, help="Flight length gained per unit height (>= 0).")
@click.option("--q", "q", type=float, required=True, help="Height each site sends into saltation per step (> 0).")
@click.option("--D", "D", type=float, required=True, help="Creep strength per step (0 to 1).")
@click.option("--jump", type=click.Choice(list(JUMPS)), default="split", show_default=True, help="Landing rule.")
@click.option("--update", type=click.Choice(list(UPDATES)), default="parallel", show_default=True)
@click.option("--steps", type=int, required=True, help="Steps (saltation then creep) to take.")
@click.option("--seed", type=int, default=None, help="Seed of the initial bed and the sequential updates.")
@click.option(
    "--amplitude", type=float, default=0.1, show_default=True, help="R.m.s. height of the initial random bed."
)
@click.option("--samples", type=int, default=None, help="Measurement samples (default 400 in 1D, 100 in 2D).")
@click.option("--snapshots", type=int, default=None, help="Stored beds (default 200 in 1D, 24 in 2D).")
@click.option("--threads", type=int, default=None, help="Threads for 2D parallel updates (default 1).")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: when stderr is a terminal).")
@json_option
@out_option("Write the run as NetCDF (.nc).")
@plot_option("Write the kymograph (1D) or top view (2D) with the time series (PNG/PDF/SVG).")
@animate_option("Write the drifting pattern as an animation (.gif, or .mp4 with ffmpeg).")
@overwrite_option
@quiet_option
def lattice(
    size: int,
    size_across: tuple[int, ...],
    L0: float,
    b: float,
    q: float,
    D: float,
    jump: str,
    update: str,
    steps: int,
    seed: int | None,
    amplitude: float,
    samples: int | None,
    snapshots: int | None,
    threads: int | None,
    progress: bool | None,
    as_json: bool,
    out: str | None,
    plot: str | None,
    animate: str | None,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Run the Nishimori–Ouchi lattice model and measure its ripples.

    Reports the wavelength (cells), the drift velocity (cells per step,
    positive downwind, with its direction) and the rms height. Every output
    path is checked before the run; files are written atomically, also after
    Ctrl-C (exit status 130).
    """
    if len(size_across) > 1:
        raise click.UsageError(f"--size takes one or two numbers, got {1 + len(size_across)}")
    check_outputs(kind=FILE_KIND, overwrite=overwrite, out=out, plot=plot, animate=animate)
    shape = (size, *size_across)
    if threads is not None:
        from ..lattice import set_threads

        set_threads(threads)
    from ..lattice import run_lattice  # the run loads scipy; --help does not need it

    result = run_lattice(
        shape,
        L0=L0,
        b=b,
        q=q,
        D=D,
        jump=jump,
        update=update,
        steps=steps,
        seed=seed,
        amplitude=amplitude,
        samples=samples,
        snapshots=snapshots,
        progress=show_progress(quiet, progress),
    )
    # Written even after Ctrl-C: run_lattice returns the partial result then.
    if out is not None:
        result.to_netcdf(out, command=command_line(), overwrite=overwrite)
    if plot is not None:
        from .._output import save_figure_atomic
        from ..lattice import lattice_figure

        save_figure_atomic(lattice_figure(result), plot, dpi=150)
    if animate is not None:
        from ..lattice._figures import save_lattice_animation

        save_lattice_animation(result, animate)
    d = result.to_dict()
    interrupted = result.status.name == "INTERRUPTED"
    if as_json:
        for key, path in (("out", out), ("plot", plot), ("animate", animate)):
            if path is not None:
                d[key] = path
        emit_json(d)
    else:
        click.echo(f"lattice {'x'.join(map(str, shape))} ({jump}/{update}, J = {d.get('J', float('nan')):.4g}): "
                   f"{cli_text(result.message)}")  # fmt: skip
        click.echo(
            f"wavelength = {d['wavelength']:.6g} cells, drift_velocity = {d['drift_velocity']:+.6g} "
            f"± {d['drift_velocity_error']:.2g} cells/step ({d['direction']}), rms = {d['rms']:.6g}, "
            f"mass_drift = {d['mass_drift']:.3g} ({result.wall_time:.3g} s)"
        )
        for path in (out, plot, animate):
            if path is not None:
                note(f"wrote {path}", quiet)
    if interrupted:
        raise click.exceptions.Exit(130)
