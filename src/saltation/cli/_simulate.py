"""``saltation simulate``: integrate the ripple equation to a steady state [KBH Sec. V]."""

from __future__ import annotations

import math
from typing import Any

import click

from .._numbers import format_error, format_number
from ..models import get_model
from ..simulation import (
    INITS,
    METHODS,
    InitialBed,
    Output,
    PaperOptions,
    Resolution,
    SpectralOptions,
    SteadyStateCriterion,
    simulate,
)
from ._common import (
    animate_option,
    check_outputs,
    cli_text,
    emit_json,
    flux_option,
    json_option,
    max_modes_option,
    model_option,
    modes_option,
    note,
    out_option,
    overwrite_option,
    plot_option,
    quiet_option,
    show_progress,
    tol_option,
    wavenumber_option,
)
from ._physical import physical_option, require_out, write_output
from ._planform import SizeDispatch

#: Profiles stored for the kymograph and the animation unless --snapshots says otherwise.
DEFAULT_PICTURE_SNAPSHOTS = 200
#: First interval between stored profiles of a run without --t-end (L0^2/D); doubled as needed.
FIRST_SNAPSHOT_INTERVAL = 0.05


@click.command(cls=SizeDispatch)  # --size LX LY: the 2D bed (cli/_planform.py)
@model_option
@flux_option("Flux J (> 0).", required=True)
@wavenumber_option("Wave number (1/L0, > 0); default: the critical k_c.")
@click.option("--wavelengths", type=int, default=1, show_default=True, help="Ripples in the periodic domain.")
@modes_option
@tol_option
@max_modes_option(None, "Most modes of the adaptive resolution (default 256 per wavelength).")
@click.option(
    "--dt-max",
    "dt_max",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help=f"Largest time step of the spectral scheme (L0^2/D; default {SpectralOptions.dt_max:g}).",
)
@click.option(
    "--rtol",
    "rtol",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Relative local error per step of the spectral scheme, measured against the change of the bed over the "
    f"step (SpectralOptions.change_tol, default {SpectralOptions.change_tol:g}): it sets the step size and the "
    "accuracy of a transient (a run stopped at --t-end reports its estimated error); a steady ripple is a fixed "
    "point of the scheme and is reached exactly whatever its value.",
)
@click.option(
    "--nufft-eps",
    "nufft_eps",
    type=float,
    default=None,
    help="Relative accuracy asked of the landing sums' non-uniform FFTs, in (0, 1e-3] (default: as accurate as "
    "the size allows); 1e-9 makes a 2048-mode bed's right-hand side about 1.2x faster.",
)
@click.option(
    "--sites",
    "n_sites",
    type=click.IntRange(min=8),
    default=None,
    help=f"Grid sites of the paper's scheme (default {PaperOptions.n_sites}).",
)
@click.option(
    "--dt-factor",
    "dt_factor",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help=f"Time step of the paper's scheme as dt = factor * dx^2 (default {PaperOptions.dt_factor:g}).",
)
@click.option("--method", type=click.Choice(sorted(METHODS)), default="spectral", show_default=True)
@click.option("--init", type=click.Choice(INITS), default="sine", show_default=True, help="Initial profile.")
@click.option("--amplitude", type=float, default=None, help="Initial amplitude (L0/b).")
@click.option("--seed", type=int, default=None, help="Seed of the random initial profile.")
@click.option("--t-end", "t_end", type=float, default=None, help="Latest time (L0^2/D).")
@click.option(
    "--snapshots",
    "n_snapshots",
    type=click.IntRange(min=2, max=100_000),
    default=None,
    help="Store N evenly spaced profiles (default 200 with --plot/--animate, else one per steady-state check).",
)
@click.option(
    "--steady-tol",
    type=float,
    default=SteadyStateCriterion.steady_tol,
    show_default=True,
    help="Steady-state tolerance.",
)
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: when stderr is a terminal).")
@json_option
@out_option("Write the run as NetCDF (.nc).")
@physical_option()
@plot_option("Write kymograph + profile (PNG/PDF/SVG).")
@animate_option("Write the bed's evolution as an animation (.gif, or .mp4 with ffmpeg).")
@overwrite_option
@quiet_option
def simulate_command(
    model: str,
    J: float,
    k: float | None,
    wavelengths: int,
    n_modes: int | None,
    tol: float,
    max_modes: int | None,
    dt_max: float | None,
    rtol: float | None,
    nufft_eps: float | None,
    n_sites: int | None,
    dt_factor: float | None,
    method: str,
    init: str,
    amplitude: float | None,
    seed: int | None,
    t_end: float | None,
    n_snapshots: int | None,
    steady_tol: float,
    progress: bool | None,
    as_json: bool,
    out: str | None,
    physical: str | None,
    plot: str | None,
    animate: str | None,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Simulate h_t = h_xx + J(dxi/dx - 1) until the ripple is steady.

    Every output path is checked before the run; files are written atomically,
    also after Ctrl-C (then the exit status is 130, in --json mode too).
    """
    require_out(physical, out)
    check_outputs(kind="simulate", overwrite=overwrite, out=out, plot=plot, animate=animate)
    m = get_model(model, J)
    options = _scheme_options(
        method, dt_max=dt_max, rtol=rtol, nufft_eps=nufft_eps, n_sites=n_sites, dt_factor=dt_factor
    )
    _refuse_contradictions(method, n_modes=n_modes, max_modes=max_modes, t_end=t_end, n_snapshots=n_snapshots)
    if k is None:
        from ..linear import critical_point

        k = critical_point(m).k_c
    progress = show_progress(quiet, progress)
    if n_snapshots is None and (plot is not None or animate is not None):
        n_snapshots = DEFAULT_PICTURE_SNAPSHOTS
    output = Output(progress=progress)
    if n_snapshots is not None:
        # With --t-end the interval is exact; else it starts short and doubles as the run goes on.
        interval = t_end / (n_snapshots - 1) if t_end is not None and t_end > 0 else FIRST_SNAPSHOT_INTERVAL
        output = Output(snapshot_interval=interval, max_snapshots=n_snapshots, progress=progress)
    if method == "paper" and t_end is None:
        # The explicit scheme needs ~1e6 steps per steady state [KBH Sec. V]: say so before it starts.
        note(
            "note: the paper's explicit scheme takes ~1e6 steps to a steady state (minutes to hours); "
            "give --t-end to bound it, Ctrl-C keeps what was computed",
            quiet,
            err=True,
        )
    result = simulate(
        m,
        k,
        wavelengths=wavelengths,
        init=InitialBed(init, amplitude=amplitude, seed=seed),
        t_end=t_end,
        method=method,
        options=options,
        resolution=Resolution(n_modes=n_modes, max_modes=max_modes, tol=tol),
        steady=SteadyStateCriterion(steady_tol=steady_tol),
        output=output,
    )
    # Written even after Ctrl-C: simulate returns the partial result then.
    if out is not None:
        write_output(result, out, physical=physical, overwrite=overwrite)
    if plot is not None:
        from ..figures import save_figure, simulation_figure

        save_figure(simulation_figure(result), plot)
    if animate is not None:
        from ..figures._simulation import save_simulation_animation

        save_simulation_animation(result, animate)
    d = result.diagnostics
    flat = result.status.name == "FLAT"
    if as_json:
        d = result.to_dict()
        if flat:
            # A decayed bed has no ripple to move: the drift of its last round-off is no speed.
            d.update(phase_velocity=None, error_estimate=None)
        if out is not None:
            d["out"] = out
        if plot is not None:
            d["plot"] = plot
        if animate is not None:
            d["animate"] = animate
        emit_json(d)
        if result.status.name == "INTERRUPTED":
            raise click.exceptions.Exit(130)
        return
    click.echo(f"{m.label} model, J = {m.J:g}, k = {k:.6g}, method {method}: {cli_text(result.message)}")
    if flat:
        click.echo(
            f"t = {d['t_end']:.6g} after {d['steps']} steps ({result.wall_time:.3g} s); {d['n_modes']} modes; "
            f"the bed is flat (no ripple, no phase velocity), mean height = {d['mean_height']:.3g}"
        )
    elif result.stopped_early:
        # No steady state: the answers measured from the series, with their change over its last samples.
        s = result.settling
        click.echo(f"t = {d['t_end']:.6g} after {d['steps']} steps ({result.wall_time:.3g} s); {d['n_modes']} modes")
        a1 = format_number(s.a1, s.a1_change if s.a1_change > 0 else None, digits=6)
        v = format_number(s.phase_velocity, s.velocity_change if s.velocity_change > 0 else None, digits=6)
        click.echo(f"a1 = {a1}, phase velocity = {v}, mean height = {d['mean_height']:.3g}")
        click.echo(harmonics_text(d))
    else:
        if math.isfinite(d["error_estimate"]):
            error = f"estimated relative error {format_error(d['error_estimate'])}"
        elif math.isfinite(d["time_error"]):
            error = f"estimated time-discretisation error {format_error(d['time_error'])} (relative, of the final bed)"
        else:
            error = "no error estimate"
        click.echo(
            f"t = {d['t_end']:.6g} after {d['steps']} steps ({result.wall_time:.3g} s); {d['n_modes']} modes, {error}"
        )
        relative = d["error_estimate"] if math.isfinite(d["error_estimate"]) else d["time_error"]
        a1, v = (format_number(d[key], abs(d[key]) * relative, digits=6) for key in ("a1", "phase_velocity"))
        click.echo(f"a1 = {a1}, phase velocity = {v}, mean height = {format_number(d['mean_height'])}")
        click.echo(harmonics_text(d))
    if d["folded"]:
        click.echo("the landing map folded during the run (spectral accuracy reduced)")
    for path in (out, plot, animate):
        if path is not None:
            note(f"wrote {path}", quiet)
    if result.status.name == "INTERRUPTED":
        raise click.exceptions.Exit(130)


def _refuse_contradictions(
    method: str, *, n_modes: int | None, max_modes: int | None, t_end: float | None, n_snapshots: int | None
) -> None:
    """Options that cannot hold together: refused (exit status 2) rather than one silently ignored."""
    if n_modes is not None and max_modes is not None:
        raise click.UsageError(
            f"--modes {n_modes} forces the resolution and --max-modes {max_modes} caps the adaptive one: give one"
        )
    if method != "spectral" and max_modes is not None:
        raise click.UsageError(f"--max-modes caps the adaptive spectral resolution, not --method {method}")
    if n_snapshots is not None and t_end is not None and n_snapshots > 1 and t_end / (n_snapshots - 1) <= 0.0:
        raise click.UsageError(f"--snapshots {n_snapshots} cannot be spaced evenly over --t-end {t_end:g}")


def _scheme_options(method: str, **given: Any):
    """The scheme's option object from the CLI's; an option of the other scheme is an error."""
    spectral = {"dt_max": "--dt-max", "rtol": "--rtol", "nufft_eps": "--nufft-eps"}
    paper = {"n_sites": "--sites", "dt_factor": "--dt-factor"}
    mine, other, cls = (spectral, paper, SpectralOptions) if method == "spectral" else (paper, spectral, PaperOptions)
    for name, flag in other.items():
        if given.get(name) is not None:
            raise click.UsageError(f"{flag} applies to the other method, not --method {method}")
    chosen = {name: given[name] for name in mine if given.get(name) is not None}
    if "rtol" in chosen:
        # --rtol is the tolerance that sets the step (SpectralOptions.change_tol; SpectralOptions.rtol,
        # against the size of the bed, binds only where the bed barely changes, at a steady ripple).
        chosen["change_tol"] = chosen.pop("rtol")
    return cls(**chosen)


simulate_command.name = "simulate"


def harmonics_text(d: dict[str, Any]) -> str:
    """The second and third harmonics' amplitude ratios and phases (no error of their own: 6 digits)."""
    return ", ".join(f"{key} = {format_number(d[key], digits=6)}" for key in ("r2", "theta2", "r3", "theta3"))
