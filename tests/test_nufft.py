"""The NUFFT accuracy: derived from the transform's size, accepted by the installed finufft.

finufft refuses (from 2.6) an accuracy below its rounding floor, about
``|N| eps_mach`` for ``|N|`` modes; :func:`saltation._fourier.nufft_tolerance`
asks for that floor and :func:`saltation._fourier.nufft` is the one way
saltation calls finufft.
"""

from __future__ import annotations

import math
import threading

import finufft
import numpy as np
import pytest

from saltation import SaltationError, _fourier
from saltation._fourier import NufftAccuracyError, nufft, nufft_tolerance, planned_nufft
from saltation.cli import main
from saltation.models._base import nufft_accuracy

EPS = float(np.finfo(float).eps)
#: finufft's accuracy statement is for the relative l2 error of the output vector
#: ("relative l2 errors match the requested tolerances"); the factor allows for
#: the reference's own rounding, which has the same |N| eps_mach condition.
ACCURACY_FACTOR = 10.0
SIZES = [64, 127, 256, 511, 1024, 2047, 4096, 8191]
#: 2D mode counts: square (the Euclidean norm of the counts, which the limit
#: follows, is sqrt(2) times the largest) and elongated up to 8192 along x.
SHAPES = [(64, 64), (127, 64), (255, 256), (1023, 1024), (2047, 8), (8191, 4), (4, 8192), (8192, 2)]
#: The CLI case that finufft 2.6 refused at a typed 1e-14: 512 modes, 1023 in the landing sums.
SIMULATE = ["simulate", "--J", "4.7", "--wavelengths", "16", "--modes", "512", "--t-end", "0.05", "--quiet"]
REFUSAL = "FINUFFT eps tolerance too small to achieve"


def _accepted(call, eps: float) -> bool:
    try:
        call(eps)
    except RuntimeError as exc:
        if "too small" not in str(exc):
            raise
        return False
    return True


def _points(rng, n: int, dim: int) -> list[np.ndarray]:
    return [rng.uniform(0.0, 2.0 * np.pi, n) for _ in range(dim)]


@pytest.mark.parametrize("n_modes", SIZES)
def test_tolerance_is_accepted_by_finufft_in_1d(rng, n_modes):
    eps = nufft_tolerance(n_modes)
    assert eps == n_modes * EPS  # nothing requested: the size's floor, no typed accuracy
    (x,) = _points(rng, 16, 1)
    ones = np.ones(x.size, dtype=complex)
    assert _accepted(lambda e: finufft.nufft1d1(x, ones, n_modes, eps=e, isign=-1, nthreads=1), eps)
    modes = np.ones(n_modes, dtype=complex)
    assert _accepted(lambda e: finufft.nufft1d2(x, modes, eps=e, isign=1, nthreads=1), eps)


@pytest.mark.parametrize("shape", SHAPES)
def test_tolerance_is_accepted_by_finufft_in_2d(rng, shape):
    eps = nufft_tolerance(shape)
    # the Euclidean norm of the counts: between the largest count and the total
    assert max(shape) * EPS <= eps <= math.sqrt(2) * max(shape) * EPS < math.prod(shape) * EPS
    x, y = _points(rng, 16, 2)
    ones = np.ones(x.size, dtype=complex)
    assert _accepted(lambda e: finufft.nufft2d1(x, y, ones, shape, eps=e, isign=-1, nthreads=1), eps)
    modes = np.ones(shape, dtype=complex)
    assert _accepted(lambda e: finufft.nufft2d2(x, y, modes, eps=e, isign=1, nthreads=1), eps)


def _smallest_accepted(call, lo: float, hi: float, steps: int = 12) -> float:
    """The smallest accepted accuracy in [lo, hi] by bisection in log (hi accepted)."""
    if _accepted(call, lo):
        return lo
    for _ in range(steps):
        mid = math.sqrt(lo * hi)
        lo, hi = (lo, mid) if _accepted(call, mid) else (mid, hi)
    return hi


@pytest.mark.parametrize("shape", [(1023,), (255, 256)])
def test_finufft_limit_does_not_depend_on_the_point_count(rng, shape):
    # What lets the acceptance tests above use 16 points: finufft's limit is set by
    # the modes alone (its documentation: "No such dependence on M occurs").
    hi = nufft_tolerance(shape)
    type1 = getattr(finufft, f"nufft{len(shape)}d1")
    modes = shape[0] if len(shape) == 1 else shape
    limits = []
    for n_points in (8, 4 * max(shape)):
        pts = _points(rng, n_points, len(shape))
        ones = np.ones(n_points, dtype=complex)
        limits.append(_smallest_accepted(lambda e, p=pts, c=ones: type1(*p, c, modes, eps=e), hi / 100, hi))
    # 12 halvings of a factor 100 in log: resolution 100 ** (1 / 4096), about 1.001
    assert limits[0] == pytest.approx(limits[1], rel=0.01)


