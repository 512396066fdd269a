"""A branch that produced the points asked for ends with SUCCESS; MAX_POINTS is an early stop that says why."""

from __future__ import annotations

import json

import pytest

from saltation import get_model
from saltation._status import Outcome
from saltation.cli import main
from saltation.travelling import _continuation as continuation
from saltation.travelling import continue_branch


def test_the_requested_points_are_a_success():
    b = continue_branch(get_model("no", 4.7), start=4.40, stop=4.6, n_points=3, n_modes=10, stability=False)
    assert len(b) == 3 and b.status == Outcome.SUCCESS and b.status.success
    assert "requested 3 points" in b.message and "4.6" in b.message  # where the range would have gone on


def test_a_branch_followed_to_the_end_of_its_range():
    b = continue_branch(get_model("no", 4.7), start=4.45, stop=4.5, n_modes=10, stability=False)
    assert b.status == Outcome.REACHED_LIMIT and b.k.max() == pytest.approx(4.5, rel=1e-12)


def test_the_cap_on_points_is_an_early_stop_with_its_reason(monkeypatch):
    monkeypatch.setattr(continuation, "MAX_BRANCH_POINTS", 3)
    b = continue_branch(get_model("no", 4.7), start=4.40, stop=4.6, n_modes=10, stability=False)
    assert len(b) == 3 and b.status == Outcome.MAX_POINTS and not b.status.success
    assert "before the end of the family" in b.message and "`n_points`" in b.message


def test_cli_branch_with_n_points_succeeds(capsys):
    assert main(["branch", "--J", "4.8", "--n-points", "3", "--modes", "10", "--no-stability", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "SUCCESS" and d["success"] and len(d["points"]) == 3 == d["n_points"]
