"""Figure creation and saving."""

from __future__ import annotations

from pathlib import Path

from matplotlib.axes import Axes
from matplotlib.figure import Figure

#: Formats save_figure accepts, by file suffix.
FORMATS = ("png", "pdf", "svg")


def new_figure(nrows: int = 1, ncols: int = 1, *, width: float = 6.0, height: float = 4.0):
    """A pyplot-free figure and its axes, ``nrows`` x ``ncols`` in matplotlib's order (as ``plt.subplots``).

    ``width`` and ``height`` are those of one panel (inches); ``axes`` is always 2D
    (``axes[row, column]``).
    """
    fig = Figure(figsize=(width * ncols, height * nrows), layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=False)
    return fig, axes


def axes_or_new(ax: Axes | None) -> Axes:
    """``ax``, or the axes of a new figure."""
    if ax is not None:
        return ax
    _, axes = new_figure()
    return axes[0, 0]


def save_figure(fig: Figure, path: str | Path, *, dpi: int = 150) -> Path:
    """Write ``fig`` to ``path`` atomically; the format follows the suffix (png, pdf or svg).

    PDFs embed Type 42 (TrueType) fonts (see :func:`saltation._output.save_figure_atomic`).
    """
    from .._output import save_figure_atomic

    path = Path(path)
    suffix = path.suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ValueError(f"plot file must end in one of {', '.join('.' + f for f in FORMATS)}; got {str(path)!r}")
    path.parent.mkdir(parents=True, exist_ok=True)
    return save_figure_atomic(fig, path, dpi=dpi)
