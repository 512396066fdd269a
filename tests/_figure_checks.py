"""Checks of a drawn figure: no text clipped by the canvas, no legend over data, a colour bar with units
for every colour map. Each returns a list of what is wrong (empty: nothing)."""

from __future__ import annotations

import io
import re
from unittest import mock

import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.collections import PathCollection, QuadMesh
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.legend import Legend
from matplotlib.text import Text
from matplotlib.transforms import Bbox

#: A unit in square brackets, or the word that marks a pure number (as tests/test_figure_units.py).
UNIT = re.compile(r"\[[^\]]+\]|dimensionless")
#: The resolution figures are saved at (saltation.figures.save_figure's default).
SAVE_DPI = 150
#: Attribute set on a figure once :func:`draw` has drawn it.
DRAWN = "_drawn_for_checks"
#: Slack in pixels: a glyph's extent is rounded to whole pixels by Agg.
SLACK = 1.0
#: Points per segment when a drawn line is checked against a legend (its vertices alone skip the legend).
SEGMENT_POINTS = 25


def draw(fig: Figure, dpi: float = SAVE_DPI) -> tuple[list[tuple[Text, Bbox]], Bbox]:
    """Draw ``fig`` as it is saved (Agg, in memory); return every text drawn with its extent, and the canvas.

    A figure's first drawing is the one checked, as :func:`saltation.figures.save_figure`
    makes it: constrained layout settles over several drawings, and only the first is saved.
    """
    drawn: list[tuple[Text, Bbox]] = []
    canvas: list[Bbox] = []
    original = Text.draw

    def record(self, renderer):
        original(self, renderer)
        if not canvas:
            canvas.append(Bbox.from_bounds(0, 0, renderer.width, renderer.height))
        if self.get_visible() and self.get_text().strip() and all(t is not self for t, _ in drawn):
            drawn.append((self, self.get_window_extent(renderer)))

    with mock.patch.object(Text, "draw", record):
        fig.savefig(io.BytesIO(), format="raw", dpi=dpi)  # as the PNG is drawn, without its compression
    setattr(fig, DRAWN, True)
    return drawn, canvas[0] if canvas else fig.bbox


def _where(text: Text) -> str:
    ax = text.axes
    title = ax.get_title() if isinstance(ax, Axes) else ""
    return f"{text.get_text()!r}" + (f" (axes {title!r})" if title else "")


def clipped_texts(fig: Figure, drawing: tuple[list[tuple[Text, Bbox]], Bbox] | None = None) -> list[str]:
    """Texts drawn (partly) outside the canvas: cut off in the saved file (``drawing``: :func:`draw`'s)."""
    drawn, canvas = draw(fig) if drawing is None else drawing
    bad = []
    for text, box in drawn:
        if (
            box.x0 < canvas.x0 - SLACK
            or box.y0 < canvas.y0 - SLACK
            or box.x1 > canvas.x1 + SLACK
            or box.y1 > canvas.y1 + SLACK
        ):
            bad.append(f"{_where(text)} at {np.round(box.extents, 1).tolist()} outside {canvas.extents.tolist()}")
    return bad


def _data_points(ax: Axes) -> np.ndarray:
    """Display coordinates of the data drawn in ``ax`` (line vertices and segments, scatter points), in view."""
    chunks = []
    for line in ax.get_lines():
        if not line.get_visible() or line.get_transform() != ax.transData:
            continue  # axhline/axvline span the axes in axes coordinates: not data points
        xy = line.get_transform().transform(np.asarray(line.get_xydata(), dtype=float))
        if line.get_linestyle() not in ("None", "none", " ", "") and len(xy) > 1:
            # Segments are straight on the screen (on log and symlog axes too): interpolated there.
            # A vertex that is not finite (a curve's pole, a gap) breaks the line, as matplotlib draws it.
            finite = np.isfinite(xy).all(axis=1)
            start, end = xy[:-1][finite[:-1] & finite[1:]], xy[1:][finite[:-1] & finite[1:]]
            t = np.linspace(0.0, 1.0, SEGMENT_POINTS)[:-1, None, None]
            xy = np.concatenate([(start + t * (end - start)).reshape(-1, 2), xy[finite]])
        chunks.append(xy)
    for coll in ax.collections:
        if isinstance(coll, PathCollection) and coll.get_visible():
            chunks.append(coll.get_offset_transform().transform(coll.get_offsets()))
    if not chunks:
        return np.empty((0, 2))
    pts = np.concatenate(chunks)
    pts = pts[np.isfinite(pts).all(axis=1)]
    box = ax.get_window_extent()
    inside = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
    return pts[inside]


