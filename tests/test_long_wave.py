"""The exact long-wave (Eckhaus) coefficient against the Bloch spectrum at small mu and the band's edges."""

import numpy as np
import pytest

from saltation.models import get_model
from saltation.travelling import eckhaus_boundary, travelling_ripple
from saltation.travelling._bloch import BlochOperator
from saltation.travelling._long_wave import long_wave_growth

MODES = 16


@pytest.fixture(scope="module")
def no48():
    return get_model("no", 4.8)


@pytest.mark.parametrize("k", [4.30, 4.45])
def test_lambda2_is_the_limit_of_the_small_mu_growth(no48, k):
    ripple = travelling_ripple(no48, k, n_modes=MODES)
    lw = long_wave_growth(ripple, double=False)
    op = BlochOperator(ripple, MODES - 1)
    mu = np.array([1e-3, 1.5e-3, 2e-3, 3e-3])
    lam = op.spectrum(mu)
    # Re lambda(mu)/mu^2 = Re lambda2 + O(mu^2) (Re lambda is even in mu): fit the two terms per branch.
    design = np.stack([np.ones_like(mu), mu**2], axis=1)
    roundoff = 1e-14 * np.abs(op.matrices(mu[:1])).max() / mu.min() ** 2
    for nu, lam2 in zip(lw.nu, lw.lambda2, strict=True):
        near = lam[np.arange(mu.size), np.argmin(np.abs(lam - (mu * nu)[:, None]), axis=1)]
        assert np.allclose(near.imag / mu, nu.imag, rtol=1e-3)  # the branch is the one of this nu
        coef, *_ = np.linalg.lstsq(design, near.real / mu**2, rcond=None)
        residual = np.abs(design @ coef - near.real / mu**2).max()
        assert abs(coef[0] - lam2.real) <= 10 * (residual + roundoff) + lw.error


def test_lambda2_converges_on_doubling(no48):
    values = []
    for n in (MODES, 2 * MODES, 4 * MODES):
        lw = long_wave_growth(travelling_ripple(no48, 4.30, n_modes=n), double=n == MODES)
        values.append(lw.growth)
        if n == MODES:
            error = lw.error
    # spectral convergence: each doubling gains far more than a factor 2, so the first doubling's
    # change (the estimate) bounds the error up to the next, much smaller, one
    assert abs(values[1] - values[2]) < 0.1 * abs(values[0] - values[1])
    # (the estimate is one doubling's change computed in its own solve: good to about a percent, as printed)
    assert abs(values[0] - values[2]) <= 1.01 * error + abs(values[1] - values[2])
    assert error < 1e-3 * abs(values[0])


def test_lambda2_changes_sign_at_the_eckhaus_edges(no48):
    edges = eckhaus_boundary(no48, n_modes=MODES)
    assert edges.k_low_error <= 1e-6 and edges.k_high_error <= 1e-6
    for k_edge, err, outside in ((edges.k_low, edges.k_low_error, -1), (edges.k_high, edges.k_high_error, 1)):
        dk = 10 * err
        grow_out = long_wave_growth(travelling_ripple(no48, k_edge + outside * dk, n_modes=MODES))
        grow_in = long_wave_growth(travelling_ripple(no48, k_edge - outside * dk, n_modes=MODES))
        assert grow_out.growth > grow_out.error
        assert grow_in.growth < -grow_in.error
