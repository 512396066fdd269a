"""Linear stability of the flat bed: the J–k diagram, sigma(k), omega(k) and the 2D growth-rate map [KBH Sec. III]."""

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
    ax.set_ylabel("flux J (dimensionless)")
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


def plot_frequency(
    model: SaltationModel, *, k_range: tuple[float, float] | None = None, ax: Axes | None = None
) -> Axes:
    """Frequency ω(k) [KBH eq. 14] at the model's flux, and the phase velocity ω/k it gives."""
    ax = axes_or_new(ax)
    crit = lin.critical_point(model)
    lo, hi = k_range if k_range is not None else (0.8 * crit.k_c, 1.25 * crit.k_c)
    k = np.linspace(lo, hi, 600)
    ax.plot(k, lin.frequency(model, k), color="C2", label=f"ω(k), J = {model.J:g}")
    ax.axvline(crit.k_c, color="0.6", lw=0.8, ls=":", label=f"k_c = {crit.k_c:.4f}")
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("frequency ω  [D/L0²]  (ω/k < 0: upwind drift)")
    ax.legend(fontsize="small", loc="best")
    return ax


def plot_growth_map(
    model: SaltationModel,
    *,
    k_range: tuple[float, float] | None = None,
    ky_max: float | None = None,
    ax: Axes | None = None,
) -> Axes:
    """Growth rate σ(k, k_y) of a 2D bed [KBH eq. 20] as a colour map, with its zero contour."""
    ax = axes_or_new(ax)
    crit = lin.critical_point(model)
    lo, hi = k_range if k_range is not None else (0.8 * crit.k_c, 1.25 * crit.k_c)
    k = np.linspace(lo, hi, 160)
    sigma0 = lin.growth_rate(model, k)
    top = ky_max if ky_max is not None else max(0.5, 1.5 * float(np.sqrt(max(float(np.max(sigma0)), 0.0))))
    ky = np.linspace(0.0, top, 120)
    grid = np.array([lin.growth_rate(model, k, float(y)) for y in ky])
    from matplotlib.colors import TwoSlopeNorm

    # Growth (red) and decay (blue) on their own scales: the growth is small beside the decay.
    top_sigma = max(float(grid.max()), 1e-12)
    norm = TwoSlopeNorm(vmin=min(float(grid.min()), -1e-12), vcenter=0.0, vmax=top_sigma)
    mesh = ax.pcolormesh(k, ky, grid, shading="auto", cmap="RdBu_r", norm=norm, rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, label="σ  [D/L0²]")
    if grid.max() > 0 > grid.min():
        ax.contour(k, ky, grid, levels=[0.0], colors="k", linewidths=1.0)
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("transverse wave number k_y  [1/L0]")
    ax.set_title("2D growth rate (black: σ = 0)", fontsize="medium")
    return ax


def stability_diagram(model: str | type[SaltationModel] | SaltationModel, *, J: float | None = None) -> Figure:
    """The J–k diagram; with ``J`` also σ(k), ω(k) and the 2D growth-rate map σ(k, k_y) at that flux."""
    m = model if isinstance(model, SaltationModel) else get_model(model, 1.0)
    if J is None:
        fig, axes = new_figure()
        plot_neutral_curve(m, ax=axes[0, 0])
    else:
        fig, axes = new_figure(ncols=2, nrows=2, width=5.5, height=4.0)
        at_J = m.with_flux(J)
        plot_neutral_curve(m, J=J, ax=axes[0, 0])
        plot_growth_rate(at_J, ax=axes[0, 1])
        plot_frequency(at_J, ax=axes[1, 0])
        plot_growth_map(at_J, ax=axes[1, 1])
    fig.suptitle(f"{m.label} saltation relation: linear stability of the flat bed")
    return fig
