"""Kymographs of a long bed's local measures: ``h``, ``k(x, t)``, ``A(x, t)``, and the crest count.

Every plot function takes ``ax=`` (a new figure when omitted) and returns the
artist it drew (the colour mesh, the line), so that a caller can add a colour
bar or a legend of its own.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from .._validation import check_choice

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.collections import QuadMesh
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from ._measures import LocalMeasures

__all__ = ["KYMOGRAPH_FIELDS", "dynamics_figure", "plot_crest_count", "plot_field", "plot_slips"]

#: Fields a kymograph can show: attribute of LocalMeasures, colour map, colour-bar label.
KYMOGRAPH_FIELDS: dict[str, tuple[str, str, str]] = {
    "h": ("height", "copper", "h  [L0/b]"),
    "wavenumber": ("wavenumber", "RdBu_r", "local k  [1/L0]"),
    "amplitude": ("amplitude", "viridis", "A  [L0/b]"),
    "mean_height": ("mean_height", "PuOr", "mean height  [L0/b]"),
}


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    from ..figures._common import new_figure

    _, axes = new_figure(nrows=1, ncols=1)
    return axes[0, 0]


def plot_field(
    measures: LocalMeasures,
    field: str = "h",
    *,
    ax: Axes | None = None,
    colorbar: bool = True,
    k_range: tuple[float, float] | None = None,
) -> QuadMesh:
    """Kymograph of one field (x across, t up) with the phase slips marked; returns the mesh.

    Parameters
    ----------
    measures : LocalMeasures
    field : {"h", "wavenumber", "amplitude", "mean_height"}
    ax : Axes, optional
    colorbar : bool
        Add a colour bar with the field's label.
    k_range : (float, float), optional
        Colour range of the local wave number (default: its 1st to 99th
        percentile, so the unbounded values at the cores of slips do not wash the picture out).
    """
    check_choice("field", field, tuple(KYMOGRAPH_FIELDS))
    attribute, cmap, label = KYMOGRAPH_FIELDS[field]
    ax = _axes(ax)
    values = np.asarray(getattr(measures, attribute), dtype=float)
    options: dict[str, Any] = {"shading": "nearest", "cmap": cmap, "rasterized": True}
    if field == "wavenumber":
        finite = values[np.isfinite(values)]
        lo, hi = k_range if k_range is not None else (np.percentile(finite, [1, 99]) if finite.size else (0, 1))
        options.update(vmin=float(lo), vmax=float(hi))
    mesh = ax.pcolormesh(measures.x, measures.times, values, **options)
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=label)
    plot_slips(measures, ax=ax)
    ax.set_xlabel("x  [L0]")
    ax.set_ylabel("t  [L0²/D]")
    ax.set_xlim(0.0, measures.length)
    return mesh


def plot_slips(measures: LocalMeasures, *, ax: Axes | None = None) -> Any:
    """Phase slips as markers (crest created: up triangle, annihilated: down); returns the artist (or None)."""
    ax = _axes(ax)
    if not measures.slips:
        return None
    x = [s.x for s in measures.slips]
    t = [s.time for s in measures.slips]
    colours = ["tab:green" if s.sign > 0 else "tab:red" for s in measures.slips]
    markers = ax.scatter(x, t, s=28, c=colours, marker="x", linewidths=1.2, zorder=3, label="phase slips")
    return markers


def plot_crest_count(measures: LocalMeasures, *, ax: Axes | None = None) -> Line2D:
    """Crest count ``N(t)`` as a step line; returns the line."""
    ax = _axes(ax)
    (line,) = ax.step(measures.times, measures.crests, where="post", color="k", label="crests N(t)")
    ax.set_xlabel("t  [L0²/D]")
    ax.set_ylabel("crests N  [count]")
    return line


def dynamics_figure(measures: LocalMeasures, *, title: str | None = None) -> Figure:
    """Three kymographs side by side (h, k(x, t), A(x, t)) and the crest count below."""
    from ..figures._common import new_figure

    fig, axes = new_figure(nrows=2, ncols=3, width=4.2, height=3.6)
    for ax, name in zip(axes[0], ("h", "wavenumber", "amplitude"), strict=True):
        plot_field(measures, name, ax=ax)
    gs = axes[1, 0].get_gridspec()
    for ax in axes[1]:
        ax.remove()
    bottom = fig.add_subplot(gs[1, :])
    plot_crest_count(measures, ax=bottom)
    if title:
        fig.suptitle(title)
    return fig
