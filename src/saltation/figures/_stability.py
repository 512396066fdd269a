"""The J–k stability diagram of the flat bed [KBH Sec. III]."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .. import linear as lin
from ..models import SaltationModel, get_model
from ._common import axes_or_new, new_figure


def plot_neutral_curve(
    model: str | type[SaltationModel] | SaltationModel,
    *,
    J: float | None = None,
    k_range: tuple[float, float] | None = None,
    ax: Axes | None = None,
) -> Axes:
    """Neutral curve J_n(k), the critical point and (optionally) the band at ``J``."""
    ax = axes_or_new(ax)
    crit = lin.critical_point(model)
    lo, hi = k_range if k_range is not None else (0.8 * crit.k_c, 1.25 * crit.k_c)
    k = np.linspace(lo, hi, 600)
    jn = lin.neutral_flux(model, k)
    ax.plot(k, jn, color="C0", label="neutral curve σ = 0")
    ax.plot([crit.k_c], [crit.J_c], "o", color="C3", label=f"critical point ({crit.k_c:.3f}, {crit.J_c:.3f})")
    if J is not None:
        for i, band in enumerate(lin.unstable_bands(get_model(model, J))):
            ax.plot([band.k_low, band.k_high], [J, J], "-", color="C1", lw=3, label="unstable band" if i == 0 else None)
    finite = jn[np.isfinite(jn)]
    top = max(float(np.nanmin(finite)) * 1.6, J * 1.1 if J else 0.0) if finite.size else 10.0
    ax.set_ylim(0.9 * crit.J_c, top)
    ax.set_xlim(lo, hi)
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("flux J")
    ax.set_title("flat bed unstable above the neutral curve")
    ax.legend(loc="upper center", fontsize="small")
    return ax


def plot_growth_rate(
    model: SaltationModel, *, k_range: tuple[float, float] | None = None, ax: Axes | None = None
) -> Axes:
    """Growth rate σ(k) at the model's flux, with the fastest mode marked."""
    ax = axes_or_new(ax)
    crit = lin.critical_point(model)
    lo, hi = k_range if k_range is not None else (0.8 * crit.k_c, 1.25 * crit.k_c)
    k = np.linspace(lo, hi, 600)
    ax.plot(k, lin.growth_rate(model, k), color="C0", label=f"σ(k), J = {model.J:g}")
    ax.axhline(0.0, color="0.5", lw=0.8)
    stab = lin.linear_stability(model)
    if not stab.stable:
        ax.plot([stab.k_max], [stab.sigma_max], "o", color="C3", label=f"fastest k = {stab.k_max:.4f}")
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("growth rate σ  [D/L0²]")
    ax.legend(fontsize="small")
    return ax


def stability_diagram(model: str | type[SaltationModel] | SaltationModel, *, J: float | None = None) -> Figure:
    """The J–k diagram, and σ(k) at ``J`` beside it when ``J`` is given."""
    fig, axes = new_figure(ncols=2 if J is not None else 1)
    m = model if isinstance(model, SaltationModel) else get_model(model, 1.0)
    plot_neutral_curve(m, J=J, ax=axes[0, 0])
    if J is not None:
        plot_growth_rate(m.with_flux(J), ax=axes[0, 1])
    fig.suptitle(f"{m.label} saltation relation: linear stability of the flat bed")
    return fig
