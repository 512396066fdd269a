"""Space–time picture (kymograph) and final profile of a simulation [KBH Sec. V]."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes

from .._fourier import to_grid
from ._common import axes_or_new, new_figure

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from ..simulation import SimulationResult

__all__ = ["plot_kymograph", "plot_final_profile", "simulation_figure"]


def plot_kymograph(result: SimulationResult, *, ax: Axes | None = None, n_points: int = 128) -> Axes:
    """Heights ``h(x, t)`` of the stored snapshots as a colour map (x across, t up)."""
    ax = axes_or_new(ax)
    x = np.arange(n_points + 1) * (result.length / n_points)
    h = to_grid(result.snapshots, n_points)
    h = np.concatenate([h, h[:, :1]], axis=1)
    t = result.snapshot_times
    mesh = ax.pcolormesh(x, t, h, shading="nearest", cmap="copper", rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, label="h (L0/b)")
    ax.set_xlabel("x (L0)")
    ax.set_ylabel("t (L0²/D)")
    ax.set_title(f"{result.parameters['model']}, J = {result.parameters['J']:g}, k = {result.k:.4g}")
    return ax


def plot_final_profile(result: SimulationResult, *, ax: Axes | None = None, n_points: int = 256) -> Axes:
    """The final profile over one period, with the wind direction marked."""
    ax = axes_or_new(ax)
    x, h = result.profile(n_points)
    ax.plot(np.append(x, result.length), np.append(h, h[0]), color="saddlebrown")
    ax.set_xlabel("x (L0), wind →")
    ax.set_ylabel("h (L0/b)")
    d = result.diagnostics
    ax.set_title(
        f"t = {d['t_end']:.4g}: a1 = {d['a1']:.5g}, v = {d['phase_velocity']:.4g} ({result.status.name.lower()})"
    )
    return ax


def simulation_figure(result: SimulationResult) -> Figure:
    """Kymograph and final profile side by side."""
    fig, axes = new_figure(2, 1, width=5.5, height=4.0)
    plot_kymograph(result, ax=axes[0, 0])
    plot_final_profile(result, ax=axes[0, 1])
    return fig
