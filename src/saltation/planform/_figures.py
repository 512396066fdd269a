"""Pictures of 2D ripple fields and of the stability region. Plot functions take ``ax=``."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

from ._measure import crest_skeleton, fine_grid, structure_peak
from ._result import PlanformResult

__all__ = [
    "CMAP",
    "plot_top_view",
    "plot_wind_profile",
    "plot_series",
    "planform_figure",
    "animate_planform",
    "save_planform_animation",
    "plot_stability_region",
    "stability_region_figure",
    "fields_figure",
    "defects_figure",
    "wavelength_figure",
]

#: Perceptually uniform colour map of the heights (also readable in grey and by colour-blind readers).
CMAP = "cividis"


def _axes(ax):
    from ..figures._common import new_figure

    if ax is not None:
        return ax
    _, axes = new_figure()
    return axes[0, 0]


def _bed(result: PlanformResult, coefficients: np.ndarray | None):
    c = result.final_coefficients if coefficients is None else np.asarray(coefficients)
    peak = structure_peak(c, result.length_x, result.length_y)
    lam = peak.wavelength if math.isfinite(peak.wavelength) else min(result.length_x, result.length_y) / 8
    h = fine_grid(c, result.length_x, result.length_y, lam / 12.0)
    return c, h, lam


def plot_top_view(result: PlanformResult, *, coefficients=None, crests: bool = True, ax=None, colorbar: bool = True):
    """Top view of the bed (wind from the left), crest lines of the skeleton on top."""
    ax = _axes(ax)
    _, h, lam = _bed(result, coefficients)
    extent = (0.0, result.length_x, 0.0, result.length_y)
    im = ax.imshow(h, origin="lower", extent=extent, cmap=CMAP, aspect="equal", interpolation="bilinear")
    if crests:
        px = lam / max(result.length_x / h.shape[1], result.length_y / h.shape[0])
        skel = crest_skeleton(h, px)
        yy, xx = np.nonzero(skel)
        ax.plot(
            (xx + 0.5) * result.length_x / h.shape[1],
            (yy + 0.5) * result.length_y / h.shape[0],
            ".",
            color="white",
            ms=1.2,
            alpha=0.9,
            label="crest lines",
        )
    ax.set_xlabel("x (downwind) [L0]")
    ax.set_ylabel("y [L0]")
    if colorbar:
        ax.figure.colorbar(im, ax=ax, label="h [L0/b]", shrink=0.8)
    return ax


def plot_wind_profile(result: PlanformResult, *, coefficients=None, y: float | None = None, ax=None):
    """Profile h(x) along the wind at cross-wind position ``y`` (default the middle row)."""
    ax = _axes(ax)
    _, h, _ = _bed(result, coefficients)
    row = h.shape[0] // 2 if y is None else round(y / result.length_y * h.shape[0]) % h.shape[0]
    x = np.arange(h.shape[1]) * result.length_x / h.shape[1]
    ax.plot(x, h[row], lw=1.0)
    ax.set_xlabel("x (downwind) [L0]")
    ax.set_ylabel("h [L0/b]")
    ax.set_title(f"profile along the wind at y = {row * result.length_y / h.shape[0]:.3g} L0", fontsize="medium")
    return ax


def plot_series(result: PlanformResult, names=("wavelength", "mean_wavelength"), *, ax=None, logy: bool = False):
    """Measurement time series against time."""
    from ._result import SERIES

    ax = _axes(ax)
    for name in names:
        ax.plot(result.times, result.series[name], marker=".", ms=3, label=name.replace("_", " "))
    units = {SERIES[n][1] for n in names}
    ax.set_xlabel("t [L0²/D]")
    shown = ", ".join(n.replace("_", " ") for n in names)
    ax.set_ylabel(f"{shown}  [{' / '.join(sorted(units))}]" if units != {"1"} else f"{shown} (dimensionless)")
    if logy:
        ax.set_yscale("log")
    ax.legend(fontsize="small")
    return ax


def planform_figure(result: PlanformResult):
    """Top view with crest lines, the profile along the wind, wavelength and defects against time."""
    from ..figures._common import new_figure

    fig, axes = new_figure(2, 2, width=5.5, height=4.0)
    plot_top_view(result, ax=axes[0, 0])
    plot_wind_profile(result, ax=axes[0, 1])
    plot_series(result, ("wavelength", "mean_wavelength"), ax=axes[1, 0])
    plot_series(result, ("crest_ends", "junctions", "defects"), ax=axes[1, 1])
    p = result.parameters
    fig.suptitle(f"{p.get('model')} J = {p.get('J'):g}, t = {result.t_end:.4g}: {result.status.name.lower()}")
    return fig


def fields_figure(runs) -> Any:
    """Top views of several runs side by side, each with its colour bar (the report's "2D fields from noise").

    ``runs``: mappings with the run's ``result`` (:class:`PlanformResult`), ``label`` and ``J``.
    The panels keep the beds' aspect ratio: the "compressed" layout packs such
    panels without cutting off their titles and labels, which constrained layout did.
    """
    from ..figures._common import new_figure

    fig, axes = new_figure(1, max(len(runs), 1), width=3.6, height=3.6)
    fig.set_layout_engine("compressed")
    for ax, run in zip(axes[0], runs, strict=False):
        plot_top_view(run["result"], ax=ax)
        ax.set_title(f"{run['label']}, J = {run['J']:g}", fontsize="small")
    return fig


def defects_figure(runs) -> Any:
    """Defects (crest ends + Y-junctions) of several runs against time (``runs`` as :func:`fields_figure`)."""
    from ..figures._common import new_figure

    fig, axes = new_figure(1, 1, width=6.0, height=4.0)
    ax = axes[0, 0]
    for run in runs:
        r = run["result"]
        ax.plot(r.times, r.series["defects"], label=f"{run['label']} J = {run['J']:g}")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set_xlabel("t [L0²/D]")
    ax.set_ylabel("defects (crest ends + Y-junctions)  [count]")
    ax.legend(fontsize="small", loc="best")
    return fig


def wavelength_figure(runs) -> Any:
    """Mean wavelength of several runs against time (``runs`` as :func:`fields_figure`)."""
    from ..figures._common import new_figure

    fig, axes = new_figure(1, 1, width=6.0, height=4.0)
    ax = axes[0, 0]
    for run in runs:
        r = run["result"]
        ax.plot(r.times, r.series["mean_wavelength"], marker=".", ms=3, label=f"{run['label']} J = {run['J']:g}")
    ax.set_xlabel("t [L0²/D]")
    ax.set_ylabel("mean wavelength  [L0]")
    ax.legend(fontsize="small", loc="best")
    return fig


def animate_planform(result: PlanformResult, *, interval_ms: int = 120):
    """A matplotlib animation of the stored beds (top view): the pattern's drift and coarsening."""
    from matplotlib import animation

    from ..figures._common import new_figure

    fig, axes = new_figure(1, 1, width=6.0, height=6.0 * result.length_y / max(result.length_x, 1e-12) + 0.8)
    ax = axes[0, 0]
    frames = list(range(len(result.snapshots)))
    _, h0, _ = _bed(result, result.snapshots[0])
    vmax = max(float(np.abs(_bed(result, s)[1]).max()) for s in result.snapshots) or 1.0
    extent = (0.0, result.length_x, 0.0, result.length_y)
    im = ax.imshow(h0, origin="lower", extent=extent, cmap=CMAP, vmin=-vmax, vmax=vmax, aspect="equal")
    # The colour bar follows the image's range, which each frame sets.
    fig.colorbar(im, ax=ax, label="h [L0/b]", shrink=0.8)
    ax.set_xlabel("x (downwind) [L0]")
    ax.set_ylabel("y [L0]")
    title = ax.set_title("")

    def update(i: int):
        # Each frame on its own scale early on (noise grows by orders), then the common one.
        _, h, _ = _bed(result, result.snapshots[i])
        im.set_data(h)
        scale = float(np.abs(h).max()) or 1.0
        im.set_clim(-scale, scale)
        title.set_text(f"t = {result.snapshot_times[i]:.4g}   max |h| = {scale:.3g}")
        return (im, title)

    return animation.FuncAnimation(fig, update, frames=frames, interval=interval_ms, blit=False)


def save_planform_animation(result: PlanformResult, path: str | Path, *, fps: int = 8) -> Path:
    """Write :func:`animate_planform` to ``path`` (.gif, or .mp4 with ffmpeg), atomically."""
    from .._output import save_animation_atomic

    return save_animation_atomic(animate_planform(result), path, fps=fps)


def plot_stability_region(region: dict[str, Any], *, ax=None):
    """The (k, J) plane of one relation: existence band, Eckhaus band, transverse boundary.

    ``region`` is what :func:`saltation.planform.stability_region` returns.
    """
    ax = _axes(ax)
    J = np.asarray(region["J"])
    ax.fill_betweenx(J, region["k_low"], region["k_high"], color="0.88", label="ripples exist (σ > 0)")
    ax.fill_betweenx(
        J,
        region["eckhaus_low"],
        region["eckhaus_high"],
        color="tab:blue",
        alpha=0.35,
        label="Eckhaus-stable (exact Bloch, ℓ = 0)",
    )
    ax.plot(region["transverse_low"], J, "o--", color="tab:red", ms=3, lw=1, label="transverse boundary (all μ, ℓ > 0)")
    ax.plot(region["transverse_high"], J, "o--", color="tab:red", ms=3, lw=1)
    ax.set_xlabel("k [1/L0]")
    ax.set_ylabel("J (dimensionless)")
    ax.set_title(f"{region['label']}: straight ripples (D⊥ = {np.nanmean(region['d_perp']):.4g})", fontsize="medium")
    ax.legend(fontsize="x-small", loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2, frameon=False)
    return ax


def stability_region_figure(regions: list[dict[str, Any]]):
    """:func:`plot_stability_region` for each relation, side by side."""
    from ..figures._common import new_figure

    fig, axes = new_figure(1, len(regions), width=5.0, height=4.2)
    for ax, region in zip(axes[0], regions, strict=True):
        plot_stability_region(region, ax=ax)
    return fig
