"""2D continuum simulation: 1D reduction, oblique linear growth, mass, failures, measurements."""

from __future__ import annotations

import math

import numpy as np
import pytest

import saltation as st
from saltation._status import Outcome
from saltation.models import MODELS, LandingPointError
from saltation.planform import (
    PlanformGain,
    count_defects,
    simulate_planform,
    straightness,
    structure_peak,
)
from saltation.planform._layout import (
    coefficients_from_grid,
    coefficients_from_rows,
    grid_from_coefficients,
    mean_square,
    rows_from_coefficients,
    x_wavenumbers,
    y_wavenumbers,
)
from saltation.simulation import InitialBed, Resolution, SpectralOptions, simulate

K_C = 4.4934
EPS = float(np.finfo(float).eps)


@pytest.mark.parametrize("name", sorted(MODELS))  # every registered law
def test_y_independent_bed_reproduces_1d_run(name):
    model = st.get_model(name, 4.7)
    r1 = simulate(model, K_C, t_end=4.0, init=InitialBed("sine", amplitude=0.1), resolution=Resolution(n_modes=32))
    r2 = simulate_planform(
        model,
        (2 * np.pi / K_C, 3.0),
        (32, 8),
        init=r1.snapshots[0],
        t_end=r1.t_end,
        snapshot_times=(),
        fundamental=(0, 1),
        measure_defects=False,
    )
    assert r2.steps == r1.steps
    c2 = r2.final_coefficients
    scale = np.abs(r1.final_coefficients).max()
    # Same integrator, same controller, the model's own row remainders: identical (0.0 measured)
    # up to round-off.
    assert np.abs(c2[0] - r1.final_coefficients).max() <= 1e-13 * scale
    assert np.abs(c2[1:]).max() <= 100 * EPS * scale  # identical rows: y-modes vanish to round-off


@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("co_moving", [False, True])
def test_small_oblique_modes_grow_at_the_2d_linear_rate(name, co_moving):
    model = st.get_model(name, 4.7)
    Lx, Ly = 4 * 2 * np.pi / K_C, 3 * 2 * np.pi / K_C
    shape = (12, 32)
    c0 = np.zeros(shape, dtype=complex)
    # Oblique modes near the band; no mode is the sum or difference of two others,
    # so quadratic interactions cannot feed them (cubic ones are ~1e-10 relative); the
    # amplitude stays well above the absolute round-off (~1e-16) of the landing-density sums.
    modes = [(1, 4), (-1, 4), (2, 4), (1, 3)]
    for q, m in modes:
        c0[q, m] = 1e-5 * (1 + 0.5j)
    t = 1.0
    r = simulate_planform(
        model,
        (Lx, Ly),
        (shape[1], shape[0]),
        init=c0,
        t_end=t,
        snapshot_times=(),
        measure_defects=False,
        options=SpectralOptions(co_moving=co_moving),
    )
    kx, ky = x_wavenumbers(shape[1], Lx), y_wavenumbers(shape[0], Ly)
    for q, m in modes:
        expected = c0[q, m] * np.exp(model.linear_symbol(kx[m], ky[q]) * t)
        assert abs(r.final_coefficients[q, m] / expected - 1) < 1e-6


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_mass_is_conserved_to_round_off(name, rng):
    model = st.get_model(name, 4.9)
    shape = (16, 32)
    h0 = 0.3 + 0.05 * rng.standard_normal((shape[0], 2 * shape[1]))
    r = simulate_planform(
        model,
        (12.0, 10.0),
        (shape[1], shape[0]),
        init=h0,
        t_end=10.0,
        snapshot_times=(0.0, 5.0, 10.0),
        measure_defects=False,
    )
    assert r.status is Outcome.T_END
    means = [grid_from_coefficients(s).mean() for s in r.snapshots]
    assert abs(means[0] - h0.mean()) < 1e-14
    assert max(abs(m - means[0]) for m in means) < 1e-12
    assert np.ptp(r.series["mean_height"]) < 1e-12
    # ... while the bed itself changed
    assert np.abs(r.snapshots[-1] - r.snapshots[0])[1:].max() > 1e-3


def test_layout_round_trips(rng):
    h = rng.standard_normal((10, 40))
    c = coefficients_from_grid(h, 16)
    assert np.allclose(coefficients_from_rows(rows_from_coefficients(c)), c, atol=1e-15)
    c2 = coefficients_from_grid(grid_from_coefficients(c, 40), 16)
    assert np.abs(c2 - c).max() < 1e-14
    # Parseval
    assert math.isclose(mean_square(c), float(np.var(grid_from_coefficients(c, 64))), rel_tol=1e-12)


