"""The comoving problem's public face and the one periodic-profile evaluator."""

from __future__ import annotations

import numpy as np
import pytest

from saltation import PeriodicProfile
from saltation._fourier import PROFILE_NUFFT_MIN_MODES, mode_powers
from saltation.models import get_model
from saltation.models._base import min_landing_slope
from saltation.travelling import ComovingProblem, bloch_stability, travelling_ripple
from saltation.travelling._fixed_point import pack_unknowns, unpack_unknowns


@pytest.mark.parametrize("n_modes", [5, 32, PROFILE_NUFFT_MIN_MODES + 8])
@pytest.mark.parametrize("derivative", [0, 1, 2])
def test_profile_equals_direct_sum_cached_seeded_or_nufft(rng, n_modes, derivative):
    length = 1.7
    c = (rng.standard_normal(n_modes) + 1j * rng.standard_normal(n_modes)) / (1.0 + np.arange(n_modes)) ** 3
    c[0] = c[0].real
    x = rng.uniform(-length, 2 * length, 4 * n_modes)
    profile = PeriodicProfile(c, length)
    ref = profile.direct(x, derivative)
    scale = np.abs(ref).max()
    assert np.abs(profile(x, derivative) - ref).max() <= 1e-12 * scale
    # at the points whose phases the profile holds (powers, or seeded by a solver)
    profile.powers(x)
    assert np.abs(profile(x, derivative) - ref).max() <= 1e-12 * scale
    seeded = PeriodicProfile(c, length)
    seeded.seed(x, mode_powers(x, n_modes, length))
    assert np.abs(seeded(x, derivative) - ref).max() <= 1e-12 * scale


def test_unknowns_round_trip(rng):
    c = rng.standard_normal(9) + 1j * rng.standard_normal(9)
    z = pack_unknowns(c, 0.3, 4.1)
    back, v, J = unpack_unknowns(z, float(c[0].real))
    # exact by construction: packing copies the numbers
    assert (v, J) == (0.3, 4.1)
    np.testing.assert_array_equal(back[1:], c[1:])


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_bloch_with_the_callers_state_equals_without(name):
    ripple = travelling_ripple(get_model(name, 4.8), 4.5, n_modes=16)
    problem = ComovingProblem(ripple.model, ripple.k, ripple.n_modes)
    state = problem.state(ripple.coefficients)
    assert state.min_landing_slope == pytest.approx(ripple.min_landing_slope, abs=1e-12)
    assert state.min_landing_slope == min_landing_slope(state.xi, state.landing, problem.length)  # same function
    a = bloch_stability(ripple, n_mu=6, refine=False)
    b = bloch_stability(ripple, n_mu=6, refine=False, state=state)
    np.testing.assert_allclose(b.growth, a.growth, rtol=0, atol=1e-12)
