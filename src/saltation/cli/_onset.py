"""Physical inputs without a ripple, refused in one line (exit status 2) before any work.

Below the onset the flat bed is stable at every wave number and no ripple
bifurcates [KBH eq. 15]; above it, a ripple of wave number k bifurcates from the
neutral curve only inside the band of growing modes [KBH eq. 20] (the
supercritical branch of the paper's relations; outside it the small-amplitude
branch turns away from J). Both follow from the linear symbol alone, a scan of
a few milliseconds, so a command that needs a ripple asks here first.
"""

from __future__ import annotations

from typing import Any

import click

__all__ = ["refuse_branch_start", "refuse_without_ripple"]


def refuse_without_ripple(
    model: Any, k: float | None = None, *, J_option: str = "--J", k_option: str = "--k", at: str = ""
) -> None:
    """A :class:`click.UsageError` naming the option, its value and the bound, where no ripple exists.

    Parameters
    ----------
    model : SaltationModel
        The law at the flux asked for.
    k : float, optional
        The ripple's wave number, checked against the band of growing modes at that flux.
    J_option, k_option : str
        How the message names the flux and the wave number (``--J``, ``the start of --range``).
    at : str
        The law's parameter where the onset depends on it (``impact_angle = 90``).
    """
    from .. import linear as lin

    law = f"the {model.name} law" + (f" at {at}" if at else "")
    bands = lin.unstable_bands(model)
    if not bands:
        try:
            J_c = lin.critical_point(model).J_c
        except lin.LongWaveOnsetError as exc:
            J_c = exc.J_c
        except lin.OnsetError as exc:
            raise click.UsageError(f"{J_option} {model.J:g}: {exc}") from None
        raise click.UsageError(
            f"{J_option} {model.J:g} is below the onset J_c = {J_c:.6g} of {law}: the flat bed "
            f"is stable at every wave number and no ripple exists; choose {J_option} > {J_c:.6g}"
        )
    if k is None or any(b.k_low < k < b.k_high for b in bands):
        return
    edges = ", ".join(f"({b.k_low:.6g}, {b.k_high:.6g})" for b in bands)
    raise click.UsageError(
        f"{k_option} {k:g} lies outside the band of growing modes {edges} at {J_option} {model.J:g}, where ripples "
        f"of {law} exist; choose {k_option} inside it"
    )


def refuse_branch_start(
    model: Any,
    vary: str,
    k: float | None,
    start: float | None,
    stop: float | None = None,
    *,
    option: str = "--range",
) -> None:
    """The ripple at the first point of a branch in ``vary``, refused (one line, exit 2) where none exists.

    The branch is continued from its start, so that is where a ripple must
    exist: in k at the start of the range (default: just inside the band), in J
    at its start (default: just above the neutral flux of ``k``), in a law
    parameter at its start (default: the law's value) with ``k`` (default: the
    fastest-growing mode there). Where the branch goes afterwards, back to the
    flat bed or out of the band, is an answer, not a refusal.

    Parameters
    ----------
    model : SaltationModel
        The law, at the fixed flux unless ``vary`` is ``"J"``.
    vary : str
        ``"k"``, ``"J"`` or a parameter of the law (any other name is left to the API, which lists them).
    k : float, optional
        The fixed wave number.
    start, stop : float, optional
        The ends of the range of ``vary`` (``--range A B``); a law parameter's must lie in its domain.
    option : str
        The option that gave them (``--range`` or ``--k-range``).
    """
    import contextlib

    from .. import linear as lin

    first = f"the start of {option}"
    if vary == "k":
        refuse_without_ripple(model, start, k_option=first)
    elif vary == "J":
        if start is None:
            # from the neutral flux of k (the API says where k destabilises nothing): only the law's onset here
            with contextlib.suppress(lin.LongWaveOnsetError):
                lin.critical_point(model)
        else:
            refuse_without_ripple(model.with_flux(start), k, J_option=first)
    elif vary in getattr(model, "parameters", {}):
        value = float(getattr(model, vary)) if start is None else start
        try:  # both ends inside the law's domain
            at_start = model.with_parameter(vary, value)
            if stop is not None:
                model.with_parameter(vary, stop)
        except ValueError as exc:
            given = " ".join(f"{v:g}" for v in (start, stop) if v is not None)
            raise click.UsageError(f"{option} {given}: {exc}") from None
        refuse_without_ripple(at_start, k, at=f"{vary} = {value:g}")
