"""Robust, self-checking numerics (issue 9): failures are rejected steps, results carry honest errors.

* every registered model and a law outside the registry run under every scheme
  with the dynamics of that law (exact small-amplitude solution);
* each scheme and ETDRK4 variant converges in time at its declared order;
* the adaptive resolution's ``error_estimate`` bounds the error measured against
  a run at four (at least two) times the modes, within a factor 100, near folds too;
* runs that used to abort (symmetric relation from noise, large J) reach their
  steady ripple, which agrees with the travelling-ripple solver to ``tol``;
* every piece of advice in a message names an option that exists.
"""

from __future__ import annotations

import ast
import dataclasses
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import ClassVar

import click
import numpy as np
import pytest

import saltation as st
import saltation.integrate._integrator as integrator_module
from saltation._fourier import wavenumbers
from saltation._status import Outcome
from saltation.cli import app, main
from saltation.diagnostics import relative_difference, ripple_shape
from saltation.integrate import METHODS as ETD_METHODS
from saltation.linear import critical_point, linear_stability, unstable_bands
from saltation.models import MODELS, SaltationModel
from saltation.models._base import nufft_accuracy
from saltation.simulation import (
    METHODS,
    InitialBed,
    PaperFTCS,
    PaperOptions,
    Resolution,
    SpectralETDRK4,
    SpectralOptions,
    simulate,
)
from saltation.simulation._options import VARIANTS
from saltation.simulation._schemes import StepSizeError, step_factor
from saltation.travelling import travelling_ripple
from saltation.travelling._fixed_point import ERROR_FLOOR

SRC = Path(__file__).resolve().parents[1] / "src" / "saltation"


@dataclass(frozen=True)
class DoubleFlight(SaltationModel):
    """A law outside the registry: x = xi + 1 + 2 h(xi) (twice the NO height sensitivity)."""

    name: ClassVar[str] = "double-flight"
    label: ClassVar[str] = "x = xi + 1 + 2 h(xi)"

    def saltation_symbol(self, k):
        k = np.asarray(k, dtype=float)
        return -2j * k * np.exp(-1j * k)

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + 2.0 * h_xi

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):
        return 2.0 * dh_xi


LAWS = [*(cls(4.7) for cls in MODELS.values()), DoubleFlight(2.5)]


def _advance_to(scheme, t_end):
    while scheme.t < t_end * (1 - 1e-12):
        scheme.advance(t_end)
    return scheme.coefficients()


# ------------------------------------------------------------ scheme registry
@pytest.mark.parametrize("method", sorted(METHODS))
@pytest.mark.parametrize("model", LAWS, ids=lambda m: m.name)
def test_every_scheme_runs_every_law_with_its_own_dynamics(model, method):
    """Small sinusoid: growth rate and phase velocity of the exact solution e^{(sigma - i omega) t}."""
    k = 2.0 if isinstance(model, DoubleFlight) else 4.49
    exact = complex(model.linear_symbol(k))
    if method == "paper":
        scheme = PaperFTCS(model, 2 * np.pi / k, 16, PaperOptions(n_sites=256))
        t_end, tol = 0.05, 6e-2  # first order in dx: ~1e-2 at 256 sites
    else:
        scheme = SpectralETDRK4(model, 2 * np.pi / k, 16, SpectralOptions())
        t_end, tol = 0.5, 1e-6
    c0 = np.zeros(16, complex)
    c0[1] = 1e-7
    scheme.start(c0)
    c = _advance_to(scheme, t_end)
    # compare the rate of the amplitude and of the (unwrapped) phase with sigma and omega
    growth = math.log(abs(c[1] / c0[1])) / scheme.t
    drift = (-scheme.phase - 0.0) / scheme.t
    assert growth == pytest.approx(exact.real, rel=tol, abs=tol * abs(exact))
    assert drift == pytest.approx(exact.imag, rel=tol, abs=tol * abs(exact))


def test_the_paper_scheme_asks_the_law_not_its_name():
    """The law x = xi + 1 + 2h(xi) decays at its own rate (-13.093), not at the NO rate (-8.547)."""
    model = DoubleFlight(2.5)
    scheme = PaperFTCS(model, np.pi, 16, PaperOptions(n_sites=256))
    c0 = np.zeros(16, complex)
    c0[1] = 1e-7
    scheme.start(c0)
    c = _advance_to(scheme, 0.05)
    growth = math.log(abs(c[1] / c0[1])) / scheme.t
    assert growth == pytest.approx(-13.0930, abs=0.1)
    assert abs(growth - float(st.NishimoriOuchi(2.5).linear_symbol(2.0).real)) > 4.0


