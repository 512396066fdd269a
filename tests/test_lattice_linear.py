"""Exact lattice dispersion relation, its convergence to KBH's sigma, omega, and the continuum map."""

from __future__ import annotations

import numpy as np
import pytest

import saltation as st
from saltation._status import Outcome
from saltation.lattice import (
    LatticeParameters,
    advance,
    continuum_map,
    lattice_critical_point,
    lattice_growth_rate,
    lattice_symbol,
)
from saltation.lattice._linear import lattice_dispersion_continuum_units, lattice_neutral_q

EPS = float(np.finfo(float).eps)


def _mode_ratio(h0: np.ndarray, h1: np.ndarray, index: tuple[int, ...]) -> complex:
    F0, F1 = np.fft.fftn(h0), np.fft.fftn(h1)
    return complex(F1[index] / F0[index])


@pytest.mark.parametrize("L0", [10.5, 7.3])
def test_small_sinusoid_grows_by_the_exact_1d_multiplier(L0):
    p = LatticeParameters(L0=L0, b=2.0, q=0.1, D=0.8)
    n, m, steps = 96, 7, 60
    x = np.arange(n)
    k = 2 * np.pi * m / n
    h0 = 1e-4 * np.cos(k * x + 0.3)
    h1 = advance(h0, steps, **{f: getattr(p, f) for f in ("L0", "b", "q", "D")})
    G = complex(lattice_symbol(p, k))
    ratio = _mode_ratio(h0, h1, (m,))
    assert abs(ratio / G**steps - 1) < 1e-10
    # No other mode is excited: the rule is exactly linear while no flight crosses a cell.
    # (mode 0 holds the round-off of the total, checked by the mass tests).
    F = np.fft.fft(h1)
    F[[0, m, n - m]] = 0
    assert np.max(np.abs(F)) < 1e-10 * np.abs(np.fft.fft(h1)[m])


def test_small_2d_mode_grows_by_the_exact_2d_multiplier():
    p = LatticeParameters(L0=6.5, b=2.0, q=0.12, D=0.6)
    ny, nx, my, mx, steps = 24, 40, 3, 5, 40
    y, x = np.mgrid[0:ny, 0:nx]
    kx, ky = 2 * np.pi * mx / nx, 2 * np.pi * my / ny
    h0 = 1e-4 * np.cos(kx * x + ky * y)
    h1 = advance(h0, steps, L0=p.L0, b=p.b, q=p.q, D=p.D)
    G = complex(lattice_symbol(p, kx, ky, ndim=2))
    assert abs(_mode_ratio(h0, h1, (my, mx)) / G**steps - 1) < 1e-10


@pytest.mark.parametrize("jump", ["floor", "round"])
def test_integer_rules_do_not_feel_small_perturbations(jump):
    # Only creep acts: G = C exactly, so the flat bed is linearly stable for any J.
    p = LatticeParameters(L0=10.25, b=2.0, q=0.3, D=0.8, jump=jump)
    n, m, steps = 64, 5, 50
    k = 2 * np.pi * m / n
    h0 = 1e-4 * np.cos(k * np.arange(n))
    h1 = advance(h0, steps, L0=p.L0, b=p.b, q=p.q, D=p.D, jump=jump)
    G = complex(lattice_symbol(p, k))
    # imag is 0 by construction (C + 0j); the real part is C computed otherwise: 100 ulp of O(1) terms
    assert G.imag == 0 and G.real == pytest.approx(1 + p.D * (np.cos(k) - 1), rel=0, abs=100 * EPS)
    assert abs(_mode_ratio(h0, h1, (m,)) / G**steps - 1) < 1e-10
    with pytest.raises(ValueError, match="sits on a jump"):
        lattice_symbol(LatticeParameters(L0=10.0 if jump == "floor" else 10.5, b=2, q=0.1, D=0.8, jump=jump), k)


def _errors(J, K, L0s, effective=False, D=0.8, b=2.0, Ky=0.0, ndim=1):
    model = st.NishimoriOuchi(J)
    sigma = st.growth_rate(model, K, Ky)
    omega = st.frequency(model, K)
    out = []
    for L0 in L0s:
        Dc = D / 2 if ndim == 1 else D / 3
        L = np.floor(L0) + 0.5 if effective else L0
        q = J * Dc / (b * L)
        p = LatticeParameters(L0=L0, b=b, q=q, D=D)
        s, w = lattice_dispersion_continuum_units(p, K, Ky, ndim=ndim, effective=effective)
        out.append((abs(s - sigma), abs(w - omega)))
    return np.array(out)


def _orders(err):
    return np.log2(err[:-1] / err[1:])


