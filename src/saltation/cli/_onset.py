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

__all__ = ["refuse_without_ripple"]


def refuse_without_ripple(model: Any, k: float | None = None, *, J_option: str = "--J", k_option: str = "--k") -> None:
    """A :class:`click.UsageError` naming the option, its value and the bound, where no ripple exists.

    Parameters
    ----------
    model : SaltationModel
        The law at the flux asked for.
    k : float, optional
        The ripple's wave number, checked against the band of growing modes at that flux.
    """
    from .. import linear as lin

    bands = lin.unstable_bands(model)
    if not bands:
        try:
            J_c = lin.critical_point(model).J_c
        except lin.LongWaveOnsetError as exc:
            J_c = exc.J_c
        except lin.OnsetError as exc:
            raise click.UsageError(f"{J_option} {model.J:g}: {exc}") from None
        raise click.UsageError(
            f"{J_option} {model.J:g} is below the onset J_c = {J_c:.6g} of the {model.name} law: the flat bed "
            f"is stable at every wave number and no ripple exists; choose {J_option} > {J_c:.6g}"
        )
    if k is None or any(b.k_low < k < b.k_high for b in bands):
        return
    edges = ", ".join(f"({b.k_low:.6g}, {b.k_high:.6g})" for b in bands)
    raise click.UsageError(
        f"{k_option} {k:g} lies outside the band of growing modes {edges} at {J_option} {model.J:g}, where ripples "
        f"of the {model.name} law exist; choose {k_option} inside it"
    )
