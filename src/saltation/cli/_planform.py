"""``saltation simulate --size LX LY``: the 2D ripple field (saltation.planform), and ``stability --transverse``.

``simulate`` hands its arguments to :data:`planform_command` when ``--size`` is
among them (:class:`SizeDispatch`), so the 1D and 2D runs share one command name
while each keeps its own options (``--modes N`` in 1D, ``--modes NX NY`` in 2D).
"""

from __future__ import annotations

import math
from typing import Any

import click

from ..models import get_model
from ._common import (
    animate_option,
    check_outputs,
    cli_text,
    emit_json,
    flux_option,
    json_option,
    model_option,
    note,
    out_option,
    overwrite_option,
    plot_option,
    quiet_option,
    show_progress,
    wavenumber_option,
)
from ._domains import apply_domains
from ._physical import physical_option, require_out, write_output

__all__ = ["SizeDispatch", "planform_command", "transverse_report", "eckhaus_check"]

#: Default x Fourier coefficients (and rows) per critical wavelength of the domain.
MODES_PER_WAVELENGTH = 8


def _default_modes(length: float, k_c: float) -> int:
    return max(8, math.ceil(MODES_PER_WAVELENGTH * length * k_c / (2 * math.pi)))


def eckhaus_check(model, wavelength: float, length_x: float, n_modes_x: int, *, n_modes: int = 16) -> dict[str, Any]:
    """Whether the dominant wave number ``2 pi / wavelength`` lies in the exact Eckhaus band at this J.

    Outside, ``eckhaus_note`` says why: no wave number ``2 pi m / L_x`` of the domain
    lies in the band, or the pattern kept the fastest-growing mode it selected from noise.
    """
    import numpy as np

    from ..linear import unstable_bands
    from ..travelling import eckhaus_boundary

    k = 2 * math.pi / wavelength if wavelength and math.isfinite(wavelength) else math.nan
    lo, hi = eckhaus_boundary(model, n_modes=n_modes)
    inside = bool(lo <= k <= hi) if math.isfinite(k) and math.isfinite(lo) else False
    note = ""
    if not inside:
        allowed = 2 * math.pi * np.arange(1, n_modes_x) / length_x
        in_band = allowed[(allowed >= lo) & (allowed <= hi)] if math.isfinite(lo) else allowed[:0]
        if not math.isfinite(k):
            note = "the bed is flat: no dominant wave number"
        elif in_band.size == 0:
            note = (
                f"no wave number 2 pi m / L_x of the domain lies in the band [{lo:.6g}, {hi:.6g}]: "
                "enlarge --size along the wind"
            )
        else:
            k_max = unstable_bands(model)[0].k_max
            note = (
                f"the pattern kept the domain's mode nearest the fastest-growing k_max = {k_max:.6g}, outside the "
                f"band; the domain holds {in_band.size} wave number(s) inside it (e.g. {in_band[0]:.6g}) and the "
                "Eckhaus instability that would move it there grows slowly near the band edge: raise --t-end"
            )
    return {"eckhaus_k_low": lo, "eckhaus_k_high": hi, "dominant_k": k, "in_eckhaus_band": inside, "eckhaus_note": note}