@pytest.mark.parametrize("ndim", [1, 2])
def test_dispersion_converges_to_kbh_at_second_order_for_half_integer_L0(ndim):
    # sigma = -K^2 - J K sin K and omega = J K cos K [KBH eqs. 13-14]; L0 = n + 1/2 doubles n each time.
    L0s = [16.5, 32.5, 64.5, 128.5, 256.5]
    err = _errors(5.25, 4.2, L0s, ndim=ndim, Ky=0.8 if ndim == 2 else 0.0)
    for column in err.T:
        orders = _orders(column)
        assert np.all(np.abs(orders[-2:] - 2.0) < 0.1), orders
    assert err[-1].max() < 2e-3


def test_dispersion_converges_at_first_order_for_other_offsets_and_second_in_the_effective_length():
    L0s = [128.25, 256.25, 512.25, 1024.25]
    err = _errors(5.25, 4.2, L0s)
    for column in err.T:
        assert np.all(np.abs(_orders(column)[-2:] - 1.0) < 0.15), _orders(column)
    eff = _errors(5.25, 4.2, L0s, effective=True)
    for column in eff.T:
        assert np.all(np.abs(_orders(column)[-2:] - 2.0) < 0.1), _orders(column)


def test_neutral_q_makes_the_mode_neutral():
    k = np.linspace(0.05, 3.0, 50)
    for ndim in (1, 2):
        qn = lattice_neutral_q(k, L0=9.5, b=1.5, D=0.7, ndim=ndim)
        for kk, qq in zip(k, qn, strict=True):
            p = LatticeParameters(L0=9.5, b=1.5, q=float(qq), D=0.7)
            assert abs(float(lattice_growth_rate(p, kk, ndim=ndim))) < 1e-13


def test_lattice_onset_tends_to_kbh_onset():
    crit = st.critical_point("no")
    diffs = []
    for L0 in (20.5, 40.5, 80.5):
        c = lattice_critical_point(L0=L0, b=2.0, D=0.8)
        diffs.append(abs(c.J_c - crit.J_c))
        p = LatticeParameters(L0=L0, b=2.0, q=c.q_c, D=0.8)
        assert abs(float(lattice_growth_rate(p, c.k_c))) < 1e-12
        assert float(lattice_growth_rate(p, c.k_c * 1.05)) < 0 and float(lattice_growth_rate(p, c.k_c / 1.05)) < 0
    assert np.all(np.abs(_orders(np.array(diffs)) - 2.0) < 0.15)
    c = lattice_critical_point(L0=160.5, b=2.0, D=0.8)
    assert c.K_c == pytest.approx(crit.k_c, rel=1e-3)
    assert c.phase_velocity_c_continuum == pytest.approx(crit.phase_velocity_c, rel=1e-2)


def test_continuum_map_units():
    p = LatticeParameters(L0=10.5, b=2.0, q=0.1, D=0.8)
    m = continuum_map(p)
    assert m.J == pytest.approx(0.1 * 2.0 * 10.5 / 0.4)
    assert m.time_unit == pytest.approx(10.5**2 / 0.4)
    assert m.velocity_unit * m.time_unit == pytest.approx(m.length_unit)
    assert continuum_map(p, ndim=2).J == pytest.approx(0.1 * 2.0 * 10.5 * 3 / 0.8)
    # A flat bed at h0 flies L0 + b h0 [KBH Sec. III, rescaling of the flat bed].
    assert continuum_map(p, h0=0.25).length_unit == pytest.approx(11.0)
    assert isinstance(m.model(), st.NishimoriOuchi)
    with pytest.raises(ValueError, match="h0"):
        continuum_map(p, h0=-6.0)
    with pytest.raises(ValueError, match="parallel"):
        lattice_symbol(LatticeParameters(L0=5, b=1, q=0.1, D=0.5, update="sequential"), 0.3)


def test_exact_onset_separates_flat_from_rippled_runs():
    from saltation.lattice import run_lattice

    c = lattice_critical_point(L0=10.5, b=2.0, D=0.8)
    below = run_lattice(1024, L0=10.5, b=2.0, q=0.9 * c.q_c, D=0.8, steps=6000, seed=2, amplitude=0.01)
    above = run_lattice(1024, L0=10.5, b=2.0, q=1.15 * c.q_c, D=0.8, steps=6000, seed=2, amplitude=0.01)
    assert below.status == Outcome.FLAT and above.status == Outcome.RIPPLED
    # Just above onset the pattern has the critical wavelength and drifts upwind [KBH Sec. III].
    assert above.wavelength[-1] == pytest.approx(c.wavelength_c, rel=0.08)
    assert above.direction == "upwind"
