"""Figures a reader can use: every figure of the package laid out whole (no text cut off, no legend on the
data, a colour bar with units for every colour map), legends off the data, one entry for a J-independent
curve, theory only where ripples exist, full names, Type 42 fonts, and the linear-stability panels."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from matplotlib.figure import Figure

from _figure_cases import every_figure, small_runs
from _figure_checks import (
    axes_without_units,
    check_figure,
    clipped_texts,
    colour_maps_without_colourbar,
    draw,
    legends_over_data,
)
from saltation.figures import paper_figures, save_figure, stability_diagram
from saltation.figures._paper import PAPER_FIGURES

# The module's fixtures are shared by its tests: under xdist (--dist loadgroup) they run on one
# worker, so each is computed once, not once per worker.
pytestmark = pytest.mark.xdist_group("figures")


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    return small_runs(tmp_path_factory.mktemp("figures"))


@pytest.fixture(scope="module")
def study(runs):
    # Both relations at J = 4.65 and 4.8, band fractions 0.03, 0.5, 0.97: near the edges, where the
    # curves' margins reach past them (a cheap "linear" task gives the grid its wave numbers).
    return runs["study"], runs["series"]


@pytest.fixture(scope="module")
def drawn(runs):
    """Every figure function's figure with its first drawing (as it is saved): the checks below share them."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", "Animation was deleted without rendering")
        figs = [(name, fig, draw(fig)) for name, fig in every_figure(runs)]
    yield figs
    for _, fig, _ in figs:
        fig.clear()


def test_every_figure_is_laid_out_whole(drawn):
    """Every figure function, drawn as it is saved: no text outside the canvas, no legend over data,
    every colour map with a colour bar that gives its unit."""
    names, bad = [], []
    for name, fig, drawing in drawn:
        names.append(name)
        bad += [f"{name}: {b}" for b in check_figure(fig, drawing)]
    assert len(names) >= 30 and {"planform_fields", "field_speeds", "fig2_amplitude", "lattice_2d"} <= set(names)
    assert not bad, "\n".join(bad)


def test_every_axis_of_every_figure_has_units(drawn):
    bad = [f"{name}: {b}" for name, fig, _ in drawn for b in axes_without_units(fig)]
    assert not bad, "axes without units:\n" + "\n".join(bad)


def test_the_layout_checks_can_fail():
    fig = Figure(figsize=(4.0, 3.0))  # no layout engine: a long y label runs off the canvas
    ax, ax_map, ax_bar = fig.subplots(1, 3)
    x = np.linspace(0.0, 1.0, 50)
    ax.plot(x, x, label="the data")
    ax.legend(loc="center")  # on the line through the middle
    ax.set_ylabel("a label far too long to fit beside three panels on four inches")
    ax_map.imshow(np.outer(x, x))  # a colour map without a colour bar
    fig.colorbar(ax_bar.imshow(np.outer(x, x)), ax=ax_bar, label="h")  # a colour bar without a unit
    clipped = clipped_texts(fig)
    assert any("a label far too long" in c for c in clipped)
    (covered,) = legends_over_data(fig)
    assert "covers" in covered
    assert len(colour_maps_without_colourbar(fig)) == 2


