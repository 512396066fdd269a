"""``saltation drift``: where a law parameter turns the ripple's drift downwind."""

from __future__ import annotations

import click

from ._common import (
    LAW_NAME,
    check_outputs,
    cli_text,
    emit_json,
    json_option,
    max_modes_option,
    note,
    out_option,
    overwrite_option,
    plot_option,
    quiet_option,
    show_progress,
    tol_option,
)
from ._physical import physical_option, write_output


def _law_option(f):
    return click.option("--law", "law", type=LAW_NAME, required=True, help="The saltation law (`saltation laws`).")(f)


@click.command()
@_law_option
@click.option("--param", "params", multiple=True, metavar="KEY=VALUE", help="Other parameters of the law (repeatable).")
@click.option("--vary", "vary", required=True, help="The law parameter to continue in.")
@click.option("--range", "value_range", type=(float, float), required=True, metavar="A B", help="Parameter range.")
@click.option("--J", "J", type=click.FloatRange(min=0.0, min_open=True), required=True, help="Flux J (> 0).")
@click.option("--k", "k", type=click.FloatRange(min=0.0, min_open=True), default=None, help="Wave number (1/L0).")
@click.option(
    "--points", "n_points", type=click.IntRange(min=2), default=11, show_default=True, help="Rows of the table."
)
@click.option(
    "--modes",
    "n_modes",
    type=click.IntRange(min=3),
    default=None,
    help="Force the Fourier modes of the branch (default: chosen to meet --tol).",
)
@tol_option
@max_modes_option(512, "Most modes of the adaptive resolution and of the reversal's extrapolation.")
@click.option("--no-eckhaus", "no_eckhaus", is_flag=True, help="Skip the exact Eckhaus band at each point.")
@click.option(
    "--no-check", "no_check", is_flag=True, help="Skip the second location of the reversal by time integrations."
)
@physical_option("Add speeds in cm/min, and write --out in SI units (m, s, m s-1), with this sand preset.")
@out_option("Write the branch in the law parameter as NetCDF (.nc).")
@plot_option("Figure of v against the parameter (format from the suffix).")
@overwrite_option
@json_option
@quiet_option
def drift(
    law,
    params,
    vary,
    value_range,
    J,
    k,
    n_points,
    n_modes,
    tol,
    max_modes,
    no_eckhaus,
    no_check,
    physical,
    out,
    plot,
    overwrite,
    as_json,
    quiet,
) -> None:
    """Continue the ripple of wave number k (default: fastest-growing) in a law parameter; locate drift reversal.

    The reversal is located on the branch (as ``saltation branch --vary``) and
    extrapolated in the modes, with its error estimate; a bisection on time
    integrations at the first of those resolutions checks it.
    """
    from ..travelling import drift_reversal
    from ._common import resolve_law
    from ._travelling import _refuse_modes_with_max_modes

    check_outputs(kind="drift", overwrite=overwrite, out=out, plot=plot)
    _refuse_modes_with_max_modes(n_modes, max_modes)
    base = resolve_law(law, law, params)
    from ..models import get_law
    from ._onset import refuse_branch_start

    # No ripple at the first point (below onset, outside the band, outside the law's domain): one line
    # (exit 2), before the branch; the range is continued from its first value. An empty range is the API's.
    if value_range[0] != value_range[1]:
        refuse_branch_start(get_law(base, J), vary, k, *value_range)
    result = drift_reversal(
        base, vary, value_range, J, k=k, n_points=n_points, n_modes=n_modes, tol=tol, max_modes=max_modes,
        eckhaus=not no_eckhaus, simulation_check=not no_check, progress=show_progress(quiet or as_json),
    )  # fmt: skip
    data = result.to_dict()
    phys = None
    if physical is not None:
        from ..field import get_sand_preset, physical_drift

        phys = data["physical"] = physical_drift(result, get_sand_preset(physical))
    if out is not None:
        write_output(result, out, physical=physical, overwrite=overwrite)
        data["out"] = out
    if plot is not None:
        from ..figures import plot_drift, save_figure
        from ..figures._common import new_figure

        fig, axes = new_figure()
        plot_drift(result, ax=axes[0, 0])
        save_figure(fig, plot)
        data["plot"] = plot
    if as_json:
        emit_json(data)
        return
    for path in (out, plot):
        if path is not None:
            note(f"wrote {path}", quiet)
    click.echo(f"{result.law}, J = {result.J:g}, k = {result.k:.6g}: {cli_text(result.message)}")
    if result.linear_reversal is not None:
        click.echo(f"  linear phase velocity at the fastest mode reverses at {vary} = {result.linear_reversal:.6g}")
    click.echo(f"  {vary:>12s} {'a1':>10s} {'v':>11s} {'v_linear':>11s} {'Eckhaus band':>21s}")
    for i, p in enumerate(result.points):
        band = f"[{p.eckhaus_low:.4f}, {p.eckhaus_high:.4f}]"
        line = f"  {p.value:12.6g} {p.a1:10.5g} {p.phase_velocity:11.5g} {p.linear_phase_velocity:11.5g} {band:>21s}"
        if phys is not None:
            line += f"  {phys['points'][i]['speed']:+9.4g} cm/min"
        click.echo(line)
    if phys is not None:
        field = ", ".join(f"{o['wavelength']:g} cm at {o['speed']:g} cm/min" for o in phys["field_speeds"])
        click.echo(f"  ({phys['sand']}: D/L0 = {phys['velocity_unit']:.4g} cm/min; field ripples: {field})")
