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

__all__ = [
    "animate_simulation",
    "plot_kymograph",
    "plot_final_profile",
    "save_simulation_animation",
    "simulation_figure",
]

#: Fewest grid points across the domain in the pictures.
MIN_POINTS = 128


def _grid_points(result: SimulationResult, n_points: int | None) -> int:
    # The profile is drawn from its coefficients: the grid must resolve every one of them.
    need = 2 * result.final_coefficients.size
    return max(MIN_POINTS, need) if n_points is None else max(int(n_points), need)


def plot_kymograph(result: SimulationResult, *, ax: Axes | None = None, n_points: int | None = None) -> Axes:
    """Heights ``h(x, t)`` of the stored snapshots as a colour map (x across, t up).

    The snapshots are those the run stored (``snapshots=`` of
    :func:`~saltation.simulation.simulate` asks for evenly spaced ones, which give
    a smooth picture of the drift). ``n_points`` (default: enough for every mode,
    at least 128) is the number of sites across the domain.
    """
    ax = axes_or_new(ax)
    n_points = _grid_points(result, n_points)
    x = np.arange(n_points + 1) * (result.length / n_points)
    h = to_grid(result.snapshots, n_points)
    h = np.concatenate([h, h[:, :1]], axis=1)
    t = result.snapshot_times
    mesh = ax.pcolormesh(x, t, h, shading="nearest", cmap="copper", rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, label="h  [L0/b]")
    ax.set_xlabel("x  [L0]")
    ax.set_ylabel("t  [L0²/D]")
    ax.set_title(f"{_model_label(result)}, J = {result.parameters['J']:g}, k = {result.k:.4g}")
    return ax


def _model_label(result: SimulationResult) -> str:
    from ..models import MODELS

    name = str(result.parameters.get("model", ""))
    return f"{MODELS[name].label} model" if name in MODELS else name


def plot_final_profile(result: SimulationResult, *, ax: Axes | None = None, n_points: int | None = None) -> Axes:
    """The final profile over one period, with the wind direction marked (``n_points``: default >= 256)."""
    ax = axes_or_new(ax)
    x, h = result.profile(max(256, _grid_points(result, n_points)))
    ax.plot(np.append(x, result.length), np.append(h, h[0]), color="saddlebrown")
    ax.set_xlabel("x  [L0], wind →")
    ax.set_ylabel("h  [L0/b]")
    d = result.diagnostics
    ax.set_title(
        f"t = {d['t_end']:.4g}: a1 = {d['a1']:.5g}, v = {d['phase_velocity']:.4g} ({result.status.name.lower()})"
    )
    return ax


def animate_simulation(result: SimulationResult, *, n_points: int | None = None, max_frames: int = 200):
    """A :class:`matplotlib.animation.FuncAnimation` of the bed through the stored snapshots."""
    from matplotlib.animation import FuncAnimation

    n_points = _grid_points(result, n_points)
    fig, axes = new_figure(width=6.0, height=3.5)
    ax = axes[0, 0]
    step = max(1, int(np.ceil(result.snapshot_times.size / max_frames)))
    frames = np.arange(0, result.snapshot_times.size, step)
    h = to_grid(result.snapshots[frames], n_points)
    x = np.arange(n_points + 1) * (result.length / n_points)
    h = np.concatenate([h, h[:, :1]], axis=1)
    (line,) = ax.plot(x, h[0], color="saddlebrown")
    lo, hi = float(h.min()), float(h.max())
    pad = 0.05 * (hi - lo) if hi > lo else 1e-3
    ax.set_ylim(lo - pad, hi + pad)
    ax.set_xlim(0.0, result.length)
    ax.set_xlabel("x  [L0], wind →")
    ax.set_ylabel("h  [L0/b]")
    title = ax.set_title("")
    label = _model_label(result)

    def draw(i: int):
        line.set_ydata(h[i])
        title.set_text(f"{label}, J = {result.parameters['J']:g}: t = {result.snapshot_times[frames[i]]:.4g}")
        return (line, title)

    return FuncAnimation(fig, draw, frames=len(frames), blit=False)


def save_simulation_animation(result: SimulationResult, path, *, fps: int = 15):
    """Write :func:`animate_simulation` to ``path`` (.gif via pillow, .mp4 via ffmpeg), atomically."""
    from .._output import save_animation_atomic

    return save_animation_atomic(animate_simulation(result), path, fps=fps)


def simulation_figure(result: SimulationResult) -> Figure:
    """Kymograph and final profile side by side."""
    fig, axes = new_figure(1, 2, width=5.5, height=4.0)
    plot_kymograph(result, ax=axes[0, 0])
    plot_final_profile(result, ax=axes[0, 1])
    return fig
