"""``saltation travelling``, ``branch`` and ``stability``: travelling ripples of the full model."""

from __future__ import annotations

from typing import Any

import click

from .._numbers import format_number, supported_digits
from .._results import law_fields
from ..models import get_model
from ._common import (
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

_J_OPTION = flux_option("Flux J (> J_c).", required=True)
_MAX_MODES_OPTION = max_modes_option(512, "Most modes of the adaptive resolution (its check uses up to this many).")


def _numerics(f):
    """``--modes``, ``--tol`` and ``--max-modes``: the resolution, as in ``simulate``."""
    return modes_option(tol_option(_MAX_MODES_OPTION(f)))


def _refuse_modes_with_max_modes(n_modes: int | None, max_modes: int) -> None:
    # --modes forces the size, --max-modes caps the adaptive one: both given, one would be ignored.
    ctx = click.get_current_context(silent=True)
    given = ctx is not None and ctx.get_parameter_source("max_modes") == click.core.ParameterSource.COMMANDLINE
    if n_modes is not None and given:
        raise click.UsageError(
            f"--modes {n_modes} forces the resolution and --max-modes {max_modes} caps the adaptive one: give one"
        )


def _refuse_without_onset(model: Any) -> None:
    """One line (exit 2), before any work, for a law whose flat bed is stable at every flux: no ripple bifurcates."""
    import contextlib

    from ..linear import LongWaveOnsetError, critical_point

    with contextlib.suppress(LongWaveOnsetError):  # a long-wave onset has ripples at finite k all the same
        critical_point(model)


def _solve(model: str, J: float, k: float, n_modes: int | None, mean_height: float, tol: float, max_modes: int):
    from ..limits import check_memory, travelling_memory
    from ..travelling import travelling_ripple

    _refuse_modes_with_max_modes(n_modes, max_modes)
    if mean_height == 0.0:
        from ._onset import refuse_without_ripple

        # Below onset or outside the band of growing modes: one line (exit 2), before the solve.
        refuse_without_ripple(get_model(model, J), k)
    else:  # a creep flux's symbol depends on the mean height: only the law's onset is checked
        _refuse_without_onset(model)
    if n_modes is not None:
        # The commands report the error estimate: a second solve at twice the modes.
        check_memory(travelling_memory(2 * n_modes), label="--modes", value=n_modes, what="the error estimate's solve")

    return travelling_ripple(
        get_model(model, J), k, n_modes=n_modes, mean_height=mean_height, tol=tol, max_modes=max_modes
    )


@click.command()
@model_option
@_J_OPTION
@wavenumber_option("Ripple wave number k (> 0, inside the unstable band).", required=True)
@_numerics
@click.option("--mean-height", "mean_height", type=float, default=0.0, show_default=True, help="Mean height h0.")
@out_option("Write the ripple (profile, Fourier coefficients, Bloch growth rates) as NetCDF (.nc).")
@physical_option()
@json_option
@overwrite_option
@quiet_option
def travelling(
    model: str,
    J: float,
    k: float,
    n_modes: int | None,
    tol: float,
    max_modes: int,
    mean_height: float,
    out: str | None,
    physical: str | None,
    as_json: bool,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Solve for the travelling ripple H(x - vt) at (J, k) by Newton's method."""
    from ..travelling import bloch_stability
    from ..travelling._result import ripple_dataset

    require_out(physical, out)
    check_outputs(kind="travelling", overwrite=overwrite, out=out)
    r = _solve(model, J, k, n_modes, mean_height, tol, max_modes)
    # far above onset the ripple needs hundreds of modes and each Bloch matrix ~0.5 s: a progress bar
    s = bloch_stability(r, progress=show_progress(quiet or as_json))
    if out is not None:
        write_output(ripple_dataset(r, s), out, physical=physical, overwrite=overwrite)
    result = r.to_dict()
    result.update(stable=s.stable, max_growth=s.max_growth, stability=s.to_dict())
    result["run"] = {"modes": n_modes, "tol": tol, "max_modes": max_modes, "mean_height": mean_height}
    if out is not None:
        result["out"] = out
    if as_json:
        emit_json(result)
        return
    click.echo(f"{r.model.label} ripple at J = {J}, k = {k}: {cli_text(r.message)}")
    # a1 and v with the digits their estimated error supports; the harmonics' ratios and phases have no
    # estimate of their own and print to 6 significant digits
    click.echo(
        f"a1 = {with_relative_error(r.a1, r.error_estimate)}, "
        f"phase velocity = {with_relative_error(r.phase_velocity, r.error_estimate)}, "
        f"r2 = {format_number(result.get('r2', float('nan')), digits=6)}, "
        f"theta2 = {format_number(result.get('theta2', float('nan')), digits=6)}, "
        f"r3 = {format_number(result.get('r3', float('nan')), digits=6)}, "
        f"theta3 = {format_number(result.get('theta3', float('nan')), digits=6)}"
    )
    click.echo(f"{r.n_modes} modes, estimated relative error of a1 and v {r.error_estimate:.2g}")
    click.echo(f"Bloch: {cli_text(s.message)}")
    if out is not None:
        note(f"wrote {out}", quiet)


@click.command()
@model_option
@_J_OPTION
@wavenumber_option("Ripple wave number k (> 0).", required=True)
@_numerics
@click.option("--n-mu", "n_mu", type=int, default=24, show_default=True, help="Bloch wave numbers on [0, k/2].")
@click.option("--transverse", is_flag=True, help="Also perturbations e^{i mu x + i l y} p(x) of the straight ripple.")
@json_option
def stability(
    model: str,
    J: float,
    k: float,
    n_modes: int | None,
    tol: float,
    max_modes: int,
    n_mu: int,
    transverse: bool,
    as_json: bool,
) -> None:
    """Floquet–Bloch stability of the travelling ripple at (J, k)."""
    from ..limits import check_count
    from ..travelling import bloch_stability

    check_count("n_mu", n_mu, label="--n-mu")  # before the ripple's solve
    r = _solve(model, J, k, n_modes, 0.0, tol, max_modes)
    s = bloch_stability(r, n_mu=n_mu, progress=show_progress(as_json))
    result = law_fields(r.model)
    result.update(J=J, k=k)
    result.update(s.to_dict())
    result["ripple"] = r.to_dict()
    result["run"] = {"modes": n_modes, "tol": tol, "max_modes": max_modes, "n_mu": n_mu}
    if transverse:
        from ._planform import transverse_report

        result["transverse"] = transverse_report(r, n_mu)
    if as_json:
        emit_json(result)
        return
    click.echo(
        f"{r.model.label} ripple at J = {J}, k = {k}: a1 = {rounded(r.a1, r.error_estimate)}, "
        f"v = {rounded(r.phase_velocity, r.error_estimate)}"
    )
    click.echo(f"Bloch: {cli_text(s.message)}")
    if transverse:
        click.echo(f"2D (mu, l): {cli_text(result['transverse']['message'])}")
    for mu, g in zip(s.mu, s.growth, strict=True):
        click.echo(f"  mu = {mu:10.5g}   growth = {g: .6e}")


@click.command()
@model_option
@flux_option("Flux J (> J_c); with --vary J the flux is the parameter and --J is not used.")
@click.option(
    "--vary",
    "vary",
    default="k",
    show_default=True,
    metavar="NAME",
    help="The parameter to continue in: k (at fixed --J), J (at fixed --k) or a parameter of the --law.",
)
@click.option(
    "--range",
    "value_range",
    type=float,
    nargs=2,
    default=None,
    metavar="A B",
    help="Continue from A to B (default: the band in k; the neutral flux J_n(k) to 2 J_n in J).",
)
@click.option("--k-range", "k_range", type=float, nargs=2, default=None, metavar="A B", help="The same as --range A B.")
@wavenumber_option("Wave number with --vary J or a law parameter (default there: the fastest-growing mode).")
@_numerics
@click.option(
    "--n-points",
    "n_points",
    type=int,
    default=None,
    help="Points on the branch (it ends after them); default: follow the family to its end (at most 200 points).",
)
@click.option("--no-stability", "no_stability", is_flag=True, help="Skip the Bloch stability of each point.")
@out_option("Write the branch (.nc).")
@physical_option()
@plot_option("Write a branch figure (PNG/PDF/SVG).")
@json_option
@overwrite_option
@quiet_option
def branch(
    model: Any,
    J: float | None,
    vary: str,
    value_range: tuple[float, float] | None,
    k_range: tuple[float, float] | None,
    k: float | None,
    n_modes: int | None,
    tol: float,
    max_modes: int,
    n_points: int | None,
    no_stability: bool,
    out: str | None,
    physical: str | None,
    plot: str | None,
    as_json: bool,
    overwrite: bool,
    quiet: bool,
) -> None:
    """Follow a ripple family by pseudo-arclength continuation in k, J or a law parameter.

    Reports every point with its error estimate and modes, the folds and the
    reversals of the drift (each located and extrapolated in the modes, with
    its error estimate). Output paths are checked before any work; Ctrl-C
    writes the points found so far and exits with status 130.
    """
    from ..travelling import continue_branch

    require_out(physical, out)
    check_outputs(kind="branch", overwrite=overwrite, out=out, plot=plot)
    if k_range is not None:
        # --k-range A B: the name of --range A B when the parameter is k
        if value_range is not None:
            raise click.UsageError("--k-range and --range are the same option: give one")
        if vary != "k":
            raise click.UsageError(f"--k-range continues in k, but --vary {vary}: give --range instead")
        value_range = k_range
    start, stop = value_range if value_range is not None else (None, None)
    _refuse_modes_with_max_modes(n_modes, max_modes)
    option = "--k-range" if k_range is not None else "--range"
    if start is not None and start == stop:
        raise click.BadParameter(
            f"must span an interval (two different ends), got {start:g} {stop:g}", param_hint=option
        )
    if vary != "J" and J is None:
        raise click.UsageError("--J is required (the fixed flux) unless --vary J")
    if vary == "J" and k is None:
        raise click.UsageError("--vary J continues at a fixed wave number: give --k")
    if vary == "k" and k is not None:
        raise click.UsageError("--vary k continues in the wave number: --k is not used, give --range A B")
    if vary not in ("k", "J") and stop is None:
        raise click.UsageError(f"--vary {vary} needs --range A B (the values of the law parameter)")
    law = get_model(model, J if J is not None else 1.0)
    from ._onset import refuse_branch_start

    # No ripple at the branch's first point (below onset, outside the band): one line (exit 2), before the solve.
    refuse_branch_start(law, vary, k, start, stop, option=option)
    b = continue_branch(
        law,
        parameter=vary,
        J=J,
        k=k,
        start=start,
        stop=stop,
        n_points=n_points,  # None: to the end of the family
        n_modes=n_modes,
        tol=tol,
        max_modes=max_modes,
        stability=not no_stability,
        progress=show_progress(quiet or as_json),
    )
    if out is not None:
        write_output(b, out, physical=physical, overwrite=overwrite)
    if plot is not None:
        from ..figures import branch_figure, save_figure

        save_figure(branch_figure(b), plot)
    if as_json:
        result: dict[str, Any] = b.to_dict()
        result.update(J=J, out=out, plot=plot)
        result["run"] = {
            "vary": vary, "range": list(value_range) if value_range else None, "k": k, "modes": n_modes, "tol": tol,
            "max_modes": max_modes, "n_points": n_points,
        }  # fmt: skip
        emit_json(result)
        if b.status.name == "INTERRUPTED":
            raise click.exceptions.Exit(130)
        return
    click.echo(f"{len(b)} points; {b.status.name}: {cli_text(b.message)}")
    stable = b.stable if b.stability is not None else None
    for i, r in enumerate(b.ripples):
        flag = "" if stable is None else ("  stable" if stable[i] else "  unstable")
        click.echo(
            # the points' coordinates are exact (chosen by the continuation), 8 digits to tell close
            # points near a fold apart; a1 and v at most the digits their estimated error supports
            f"  {vary} = {b.values[i]:.8g}  a1 = {rounded(r.a1, r.error_estimate)}  "
            f"v = {rounded(r.phase_velocity, r.error_estimate)}  "
            f"({r.n_modes} modes, error {r.error_estimate:.1e}){flag}"
        )
    for path in (out, plot):
        if path is not None:
            note(f"wrote {path}", quiet)
    if b.status.name == "INTERRUPTED":
        raise click.exceptions.Exit(130)


def rounded(value: float, relative_error: float, digits: int = 6) -> str:
    """``value`` to ``digits`` significant digits, fewer where its relative error supports fewer."""
    error = abs(value) * relative_error
    if error > 0 and error == error:
        digits = min(digits, supported_digits(value, error))
    return format_number(value, digits=digits)


def with_relative_error(value: float, relative_error: float) -> str:
    """``value ± error`` with the digits the (relative) error supports (:func:`saltation._numbers.format_number`)."""
    return format_number(value, abs(value) * relative_error)
