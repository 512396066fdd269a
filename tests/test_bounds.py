"""Every size and count of the API has a bound, checked before any work; long computations stop at a wall.

Each refusal must come within CASE_SECONDS and before the memory it names is
allocated (the traced peak of the call stays far below it); the bounds come from
:data:`saltation.limits.DOMAINS` and the memory estimates of :mod:`saltation.limits`.
"""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest

import saltation as st
from saltation import linear as lin
from saltation._status import Outcome
from saltation.limits import (
    DOMAINS,
    InsufficientMemoryError,
    bloch_memory,
    check_count,
    scan_memory,
)
from saltation.models import check_law
from saltation.travelling import (
    TravellingRippleError,
    bloch_stability,
    continue_branch,
    drift_reversal,
    eckhaus_boundary,
    refine,
    travelling_ripple,
)
from saltation.travelling._bloch import bloch_matrices
from saltation.weakly_nonlinear import eckhaus_rederived

CASE_SECONDS = 10.0
#: A refusal allocates nothing of the size it refuses: its traced peak stays below this.
REFUSAL_PEAK = 50 * 2**20

NO = st.NishimoriOuchi(4.7)


@pytest.fixture(scope="module")
def ripple():
    return travelling_ripple(NO, 4.5, n_modes=24)


def _refusals(r):
    big = 10**9
    return [
        (lin.unstable_bands, (NO,), {"k_max": 1e7}, ValueError, "k_max must lie in (0, 1e+06]"),
        (lin.unstable_bands, (NO,), {"scan_points": big}, ValueError, "scan_points must be an integer in [16, 1e+07]"),
        (lin.critical_point, ("no",), {"scan_points": big}, ValueError, "scan_points must be an integer in"),
        (lin.critical_point, ("no",), {"scan_points": 2.0}, TypeError, "scan_points must be an integer"),
        (lin.critical_point, ("no",), {"k_scan_max": float("nan")}, ValueError, "k_scan_max must be finite"),
        (bloch_stability, (r,), {"n_mu": 10**7}, ValueError, "n_mu must be an integer in [3, 4096]"),
        (bloch_stability, (r,), {"n_mu": True}, TypeError, "n_mu must be an integer"),
        (bloch_matrices, (r, np.linspace(0.0, 1.0, 10**6)), {}, InsufficientMemoryError, "mu 1000000: the Bloch"),
        (check_law, (NO,), {"n_modes": 10**6}, ValueError, "n_modes must be an integer in [3, 1024]"),
        (check_law, ("no",), {}, TypeError, "J is required when law is a law's name"),
        (check_law, (3.5,), {}, TypeError, "law must be a law's name, class or a SaltationModel"),
        (check_law, ("dune",), {"J": 4.7}, ValueError, "law must be one of"),
        (
            drift_reversal,
            ("slope-ejection", "alpha", (0.0, 0.1), 4.8),
            {"n_points": 10**6},
            ValueError,
            "n_points must be an integer in [2, 100000]",
        ),
        (continue_branch, (NO,), {"n_points": 10**6}, ValueError, "n_points must be an integer in [2, 100000]"),
        (continue_branch, (NO,), {"n_mu": 10**7}, ValueError, "n_mu must be an integer in [3, 4096]"),
        (continue_branch, (NO,), {"step": 0.5, "max_step": 0.1}, ValueError, "step must not exceed max_step"),
        (continue_branch, (NO,), {"max_step": float("inf")}, ValueError, "max_step must be finite"),
        (continue_branch, (NO,), {"max_step": -1.0}, ValueError, "max_step must be finite and > 0"),
        (eckhaus_boundary, (NO,), {"n_mu": 10**7}, ValueError, "n_mu must be an integer in"),
        (eckhaus_boundary, (NO,), {"n_scan": 10**6}, ValueError, "n_scan must be an integer in [4, 1000]"),
        (eckhaus_boundary, (NO,), {"max_time": float("nan")}, ValueError, "max_time must be finite"),
        (eckhaus_boundary, (NO,), {"max_time": -1.0}, ValueError, "max_time must lie in"),
        (travelling_ripple, (NO, 4.5), {"max_iterations": big}, ValueError, "max_iterations must be an integer in"),
        (travelling_ripple, (NO, 4.5), {"n_modes": 16, "n_quad": big}, InsufficientMemoryError, "n_quad 1000000000"),
        (refine, (r, big), {}, InsufficientMemoryError, "n_modes 1000000000: the travelling-ripple solver"),
        (eckhaus_rederived, ("no",), {"n_points": big}, ValueError, "n_points must be an integer in [10, 100000]"),
    ]