# ---------------------------------------------------------- order in time
@pytest.mark.parametrize("variant", VARIANTS)
def test_etdrk4_variants_converge_at_their_declared_order(variant):
    """ETD with only the creep treated exactly: the saltation term goes through the stages,
    so the error against the exact linear solution measures the scheme's order."""
    stepper = ETD_METHODS[variant]
    model, k, t_end = st.NishimoriOuchi(4.7), 4.49, 1.0
    length = 2 * np.pi / k
    creep = np.asarray(model.creep_symbol(wavenumbers(8, length)), dtype=complex)

    def remainder(u):
        return model.rhs(u, length) - creep * u

    exact_rate = complex(model.linear_symbol(k))
    c0 = np.zeros(8, complex)
    # linear regime: the nonlinear part of c_1 is ~1e-10 of it, round-off ~1e-11
    c0[1] = 1e-5
    errors = []
    for n in (16, 32, 64, 128):
        u = c0.copy()
        for _ in range(n):
            u = stepper.step(u, remainder(u), remainder, creep, t_end / n)
        errors.append(abs(u[1] / (c0[1] * np.exp(exact_rate * t_end)) - 1))
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    # the asymptotic order (the coarsest steps, |L dt| ~ 1, are still pre-asymptotic)
    assert abs(orders[-1] - stepper.order) <= 0.3, orders
    assert np.all(np.diff(orders) > -0.3), orders