@pytest.mark.parametrize("name", ["no", "symmetric"])
def test_gain_methods_agree(name, rng):
    model = st.get_model(name, 4.7)
    c = 0.02 * coefficients_from_grid(rng.standard_normal((16, 64)), 32)
    c[0, 0] = 0
    a = PlanformGain(model, 9.0, 7.0, 32, 16, 128, "rows").gain(c)
    b = PlanformGain(model, 9.0, 7.0, 32, 16, 128, "nufft2d").gain(c)
    assert np.abs(a - b).max() < 1e-12
    assert a[0, 0] == model.J


def test_failing_landing_point_rejects_and_shrinks(monkeypatch):
    model = st.get_model("no", 4.7)
    calls = {"n": 0}
    original = type(model).landing_points

    def flaky(self, xi, h_xi, profile, guess=None):
        calls["n"] += 1
        # one row (8 rows per evaluation) inside the stages of the first trial step
        if calls["n"] == 8 + 3:
            raise LandingPointError("synthetic failure")
        return original(self, xi, h_xi, profile, guess)

    monkeypatch.setattr(type(model), "landing_points", flaky)
    r = simulate_planform(
        model, (8.0, 6.0), (16, 8), init="noise", seed=1, t_end=2.0, snapshot_times=(), measure_defects=False
    )
    assert r.status is Outcome.T_END
    assert r.rejections >= 1


def test_step_floor_raises_saltation_error(monkeypatch):
    model = st.get_model("no", 4.7)
    original = type(model).landing_points
    calls = {"n": 0}

    def broken(self, xi, h_xi, profile, guess=None):
        # the state's own evaluation (8 rows) works, every stage fails
        calls["n"] += 1
        if calls["n"] > 8:
            raise LandingPointError("always")
        return original(self, xi, h_xi, profile, guess)

    monkeypatch.setattr(type(model), "landing_points", broken)
    with pytest.raises(st.SaltationError, match="dt_min") as info:
        simulate_planform(
            model, (8.0, 6.0), (16, 8), init="noise", seed=1, t_end=2.0, snapshot_times=(), measure_defects=False
        )
    assert "`n_modes`" in str(info.value)


def test_interrupt_keeps_partial_result(monkeypatch):
    from saltation.planform import _scheme

    model = st.get_model("no", 4.7)
    original = _scheme.PlanformETDRK4.advance
    count = {"n": 0}

    def advance(self, t_limit):
        count["n"] += 1
        if count["n"] == 4:
            raise KeyboardInterrupt
        return original(self, t_limit)

    monkeypatch.setattr(_scheme.PlanformETDRK4, "advance", advance)
    r = simulate_planform(model, (8.0, 6.0), (16, 8), init="noise", seed=1, t_end=50.0, measure_defects=False)
    assert r.status is Outcome.INTERRUPTED
    assert r.steps == 3 and r.t_end > 0 and r.times[-1] == r.t_end
    assert r.snapshot_times[-1] == r.t_end


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"size": (1.0,)}, "size"),
        ({"size": (1.0, -2.0)}, r"size\[1\]"),
        ({"modes": (2, 8)}, r"modes\[0\]"),
        ({"t_end": 0.0}, "t_end"),
        ({"init": "wave"}, "init"),
        ({"snapshot_times": (5.0,), "t_end": 1.0}, "snapshot_times"),
        ({"gain_method": "fft"}, "gain_method"),
        ({"nthreads": 0}, "nthreads"),
        ({"nufft_eps": -1.0}, "nufft_eps"),
        ({"options": "tight"}, "options"),
    ],
)
def test_bad_input_names_the_argument(kwargs, match):
    args = {"size": (8.0, 6.0), "modes": (16, 8)}
    args.update(kwargs)
    with pytest.raises((ValueError, TypeError), match=match):
        simulate_planform(st.get_model("no", 4.7), **args)


def _stripes(ny, nx, Lx, Ly, k, theta=0.0, phase=None):
    y, x = np.meshgrid(np.arange(ny) * Ly / ny, np.arange(nx) * Lx / nx, indexing="ij")
    arg = k * (np.cos(theta) * x + np.sin(theta) * y)
    if phase is not None:
        arg = arg + phase(x, y)
    return np.cos(arg)


