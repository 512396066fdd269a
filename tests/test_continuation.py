"""The continuation engine: folds, located events with their own error estimates, adaptive modes, limits.

A model problem with a known resolution error carries the engine's own tests:
F = (a^2 + p - 1 - e_N, b - p + 1/2 + e_N) with e_N = E / N^2, so the branch
folds at p = 1 + e_N and b changes sign at p = 1/2 + e_N: both converge in N
exactly like N^-2, to 1 and 1/2. The travelling ripples' drift reversal, the
case the engine exists for, is checked against an independent computation.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from saltation._status import Outcome
from saltation.cli import main
from saltation.continuation import FOLD, CurvePoint, continue_curve
from saltation.continuation._richardson import richardson
from saltation.models import get_law
from saltation.travelling import travelling_ripple

#: Size of the model problem's resolution error at N = 1.
E = 0.01


class _Problem:
    def __init__(self, n_modes: int) -> None:
        self.n_modes = n_modes
        self.e = E / n_modes**2

    def residual(self, y, p):
        a, b = y
        return np.array([a * a + p - 1.0 - self.e, b - p + 0.5 + self.e])

    def jacobian(self, y, p):
        a, _b = y
        return np.array([[2.0 * a, 0.0, 1.0], [0.0, 1.0, -1.0]])


class _Disc:
    def __init__(self) -> None:
        self.estimates: list[int] = []

    def problem(self, n_modes):
        return _Problem(n_modes)

    def transfer(self, y, n_from, n_to):
        return np.asarray(y, dtype=float).copy()

    def point_error(self, coarse, fine):
        self.estimates.append(coarse.n_modes)
        return 4.0 * abs(coarse.p - fine.p) + 4.0 * float(np.max(np.abs(coarse.y - fine.y)))


def _first(n_modes: int, p: float = 0.0) -> CurvePoint:
    e = E / n_modes**2
    return CurvePoint(np.array([math.sqrt(1.0 + e - p), p - 0.5 - e]), p, n_modes)


OBSERVABLES = {"b": lambda _problem, point: float(point.y[1])}


def test_passes_the_fold_and_locates_it_and_the_sign_change_by_richardson():
    curve = continue_curve(_Disc(), _first(8), 3.0, tol=1e-12, adaptive=False, observables=OBSERVABLES,
                           locate=(FOLD, "b"), samples=(0.25, 0.75))  # fmt: skip
    # beyond the fold the branch comes back to the start value: the end of the range on that side
    assert curve.status == Outcome.REACHED_LIMIT and "after a fold" in curve.message
    p = np.array([pt.p for pt in curve.points])
    assert 0.95 < p.max() < 1.0 + E / 64 and p[-1] == pytest.approx(0.0, abs=1e-12)
    folds = [e for e in curve.events if e.kind == FOLD]
    signs = [e for e in curve.events if e.kind == "b"]
    assert len(folds) == 1 and len(signs) == 2  # b crosses zero on the way out and back
    (fold,) = folds
    assert fold.location.n_modes == (8, 16, 32) and fold.location.order == pytest.approx(2.0, abs=1e-6)
    for event, exact in ((fold, 1.0), *((s, 0.5) for s in signs)):
        values = np.array(event.location.values)
        assert values == pytest.approx(exact + E / np.array([8, 16, 32]) ** 2, abs=1e-10)
        # the extrapolation removes the N^-2 error: far below the estimate, which is the finest's error
        assert abs(event.parameter - exact) <= 1e-9 < event.error_estimate
        assert event.error_estimate == pytest.approx(E / 32**2, rel=1e-6)
    assert [e.direction for e in signs] == [1, -1]
    # the samples lie exactly at the values asked for, on the curve
    assert [s.p for s in curve.samples] == [0.25, 0.75]
    for s in curve.samples:
        assert s.y[1] == pytest.approx(s.p - 0.5 - E / 64, abs=1e-12)


def test_adaptive_modes_meet_tol_at_every_point():
    disc = _Disc()
    curve = continue_curve(disc, _first(2), 0.9, tol=1e-4, max_modes=64, observables=OBSERVABLES, locate=("b",))
    assert curve.status == Outcome.REACHED_LIMIT and not curve.unresolved
    assert all(pt.error_estimate is not None and pt.error_estimate <= 1e-4 for pt in curve.points)
    # a point's estimate at N is 4 x (e_N - e_2N) = 3 E / N^2 at least: 1.2e-4 at 16 modes, so 32
    assert {pt.n_modes for pt in curve.points} == {32} and 16 in disc.estimates
    (event,) = curve.events
    assert event.resolved and abs(event.parameter - 0.5) <= event.error_estimate
    # a tol the modes cannot meet: every point says so
    short = continue_curve(_Disc(), _first(2), 0.9, tol=1e-12, max_modes=16)
    assert short.unresolved == list(range(len(short.points))) and max(pt.n_modes for pt in short.points) == 8


def test_points_cap_and_stop_rule():
    ok = continue_curve(_Disc(), _first(8), 0.9, n_points=3, adaptive=False)
    assert ok.status == Outcome.SUCCESS and len(ok.points) == 3 and "requested 3 points" in ok.message
    cap = continue_curve(_Disc(), _first(8), 0.9, max_points=3, adaptive=False)
    assert cap.status == Outcome.MAX_POINTS and not cap.status.success
    stopped = continue_curve(_Disc(), _first(8), 0.9, adaptive=False,
                             stop_rule=lambda pt, _pts: ("HALF", "past 0.3") if pt.p > 0.3 else None)  # fmt: skip
    assert stopped.status == Outcome.STOPPED and stopped.reason == "HALF" and 0.3 < stopped.points[-1].p < 0.5
    with pytest.raises(ValueError, match="stop must differ"):
        continue_curve(_Disc(), _first(8), 0.0)
    with pytest.raises(ValueError, match="locate"):
        continue_curve(_Disc(), _first(8), 0.5, locate=("nothing",))


def test_richardson():
    n = (16, 32, 64)
    algebraic = richardson(n, [2.0 + 3.0 / m**1.5 for m in n])
    assert algebraic.extrapolated and algebraic.order == pytest.approx(1.5, abs=1e-12)
    assert algebraic.value == pytest.approx(2.0, abs=1e-13) and algebraic.error_estimate == pytest.approx(3 / 64**1.5)
    converged = richardson(n, [1.0, 1.0 + 1e-13, 1.0 + 2e-13], floor=1e-12)
    assert not converged.extrapolated and converged.error_estimate == 1e-12 and "round-off" in converged.how
    erratic = richardson(n, [1.0, 1.001, 1.0005])
    assert not erratic.extrapolated and erratic.error_estimate == pytest.approx(4 * 5e-4)
    assert richardson(n[:2], [1.0, 1.5]).error_estimate == pytest.approx(2.0)
    assert math.isinf(richardson(n[:1], [1.0]).error_estimate)


# ------------------------------------------------------------------ the drift reversal of the shadowing law


def _bisected(law, k: float, n_modes: int, lo: float, hi: float, guess) -> tuple[float, object]:
    """The impact angle where Newton's phase velocity at n_modes vanishes: Brent's method on travelling_ripple."""
    from scipy import optimize

    state = {"r": guess}

    def v(theta: float) -> float:
        state["r"] = travelling_ripple(law.with_parameter("impact_angle", theta), k, n_modes=n_modes, guess=state["r"])
        return state["r"].phase_velocity

    return float(optimize.brentq(v, lo, hi, xtol=1e-11)), state["r"]


@pytest.mark.slow
def test_shadowing_reversal_at_j6_against_bisection_on_newton_and_drift(capsys):
    # The NO ripple at J = 6 (k of the fastest mode) has a folded landing map: it converges like N^-2.
    args = ["--law", "shadowing", "--vary", "impact_angle", "--range", "90", "88", "--J", "6"]
    assert main(["branch", *args, "--no-stability", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    (rev,) = d["reversals"]
    theta, error = rev["value"], rev["error_estimate"]
    assert 89.17 < theta < 89.19 and 0 < error <= 1e-5
    assert rev["n_modes"] == [128, 256, 512] and rev["order"] == pytest.approx(2.0, abs=0.2)
    assert all({"parameter", "a1", "phase_velocity", "error_estimate", "n_modes"} <= set(p) for p in d["points"])
    assert d["folds"] == []
    # Independently: Brent's method on the phase velocity of Newton's ripple at 128, 256, 512 modes,
    # within a bracket 20 times the claimed error, extrapolated with the order 2 of the folded ripple.
    law = get_law("shadowing", 6.0)
    k = d["points"][0]["k"]
    guess = travelling_ripple(law.with_parameter("impact_angle", theta), k, n_modes=128)
    roots = []
    for n in (128, 256, 512):
        root, guess = _bisected(law, k, n, theta - 20 * error - 2e-5, theta + 20 * error, guess)
        roots.append(root)
    assert roots == pytest.approx(rev["values"], abs=1e-9)  # the engine's location at each resolution
    independent = roots[2] + (roots[2] - roots[1]) / 3.0  # N^-2: the two finest
    assert abs(independent - theta) <= error
    # saltation drift follows the same branch and finds the same reversal
    assert main(["drift", *args, "--points", "2", "--no-eckhaus", "--no-check", "--json"]) == 0
    drift = json.loads(capsys.readouterr().out)
    assert abs(drift["reversal"] - theta) <= 1e-6 and drift["reversal_error"] == pytest.approx(error, rel=1e-3)


def test_cli_branch_in_a_law_parameter_writes_its_points_events_file_and_figure(tmp_path, capsys):
    import xarray as xr

    out, png = tmp_path / "b.nc", tmp_path / "b.png"
    args = ["branch", "--law", "biased-creep", "--vary", "bias", "--range", "0", "1", "--J", "4.8", "--modes", "16"]
    assert main([*args, "--no-stability", "--json", "--out", str(out), "--plot", str(png)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["parameter"] == "bias" and d["status"] == "REACHED_LIMIT"
    assert d["points"][0]["parameter"] == 0.0 and d["points"][-1]["parameter"] == pytest.approx(1.0, abs=1e-12)
    # Galilean invariance: the bias shifts v by itself, so the drift reverses at -v of the NO ripple
    (rev,) = d["reversals"]
    no = travelling_ripple("no", d["points"][0]["k"], J=4.8, n_modes=64)
    assert rev["n_modes"] == [16, 32, 64] and abs(rev["value"] + no.phase_velocity) <= max(rev["error_estimate"], 1e-10)
    assert rev["direction"] == 1  # upwind to downwind
    ds = xr.open_dataset(out, engine="h5netcdf")
    assert ds["bias"].attrs["units"] == "1" and ds.sizes["point"] == d["n_points"]
    ds.close()
    assert png.stat().st_size > 1000
    # --k-range is the name of --range in k only
    code = main(["branch", "--law", "biased-creep", "--vary", "bias", "--k-range", "0", "1", "--J", "4.8"])
    assert code == 2 and "--k-range" in capsys.readouterr().err