@click.command(name="simulate")
@model_option
@flux_option("Flux J (> 0).", required=True)
@click.option("--size", "size", type=float, nargs=2, required=True, metavar="LX LY", help="Domain (L0).")
@click.option(
    "--modes",
    "modes",
    type=int,
    nargs=2,
    default=None,
    metavar="NX NY",
    help="x Fourier coefficients and rows (default 8 per critical wavelength).",
)
@click.option("--init", type=click.Choice(["noise", "sine"]), default="noise", show_default=True)
@wavenumber_option("Wave number of --init sine (1/L0); default k_c.")
@click.option("--amplitude", type=float, default=None, help="Initial amplitude (L0/b; noise 1e-3, sine 0.1).")
@click.option("--seed", type=int, default=None, help="Seed of the noise.")
@click.option("--t-end", "t_end", type=float, default=100.0, show_default=True, help="End time (L0^2/D).")
@click.option("--sample-interval", type=float, default=1.0, show_default=True, help="Measurement interval.")
@click.option("--snapshot", "snapshot_times", type=float, multiple=True, help="Store the bed at this time (repeat).")
@click.option(
    "--rtol",
    type=float,
    default=None,
    help="Relative local error per step, measured against the change of the bed over the step "
    "(SpectralOptions.change_tol, default 0.01): it sets the step size.",
)
@click.option("--threads", type=int, default=1, show_default=True, help="finufft threads.")
@click.option("--eckhaus", is_flag=True, help="Also check the dominant wave number against the exact Eckhaus band.")
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: when stderr is a terminal).")
@json_option
@out_option("Write the run as NetCDF (.nc, dims time, snapshot_time, y, x).")
@physical_option()
@plot_option("Write top view, crest lines, profile along the wind and time series (PNG/PDF/SVG).")
@animate_option("Write the pattern's drift as an animation (.gif, or .mp4 with ffmpeg).")
@overwrite_option
@quiet_option
def planform_command(
    model: str,
    J: float,
    size: tuple[float, float],
    modes: tuple[int, int] | None,
    init: str,
    k: float | None,
    amplitude: float | None,
    seed: int | None,
    t_end: float,
    sample_interval: float,
    snapshot_times: tuple[float, ...],
    rtol: float | None,
    threads: int,
    eckhaus: bool,
    progress: bool | None,
    as_json: bool,
    out: str | None,
    physical: str | None,
    plot: str | None,
    animate: str | None,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Simulate the 2D bed h_t = lap h + J(dxi/dx - 1) on an LX x LY periodic domain."""
    from ..linear import critical_point
    from ..planform import simulate_planform
    from ..planform._result import FILE_KIND
    from ..simulation import SpectralOptions

    require_out(physical, out)
    check_outputs(kind=FILE_KIND, overwrite=overwrite, out=out, plot=plot, animate=animate)
    m = get_model(model, J)
    k_c = critical_point(m).k_c
    if modes is None:
        modes = (_default_modes(size[0], k_c), _default_modes(size[1], k_c))
    options = SpectralOptions() if rtol is None else SpectralOptions(change_tol=rtol)
    snaps = sorted(snapshot_times) if snapshot_times else None
    if snaps is not None and t_end not in snaps:
        snaps.append(t_end)
    result = simulate_planform(
        m,
        size,
        modes,
        init=init,
        k=k if k is not None else k_c,
        amplitude=amplitude,
        seed=seed,
        t_end=t_end,
        sample_interval=sample_interval,
        snapshot_times=snaps,
        options=options,
        nthreads=threads,
        progress=show_progress(quiet, progress),
    )
    # Written even after Ctrl-C: the partial run is returned then.
    if out is not None:
        write_output(result, out, physical=physical, overwrite=overwrite)
    if plot is not None:
        from ..figures import save_figure
        from ..planform import planform_figure

        save_figure(planform_figure(result), plot)
    if animate is not None:
        from ..planform._figures import save_planform_animation

        save_planform_animation(result, animate)
    d = result.to_dict()
    d.update(method="spectral", converged=False, folded=False)
    if eckhaus and not result.flat:
        d.update(eckhaus_check(m, d["wavelength"], size[0], modes[0]))
    for key, path in (("out", out), ("plot", plot), ("animate", animate)):
        if path is not None:
            d[key] = path
    if as_json:
        emit_json(d)
    else:
        click.echo(f"{m.label} model, J = {m.J:g}, {size[0]:g} x {size[1]:g} L0, modes {modes[0]} x {modes[1]}:")
        click.echo(f"  {cli_text(result.message)}")
        click.echo(f"  t = {result.t_end:.6g} after {result.steps} steps ({result.wall_time:.3g} s)")
        if result.flat:
            why = "decayed" if result.status.name == "FLAT" else "below onset: every mode of the domain decays"
            click.echo(
                f"  the bed is flat ({why}): no ripple, no wavelength, no phase velocity; "
                f"amplitude = {d['amplitude']:.4g}"
            )
            if eckhaus:
                click.echo("  no Eckhaus check: there is no ripple")
        else:
            click.echo(
                f"  wavelength = {d['wavelength']:.6g} (mean {d['mean_wavelength']:.6g}), orientation = "
                f"{d['orientation']:.3g} deg, phase velocity = {d['phase_velocity']:.6g}, "
                f"amplitude = {d['amplitude']:.4g}"
            )
            click.echo(
                f"  defects = {d['defects']} ({d['crest_ends']} crest ends, {d['junctions']} Y-junctions), "
                f"straightness = {d['straightness']:.4f}"
            )
        if eckhaus and not result.flat:
            where = "inside" if d["in_eckhaus_band"] else "outside"
            click.echo(
                f"  dominant k = {d['dominant_k']:.6g} is {where} the exact Eckhaus band "
                f"[{d['eckhaus_k_low']:.6g}, {d['eckhaus_k_high']:.6g}]"
                + (f": {d['eckhaus_note']}" if d["eckhaus_note"] else "")
            )
        for path in (out, plot, animate):
            if path is not None:
                note(f"wrote {path}", quiet)
    if result.status.name == "INTERRUPTED":
        raise click.exceptions.Exit(130)


# Every number option is checked against its domain of validity when parsed (cli/_domains.py).
apply_domains(planform_command)


class SizeDispatch(click.Command):
    """A command that runs as :data:`planform_command` when ``--size`` is given (2D), else as itself."""

    @staticmethod
    def _is_2d(args: list[str]) -> bool:
        return any(a == "--size" or a.startswith("--size=") for a in args)

    def parse_args(self, ctx: click.Context, args: list[str]) -> list[str]:
        if self._is_2d(args):
            ctx.meta["saltation_planform"] = True
            # The 2D command's help and usage too: the context runs as that command from here.
            ctx.command = planform_command
            return planform_command.parse_args(ctx, args)
        return super().parse_args(ctx, args)

    def invoke(self, ctx: click.Context) -> Any:
        if ctx.meta.get("saltation_planform"):
            return planform_command.invoke(ctx)
        return super().invoke(ctx)

    def format_epilog(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        super().format_epilog(ctx, formatter)
        formatter.write_paragraph()
        formatter.write_text(
            "2D beds: add --size LX LY (then --modes NX NY); 'saltation simulate --size 1 1 --help' lists the "
            "2D options (docs/planform.md)."
        )


def transverse_report(ripple, n_mu: int) -> dict[str, Any]:
    """The transverse keys of ``saltation stability --transverse`` for one ripple."""
    from ..planform import transverse_stability

    return transverse_stability(ripple, n_mu=n_mu).to_dict()