def test_every_size_is_refused_before_any_work(ripple):
    for function, args, kwargs, error, fragment in _refusals(ripple):
        tracemalloc.start()
        start = time.perf_counter()
        try:
            with pytest.raises(error) as info:
                function(*args, **kwargs)
            peak = tracemalloc.get_traced_memory()[1]
        finally:
            tracemalloc.stop()
        elapsed = time.perf_counter() - start
        assert fragment in str(info.value), (function.__name__, str(info.value))
        assert "\n" not in str(info.value)
        assert elapsed <= CASE_SECONDS, function.__name__
        assert peak <= REFUSAL_PEAK, (function.__name__, peak)


def test_a_count_names_its_range_and_refuses_bools_and_floats():
    assert check_count("n_mu", 24) == 24
    assert check_count("n_mu", np.int64(3)) == 3
    for bad, error in ((2, ValueError), (4097, ValueError), (True, TypeError), (24.0, TypeError), ("24", TypeError)):
        with pytest.raises(error, match=r"n_mu must be an integer in \[3, 4096\]"):
            check_count("n_mu", bad)
    for name, domain in DOMAINS.items():  # every domain states why it is bounded
        assert np.isfinite(domain.high) and domain.why, name


def test_the_band_scan_stops_at_the_models_bound():
    """k_max far above the bound of growing modes finds the same bands, at the cost of the default scan."""
    default = lin.unstable_bands(NO)
    start = time.perf_counter()
    wide = lin.unstable_bands(NO, k_max=1e6)
    assert time.perf_counter() - start <= CASE_SECONDS
    assert len(wide) == len(default) >= 1
    for a, b in zip(wide, default, strict=True):
        # the edges are Brent roots to WAVENUMBER_XTOL; the peak a bounded maximisation to 1e-12
        assert abs(a.k_low - b.k_low) <= 10 * lin.WAVENUMBER_XTOL
        assert abs(a.k_high - b.k_high) <= 10 * lin.WAVENUMBER_XTOL
        assert a.sigma_max == pytest.approx(b.sigma_max, rel=1e-9)


def test_the_scan_memory_estimate_bounds_its_traced_peak():
    points = 200_000
    k = np.linspace(1e-6, 50.0, points)  # outside the trace: the estimate counts the grid too
    law = st.get_law("slope-ejection", 4.7)  # the costlier symbol of the measured ones
    tracemalloc.start()
    try:
        np.real(law.linear_symbol(k))
        lin.neutral_flux(law, k)
        peak = tracemalloc.get_traced_memory()[1] + k.nbytes
    finally:
        tracemalloc.stop()
    assert peak <= scan_memory(points)
    assert peak >= 0.25 * scan_memory(points)  # and is no wild overestimate


def test_the_bloch_memory_estimate_bounds_its_traced_peak(ripple):
    tracemalloc.start()
    try:
        bloch_stability(ripple, n_mu=12, refine=False)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    from saltation.travelling._bloch import SPECTRUM_BATCH

    assert peak <= bloch_memory(SPECTRUM_BATCH, ripple.n_modes - 1, ripple.n_modes)


def test_the_bloch_spectrum_in_batches_is_the_whole_one(ripple):
    """Batching the mu (for memory and progress) changes no eigenvalue: the matrices are the same."""
    mu = np.linspace(0.0, 0.5 * ripple.k, 9)
    whole = np.linalg.eigvals(bloch_matrices(ripple, mu))
    whole = np.take_along_axis(whole, np.argsort(-whole.real, axis=-1), axis=-1)
    got = bloch_stability(ripple, n_mu=9, refine=False)
    assert got.spectrum.shape == (9, 2 * ripple.n_modes - 1)
    from saltation.travelling._bloch import BlochOperator

    batched = BlochOperator(ripple, ripple.n_modes - 1).spectrum(mu)
    np.testing.assert_allclose(batched, whole, rtol=0, atol=1e-9 * np.abs(whole).max())


def test_a_progress_bar_of_the_bloch_spectra_goes_to_stderr(ripple, capsys):
    quiet = bloch_stability(ripple, n_mu=8)
    shown = bloch_stability(ripple, n_mu=8, progress=True)
    assert "Bloch spectra" in capsys.readouterr().err
    assert shown.max_growth == quiet.max_growth


# ------------------------------------------------------------ misleading answers
def test_a_flat_guess_is_refused_and_a_fall_onto_the_flat_bed_is_no_ripple():
    with pytest.raises(ValueError, match="guess is the flat bed"):
        travelling_ripple(NO, 4.5, guess=(np.zeros(16), 0.0))
    # a guess of round-off size converges to c = 0, which solves the problem for every v
    tiny = np.zeros(16, complex)
    tiny[1] = 1e-14
    with pytest.raises(TravellingRippleError, match="converged to the flat bed"):
        travelling_ripple(NO, 4.5, n_modes=16, guess=(tiny, -1.0))
    # a real ripple as the guess still converges to it
    r = travelling_ripple(NO, 4.5, n_modes=16)
    again = travelling_ripple(NO, 4.5, n_modes=16, guess=r)
    assert again.status.success and again.a1 == pytest.approx(r.a1, rel=1e-10)


