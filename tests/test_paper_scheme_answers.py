"""A run stopped before a steady state answers with a1 and v from its own series, and their change."""

from __future__ import annotations

import json
import math
import re

import numpy as np
import pytest

from saltation import get_model
from saltation.cli import main
from saltation.simulation import PaperOptions, simulate

MODEL = get_model("no", 4.7)
K = 4.5
#: A t_end just after the sample at t = 1.29986 of the paper scheme on 32 sites (check interval 1):
#: the last window is a fraction of a step, where the run once stood still and reported v = 0.
T_SHORT_LAST_WINDOW = 1.3


@pytest.fixture(scope="module")
def paper_run():
    return simulate(MODEL, K, method="paper", options=PaperOptions(n_sites=32), t_end=T_SHORT_LAST_WINDOW)


def _phase_drift(run, i: int) -> float:
    """The drift velocity of the window ending at sample i, from the phase series itself."""
    k = 2.0 * math.pi * run.fundamental / run.length
    return (run.phase[i] - run.phase[i - 1]) / (k * (run.times[i] - run.times[i - 1]))


def test_the_paper_scheme_lands_on_t_end_and_its_last_window_moves(paper_run):
    assert paper_run.status.name == "NOT_STEADY"
    assert paper_run.t_end == pytest.approx(T_SHORT_LAST_WINDOW, rel=1e-14)
    # The last window is shorter than one step (dt = dx^2 / 4): the bed still moved in it.
    dt = 0.25 * (paper_run.length / 32) ** 2
    assert 0 < paper_run.times[-1] - paper_run.times[-2] < dt
    assert paper_run.phase[-1] != paper_run.phase[-2]


def test_reported_v_and_a1_are_the_series_last_values_within_the_stated_change(paper_run):
    d = paper_run.to_dict()
    v, dv = d["phase_velocity"], d["phase_velocity_change"]
    a1, da1 = d["a1"], d["a1_change"]
    for estimate in (dv, da1):
        assert math.isfinite(estimate) and estimate > 0
    # The velocity of the last window, recomputed from the phase series, is the reported one ...
    assert v == pytest.approx(_phase_drift(paper_run, -1), rel=1e-12)
    # ... and the window before lies within the stated change (a zero would lie 1.1 away).
    assert abs(v - _phase_drift(paper_run, -2)) <= dv * (1 + 1e-12)
    assert v != 0.0 and abs(v) > dv
    # a1 is that of the last sample; its neighbours lie within the stated change.
    assert a1 == pytest.approx(paper_run.a1[-1], rel=1e-12)
    assert np.all(np.abs(paper_run.a1[-3:] - a1) <= da1 * (1 + 1e-12))
    assert d["settled"] is False and math.isnan(d["error_estimate"])  # no verified steady state
    assert "not settled" in d["message"] and "not settled" in d["settling"]


def test_the_command_prints_the_numbers_never_zero_or_nan(capsys):
    argv = ["simulate", "--method", "paper", "--model", "no", "--J", "4.7", "--k", "4.5"]
    argv += ["--sites", "32", "--t-end", str(T_SHORT_LAST_WINDOW)]
    assert main(argv) == 0
    text = capsys.readouterr().out
    assert "nan" not in text.lower()
    line = next(line for line in text.splitlines() if line.startswith("a1 = "))
    found = re.search(r"phase velocity = (-?[\d.]+) ± ([\d.e+-]+)", line)
    assert found, line
    v, dv = float(found.group(1)), float(found.group(2))
    assert v != 0.0 and 0 < dv < abs(v)
    assert "not settled" in text
    assert main([*argv, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert abs(v - d["phase_velocity"]) <= dv
    assert d["error_estimate"] is None and "not settled" in d["message"]  # null, and the message says why


def test_one_window_gives_v_and_says_why_its_change_is_missing():
    run = simulate(MODEL, K, method="paper", options=PaperOptions(n_sites=32), t_end=0.5)
    d = run.to_dict()
    assert d["phase_velocity"] == pytest.approx(_phase_drift(run, -1), rel=1e-12)
    assert math.isnan(d["phase_velocity_change"]) and "one sampling window" in d["settling"]
    assert d["a1_change"] > 0


def test_the_spectral_scheme_stopped_at_t_end_answers_the_same_way():
    run = simulate(MODEL, K, t_end=3.0)
    d = run.to_dict()
    assert d["phase_velocity"] == pytest.approx(_phase_drift(run, -1), rel=1e-12)
    assert 0 < d["phase_velocity_change"] < abs(d["phase_velocity"])
    assert abs(d["phase_velocity"] - _phase_drift(run, -2)) <= d["phase_velocity_change"] * (1 + 1e-12)
    assert "not settled" in run.message
