"""Measurements of lattice beds and the run loop: exact answers on constructed beds."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

import saltation.lattice._run as run_module
from saltation._status import Outcome
from saltation.lattice import (
    LatticeParameters,
    crest_count,
    crest_orientation,
    crest_topology,
    dominant_wavelength,
    drift_shift,
    lattice_phase_velocity,
    rms_height,
    run_lattice,
    structure_factor,
)
from saltation.lattice._measure import coarsening_time


def _shifted(h: np.ndarray, s: float) -> np.ndarray:
    # The trigonometric interpolant of h moved by s cells downwind (+x).
    F = np.fft.rfft(h, axis=-1)
    k = 2 * np.pi * np.arange(F.shape[-1]) / h.shape[-1]
    return np.fft.irfft(F * np.exp(-1j * k * s), h.shape[-1], axis=-1)


def test_structure_factor_sums_to_the_variance(rng):
    for shape in [(128,), (127,), (16, 64)]:
        h = rng.standard_normal(shape)
        k, S = structure_factor(h)
        assert S.sum() == pytest.approx(np.var(h), rel=1e-12)
        assert k[1] == pytest.approx(2 * np.pi / shape[-1])


def test_wavelength_of_a_sinusoid():
    x = np.arange(480)
    lam, peak = dominant_wavelength(*structure_factor(np.cos(2 * np.pi * 20 * x / 480)))
    assert lam == pytest.approx(24.0, rel=1e-12) and peak == pytest.approx(24.0, rel=1e-12)
    assert math.isnan(dominant_wavelength(*structure_factor(np.zeros(16)))[0])


@pytest.mark.parametrize("s", [0.37, -1.8, 3.25])
def test_drift_shift_recovers_subcell_shifts_with_sign(s, rng):
    x = np.arange(256)
    h = np.cos(2 * np.pi * 16 * x / 256) + 0.3 * np.cos(2 * np.pi * 32 * x / 256 + 1.0)
    assert drift_shift(h, _shifted(h, s)) == pytest.approx(s, abs=1e-9)
    bed = np.cos(2 * np.pi * (8 * x[None, :] / 256 + 0.1 * rng.standard_normal((6, 1))))
    assert drift_shift(bed, _shifted(bed, s)) == pytest.approx(s, abs=1e-9)


def test_crests_and_orientation_of_straight_and_oblique_ripples():
    ny, nx = 64, 128
    y, x = np.mgrid[0:ny, 0:nx]
    straight = np.cos(2 * np.pi * 8 * x / nx)
    assert crest_count(straight[0], 16.0) == 8
    assert crest_count(straight, 16.0) == 8
    theta, order = crest_orientation(straight, 16.0)
    assert abs(theta) < 1e-12 and order == pytest.approx(1.0)
    topo = crest_topology(straight, 16.0)
    assert topo.y_junctions == 0 and topo.crest_ends == 0
    # Wave vector (8/nx, 2/ny) cycles: crests turned by atan2(2/64, 8/128) from transverse.
    oblique = np.cos(2 * np.pi * (8 * x / nx + 2 * y / ny))
    theta, order = crest_orientation(oblique, 16.0)
    assert theta == pytest.approx(math.atan2(2 / ny, 8 / nx), abs=1e-12)
    assert order == pytest.approx(1.0)
    assert crest_count(oblique, 16.0) == 2  # two crest lines wind around the torus


def test_topology_of_a_y_junction():
    # A thick "Y" of crest on a flat trough: one branch point and three crest ends.
    h = -np.ones((80, 80))
    for t in range(25):
        h[40 - 1 : 40 + 2, 15 + t] = 1.0  # stem along x
        h[40 - t - 1 : 40 - t + 2, 40 + t] = 1.0  # upper arm
        h[40 + t - 1 : 40 + t + 2, 40 + t] = 1.0  # lower arm
    topo = crest_topology(h, 4.0)
    assert (topo.y_junctions, topo.crest_ends, topo.defects) == (1, 3, 4)


def test_coarsening_time():
    t = np.arange(100.0)
    lam = np.where(t < 40, 10 + t / 4, 20.0)
    # Within 5 % of the final 20 from 10 + t/4 >= 19, i.e. t = 36 on.
    assert coarsening_time(t, lam) == (pytest.approx(36.0), True)
    t_c, stopped = coarsening_time(t, 10 + t)  # still growing at the end
    assert math.isnan(t_c) and not stopped


def test_drift_of_a_small_mode_is_the_exact_lattice_phase_velocity():
    p = LatticeParameters(L0=10.5, b=2.0, q=0.1, D=0.8)
    n, m = 120, 8
    k = 2 * np.pi * m / n
    bed = 1e-4 * np.cos(k * np.arange(n))
    r = run_lattice(bed=bed, L0=p.L0, b=p.b, q=p.q, D=p.D, steps=200, samples=10, drift_lag=5)
    v = float(lattice_phase_velocity(p, k))
    assert v < 0  # this mode drifts upwind
    np.testing.assert_allclose(r.drift_velocity[1:], v, rtol=1e-9)
    assert r.direction == "upwind"


def test_a_1d_run_forms_upwind_drifting_ripples_and_records_everything():
    r = run_lattice(1024, L0=10.5, b=2.0, q=0.1, D=0.8, steps=6000, seed=3)
    assert r.status == Outcome.RIPPLED
    d = r.to_dict()
    assert set(d) >= {"wavelength", "drift_velocity", "rms", "steps", "mass_drift", "direction"}
    assert d["direction"] == "upwind" and d["drift_velocity"] < 0
    assert 10 < d["wavelength"] < 25
    assert abs(d["mass_drift"]) < 1e-12
    assert r.times.size == r.rms.size == r.structure_factor.shape[0]
    ds = r.to_dataset()
    assert ds.attrs["Conventions"] == "CF-1.10" and ds.attrs["jump"] == "split"
    for name, var in {**ds.data_vars, **ds.coords}.items():
        assert "long_name" in var.attrs and "units" in var.attrs, name
    assert "positive" in ds.drift_velocity.attrs


def test_floor_rule_flattens_a_small_noise_bed():
    r = run_lattice(512, L0=10.5, b=2.0, q=0.1, D=0.8, jump="floor", steps=2000, seed=1, amplitude=0.02)
    assert r.status == Outcome.FLAT
    assert r.direction == "undetermined"
    assert "raise `amplitude`" in r.message


def test_a_2d_run_measures_orientation_and_defects():
    r = run_lattice((96, 64), L0=6.5, b=2.0, q=0.15, D=0.8, steps=1500, seed=2, samples=10)
    assert r.status == Outcome.RIPPLED
    assert r.final.shape == (64, 96)
    assert np.all(np.isfinite(r.orientation[1:])) and np.all(r.y_junctions[1:] >= 0)
    assert abs(r.orientation[-1]) < 0.3  # crests mostly across the wind [KBH Sec. III, 2D]
    ds = r.to_dataset()
    assert ds.h.dims == ("snapshot_time", "y", "x")
    assert {"orientation", "y_junctions", "crest_ends", "defects"} <= set(ds.data_vars)


def test_ctrl_c_keeps_the_samples(monkeypatch):
    calls = {"n": 0}
    real = run_module.bed_steps

    def interrupting(*args, **kwargs):
        calls["n"] += 1
        if calls["n"] > 8:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(run_module, "bed_steps", interrupting)
    r = run_lattice(256, L0=10.5, b=2.0, q=0.1, D=0.8, steps=5000, seed=1, samples=50)
    assert r.status == Outcome.INTERRUPTED
    assert 0 < r.steps < 5000 and r.times[-1] == r.steps
    assert r.snapshot_times[-1] == r.steps
    assert "interrupted" in r.message


def test_rms_and_input_checks(rng):
    assert rms_height(np.array([1.0, -1.0, 1.0, -1.0])) == 1.0
    with pytest.raises(ValueError, match="size"):
        run_lattice((3, 4, 5), L0=5, b=1, q=0.1, D=0.5, steps=10)
    with pytest.raises(ValueError, match="size or bed"):
        run_lattice(16, bed=np.zeros(16), L0=5, b=1, q=0.1, D=0.5, steps=10)
    with pytest.raises(ValueError, match="amplitude"):
        run_lattice(16, L0=5, b=1, q=0.1, D=0.5, steps=10, amplitude=0)


@given(s=st.integers(-300, 300).map(lambda i: i / 100), seed=st.integers(0, 10_000))
def test_drift_shift_of_any_band_limited_bed(s, seed):
    rng = np.random.default_rng(seed)
    F = np.zeros(65, dtype=complex)
    F[1:13] = rng.standard_normal(12) + 1j * rng.standard_normal(12)
    h = np.fft.irfft(F, 128)
    assert drift_shift(h, _shifted(h, s)) == pytest.approx(s, abs=1e-8)