def test_a_huge_max_step_is_clipped_to_the_range():
    """max_step far beyond the range gives the same branch as the range's own largest step."""
    kw = {"n_modes": 12, "n_points": 4, "stability": False, "events": ()}
    huge = continue_branch(NO, max_step=1e9, **kw)
    assert huge.status.success, huge.message
    assert len(huge) == 4
    assert np.all(np.diff(huge.values) > 0)
    band = lin.unstable_bands(NO)[0]
    assert band.k_low < huge.values[0] and huge.values[-1] <= band.k_high


def test_check_law_takes_a_laws_name_with_J():
    by_name = check_law("no", J=4.7)
    by_instance = check_law(NO)
    assert by_name.passed and by_instance.passed
    assert by_name.symbol_error == by_instance.symbol_error
    assert by_name.sensitivity_error == by_instance.sensitivity_error


@pytest.mark.parametrize(
    ("function", "args", "kwargs", "error", "fragment"),
    [
        (lin.growth_rate, (NO, 4.5), {"ky": float("nan")}, ValueError, "ky must be finite"),
        (lin.growth_rate, (NO, 4.5), {"ky": float("inf")}, ValueError, "ky must be finite"),
        (lin.growth_rate, (NO, True), {}, TypeError, "k must be a real number or an array of them, got True"),
        (lin.growth_rate, (NO, 4.5), {"ky": False}, TypeError, "ky must be a real number"),
        (lin.growth_rate, (NO, np.array([True, False])), {}, TypeError, "k must be a real number"),
        (lin.growth_rate, (NO, 4.5 + 1j), {}, TypeError, "k must be a real number"),
        (lin.growth_rate, (NO, "4.5"), {}, TypeError, "k must be a real number"),
        (lin.growth_rate, (NO, 4.5), {"J": True}, TypeError, "J must be a real number"),
        (lin.frequency, (NO, True), {}, TypeError, "k must be a real number"),
        (lin.phase_velocity, (NO, [4.5, float("nan")]), {}, ValueError, "k must be finite and > 0"),
        (lin.group_velocity, (NO, False), {}, TypeError, "k must be a real number"),
        (lin.neutral_flux, ("no", True), {}, TypeError, "k must be a real number"),
        (lin.critical_point, ("no",), {"k_scan_max": True}, TypeError, "k_scan_max must be a real number"),
        (lin.unstable_bands, (NO,), {"k_max": True}, TypeError, "k_max must be a real number"),
        (lin.unstable_bands, (NO,), {"k_max": float("nan")}, ValueError, "k_max must be finite"),
        (lin.linear_stability, ("no",), {"J": float("nan")}, ValueError, "J must be finite"),
        (lin.fastest_mode, ("no",), {"J": True}, TypeError, "J must be a real number"),
    ],
)
def test_the_linear_theory_refuses_bools_and_nan(function, args, kwargs, error, fragment):
    with pytest.raises(error) as info:
        function(*args, **kwargs)
    assert fragment in str(info.value)


def test_growth_rate_of_real_ky_is_unchanged():
    both = lin.growth_rate(NO, [4.5, 4.6], ky=[0.0, 0.1])
    assert both[0] == lin.growth_rate(NO, 4.5)
    assert both[1] == lin.growth_rate(NO, 4.6, 0.1)


# ------------------------------------------------------------ long computations
def test_eckhaus_boundary_stops_at_max_time():
    start = time.perf_counter()
    edges = eckhaus_boundary(NO, max_time=1e-6)
    elapsed = time.perf_counter() - start
    assert edges.status == Outcome.TIME_LIMIT
    assert not edges.status.success
    assert np.isnan(edges.k_low) and np.isnan(edges.k_high)
    assert "max_time = 1e-06 s" in edges.message
    assert elapsed <= CASE_SECONDS  # one ripple solved, then the wall


def test_far_above_onset_travelling_finds_the_branchs_ripple():
    """At J = 30 (6.5 J_c) the ripple of k = 4 is the one the branch in J from onset reaches, found quickly."""
    model = st.get_model("no", 30.0)
    n_modes = 16
    start = time.perf_counter()
    direct = travelling_ripple(model, 4.0, n_modes=n_modes)
    assert time.perf_counter() - start <= 2.0  # a continuation in J (a short simulation took 5 s)
    assert "continued in J from the neutral curve" in direct.message
    branch = continue_branch(model, parameter="J", k=4.0, stop=30.0, n_modes=n_modes, stability=False, events=())
    assert branch.values[-1] == 30.0
    end = branch.ripples[-1]
    assert direct.status.success and end.a1 > 0.1  # far from the flat bed
    # both are Newton solutions of the same equations at the same modes, to residual 1e-12
    # (the Jacobian's conditioning at 16 modes is ~1e3): they agree far below 1e-8
    assert direct.a1 == pytest.approx(end.a1, rel=1e-8)
    assert direct.phase_velocity == pytest.approx(end.phase_velocity, rel=1e-8)