def _direct_type1(points, strengths, shape, isign):
    """The type-1 sum in extended precision: the exact transform of the rounded points."""
    out = np.asarray(strengths, dtype=np.clongdouble)
    total = np.zeros(shape, dtype=np.clongdouble)
    grids = np.meshgrid(*[np.arange(-(n // 2), (n + 1) // 2) for n in shape], indexing="ij")
    for j in range(len(strengths)):
        phase = sum(g.astype(np.longdouble) * np.longdouble(p[j]) for g, p in zip(grids, points, strict=True))
        total += out[j] * np.exp(isign * 1j * phase)
    return total.astype(complex)


def _direct_type2(points, modes, isign):
    ks = [np.arange(-(n // 2), (n + 1) // 2).astype(np.longdouble) for n in modes.shape]
    phase = np.multiply.outer(np.asarray(points[0], np.longdouble), ks[0])
    return (np.exp(isign * 1j * phase) @ modes.astype(np.clongdouble)).astype(complex)


def _relative_l2(a, b):
    return float(np.linalg.norm(a - b) / np.linalg.norm(b))


@pytest.mark.parametrize("shape", [(127,), (1023,), (8191,), (127, 64), (255, 256)])
def test_fast_path_agrees_with_the_direct_sum_to_its_accuracy(rng, shape):
    pts = _points(rng, 64, len(shape))
    c = rng.standard_normal(64) + 1j * rng.standard_normal(64)
    fast = nufft(1, pts, c, shape, isign=-1)
    tol = ACCURACY_FACTOR * nufft_tolerance(shape)
    assert _relative_l2(fast, _direct_type1(pts, c, shape, -1)) <= tol
    if len(shape) == 1:
        f = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
        assert _relative_l2(nufft(2, pts, f, isign=1), _direct_type2(pts, f, 1)) <= tol


def test_a_loose_request_is_kept_and_a_tight_one_raised():
    assert nufft_tolerance(1023, requested=1e-9) == 1e-9
    assert nufft_tolerance(1023, requested=1e-16) == nufft_tolerance(1023)
    assert nufft_tolerance(8192) == nufft_tolerance((8192,))


@pytest.mark.parametrize(
    ("bad", "error"),
    [
        ({"n_modes": 0}, ValueError),
        ({"n_modes": (64, 0)}, ValueError),
        ({"n_modes": 3.5}, TypeError),
        ({"requested": -1e-3}, ValueError),
        ({"requested": math.nan}, ValueError),
    ],
)
def test_bad_arguments_name_themselves(bad, error):
    kwargs = {"n_modes": 64, "requested": 0.0} | bad
    with pytest.raises(error, match=next(iter(bad))):
        nufft_tolerance(**kwargs)


def test_solver_accuracy_is_that_of_the_transforms_it_uses():
    assert nufft_accuracy(32) == 0.0  # powers by recurrence, no NUFFT
    assert nufft_accuracy(64) == nufft_tolerance(127)  # the landing sums of 2 * 64 - 1 modes
    assert nufft_accuracy(512) == nufft_tolerance(1024)  # and the profile's 2 * 512


def _refuse_below(threshold, calls):
    real = finufft.nufft1d1

    def fake(*args, eps, **kwargs):
        calls.append(eps)
        if eps < threshold:
            raise RuntimeError(REFUSAL)
        return real(*args, eps=eps, **kwargs)

    return fake


def test_a_refusal_is_retried_once_ten_times_looser_and_remembered(rng, monkeypatch):
    monkeypatch.setattr(_fourier, "_LOOSENED", {})
    calls: list[float] = []
    first = nufft_tolerance(1023)
    monkeypatch.setattr(finufft, "nufft1d1", _refuse_below(5 * first, calls))
    (x,) = _points(rng, 32, 1)
    c = np.ones(32, dtype=complex)
    out = nufft(1, (x,), c, 1023, isign=-1)
    assert calls == [first, 10 * first]
    assert _relative_l2(out, _direct_type1((x,), c, (1023,), -1)) <= ACCURACY_FACTOR * 10 * first
    # the size now asks for the accepted accuracy at once, and reports it as the one used
    assert nufft_tolerance(1023) == 10 * first
    assert nufft_accuracy(512) == 10 * first
    nufft(1, (x,), c, 1023, isign=-1)
    assert calls[2:] == [10 * first]


def test_a_second_refusal_is_a_one_line_saltation_error(rng, monkeypatch):
    monkeypatch.setattr(_fourier, "_LOOSENED", {})
    calls: list[float] = []
    monkeypatch.setattr(finufft, "nufft1d1", _refuse_below(1.0, calls))
    (x,) = _points(rng, 32, 1)
    with pytest.raises(NufftAccuracyError) as info:
        nufft(1, (x,), np.ones(32, dtype=complex), 1023, isign=-1)
    assert isinstance(info.value, SaltationError)
    message = str(info.value)
    assert "\n" not in message
    for part in (f"finufft {finufft.__version__}", "1023 modes", f"{calls[0]:.1e}", f"{calls[1]:.1e}", "fewer modes"):
        assert part in message
    assert len(calls) == 2


def test_other_finufft_errors_are_not_taken_for_a_refusal(rng, monkeypatch):
    def broken(*args, **kwargs):
        raise RuntimeError("FINUFFT general malloc failure")

    monkeypatch.setattr(finufft, "nufft1d1", broken)
    (x,) = _points(rng, 8, 1)
    with pytest.raises(RuntimeError, match="malloc"):
        nufft(1, (x,), np.ones(8, dtype=complex), 127, isign=-1)


def test_cli_simulate_with_many_modes_runs(capsys):
    # 512 modes: the landing sums (1023 modes) and the profile (1024) both go through finufft.
    assert main(SIMULATE) == 0
    out = capsys.readouterr().out
    assert "512 modes" in out


def test_cli_reports_a_refusal_in_one_line_and_exits_1(monkeypatch, capsys):
    monkeypatch.setattr(_fourier, "_LOOSENED", {})

    def refuse(*args, **kwargs):
        raise RuntimeError(REFUSAL)

    class RefusingPlan:
        def __init__(self, *args, **kwargs):
            raise RuntimeError(REFUSAL)

    monkeypatch.setattr(finufft, "nufft1d1", refuse)
    monkeypatch.setattr(finufft, "nufft1d2", refuse)
    # The solvers keep their plans (planned_nufft): a fresh cache, and plans that refuse too.
    monkeypatch.setattr(_fourier, "_PLANS", threading.local())
    monkeypatch.setattr(finufft, "Plan", RefusingPlan)
    assert main(SIMULATE) == 1
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("saltation: numerical failure: finufft")
    assert "Traceback" not in err


@pytest.mark.parametrize("transform", [1, 2])
@pytest.mark.parametrize("shape", [(1023,), (127, 64)])
def test_planned_nufft_is_the_one_call_transform(rng, transform, shape):
    # The kept plan gives what the one-call function gives, on new points every call.
    for _ in range(3):
        pts = _points(rng, 40, len(shape))
        if transform == 1:
            c = rng.standard_normal(40) + 1j * rng.standard_normal(40)
            a, b = planned_nufft(1, pts, c, shape, isign=-1), nufft(1, pts, c, shape, isign=-1)
        else:
            f = rng.standard_normal(shape) + 1j * rng.standard_normal(shape)
            a, b = planned_nufft(2, pts, f, isign=1), nufft(2, pts, f, isign=1)
        # Same plan parameters and points: finufft computes the same numbers.
        np.testing.assert_array_equal(a, b)


def test_planned_nufft_falls_back_to_the_retry_on_a_refusal(rng, monkeypatch):
    monkeypatch.setattr(_fourier, "_LOOSENED", {})
    monkeypatch.setattr(_fourier, "_PLANS", threading.local())
    calls: list[float] = []
    first = nufft_tolerance(1023)

    class RefusingPlan:
        def __init__(self, *args, eps, **kwargs):
            calls.append(eps)
            raise RuntimeError(REFUSAL)

    monkeypatch.setattr(finufft, "Plan", RefusingPlan)
    monkeypatch.setattr(finufft, "nufft1d1", _refuse_below(5 * first, calls))
    (x,) = _points(rng, 32, 1)
    c = np.ones(32, dtype=complex)
    out = planned_nufft(1, (x,), c, 1023, isign=-1)
    # the plan refused at the size's accuracy, nufft() retried ten times looser and remembered it
    assert calls == [first, first, 10 * first]
    assert nufft_tolerance(1023) == 10 * first
    assert _relative_l2(out, _direct_type1((x,), c, (1023,), -1)) <= ACCURACY_FACTOR * 10 * first
