"""``saltation eckhaus-test``: the Eckhaus test by simulation of a uniform train of ripples."""

from __future__ import annotations

import click

from ._common import (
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


def _law_option(f):
    # LAW_NAME reads the registry when the command runs, not when the CLI is imported (plug-ins load lazily)
    from ._common import LAW_NAME

    return click.option("--law", "law", type=LAW_NAME, required=True, help="The saltation law (`saltation laws`).")(f)


@click.command("eckhaus-test")
@_law_option
@click.option("--param", "params", multiple=True, metavar="KEY=VALUE", help="Other parameters of the law (repeatable).")
@click.option("--J", "J", type=click.FloatRange(min=0.0, min_open=True), required=True, help="Flux J (> 0).")
@click.option(
    "--k", "k", type=click.FloatRange(min=0.0, min_open=True), required=True, help="Wave number of the train (1/L0)."
)
@click.option(
    "--wavelengths", type=click.IntRange(min=4), default=128, show_default=True, help="Ripples in the domain."
)
@click.option("--t-end", "t_end", type=float, default=2000.0, show_default=True, help="Last time (L0^2/D).")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True, help="Seed of the noise.")
@click.option(
    "--noise", type=click.FloatRange(min=0.0, min_open=True), default=1e-4, show_default=True, help="Noise amplitude."
)
@click.option(
    "--modes-per-wavelength",
    "modes_per_wavelength",
    type=click.IntRange(min=4),
    default=8,
    show_default=True,
    help="Fourier coefficients per wavelength.",
)
@click.option(
    "--sample-interval",
    "sample_interval",
    type=float,
    default=2.0,
    show_default=True,
    help="Time between samples (L0^2/D).",
)
@click.option(
    "--settle",
    "settle_time",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Stop once the crest count has kept its value this long after a slip (default: run to --t-end).",
)
@click.option(
    "--max-time",
    "max_time",
    type=click.FloatRange(min=0.0, min_open=True),
    default=None,
    help="Wall-clock seconds the integration may take; then the samples so far are measured, "
    "written, and the exit status is 1 (default: no limit).",
)
@click.option("--progress/--no-progress", default=None, help="Progress bar (default: when stderr is a terminal).")
@out_option("Write the crest count, sideband norm and slips as NetCDF (.nc).")
@plot_option("Kymographs of h, k(x, t) and A(x, t) with the crest count (PNG/PDF/SVG).")
@overwrite_option
@json_option
@quiet_option
def eckhaus_test_command(
    law,
    params,
    J,
    k,
    wavelengths,
    t_end,
    seed,
    noise,
    modes_per_wavelength,
    sample_interval,
    settle_time,
    max_time,
    progress,
    out,
    plot,
    overwrite,
    as_json,
    quiet,
) -> None:
    """A uniform train at k plus noise: does it slip, how fast do its sidebands grow, where does k end?"""
    from ..dynamics import eckhaus_test
    from ..dynamics._eckhaus import _check_resolution
    from ..models import get_law
    from ._common import resolve_law

    check_outputs(kind="eckhaus_test", overwrite=overwrite, out=out, plot=plot)
    model = get_law(resolve_law(law, law, params), J)
    from ._onset import refuse_without_ripple

    # A train needs a ripple: below onset or outside the band of growing modes, one line (exit 2) first.
    refuse_without_ripple(model, k)
    # Far above onset more bands grow than the bed's modes hold: one line naming the option, before any work.
    _check_resolution(model, k, modes_per_wavelength, "--modes-per-wavelength")
    result = eckhaus_test(
        model,
        k,
        wavelengths=wavelengths,
        t_end=t_end,
        seed=seed,
        noise=noise,
        modes_per_wavelength=modes_per_wavelength,
        sample_interval=sample_interval,
        settle_time=settle_time,
        max_time=max_time,
        progress=show_progress(quiet or as_json, progress),
    )
    data = result.to_dict()
    if out is not None:
        result.to_netcdf(out, overwrite=overwrite)
        data["out"] = out
    if plot is not None:
        from ..dynamics import dynamics_figure
        from ..figures import save_figure

        title = f"{result.model.name}, J = {J:g}, k = {k:.5g}, {wavelengths} wavelengths"
        save_figure(dynamics_figure(result.measures(), title=title), plot)
        data["plot"] = plot
    if as_json:
        emit_json(data)
    else:
        for path in (out, plot):
            if path is not None:
                note(f"wrote {path}", quiet)
        click.echo(cli_text(result.message))
        click.echo(
            f"  band [{result.band[0]:.6g}, {result.band[1]:.6g}]; measured growth {result.measured_growth:.5g} "
            f"at mu = {result.measured_mu:.4g}; Bloch {result.bloch_growth:.5g} at mu = {result.bloch_mu:.4g} "
            f"(whole zone {result.bloch_growth_continuum:.5g}); {result.run.steps} steps, {result.run.wall_time:.3g} s"
        )
    if result.status.name == "INTERRUPTED":
        raise click.exceptions.Exit(130)
    if result.status.name == "TIME_LIMIT":
        click.echo(
            f"saltation: stopped at --max-time {max_time:g} s at t = {result.t_end:.6g} of --t-end {t_end:g}; "
            "raise --max-time, or lower --wavelengths or --t-end",
            err=True,
        )
        raise click.exceptions.Exit(1)


@click.command("wavelength-selection")
@click.option(
    "--law",
    "laws",
    multiple=True,
    help="A registered law (repeatable; default: every law, at its defaults and its typical values).",
)
@click.option("--lattice/--no-lattice", default=True, show_default=True, help="Add the lattice model (split rule).")
@click.option(
    "--flux-ratio",
    "flux_ratio",
    type=click.FloatRange(min=1.0, min_open=True),
    default=1.021,
    show_default=True,
    help="J as a multiple of each law's onset J_c.",
)
@click.option("--seeds", type=click.IntRange(min=1), default=10, show_default=True, help="Seeds per law.")
@click.option(
    "--wavelengths",
    type=click.IntRange(min=4),
    default=256,
    show_default=True,
    help="Fastest-mode wavelengths per bed.",
)
@click.option("--t-end", "t_end", type=float, default=1000.0, show_default=True, help="Last time (L0^2/D).")
@click.option("--workers", type=click.IntRange(min=1), default=None, help="Processes (default: the cores).")
@json_option
@quiet_option
def wavelength_selection_command(laws, lattice, flux_ratio, seeds, wavelengths, t_end, workers, as_json, quiet):
    """Beds from noise: final k of every law (mean +- spread over seeds) against its fastest mode and band."""
    from ..dynamics import selection_table
    from ..dynamics._selection_table import format_table

    def progress(study) -> None:
        note(cli_text(study.message), quiet or as_json, err=True)

    studies = selection_table(
        laws or None,
        lattice=lattice,
        flux_ratio=flux_ratio,
        seeds=seeds,
        workers=workers,
        progress=progress,
        wavelengths=wavelengths,
        t_end=t_end,
    )
    if as_json:
        emit_json({"rows": [s.row() for s in studies], "studies": [s.to_dict() for s in studies]})
        return
    click.echo(format_table(studies))