def legends_over_data(fig: Figure) -> list[str]:
    """Legends whose box holds a data point of any axes of ``fig`` (a legend may sit outside the axes).

    Checked on the layout of the figure's first drawing (made here if there was none).
    """
    if not getattr(fig, DRAWN, False):
        draw(fig)
    renderer = FigureCanvasAgg(fig).get_renderer()
    every_axes = [a for top in fig.axes for a in (top, *top.child_axes)]
    legends = [a.get_legend() for a in every_axes] + list(fig.legends)
    bad = []
    for legend in legends:
        if not isinstance(legend, Legend) or not legend.get_visible():
            continue
        box = legend.get_window_extent(renderer).padded(-SLACK)
        for ax in every_axes:
            pts = _data_points(ax)
            covered = pts[(pts[:, 0] > box.x0) & (pts[:, 0] < box.x1) & (pts[:, 1] > box.y0) & (pts[:, 1] < box.y1)]
            if covered.size:
                owner = legend.axes.get_title() if legend.axes is not None else "figure"
                bad.append(f"the legend of {owner!r} covers {len(covered)} data points of axes {ax.get_title()!r}")
    return bad


def colour_maps_without_colourbar(fig: Figure) -> list[str]:
    """Images and meshes (colour maps) without a colour bar, or whose colour bar's label gives no unit."""
    bad = []
    for ax in [a for top in fig.axes for a in (top, *top.child_axes)]:
        if getattr(ax, "_colorbar", None) is not None:
            continue  # a colour bar's own axes: its colours are a mesh too
        mappables = [m for m in (*ax.images, *ax.collections) if isinstance(m, AxesImage | QuadMesh)]
        mappables += [c for c in ax.collections if isinstance(c, PathCollection) and c.get_array() is not None]
        for m in mappables:
            bar = m.colorbar
            if bar is None:
                bad.append(f"a colour map in axes {ax.get_title()!r} has no colour bar")
                continue
            label = bar.ax.get_ylabel() if bar.orientation == "vertical" else bar.ax.get_xlabel()
            if not UNIT.search(label):
                bad.append(f"the colour bar of axes {ax.get_title()!r} says no unit: {label!r}")
    return bad


def check_figure(fig: Figure, drawing: tuple[list[tuple[Text, Bbox]], Bbox] | None = None) -> list[str]:
    """All three checks, on the figure's first drawing (``drawing``: :func:`draw`'s, if it was drawn)."""
    drawing = draw(fig) if drawing is None else drawing
    return clipped_texts(fig, drawing) + legends_over_data(fig) + colour_maps_without_colourbar(fig)


def axes_without_units(fig: Figure) -> list[str]:
    """The axes of ``fig`` that show numbers but whose label gives no unit (it draws ``fig`` if not yet drawn)."""
    if not getattr(fig, DRAWN, False):
        fig.draw_without_rendering()
    bad = []
    for ax in [a for top in fig.axes for a in (top, *top.child_axes)]:
        if not ax.get_visible() or not ax.axison:
            continue
        for name, axis in (("x", ax.xaxis), ("y", ax.yaxis)):
            ticks = [t.get_text() for t in axis.get_ticklabels() if t.get_visible() and t.get_text()]
            if not axis.get_visible() or not ticks:
                continue  # an axis without numbers (a colour bar's short side) needs no unit
            label = axis.get_label_text()
            if not UNIT.search(label):
                bad.append(f"{ax.get_title() or type(ax).__name__!s} {name}: {label!r}")
    return bad
