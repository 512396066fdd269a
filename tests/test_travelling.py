"""Newton solver for travelling ripples: residual, exact Jacobian, convergence, agreement with simulation."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from saltation import SaltationError
from saltation._ripple._comoving import _landing_pair_sums
from saltation._status import Outcome
from saltation.linear import critical_point
from saltation.models import get_model
from saltation.simulation import InitialBed, Resolution, SteadyStateCriterion, simulate
from saltation.travelling import (
    ComovingProblem,
    TravellingRipple,
    TravellingRippleError,
    travelling_ripple,
)

MODELS = ("no", "symmetric")
EPS = float(np.finfo(float).eps)


def _random_state(rng, n_modes, amplitude):
    c = np.zeros(n_modes, complex)
    decay = amplitude * 0.3 ** np.arange(n_modes - 1)
    c[1:] = decay * (rng.standard_normal(n_modes - 1) + 1j * rng.standard_normal(n_modes - 1))
    c[0] = 0.01
    return c


@pytest.mark.parametrize("name", MODELS)
def test_residual_is_model_rhs_in_comoving_frame(name, rng):
    model = get_model(name, 4.8)
    problem = ComovingProblem(model, 4.5, 24)
    c = _random_state(rng, 24, 0.015)
    v = -1.3
    expected = model.rhs(c, problem.length, problem.n_quad) + 1j * v * problem.kappa * c
    got = problem.residual(problem.state(c), v, model.J)
    assert np.max(np.abs(got - expected)) < 1e-13 * max(1.0, np.max(np.abs(expected)))
    # ... and its own min landing slope is the model's.
    assert problem.state(c).min_landing_slope == pytest.approx(
        model.min_landing_slope(c, problem.length, problem.n_quad), abs=1e-12
    )


@pytest.mark.parametrize("name", MODELS)
def test_exact_jacobian_matches_central_differences(name, rng):
    model = get_model(name, 4.8)
    problem = ComovingProblem(model, 4.5, 12)
    c = _random_state(rng, 12, 0.015)
    v, J = -1.3, model.J
    d_c, d_v, d_J = problem.jacobian(problem.state(c), v, J)
    m, h = problem.M, 1e-6

    def res(cc, vv=v, JJ=J):
        return problem.residual(problem.state(cc), vv, JJ)

    fd = np.empty_like(d_c)
    for j in range(2 * m):
        e = np.zeros(12, complex)
        e[j % m + 1] = 1.0 if j < m else 1j
        fd[:, j] = (res(c + h * e) - res(c - h * e)) / (2 * h)
    scale = np.max(np.abs(d_c))
    assert np.max(np.abs(fd - d_c)) < 1e-8 * scale
    assert np.max(np.abs((res(c, v + h) - res(c, v - h)) / (2 * h) - d_v)) < 1e-8
    assert np.max(np.abs((res(c, v, J + h) - res(c, v, J - h)) / (2 * h) - d_J)) < 1e-8


@pytest.mark.parametrize("name", MODELS)
def test_fast_jacobian_sums_equal_the_dense_products(name, rng):
    # The Jacobian's grid part is an FFT and the symmetric relation's landing part sums of
    # pairs of powers; both equal the dense products they replace, to round-off of their size.
    model = get_model(name, 4.8)
    problem = ComovingProblem(model, 4.5, 40)
    state = problem.state(_random_state(rng, 40, 0.015))
    a, b = problem.sensitivity(state)
    p = state.powers
    grid = problem.xi_directions
    dense = p.real @ (a[:, None] * grid), p.imag @ (a[:, None] * grid)
    fast = problem._grid_product(p.real * a), problem._grid_product(p.imag * a)
    landing = np.concatenate([2.0 * p[1:].real, -2.0 * p[1:].imag], axis=0).T
    b = b if np.any(b) else rng.uniform(-0.5, 0.5, b.size)  # NO has b = 0: the sums on made-up weights
    dense_b = p.real @ (b[:, None] * landing), p.imag @ (b[:, None] * landing)
    for got, want, w in ((fast, dense, a), (_landing_pair_sums(p, b), dense_b, b)):
        bound = 1e-13 * problem.n_quad * np.max(np.abs(w))  # sums of n_quad terms of size |w|
        assert np.max(np.abs(got[0] - want[0])) < bound and np.max(np.abs(got[1] - want[1])) < bound


@pytest.mark.parametrize("name", MODELS)
def test_exact_k_derivative_matches_central_differences(name, rng):
    # The continuation in k uses k_derivative as its parameter column: check it
    # against central differences, whose error falls as h^2 towards it.
    model = get_model(name, 4.8)
    c = _random_state(rng, 12, 0.015)
    k, v, J = 4.5, -1.3, model.J
    problem = ComovingProblem(model, k, 12)
    exact = problem.k_derivative(problem.state(c), v, J)

    def fd(h):
        up, down = ComovingProblem(model, k + h, 12), ComovingProblem(model, k - h, 12)
        return (up.residual(up.state(c), v, J) - down.residual(down.state(c), v, J)) / (2 * h)

    errors = [np.max(np.abs(fd(h) - exact)[1:]) for h in (1e-3, 5e-4)]
    assert errors[1] < 1e-6 * np.max(np.abs(exact))
    assert errors[0] / errors[1] == pytest.approx(4.0, rel=0.05)


def _landing_bound(model, landing) -> float:
    """How far two landing solves of the same points may end apart: the symmetric relation's Newton stops
    at an update (or its quadratic bound) below ``landing_tol (1 + max|x|)``, each solve within that of the
    root; 100 ulp of the points besides."""
    tol = getattr(model, "landing_tol", 0.0) * (1.0 + float(np.max(np.abs(landing))))
    return 2.0 * tol + 100 * EPS * float(np.max(np.abs(landing)))


@pytest.mark.parametrize("name", MODELS)
def test_warm_started_state_equals_cold(name, rng):
    # A state warm-started from a nearby one (same k: reused phases; other k:
    # first-order prediction) has the same landing points and residual as a cold one.
    model = get_model(name, 4.8)
    c = _random_state(rng, 16, 0.03)
    near = c * (1 + 1e-3)
    base = ComovingProblem(model, 4.5, 16).state(c)
    for k in (4.5, 4.5 + 1e-3):
        problem = ComovingProblem(model, k, 16)
        warm, cold = problem.state(near, base), problem.state(near)
        # both solves stop within the landing solver's tolerance (explicit NO landings: exact)
        bound = _landing_bound(model, cold.landing)
        assert np.max(np.abs(warm.landing - cold.landing)) <= bound
        # which moves each gain coefficient by at most J kappa_m times it, plus 100 ulp of the residual's terms
        got, ref = problem.residual(warm, -1.3, 4.8), problem.residual(cold, -1.3, 4.8)
        terms = np.abs(model.rhs(near, problem.length, problem.n_quad)) + 1.3 * problem.kappa * np.abs(near)
        assert np.all(np.abs(got - ref) <= model.J * problem.kappa * bound + 100 * EPS * terms.max())


def test_symmetric_landing_guess():
    model = get_model("symmetric", 4.8)
    c = np.array([0.0, 0.05, 0.01 - 0.004j, 0.002j])
    xi, cold, profile = model.landing_map(c, 1.4, 32)
    h_xi = profile(xi)
    warm = model.landing_points(xi, h_xi, profile, guess=cold + 1e-4 * np.sin(xi))
    assert np.max(np.abs(warm - cold)) <= _landing_bound(model, cold)  # measured 6e-15, bound 7e-14
    with pytest.raises(ValueError, match="guess"):
        model.landing_points(xi, h_xi, profile, guess=cold[:-1])


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("dk", [-0.15, 0.0, 0.15])
def test_newton_converges_quadratically_from_onset_guess(name, dk):
    k = critical_point(name).k_c + dk
    r = travelling_ripple(name, k, J=4.8, n_modes=32)
    assert r.converged and r.status == Outcome.CONVERGED
    assert r.residual <= 1e-12
    assert r.iterations <= 5
    hist = np.array(r.residual_history)
    # Quadratic: each residual at most ~ C * previous^2 until round-off.
    for a, b in itertools.pairwise(hist):
        if a < 1e-3 and b > 1e-12:
            assert b < 1e3 * a**2
    # The phase condition and the fixed mean.
    assert r.coefficients[1].imag == 0.0 and r.coefficients[0] == 0.0  # fixed by construction: phase and mean
    d = r.diagnostics
    for key in ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "residual", "iterations"):
        assert key in d


@pytest.mark.parametrize("name", MODELS)
def test_spectral_convergence_in_modes(name):
    model = get_model(name, 4.7)
    k = 4.55
    ref = travelling_ripple(model, k, n_modes=40)
    errs = []
    for n in (6, 10, 16):
        r = travelling_ripple(model, k, n_modes=n, guess=ref)
        errs.append(abs(r.a1 - ref.a1) + abs(r.phase_velocity - ref.phase_velocity))
    # Errors fall geometrically with the number of modes.
    assert errs[0] > 30 * errs[1] > 0 and errs[1] > 10 * errs[2]
    assert errs[2] < 1e-8


def test_guess_reuse_and_resizing():
    model = get_model("symmetric", 4.8)
    coarse = travelling_ripple(model, 4.5, n_modes=8)
    fine = travelling_ripple(model, 4.5, n_modes=24, guess=coarse)
    assert fine.iterations <= 4
    # A shifted guess (phase not normalised) converges to the same ripple.
    shift = np.exp(-1j * 0.7 * np.arange(24))
    again = travelling_ripple(model, 4.5, n_modes=24, guess=(fine.coefficients * shift, fine.phase_velocity))
    assert np.max(np.abs(again.coefficients - fine.coefficients)) < 1e-12


def test_no_mean_height_matters_symmetric_does_not():
    no = get_model("no", 4.8)
    assert travelling_ripple(no, 4.5, n_modes=16, mean_height=0.05).a1 != pytest.approx(
        travelling_ripple(no, 4.5, n_modes=16).a1, rel=1e-3
    )
    sym = get_model("symmetric", 4.8)
    a = travelling_ripple(sym, 4.5, n_modes=16, mean_height=0.3)
    b = travelling_ripple(sym, 4.5, n_modes=16)
    assert a.a1 == pytest.approx(b.a1, rel=1e-12) and a.phase_velocity == pytest.approx(b.phase_velocity, rel=1e-12)


def test_outside_band_raises_with_advice():
    with pytest.raises(TravellingRippleError, match="existence band") as err:
        travelling_ripple("no", 4.2, J=4.8)
    assert isinstance(err.value, SaltationError)


def test_newton_failure_reports_history():
    with pytest.raises(TravellingRippleError, match=r"residual history .*closer to onset"):
        travelling_ripple("no", 4.5, J=4.8, n_modes=16, max_iterations=1, guess=(np.array([0, 0.05, 0.01]), -1.0))


@given(k=st.one_of(st.floats(max_value=0.0), st.just(float("nan")), st.just(float("inf"))))
def test_bad_k_rejected(k):
    with pytest.raises(ValueError, match="k"):
        travelling_ripple("no", k, J=4.8)


@given(n=st.integers(max_value=2))
def test_bad_n_modes_rejected(n):
    with pytest.raises(ValueError, match="n_modes"):
        travelling_ripple("no", 4.5, J=4.8, n_modes=n)


def test_bad_guess_type_rejected():
    with pytest.raises(TypeError, match="guess"):
        travelling_ripple("no", 4.5, J=4.8, guess=[1, 2, 3])  # type: ignore[arg-type]


def _steady_state_of_simulation(model, k, n_modes):
    """Long-time simulation from the paper's sinusoid; returns a1 and v."""
    res = simulate(
        model,
        k,
        init=InitialBed("sine", amplitude=0.05),
        resolution=Resolution(n_modes=n_modes),
        steady=SteadyStateCriterion(steady_tol=1e-11),
    )
    assert res.converged, res.message
    return res.diagnostics["a1"], res.diagnostics["phase_velocity"]


@pytest.mark.parametrize(
    ("name", "J", "k"), [("no", 4.7, 4.45), ("no", 4.8, 4.6), ("symmetric", 4.7, 4.5), ("symmetric", 5.0, 4.4)]
)
def test_newton_equals_long_time_simulation(name, J, k):
    model = get_model(name, J)
    n_modes = 16
    r = travelling_ripple(model, k, n_modes=n_modes)
    a1, v = _steady_state_of_simulation(model, k, n_modes)
    assert a1 == pytest.approx(r.a1, rel=1e-6)
    assert v == pytest.approx(r.phase_velocity, rel=1e-6)


def test_ripple_result_accessors():
    r = travelling_ripple("no", 4.5, J=4.8, n_modes=12)
    assert isinstance(r, TravellingRipple)
    assert r.length == pytest.approx(2 * np.pi / 4.5)
    x = np.linspace(0, r.length, 7)
    h = r.profile(x)
    assert h[0] == pytest.approx(h[-1], abs=1e-12)
    assert r.min_landing_slope > 0
