"""``saltation linear``: critical point and stability diagram [KBH Sec. III]."""

from __future__ import annotations

import click

from .. import linear as lin
from ..models import get_model
from ._common import check_outputs, emit_json, flux_option, json_option, model_option, overwrite_option, plot_option


@click.command()
@model_option
@flux_option("Flux J (> 0): also report the unstable band(s).")
@json_option
@plot_option("Write the J–k diagram, and with --J sigma(k), omega(k) and the 2D growth-rate map (PNG/PDF/SVG).")
@overwrite_option
def linear(model: str, J: float | None, as_json: bool, plot: str | None, overwrite: bool) -> None:
    """Linear stability of the flat bed: critical point, bands, velocities.

    A law whose flat bed is stable at every flux has no onset (``onset`` null in
    --json); one whose onset is long-wave (k_c -> 0) reports its J_c with
    ``onset`` "long-wave". Both are answers, not errors.
    """
    check_outputs(kind="linear", overwrite=overwrite, plot=plot)
    crit: lin.CriticalPoint | None
    error: lin.OnsetError | None = None
    if J is not None:
        stability = lin.linear_stability(get_model(model, J))
        result = stability.to_dict()
        crit = stability.critical
        onset_message = stability.onset_message
    else:
        try:
            crit = lin.critical_point(model)
        except lin.OnsetError as exc:
            crit, error = None, exc
        m = get_model(model, 1.0)
        result = lin.onset_fields(m, error, crit)
        onset_message = result["onset_message"]
    if plot is not None:
        if crit is None:
            raise click.BadParameter(f"there is no J-k diagram to draw: {onset_message}", param_hint="--plot")
        from ..figures import save_figure, stability_diagram

        fig = stability_diagram(model, J=J)
        save_figure(fig, plot)
        result["plot"] = plot
    if as_json:
        emit_json(result)
        return
    click.echo(f"model: {result['model']}")
    if crit is not None:
        click.echo(
            f"critical point: k_c = {crit.k_c:.6f}, J_c = {crit.J_c:.6f}, wavelength_c = {crit.wavelength_c:.6f}"
        )
        click.echo(
            f"at onset: phase velocity = {crit.phase_velocity_c:.6f}, group velocity = {crit.group_velocity_c:.6f}"
        )
    elif result["onset"] == "long-wave":
        click.echo(f"long-wave onset: k_c -> 0, J_c = {result['J_c']:.6f}")
        click.echo(f"  {onset_message}")
    else:
        click.echo(f"no onset: {onset_message}")
    if J is not None:
        if stability.stable:
            below = "" if stability.J_c is None else " (J < J_c)" if J < stability.J_c else ""
            click.echo(f"J = {J}: flat bed stable{below}, no unstable band")
        for band in stability.bands:
            click.echo(f"J = {J}: unstable band {band.k_low:.6f} < k < {band.k_high:.6f}")
        if not stability.stable:
            click.echo(
                f"fastest mode k = {stability.k_max:.6f}, sigma = {stability.sigma_max:.6g}, "
                f"phase velocity = {stability.phase_velocity:.6f}, group velocity = {stability.group_velocity:.6f}"
            )
    if plot is not None:
        click.echo(f"wrote {plot}")