def _legends_below_the_data(fig: Figure) -> int:
    """Assert that every axes with labelled data has a legend, and that it lies below the data area.

    Returns the number of legends checked (an axes without labelled artists needs none).
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    renderer = canvas.get_renderer()
    checked = 0
    for ax in fig.axes:
        labelled = [a for a in (*ax.get_lines(), *ax.collections) if not str(a.get_label()).startswith("_")]
        legend = ax.get_legend()
        if not labelled:
            continue
        assert legend is not None, f"{ax.get_title()!r}: labelled data but no legend"
        assert legend.get_texts(), f"{ax.get_title()!r}: an empty legend"
        box, frame = legend.get_window_extent(renderer), ax.get_window_extent(renderer)
        assert box.y1 <= frame.y0 + 1, f"{ax.get_title()!r}: the legend overlaps the data area"
        checked += 1
    return checked


def test_legends_are_off_the_data(drawn):
    figs = {name: fig for name, fig, _ in drawn if name in PAPER_FIGURES or name == "jk_diagram"}
    assert set(PAPER_FIGURES) <= set(figs)
    for stem, fig in figs.items():
        # every panel with labelled data has its legend, off the data; each figure has some
        assert _legends_below_the_data(fig) >= 1, stem


def test_a_curve_that_does_not_depend_on_J_is_drawn_and_listed_once(study):
    ds, series = study
    figs = paper_figures(ds, series=series)
    ax = figs["fig4a_r2"].axes[0]
    theory = [ln for ln in ax.get_lines() if "theory" in str(ln.get_label())]
    assert [ln.get_label() for ln in theory] == ["theory (every J)"]
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels.count("weakly nonlinear (same at every J)") == 1
    # the amplitude depends on J: one curve per flux
    amp = [ln for ln in figs["fig2_amplitude"].axes[0].get_lines() if "theory" in str(ln.get_label())]
    assert len(amp) == 2


# Band edges are Brent roots to 1e-12 in k; |dM²/dk| < 10 there, so M² at an edge is within 1e-11 of 0.
EDGE_K, EDGE_M2 = 1e-10, 1e-10


def test_theory_is_drawn_only_where_the_ripple_exists(study):
    """Every theory line of every paper figure lies on its existence band: M² > 0 and σ > 0 (one piece)."""
    from saltation import linear as lin
    from saltation.models import get_model

    ds, series = study
    models = [str(m) for m in ds.model.values]
    fluxes = [float(J) for J in ds.J.values]
    beyond = 0  # plotted wave numbers where M² > 0 but the flat bed is stable: where the old curves reappeared
    for stem, fig in paper_figures(ds, series=series).items():
        for ax, model in zip(fig.axes, models, strict=True):
            s = series[model]
            lines = [ln for ln in ax.get_lines() if "theory" in str(ln.get_label())]
            assert lines, (stem, model)
            for line in lines:
                label = str(line.get_label())
                own = fluxes if label == "theory (every J)" else [float(label.split()[2])]
                k, y = np.asarray(line.get_xdata(), dtype=float), np.asarray(line.get_ydata(), dtype=float)
                drawn = np.isfinite(y)
                assert drawn.any(), (stem, label)
                first, last = np.flatnonzero(drawn)[[0, -1]]
                assert drawn[first : last + 1].all(), f"{stem} {model} {label}: the curve is drawn in pieces"
                ok = np.zeros(k.shape, dtype=bool)
                for J in own:
                    eps = np.sqrt(J - s.J_c)
                    m2 = np.array([s.amplitude_squared(eps, (kk - s.k_c) / eps) for kk in k])
                    (band,) = [b for b in lin.unstable_bands(get_model(model, J)) if b.k_low <= s.k_c <= b.k_high]
                    growing = (k >= band.k_low - EDGE_K) & (k <= band.k_high + EDGE_K)
                    ok |= growing & (m2 > -EDGE_M2)
                    beyond += int(np.sum(~growing & (m2 > 0)))
                assert ok[drawn].all(), f"{stem} {model} {label}: drawn at k = {k[drawn & ~ok]}, outside its band"
                if label != "theory (every J)":
                    # and on the whole band: finite wherever both conditions hold near k_c
                    assert drawn[ok & (np.abs(k - s.k_c) < 0.05)].all(), (stem, label)
    assert beyond > 0, "the study's k range never reaches where the expansion's M² turns positive again"


def test_titles_name_the_relation_in_full(study):
    ds, series = study
    titles = [ax.get_title() for ax in paper_figures(ds, series=series)["fig2_amplitude"].axes]
    assert titles[0].startswith("Nishimori–Ouchi relation") and titles[1].startswith("symmetric relation")


def test_pdf_embeds_truetype_not_type3_fonts(tmp_path):
    path = save_figure(stability_diagram("no", J=4.7), tmp_path / "diagram.pdf")
    data = path.read_bytes()
    # Type 42: a TrueType program (FontFile2) in a CID font, no Type 3 procedures
    assert b"/FontFile2" in data and b"/CIDFontType2" in data and b"/Type3" not in data


def test_linear_figure_has_sigma_omega_and_the_growth_map():
    fig = stability_diagram("symmetric", J=4.7)
    labels = [ax.get_ylabel() for ax in fig.axes]
    assert any(lab.startswith("growth rate σ") for lab in labels)
    assert any(lab.startswith("frequency ω") for lab in labels)
    assert any(lab.startswith("transverse wave number k_y") for lab in labels)
    (mesh_ax,) = [ax for ax in fig.axes if ax.get_ylabel().startswith("transverse")]
    sigma = mesh_ax.collections[0].get_array()
    assert sigma.max() > 0 > sigma.min()  # the growing band at ky = 0 and the decay around it
