"""``saltation theory`` and ``saltation eckhaus``: weakly nonlinear theory [KBH Sec. IV, Appendix]."""

from __future__ import annotations

import click

from .. import weakly_nonlinear as wn
from .._results import law_fields
from .._status import Outcome
from ..linear import critical_point
from ..models import get_model
from ..weakly_nonlinear._amplitude import check_expansion
from ._common import cli_text, emit_json, flux_option, json_option, model_option, wavenumber_option

_PREDICTION_KEYS = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "group_velocity", "landau")


@click.command()
@model_option
@flux_option("Flux J (> 0): predict the ripple at (J, k).")
@wavenumber_option("Wave number k (> 0); default k_c. Needs --J.")
@json_option
def theory(model: str, J: float | None, k: float | None, as_json: bool) -> None:
    """Weakly nonlinear coefficients [KBH eqs 37-42, 48-53], or the predicted ripple at (J, k)."""
    if k is not None and J is None:
        raise click.BadParameter("--k needs --J", param_hint="--k")
    coeffs = wn.series(model)
    result: dict = law_fields(model)
    result.update({key: None for key in _PREDICTION_KEYS})
    result.update(k_c=coeffs.k_c, J_c=coeffs.J_c, q0=coeffs.q0, series=coeffs.to_dict())
    prediction = None
    if J is not None:
        kk = coeffs.k_c if k is None else k
        prediction = wn.ripple_prediction(get_model(model, J), kk)
        result.update(prediction.to_dict())
        if not prediction.status.success:
            # Outside the expansion's range: the values come with a warning, not as a prediction.
            click.echo(f"saltation: warning: {cli_text(prediction.message)}", err=True)
    if as_json:
        emit_json(result)
        return
    click.echo(f"model: {coeffs.model}   k_c = {coeffs.k_c:.6f}, J_c = {coeffs.J_c:.6f}, q0 = {coeffs.q0:.6f}")
    click.echo("expansions, J = J_c + eps^2, k = k_c + eps q   (coefficients of eps^n q^m):")
    for name in coeffs.names:
        s = getattr(coeffs, name)
        parts = [
            f"{c:+.6g} eps^{n} q^{m}"
            for n, poly in sorted(s.terms.items())
            for m, c in enumerate(poly)
            if abs(c) > 1e-9 * max(1.0, abs(poly).max())
        ]
        click.echo(f"  {name:18s} = " + " ".join(parts))
    if prediction is not None:
        p = prediction
        click.echo(
            f"prediction at J = {p.J}, k = {p.k:.6f}: {p.status.name.lower().replace('_', ' ')}: {cli_text(p.message)}"
        )
        click.echo(
            f"  a1 = {p.a1:.6g}, r2 = {p.r2:.6g}, theta2 = {p.theta2:.6g}, r3 = {p.r3:.6g}, theta3 = {p.theta3:.6g}"
        )
        click.echo(
            f"  phase velocity = {p.phase_velocity:.6g}, group velocity = {p.group_velocity:.6g}, "
            f"landau = {p.landau:.6g}"
        )


@click.command()
@model_option
@flux_option("Flux J (> J_c): also report the bands.")
@json_option
def eckhaus(model: str, J: float | None, as_json: bool) -> None:
    """Eckhaus boundary: the Appendix as printed (the paper's relations) and the program's own sideband analysis."""
    if J is not None:
        # Before any work: bands exist above onset, and the leading order holds only near it.
        J_c = critical_point(model).J_c
        if J <= J_c:
            raise click.BadParameter(f"J must exceed J_c = {J_c:.6f}, got {J}", param_hint="--J")
        # Leading-order bands beyond the expansion's range are no prediction (they reach k < 0 at large J).
        check_expansion(J, J_c, label="--J")
    # The Appendix is the paper's derivation for its two relations; a general law has only the program's.
    printed = wn.eckhaus_printed(model) if wn.appendix_applies(model) else None
    rederived = wn.eckhaus_rederived(model)
    result: dict = law_fields(model)
    result.update(printed=None if printed is None else printed.to_dict(), rederived=rederived.to_dict())
    gl = rederived.ginzburg_landau
    if J is not None:
        result["J"] = J
        result["bands"] = {
            "existence": list(rederived.existence_band(J)),
            "eckhaus_printed": list(printed.eckhaus_band(J))
            if printed is not None and printed.status.success
            else None,
            "eckhaus_rederived": list(rederived.eckhaus_band(J)) if rederived.stable_fraction > 0 else None,
        }
    if as_json:
        emit_json(result)
        return
    click.echo(f"model: {rederived.model}   k_c = {gl.k_c:.6f}, J_c = {gl.J_c:.6f}, q0 = {rederived.q0:.6f}")
    if printed is not None:
        c = printed.constants
        click.echo(
            f"as printed (A-4)/(A-13): alpha0 = {c.alpha0:.6f} ({c.alpha0_without_second_harmonic:.6f} without "
            f"2nd harmonic), beta = {c.beta:.6f}"
        )
        if printed.status.success:
            click.echo(
                f"  max of (A-13) = {printed.a13_max:.6f}, stable |q| < {printed.stable_fraction:.6f} q0, "
                f"edge amplitude ratio {printed.edge_amplitude_ratio:.6f}, "
                f"band coefficient {printed.band_coefficient:.6f}"
            )
        else:
            click.echo(f"  {cli_text(printed.message)}")
    click.echo(
        f"rederived (CGLE sidebands, b = {gl.b:.6f}, c = {gl.c:.6f}): stable |q| < "
        f"{rederived.stable_fraction:.6f} q0, edge amplitude ratio {rederived.edge_amplitude_ratio:.6f}, "
        f"band coefficient {rederived.band_coefficient:.6f}; mean-mode feedback ~ kappa^{rederived.mean_mode_order:.2f}"
    )
    if rederived.status is not Outcome.BAND:
        click.echo(f"  {cli_text(rederived.message)}")
    if J is not None:
        for name, band in result["bands"].items():
            if band is not None:
                click.echo(f"  J = {J}: {name:18s} {band[0]:.6f} < k < {band[1]:.6f}")
