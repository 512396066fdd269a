"""The unit check of every figure's axes can fail (tests/test_figures.py runs it on every figure), plotting
functions take ``ax=`` and return what they drew, and ``new_figure`` takes rows then columns, as matplotlib
does."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.axes import Axes

import saltation.figures as figures
from _figure_checks import axes_without_units
from saltation import get_model
from saltation._status import Outcome
from saltation.figures._common import new_figure
from saltation.planform._figures import plot_stability_region
from saltation.simulation import Output, Resolution, simulate
from saltation.travelling import DriftPoint, DriftResult, continue_branch


def _drift_result():
    points = tuple(
        DriftPoint(value=a, a1=0.2, phase_velocity=v, linear_phase_velocity=v + 0.1, k_fastest=4.5)
        for a, v in ((0.0, -0.5), (0.1, 0.2))
    )
    return DriftResult(
        law="slope-ejection", parameter="alpha", J=4.8, k=4.5, reversal=0.07, reversal_simulation=None,
        linear_reversal=0.05, points=points, status=Outcome.REVERSAL, message="",
    )  # fmt: skip


@pytest.fixture(scope="module")
def runs():
    return {
        "simulation": simulate(
            get_model("no", 4.8),
            4.5,
            t_end=1.0,
            resolution=Resolution(n_modes=8),
            output=Output(snapshot_interval=0.25, max_snapshots=5),
        ),
        "branch": continue_branch(get_model("no", 4.7), start=4.45, stop=4.5, n_points=3, n_modes=10, n_mu=4),
    }


def _region():
    J = np.array([4.7, 4.8])
    return {
        "J": J, "k_low": J - 0.5, "k_high": J - 0.1, "eckhaus_low": J - 0.4, "eckhaus_high": J - 0.2,
        "transverse_low": J - 0.35, "transverse_high": J - 0.25, "label": "Nishimori–Ouchi", "d_perp": [1.0],
    }  # fmt: skip


def test_the_unit_check_can_fail():
    fig, axes = new_figure()
    axes[0, 0].plot([0, 1], [0, 1])
    axes[0, 0].set_xlabel("flux J")
    axes[0, 0].set_ylabel("x  [L0]")
    assert axes_without_units(fig) == ["Axes x: 'flux J'"]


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
