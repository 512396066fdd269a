"""Every axis of every figure says its unit, plotting functions take ``ax=`` and return what they drew,
and ``new_figure`` takes rows then columns, as matplotlib does."""

from __future__ import annotations

import re

import numpy as np
import pytest
from matplotlib.axes import Axes
from matplotlib.figure import Figure

import saltation.figures as figures
from saltation import get_model
from saltation.figures import new_figure
from saltation.lattice import animate_lattice, lattice_figure, run_lattice
from saltation.planform import animate_planform, planform_figure, plot_stability_region, simulate_planform
from saltation.simulation import Output, Resolution, simulate
from saltation.sweeps import SweepGrid, run_sweep
from saltation.travelling import DriftPoint, DriftResult, DriftStatus, continue_branch

# With tests/test_figures.py on one xdist worker: the theory curves both draw are computed once there.
pytestmark = pytest.mark.xdist_group("figures")

#: A unit in square brackets, or the word that marks a pure number.
UNIT = re.compile(r"\[[^\]]+\]|dimensionless")


def _unlabelled_axes(fig: Figure) -> list[str]:
    """The axes of ``fig`` that show numbers but whose label gives no unit."""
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


def _drift_result():
    points = tuple(
        DriftPoint(value=a, a1=0.2, phase_velocity=v, linear_phase_velocity=v + 0.1, k_fastest=4.5)
        for a, v in ((0.0, -0.5), (0.1, 0.2))
    )
    return DriftResult(
        law="slope-ejection", parameter="alpha", J=4.8, k=4.5, reversal=0.07, reversal_simulation=None,
        linear_reversal=0.05, points=points, status=DriftStatus.REVERSAL, message="",
    )  # fmt: skip


@pytest.fixture(scope="module")
def runs(tmp_path_factory):
    model = get_model("no", 4.8)
    grid = SweepGrid(models=("no",), J=(4.65, 4.8), band_fractions=(0.1, 0.5, 0.9), tasks=("linear",))
    study = run_sweep(grid, tmp_path_factory.mktemp("units"), workers=1, progress=False).dataset
    return {
        "simulation": simulate(
            model,
            4.5,
            t_end=1.0,
            resolution=Resolution(n_modes=8),
            output=Output(snapshot_interval=0.25, max_snapshots=5),
        ),
        "branch": continue_branch(get_model("no", 4.7), start=4.45, stop=4.5, n_points=3, n_modes=10, n_mu=4),
        "planform": simulate_planform(model, (2.8, 2.0), (16, 4), seed=1, t_end=0.5, measure_defects=False),
        "lattice_1d": run_lattice(64, L0=10.5, b=2.0, q=0.1, D=0.8, steps=20, seed=1),
        "lattice_2d": run_lattice((16, 16), L0=3.0, b=1.0, q=0.1, D=0.1, steps=8, seed=1),
        "study": study,
    }


def _region():
    J = np.array([4.7, 4.8])
    return {
        "J": J, "k_low": J - 0.5, "k_high": J - 0.1, "eckhaus_low": J - 0.4, "eckhaus_high": J - 0.2,
        "transverse_low": J - 0.35, "transverse_high": J - 0.25, "label": "Nishimori–Ouchi", "d_perp": [1.0],
    }  # fmt: skip


def _figures(runs):
    from saltation.figures._paper import theory_series

    ds = runs["study"]
    yield "simulation_figure", figures.simulation_figure(runs["simulation"])
    yield "animate_simulation", figures.animate_simulation(runs["simulation"])._fig
    yield "stability_diagram", figures.stability_diagram("no")
    yield "stability_diagram J", figures.stability_diagram("symmetric", J=4.7)
    yield "branch_figure", figures.branch_figure(runs["branch"])
    yield "travelling_diagram", figures.travelling_diagram("symmetric", [4.62, 4.7], n_modes=10)
    yield "plot_drift", figures.plot_drift(_drift_result(), velocity_unit=0.4).figure
    yield "figure6", figures.figure6(("no",))
    yield from figures.paper_figures(ds, series=theory_series(("no",))).items()
    yield "jk_diagram", figures.jk_diagram(ds)
    yield "planform_figure", planform_figure(runs["planform"])
    yield "animate_planform", animate_planform(runs["planform"])._fig
    yield "plot_stability_region", plot_stability_region(_region()).figure
    for name in ("lattice_1d", "lattice_2d"):
        yield name, lattice_figure(runs[name])
        yield f"animate {name}", animate_lattice(runs[name])._fig


@pytest.mark.filterwarnings("ignore:Animation was deleted without rendering")
def test_every_axis_of_every_figure_has_units(runs):
    bad = []
    count = 0
    for name, fig in _figures(runs):
        bad += [f"{name}: {b}" for b in _unlabelled_axes(fig)]
        count += 1
    assert count >= 20
    assert not bad, "axes without units:\n" + "\n".join(bad)


def test_the_unit_check_can_fail():
    fig, axes = new_figure()
    axes[0, 0].plot([0, 1], [0, 1])
    axes[0, 0].set_xlabel("flux J")
    axes[0, 0].set_ylabel("x  [L0]")
    assert _unlabelled_axes(fig) == ["Axes x: 'flux J'"]


def test_new_figure_takes_rows_then_columns():
    fig, axes = new_figure(2, 3, width=2.0, height=1.0)
    assert axes.shape == (2, 3)
    assert tuple(fig.get_size_inches()) == (6.0, 2.0)  # width per column, height per row
    assert new_figure()[1].shape == (1, 1)


def test_plot_functions_take_ax_and_return_what_they_drew(runs):
    model = get_model("no", 4.8)
    for plot, args in (
        (figures.plot_kymograph, (runs["simulation"],)),
        (figures.plot_final_profile, (runs["simulation"],)),
        (figures.plot_neutral_curve, ("no",)),
        (figures.plot_growth_rate, (model,)),
        (figures.plot_frequency, (model,)),
        (figures.plot_growth_map, (model,)),
        (figures.plot_branch_profiles, (runs["branch"],)),
        (figures.plot_drift, (_drift_result(),)),
        (figures.plot_eckhaus_diagram, ("no", np.array([4.7]), np.array([4.4]), np.array([4.55]))),
        (plot_stability_region, (_region(),)),
    ):
        _fig, axes = new_figure()
        assert plot(*args, ax=axes[0, 0]) is axes[0, 0], plot.__name__
        assert isinstance(plot(*args), Axes), plot.__name__  # without ax: on a new figure of its own
