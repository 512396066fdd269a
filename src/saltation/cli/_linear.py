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
    """Linear stability of the flat bed: critical point, bands, velocities."""
    check_outputs(kind="linear", overwrite=overwrite, plot=plot)
    if J is not None:
        stability = lin.linear_stability(get_model(model, J))
        result = stability.to_dict()
        crit = stability.critical
    else:
        crit = lin.critical_point(model)
        result = crit.to_dict()
    if plot is not None:
        from ..figures import save_figure, stability_diagram

        fig = stability_diagram(model, J=J)
        save_figure(fig, plot)
        result["plot"] = plot
    if as_json:
        emit_json(result)
        return
    click.echo(f"model: {crit.model}")
    click.echo(f"critical point: k_c = {crit.k_c:.6f}, J_c = {crit.J_c:.6f}, wavelength_c = {crit.wavelength_c:.6f}")
    click.echo(f"at onset: phase velocity = {crit.phase_velocity_c:.6f}, group velocity = {crit.group_velocity_c:.6f}")
    if J is not None:
        if stability.stable:
            click.echo(f"J = {J}: flat bed stable (J < J_c)")
        for band in stability.bands:
            click.echo(f"J = {J}: unstable band {band.k_low:.6f} < k < {band.k_high:.6f}")
        if not stability.stable:
            click.echo(
                f"fastest mode k = {stability.k_max:.6f}, sigma = {stability.sigma_max:.6g}, "
                f"phase velocity = {stability.phase_velocity:.6f}, group velocity = {stability.group_velocity:.6f}"
            )
    if plot is not None:
        click.echo(f"wrote {plot}")