def test_paper_scheme_converges_in_time_at_its_declared_order():
    model, k, t_end = st.NishimoriOuchi(4.7), 4.49, 0.02

    def run(factor):
        scheme = PaperFTCS(model, 2 * np.pi / k, 8, PaperOptions(n_sites=64, dt_factor=factor))
        c0 = np.zeros(8, complex)
        c0[1] = 1e-6
        scheme.start(c0)
        return _advance_to(scheme, t_end)[1]

    reference = run(0.25 / 64)
    errors = [abs(run(0.25 / 2**j) - reference) for j in range(3)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(np.abs(orders - PaperFTCS.order) <= 0.3), orders


@pytest.mark.parametrize("order", [1, 2, 4])
def test_step_factor_aims_the_next_error_at_the_tolerance_for_its_order(order):
    """The doubling error of a scheme of order p scales as dt^(p+1): after a trial with error err, the
    factor f = step_factor(err, p) predicts the next error err f^(p+1) = safety^(p+1), just inside the
    tolerance, wherever f is not clipped (a few roundings of a power: rel 1e-12 is > 1000 ulp)."""
    opts = SpectralOptions()
    unclipped = 0
    for err in np.geomspace(1e-4, 1e4, 17):
        f = step_factor(err, order, opts)
        assert opts.min_factor <= f <= opts.max_factor
        if opts.min_factor < f < opts.max_factor:
            unclipped += 1
            assert err * f ** (order + 1) == pytest.approx(opts.safety ** (order + 1), rel=1e-12)
        else:  # clipped: a small error grows the step by max_factor at most, a large one shrinks it by min_factor
            assert (f == opts.max_factor and err < 1) or (f == opts.min_factor and err > 1)
    assert unclipped >= 3
    assert step_factor(math.inf, order, opts) == opts.min_factor  # a failed stage
    assert step_factor(0.0, order, opts) == opts.max_factor


def test_the_controller_is_given_the_order_the_scheme_declares(monkeypatch):
    """Every step-size decision of a run uses the scheme's declared order (4, or 2 when declared 2)."""
    real = integrator_module.step_factor
    seen: list[int] = []

    def spy(err, order, options):
        seen.append(order)
        return real(err, order, options)

    monkeypatch.setattr(integrator_module, "step_factor", spy)
    default = SpectralOptions().variant
    for order in (ETD_METHODS[default].order, 2):
        monkeypatch.setitem(ETD_METHODS, default, dataclasses.replace(ETD_METHODS[default], order=order))
        seen.clear()
        simulate(st.NishimoriOuchi(4.7), 4.49, t_end=1.0, resolution=Resolution(n_modes=16))
        assert seen and set(seen) == {order}


# ------------------------------------------------------- failures are retried
def test_a_failing_stage_is_a_rejected_step_not_an_aborted_run():
    """The first experiment of a new user: ripples from noise, symmetric relation (aborted in 0.1.0)."""
    for seed in (0, 1):
        run = simulate(st.Symmetric(4.75), critical_point(st.Symmetric(4.75)).k_c, init=InitialBed("noise", seed=seed))
        assert run.status == Outcome.STEADY, run.message


def test_step_floor_message_names_options_that_exist():
    model = st.Symmetric(4.7)
    with pytest.raises(StepSizeError) as info:
        simulate(
            model,
            4.49,
            options=SpectralOptions(dt_min=1e-2, dt_initial=5e-2, rtol=1e-30, atol=1e-30, change_tol=1e-30),
            resolution=Resolution(n_modes=8),
        )
    _assert_advice_exists(str(info.value))


def test_large_flux_symmetric_runs_and_says_when_unresolved():
    run = simulate(st.Symmetric(7.0), 4.4934, resolution=Resolution(max_modes=64))
    assert run.status in (Outcome.STEADY, Outcome.UNRESOLVED)
    if run.status == Outcome.UNRESOLVED:
        assert "`max_modes`" in run.message and run.error_estimate > 1e-8


# --------------------------------------------------------------- domains
@pytest.mark.parametrize("J", [1e-3, 4.7, 100.0, 1000.0, 1e4])
def test_linear_theory_for_any_finite_flux(J):
    for cls in MODELS.values():
        model = cls(J)
        bands = unstable_bands(model)
        assert linear_stability(model).stable == (not bands)
        for band in bands:
            assert float(model.linear_symbol(band.k_max).real) > 0
            for edge in (band.k_low, band.k_high):
                assert abs(float(model.linear_symbol(edge).real)) <= 1e-6 * (1 + band.sigma_max)
        # J / (2 pi) bands below k ~ J (sin k < -k/J), none missed
        if J > 100:
            assert len(bands) == pytest.approx(J / (2 * np.pi), abs=2)


def test_unresolvable_wavenumber_and_flat_bed_give_nan_shapes():
    tiny = simulate(st.NishimoriOuchi(4.7), 1e-300)
    assert tiny.status == Outcome.UNRESOLVED and "cannot be resolved" in tiny.message
    assert all(math.isnan(tiny.diagnostics[key]) for key in ("r2", "r3", "phase_velocity"))
    flat = simulate(st.NishimoriOuchi(4.7), 3.0)
    assert flat.status == Outcome.FLAT
    assert math.isnan(flat.diagnostics["r2"]) and math.isnan(flat.diagnostics["r3"])
    assert math.isnan(ripple_shape(np.array([0, 1e-12, 1e-20, 1e-30])).ratio(3))


# ----------------------------------------------------- honest error estimates
def _band_points():
    points = []
    for cls in MODELS.values():
        for J in (4.62, 4.70, 5.0, 5.5):
            band = unstable_bands(cls(J))[0]
            for f in (0.2, 0.5, 0.8):
                points.append((cls(J), band.k_low + f * (band.k_high - band.k_low)))
    # near a fold of the landing map (min dT/dxi = 0.036) and deeply folded
    points += [(st.NishimoriOuchi(5.0), 4.396212), (st.NishimoriOuchi(5.5), 4.6)]
    return points


def _estimate_floor(n_modes: int) -> float:
    """The floor of an error estimate from a comparison at ``n_modes``: round-off, or the NUFFTs' accuracy."""
    return max(ERROR_FLOOR, nufft_accuracy(n_modes))


@pytest.mark.slow
@pytest.mark.parametrize(("model", "k"), _band_points(), ids=lambda p: f"{p}" if not hasattr(p, "J") else p.name)
def test_travelling_error_estimate_is_honest(model, k):
    ripple = travelling_ripple(model, k)
    assert ripple.resolved and ripple.error_estimate <= 1e-8
    reference = travelling_ripple(model, k, n_modes=min(4 * ripple.n_modes, 512), guess=ripple)
    assert reference.n_modes >= 2 * ripple.n_modes
    measured = relative_difference(ripple.a1, ripple.phase_velocity, reference.a1, reference.phase_velocity)
    assert measured <= 1e-8
    # the estimate is ERROR_SAFETY times the N / 2N difference, the measurement is against >= 2N (4N mostly)
    assert ripple.error_estimate >= measured
    assert ripple.error_estimate <= 100 * max(measured, _estimate_floor(2 * ripple.n_modes))


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize("J", [4.62, 5.0])
def test_simulation_error_estimate_is_honest_and_matches_the_travelling_ripple(name, J):
    model = st.get_model(name, J)
    k = critical_point(model).k_c
    run = simulate(model, k)
    assert run.status == Outcome.STEADY, run.message
    d = run.diagnostics
    # the 4x-resolution answer: the fixed point of 4x the modes (Newton, no time error of its own)
    fine = travelling_ripple(model, k, n_modes=4 * run.n_modes, guess=(run.final_coefficients, d["phase_velocity"]))
    measured = relative_difference(d["a1"], d["phase_velocity"], fine.a1, fine.phase_velocity)
    # The estimate is computed otherwise: TIME_ERROR_SAFETY (2) times the distance from the fixed point of
    # the same modes plus ERROR_SAFETY (4) times that fixed point's difference from 2N. Where the time
    # error dominates (J = 4.62) it is 2x the measured error, so round-off of the fixed points (a few
    # 1e-13) cannot turn it around; the upper bound leaves 50x.
    assert measured <= run.error_estimate <= 100 * max(measured, _estimate_floor(2 * run.n_modes))
    ripple = travelling_ripple(model, k, tol=1e-10)
    assert relative_difference(d["a1"], d["phase_velocity"], ripple.a1, ripple.phase_velocity) <= 1e-8


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MODELS))
@pytest.mark.parametrize(
    ("J", "init", "wavelengths"),
    [(4.62, "noise", 1), (4.70, "sine", 1), (5.0, "noise", 1), (5.5, "sine", 1), (4.70, "noise", 8)],
)
def test_ordinary_runs_reach_the_travelling_ripple(name, J, init, wavelengths):
    """A subset of the issue's grid (benchmarks/robustness_sweep.py runs all of it)."""
    model = st.get_model(name, J)
    k = critical_point(model).k_c
    amplitude = 1e-4 if init == "sine" else None
    run = simulate(model, k, wavelengths=wavelengths, init=InitialBed(init, seed=7, amplitude=amplitude))
    assert run.status == Outcome.STEADY, run.message
    d = run.diagnostics
    ripple = travelling_ripple(model, d["ripple_k"], tol=1e-10)
    assert relative_difference(d["a1"], d["phase_velocity"], ripple.a1, ripple.phase_velocity) <= 1e-8


