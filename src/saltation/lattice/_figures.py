"""Figures of lattice runs: kymograph (1D), top view (2D), time series, animation.

Plot functions take ``ax=`` and return it; none calls ``plt.show()``. Figures
are built on :class:`matplotlib.figure.Figure` directly (no pyplot registry).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

if TYPE_CHECKING:
    from ._result import LatticeResult

__all__ = [
    "plot_lattice_kymograph",
    "plot_lattice_top_view",
    "plot_lattice_series",
    "lattice_figure",
    "animate_lattice",
    "save_lattice_animation",
]


def _axes(ax: Axes | None) -> Axes:
    if ax is not None:
        return ax
    return Figure(figsize=(6.0, 4.0), layout="constrained").subplots()


def _title(r: LatticeResult) -> str:
    p = r.parameters
    return f"L0 = {p.L0:g}, b = {p.b:g}, q = {p.q:g}, D = {p.D:g}, {p.jump}/{p.update}"


def _window(result: LatticeResult, window: int | None) -> int:
    # About a dozen ripples: enough to see the drift, few enough to see the crests.
    if window is not None:
        return max(3, min(int(window), result.shape[-1]))
    lam = float(result.wavelength[-1]) if result.wavelength.size else np.nan
    return result.shape[-1] if not np.isfinite(lam) else int(min(result.shape[-1], max(64, round(12 * lam))))


def plot_lattice_kymograph(result: LatticeResult, *, ax: Axes | None = None, window: int | None = None) -> Axes:
    """Heights h(x, t) of a 1D run's snapshots: x across (wind to the right), steps up.

    ``window``: cells shown from x = 0 (default about twelve wavelengths).
    """
    ax = _axes(ax)
    if result.ndim != 1:
        raise ValueError("plot_lattice_kymograph needs a 1-D run; use plot_lattice_top_view for 2-D")
    n = _window(result, window)
    h = result.snapshots.astype(float)
    h = (h - h.mean(axis=1, keepdims=True))[:, :n]
    mesh = ax.pcolormesh(np.arange(n), result.snapshot_times, h, shading="nearest", cmap="copper", rasterized=True)
    ax.figure.colorbar(mesh, ax=ax, label="h − mean  [unit of q]")
    ax.set_xlabel("x  [cells], wind →")
    ax.set_ylabel("t  [steps]")
    v, err = result.mean_drift_velocity
    ax.set_title(f"{_title(result)}\ndrift {v:+.3g} ± {err:.1g} cells/step ({result.direction})", fontsize=9)
    return ax


def plot_lattice_top_view(result: LatticeResult, *, ax: Axes | None = None, index: int = -1) -> Axes:
    """A 2D bed seen from above (snapshot ``index``; default the final bed), wind to the right."""
    ax = _axes(ax)
    if result.ndim != 2:
        raise ValueError("plot_lattice_top_view needs a 2-D run; use plot_lattice_kymograph for 1-D")
    h = result.final if index == -1 else result.snapshots[index].astype(float)
    t = result.steps if index == -1 else result.snapshot_times[index]
    im = ax.imshow(h - h.mean(), origin="lower", cmap="copper", interpolation="nearest")
    ax.figure.colorbar(im, ax=ax, label="h − mean  [unit of q]", shrink=0.8)
    ax.set_xlabel("x  [cells], wind →")
    ax.set_ylabel("y  [cells]")
    ax.set_title(f"{_title(result)}\nstep {t:g}", fontsize=9)
    return ax


def plot_lattice_series(result: LatticeResult, *, ax: Axes | None = None) -> Axes:
    """Wavelength (left axis) and rms height (right axis) against steps."""
    ax = _axes(ax)
    ax.plot(result.times, result.wavelength, color="C0", label="wavelength")
    ax.set_xlabel("t  [steps]")
    ax.set_ylabel("wavelength  [cells]", color="C0")
    twin = ax.twinx()
    twin.semilogy(result.times, result.rms, color="C3", label="rms")
    twin.set_ylabel("rms height  [unit of q]", color="C3")
    from ._measure import coarsening_time

    t_c, stopped = coarsening_time(result.times, result.wavelength)
    if stopped:
        ax.axvline(t_c, color="0.5", ls=":", lw=1)
    ax.set_title(f"coarsening stopped at step {t_c:g}" if stopped else "wavelength still changing", fontsize=9)
    return ax


def lattice_figure(result: LatticeResult) -> Figure:
    """Kymograph (1D) or top view (2D) beside the wavelength and rms time series."""
    fig = Figure(figsize=(11.0, 4.2), layout="constrained")
    axes = fig.subplots(1, 2)
    if result.ndim == 1:
        plot_lattice_kymograph(result, ax=axes[0])
    else:
        plot_lattice_top_view(result, ax=axes[0])
    plot_lattice_series(result, ax=axes[1])
    return fig


def animate_lattice(result: LatticeResult, *, max_frames: int = 200):
    """A :class:`matplotlib.animation.FuncAnimation` of the drifting pattern through the snapshots."""
    from matplotlib.animation import FuncAnimation

    fig = Figure(figsize=(6.0, 3.5 if result.ndim == 1 else 5.0), layout="constrained")
    ax = fig.subplots()
    step = max(1, int(np.ceil(result.snapshot_times.size / max_frames)))
    frames = np.arange(0, result.snapshot_times.size, step)
    h = result.snapshots[frames].astype(float)
    h = h - h.reshape(h.shape[0], -1).mean(axis=1).reshape((-1,) + (1,) * result.ndim)
    lo, hi = float(h.min()), float(h.max())
    title = ax.set_title("")
    if result.ndim == 1:
        n = _window(result, None)
        h = h[:, :n]
        (artist,) = ax.plot(np.arange(n), h[0], color="saddlebrown", lw=0.8)
        pad = 0.05 * (hi - lo) if hi > lo else 1e-3
        ax.set_ylim(lo - pad, hi + pad)
        ax.set_xlabel("x  [cells], wind →")
        ax.set_ylabel("h − mean  [unit of q]")

        def draw(i: int):
            artist.set_ydata(h[i])
            title.set_text(f"step {result.snapshot_times[frames[i]]:g}")
            return (artist, title)

    else:
        image = ax.imshow(h[0], origin="lower", cmap="copper", vmin=lo, vmax=hi, interpolation="nearest")
        fig.colorbar(image, ax=ax, label="h − mean  [unit of q]", shrink=0.8)
        # A bed of fixed aspect with its colour bar: constrained layout cut the y label off.
        fig.set_layout_engine("compressed")
        ax.set_xlabel("x  [cells], wind →")
        ax.set_ylabel("y  [cells]")

        def draw(i: int):
            image.set_data(h[i])
            title.set_text(f"step {result.snapshot_times[frames[i]]:g}")
            return (image, title)

    return FuncAnimation(fig, draw, frames=len(frames), blit=False)


def save_lattice_animation(result: LatticeResult, path: str | Path, *, fps: int = 15) -> Path:
    """Write :func:`animate_lattice` to ``path`` (.gif via pillow, .mp4 via ffmpeg), atomically."""
    from .._output import save_animation_atomic

    return save_animation_atomic(animate_lattice(result), path, fps=fps)