def test_structure_peak_wavelength_and_orientation():
    Lx, Ly = 8 * 2 * np.pi / K_C, 8 * 2 * np.pi / K_C
    kx, ky = 8 * 2 * np.pi / Lx, 2 * 2 * np.pi / Ly
    k, theta = math.hypot(kx, ky), math.atan2(ky, kx)
    h = _stripes(64, 128, Lx, Ly, k, theta)
    peak = structure_peak(coefficients_from_grid(h, 64), Lx, Ly)
    assert math.isclose(peak.wavelength, 2 * np.pi / k, rel_tol=1e-12)
    assert math.isclose(peak.orientation, math.degrees(theta), rel_tol=1e-12)
    assert math.isclose(peak.mean_wavelength, 2 * np.pi / k, rel_tol=1e-9)


def test_defects_zero_for_straight_crests_and_found_at_dislocations():
    Lx = Ly = 12 * 2 * np.pi / K_C
    n = 192
    lam_px = (2 * np.pi / K_C) / (Lx / n)
    straight = _stripes(n, n, Lx, Ly, K_C)
    assert count_defects(straight, lam_px) == (0, 0)
    c = coefficients_from_grid(straight, n // 2)
    assert straightness(c, Lx, Ly, 2 * np.pi / K_C) > 0.999

    # A dislocation pair: the phase winds by +2 pi around one point and -2 pi around another.
    def phase(x, y):
        return np.arctan2(y - Ly / 2, x - Lx / 3) - np.arctan2(y - Ly / 2, x - 2 * Lx / 3)

    h = _stripes(n, n, Lx, Ly, K_C, phase=phase)
    ends, junctions = count_defects(h, lam_px)
    assert ends + junctions >= 2
    assert ends + junctions <= 6
    c = coefficients_from_grid(h, n // 2)
    assert straightness(c, Lx, Ly, 2 * np.pi / K_C) < 0.99


def test_dataset_is_cf_and_has_xy_t(tmp_path):
    r = simulate_planform(
        st.get_model("no", 4.8), (9.0, 7.0), (24, 12), init="noise", seed=2, t_end=3.0, snapshot_times=(0.0, 1.5, 3.0)
    )
    ds = r.to_dataset()
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds["h"].dims == ("snapshot_time", "y", "x")
    assert ds["h"].shape == (3, 12, 48)
    for name in ds.variables:
        assert "units" in ds[name].attrs, name
    for name in ds.data_vars:
        assert "long_name" in ds[name].attrs, name
    path = r.to_netcdf(tmp_path / "run.nc")
    import xarray as xr

    with xr.open_dataset(path, engine="h5netcdf") as back:
        assert np.allclose(back["h"].values, ds["h"].values)
    d = r.to_dict()
    for key in ("wavelength", "orientation", "defects", "phase_velocity", "status", "message"):
        assert key in d


class _DampedGain(st.NishimoriOuchi):
    """A law whose gain is not J times the plain landing density (the 2D NUFFT must not be used)."""

    def gain_coefficients(self, coefficients, length, n_quad=None):
        g = super().gain_coefficients(coefficients, length, n_quad)
        g[1:] *= 0.9
        return g


def test_auto_uses_the_models_own_gain_when_it_is_not_a_plain_density():
    shape = (64, 32)  # 64 rows x 128 takeoff points: the size from which auto would take the 2D NUFFT
    plain = PlanformGain(st.get_model("no", 4.7), 9.0, 7.0, shape[1], shape[0], 128, "auto")
    assert plain.method == "nufft2d" and "agrees" in plain.reason
    model = _DampedGain(4.7)
    damped = PlanformGain(model, 9.0, 7.0, shape[1], shape[0], 128, "auto")
    assert damped.method == "rows" and "differs" in damped.reason
    # and the 2D run of that law still reproduces its 1D run
    r1 = simulate(model, K_C, t_end=1.0, init=InitialBed("sine", amplitude=0.1), resolution=Resolution(n_modes=32))
    r2 = simulate_planform(
        model, (2 * np.pi / K_C, 3.0), (32, 64), init=r1.snapshots[0], t_end=r1.t_end, snapshot_times=(),
        fundamental=(0, 1), measure_defects=False,
    )  # fmt: skip
    assert r2.parameters["gain_method"] == "rows"
    assert np.abs(r2.final_coefficients[0] - r1.final_coefficients).max() <= 1e-13 * np.abs(r1.final_coefficients).max()