def test_travelling_finds_a_ripple_the_onset_continuation_misses():
    """NO at J = 7, k = 3.8 (deeply folded): the onset branch turns away, a short simulation starts Newton."""
    ripple = travelling_ripple(st.NishimoriOuchi(7.0), 3.8, n_modes=64)
    assert ripple.a1 == pytest.approx(0.5032, abs=1e-3) and ripple.min_landing_slope < 0


# ------------------------------------------------------ advice names options
def _cli_options() -> set[str]:
    names: set[str] = set()

    def walk(command: click.Command) -> None:
        for param in command.params:
            names.update(o for o in getattr(param, "opts", []) + getattr(param, "secondary_opts", []))
        for sub in getattr(command, "commands", {}).values():
            walk(sub)

    walk(app)
    return names


ADVICE = re.compile(r"(?<![\w-])--[a-z][a-z0-9-]*")


def _assert_advice_exists(message: str) -> None:
    options = _cli_options()
    named = ADVICE.findall(message)
    missing = [o for o in named if o not in options]
    assert not missing, f"advice names options that do not exist: {missing} in {message!r}"


def _message_strings() -> list[str]:
    """Every string literal (f-string parts joined) inside a raise statement or a status message in src."""
    out = []
    for path in SRC.rglob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            if isinstance(node, ast.Raise | ast.Return | ast.Assign):
                for sub in ast.walk(node):
                    if isinstance(sub, ast.Constant) and isinstance(sub.value, str):
                        out.append(sub.value)
    return out


def test_every_piece_of_advice_names_an_option_that_exists():
    messages = [m for m in _message_strings() if ADVICE.search(m)]
    assert len(messages) >= 10  # the scan finds the advice (it could not pass vacuously)
    for message in messages:
        _assert_advice_exists(message)


def test_cli_failure_advice_names_options_that_exist(capsys):
    code = main(["simulate", "--J", "4.7", "--modes", "8", "--rtol", "1e-30", "--dt-max", "1e-3", "--t-end", "1"])
    err = capsys.readouterr().err
    assert code in (0, 1)
    _assert_advice_exists(err)
    # Outside the band of growing modes: a bad physical input, refused (exit 2) before the solve.
    code = main(["travelling", "--model", "no", "--J", "4.7", "--k", "3.0"])
    err = capsys.readouterr().err
    assert code == 2 and len(err.strip().splitlines()) == 1
    _assert_advice_exists(err)


def test_symmetric_landing_is_the_first_crossing_downwind_where_the_map_folds():
    """x + h(x) not monotone (h' < -1 somewhere): the landing point is the smallest root x > xi."""
    from saltation._fourier import PeriodicProfile

    length = 2 * np.pi / 4.49
    c = np.zeros(16, complex)
    c[1], c[2] = 0.2, 0.05j  # max |h'| ~ 2.2 > 1
    profile = PeriodicProfile(c, length)
    xi = np.arange(64) * (length / 64)
    h_xi = profile(xi)
    landing = st.Symmetric(4.7).landing_points(xi, h_xi, profile)
    g = lambda x, i: x + profile(np.array([x]))[0] - xi[i] - 1.0 - h_xi[i]  # noqa: E731
    for i in range(xi.size):
        assert abs(g(landing[i], i)) < 1e-12 and landing[i] > xi[i]
        grid = np.linspace(xi[i], landing[i], 400)[:-1]
        assert np.all(grid + profile(grid) - xi[i] - 1.0 - h_xi[i] < 0)  # no earlier crossing
    assert np.min(1.0 + profile(np.linspace(0, length, 512), 1)) < 0  # the map does fold here
