"""The lattice model's stepping function: against a per-site reference, mass, validation."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from saltation.lattice import JUMPS, UPDATES, advance, reference_advance
from saltation.lattice._kernels import parallel_steps, set_threads

PARAMS = {"L0": 4.3, "b": 2.0, "q": 0.1, "D": 0.8}
EPS = float(np.finfo(float).eps)


@pytest.mark.parametrize("shape", [(41,), (3, 11), (4, 13), (7, 23)])
@pytest.mark.parametrize("jump", list(JUMPS))
@pytest.mark.parametrize("update", UPDATES)
def test_one_step_equals_per_site_reference(shape, jump, update, rng):
    # Random beds with heights of order 1: flight lengths span many cells and cross the
    # clip at L = 0 (b h < -L0 somewhere), so every branch of every rule is exercised.
    h = 1.5 * rng.standard_normal(shape)
    for steps in (1, 3):
        fast = advance(h, steps, **PARAMS, jump=jump, update=update, seed=11)
        ref = reference_advance(h, steps, **PARAMS, jump=jump, update=update, seed=11)
        # a few roundings of |h| per site and step (measured 1 ulp): 100 ulp of max|h| per step
        np.testing.assert_allclose(fast, ref, rtol=0, atol=100 * steps * EPS * np.abs(h).max())
    assert np.any(PARAMS["L0"] + PARAMS["b"] * h < 0), "the test bed should reach the L >= 0 clip"


def test_advance_is_pure_and_keeps_shape(rng):
    h = rng.standard_normal((5, 9))
    before = h.copy()
    out = advance(h, 2, **PARAMS)
    assert out.shape == h.shape and out.dtype == np.float64
    np.testing.assert_array_equal(h, before)
    np.testing.assert_array_equal(advance(h, 0, **PARAMS), h)


def test_threaded_kernel_equals_serial(rng):
    # The threaded kernel advances blocks of rows with halos; it must give the serial result.
    h = 0.5 * rng.standard_normal((160, 128))
    serial = parallel_steps(h, 37, 10.5, 2.0, 0.1, 0.8, JUMPS["split"])
    try:
        set_threads(2)
        threaded = parallel_steps(h, 37, 10.5, 2.0, 0.1, 0.8, JUMPS["split"])
    finally:
        set_threads(1)
    # the same arithmetic per site (0.0 measured); 100 ulp of the bed allows another vectorisation
    np.testing.assert_allclose(threaded, serial, rtol=0, atol=100 * EPS * np.abs(serial).max())


def test_sequential_is_seeded(rng):
    h = rng.standard_normal(50)
    a = advance(h, 5, **PARAMS, update="sequential", seed=3)
    b = advance(h, 5, **PARAMS, update="sequential", seed=3)
    c = advance(h, 5, **PARAMS, update="sequential", seed=4)
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, c)


@pytest.mark.parametrize("jump", list(JUMPS))
@pytest.mark.parametrize("update", UPDATES)
def test_mass_conserved_over_long_runs(jump, update, rng):
    h = 0.3 * rng.standard_normal((24, 32))
    out = advance(h, 3000, L0=6.5, b=2.0, q=0.1, D=0.8, jump=jump, update=update, seed=1)
    # Round-off only: each step adds O(eps |h|) per site, with random signs.
    assert abs(out.sum() - h.sum()) < 1e-9
    assert np.std(out) > 0


@pytest.mark.parametrize("jump", ["floor", "round"])
def test_integer_rules_conserve_mass_exactly_on_a_dyadic_bed(jump, rng):
    # Saltation alone (D = 0) with q = 1/8 on heights that are multiples of 1/8: every move is
    # exact in binary floating point, so the total is conserved bit for bit.
    h = rng.integers(-16, 16, size=(9, 40)) / 8.0
    out = advance(h, 500, L0=5.0, b=1.0, q=0.125, D=0.0, jump=jump)
    assert out.sum() == h.sum()  # exact by construction (dyadic moves), not a tolerance
    assert not np.array_equal(out, h)


@given(
    L0=st.floats(0.1, 30.0),
    b=st.floats(0.0, 5.0),
    q=st.floats(1e-3, 1.0),
    D=st.floats(0.0, 1.0),
    jump=st.sampled_from(list(JUMPS)),
    n=st.integers(3, 40),
)
def test_any_parameters_conserve_mass_and_stay_finite(L0, b, q, D, jump, n):
    h = np.sin(np.arange(n) * 0.7) * 0.5
    out = advance(h, 20, L0=L0, b=b, q=q, D=D, jump=jump)
    assert np.all(np.isfinite(out))
    assert abs(out.sum() - h.sum()) < 1e-10 * (1 + n * q * 20)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"L0": 0.0}, "L0"),
        ({"b": -1.0}, "b"),
        ({"q": 0.0}, "q"),
        ({"D": 1.5}, "D"),
        ({"jump": "nearest"}, "jump"),
        ({"update": "async"}, "update"),
    ],
)
def test_bad_parameters_name_the_argument(kwargs, match):
    with pytest.raises(ValueError, match=match):
        advance(np.zeros(8), 1, **{**PARAMS, **kwargs})


def test_bad_beds_and_steps():
    with pytest.raises(ValueError, match="h must be 1-D or 2-D"):
        advance(np.zeros((3, 3, 3)), 1, **PARAMS)
    with pytest.raises(ValueError, match=">= 3 cells"):
        advance(np.zeros(2), 1, **PARAMS)
    with pytest.raises(ValueError, match="finite"):
        advance(np.array([0.0, np.nan, 0.0]), 1, **PARAMS)
    with pytest.raises(ValueError, match="steps"):
        advance(np.zeros(8), -1, **PARAMS)
    with pytest.raises(TypeError, match="steps"):
        advance(np.zeros(8), 1.5, **PARAMS)
    with pytest.raises(ValueError, match="seed"):
        advance(np.zeros(8), 1, **PARAMS, update="sequential", seed=-3)
