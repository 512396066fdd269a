"""The one exponential integrator core (saltation.integrate) under the 1D and the 2D simulator.

* every registered scheme converges at its declared order as dt halves, on a 1D
  spectrum and on a 2D one (stateless steps on arrays of any shape);
* the mean height is conserved; a batch of beds is advanced bed by bed;
* a step that ends where the law cannot be evaluated is rejected and retried smaller;
* a y-independent 2D bed takes the same steps as the 1D run, for every registered law
  at its typical value and at full strength (the stiff-creep shift and the domain
  check are the 1D ones);
* importing the simulator does not load the travelling-ripple solver (the package's layers,
  imports inside functions included, are tests/test_layers.py's).
"""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

import saltation.integrate._integrator as integrator_module
import saltation.linear as lin
from _laws import at_strength
from saltation import SaltationError, get_model
from saltation._fourier import wavenumbers
from saltation.integrate import (
    METHODS,
    ETDIntegrator,
    SemilinearProblem,
    SpectralOptions,
    StepSizeError,
)
from saltation.integrate._options import VARIANTS
from saltation.models import LAWS, LandingPointError
from saltation.planform import PlanformETDRK4
from saltation.simulation import InitialBed, Resolution, SpectralETDRK4
from saltation.simulation._run import initial_coefficients

K_C = 4.4934
STEPPERS = sorted(METHODS)


# ------------------------------------------------------------------ convergence
def _orders(errors: list[float]) -> np.ndarray:
    return np.log2(np.array(errors[:-1]) / np.array(errors[1:]))


@pytest.mark.parametrize("name", STEPPERS)
def test_every_scheme_converges_at_its_declared_order_in_1d(name):
    """Only the creep is exact: the saltation term goes through the stages, so the error against the
    exact linear solution e^{(sigma - i omega) t} measures the scheme's order (linear regime: the
    nonlinear part of c_1 is ~1e-10 of it, round-off ~1e-11)."""
    stepper = METHODS[name]
    model, t_end = get_model("no", 4.7), 1.0
    length = 2 * np.pi / K_C
    creep = np.asarray(model.creep_symbol(wavenumbers(8, length)), dtype=complex)

    def remainder(u):
        return model.rhs(u, length) - creep * u

    c0 = np.zeros(8, complex)
    c0[1] = 1e-5
    exact = c0[1] * np.exp(complex(model.linear_symbol(K_C)) * t_end)
    errors = []
    for n in (16, 32, 64, 128):
        u = c0.copy()
        for _ in range(n):
            u = stepper.step(u, remainder(u), remainder, creep, t_end / n)
        errors.append(abs(u[1] / exact - 1))
    orders = _orders(errors)
    # the asymptotic order (the coarsest steps, |L dt| ~ 1, are still pre-asymptotic)
    assert abs(orders[-1] - stepper.order) <= 0.3, orders
    assert np.all(np.diff(orders) > -0.3), orders


@pytest.mark.parametrize("name", STEPPERS)
def test_every_scheme_converges_at_its_declared_order_in_2d(name):
    """The same on a 2D spectrum c[q, m] (the steps see a (rows, modes) array): oblique modes
    grow at the 2D linear rate [KBH eq. 20], the saltation part of it through the stages."""
    stepper = METHODS[name]
    model, t_end = get_model("no", 4.7), 1.0
    shape = (4, 8)
    length_x, length_y = 2 * np.pi / K_C, 2 * np.pi / 2.0
    scheme = PlanformETDRK4(model, length_x, length_y, shape[1], shape[0], gain_method="rows")
    creep = scheme.creep.reshape(shape)
    full = scheme.L.reshape(shape)

    def remainder(u):
        flat = u.reshape(-1)
        return scheme.remainder(flat).reshape(shape) + (full - creep) * u

    c0 = np.zeros(shape, complex)
    c0[1, 1] = 1e-5  # the mode exp(i (k x + l y)), l = 2
    exact = c0[1, 1] * np.exp(full[1, 1] * t_end)
    errors = []
    for n in (16, 32, 64, 128):
        u = c0.copy()
        for _ in range(n):
            u = stepper.step(u, remainder(u), remainder, creep, t_end / n)
        errors.append(abs(u[1, 1] / exact - 1))
    orders = _orders(errors)
    assert abs(orders[-1] - stepper.order) <= 0.3, orders
    assert np.all(np.diff(orders) > -0.3), orders


@pytest.mark.parametrize("name", STEPPERS)
def test_a_travelling_fixed_point_is_a_fixed_point_of_every_scheme(name):
    """L c + N(c) = 0 gives c back for any step (every stage's weights sum to phi_1): a
    semi-discrete fixed point made by choosing N = -L c* + (small change), to round-off."""
    rng = np.random.default_rng(5)
    L = -(np.arange(12.0) ** 2) + 1j * np.arange(12.0)
    star = rng.standard_normal(12) + 1j * rng.standard_normal(12)

    def remainder(u):
        return -L * star + 0.0 * u

    for h in (1e-3, 0.1, 10.0):
        out = METHODS[name].step(star, remainder(star), remainder, L, h)
        assert np.abs(out - star).max() <= 100 * np.finfo(float).eps * np.abs(star).max() * 12


# ---------------------------------------------------------------- conservation
@pytest.mark.parametrize("name", STEPPERS)
def test_mean_height_is_conserved_in_1d_and_2d(name):
    model = get_model("symmetric", 4.7)  # the symmetric relation depends on h itself, not only on slopes
    options = SpectralOptions(variant=name)
    c = initial_coefficients("sine", 16, 1, 0.2)
    c[0] = 0.3
    one = SpectralETDRK4(model, 2 * np.pi / K_C, 16, options)
    one.start(c)
    two = PlanformETDRK4(model, 2 * np.pi / K_C, 3.0, 16, 4, options)
    bed = np.zeros((4, 16), complex)
    bed[0] = c
    bed[1, 2] = 0.01  # a y-dependent bed
    two.start(bed)
    for scheme in (one, two):
        while scheme.t < 1.0:
            scheme.advance(1.0)
    # exact by construction: the mean's symbol is 0 and every step keeps it
    assert one.coefficients()[0] == c[0]
    assert two.coefficients()[0, 0] == c[0]


# ----------------------------------------------------------------------- batch
def _problem(model, n_modes: int, length: float) -> SemilinearProblem:
    kappa = wavenumbers(n_modes, length)
    L = np.asarray(model.linear_symbol(kappa), dtype=complex)
    L[0] = 0.0

    def remainder(d):
        if d.ndim == 1:
            return model.nonlinear_remainder(d, length)
        return np.stack([model.nonlinear_remainder(row, length) for row in d])

    return SemilinearProblem(L, remainder, kappa=kappa)


@pytest.mark.parametrize("name", STEPPERS)
def test_a_stateless_step_on_a_batch_is_the_step_of_each_bed(name):
    model = get_model("no", 4.7)
    problem = _problem(model, 16, 2 * np.pi / K_C)
    beds = np.stack([initial_coefficients("sine", 16, 1, a) for a in (0.05, 0.2)])
    beds[1, 3] = 0.01j
    stepper = METHODS[name]
    batch = stepper.step(beds, problem.remainder(beds), problem.remainder, problem.linear, 0.05)
    for bed, out in zip(beds, batch, strict=True):
        alone = stepper.step(bed, problem.remainder(bed), problem.remainder, problem.linear, 0.05)
        # elementwise arithmetic on the same numbers: identical
        assert np.array_equal(out, alone)


def test_a_batch_of_beds_moves_each_in_its_own_frame_to_its_own_tolerance():
    model = get_model("no", 4.7)
    problem = _problem(model, 16, 2 * np.pi / K_C)
    options = SpectralOptions(rtol=1e-6, change_tol=1e-6)
    beds = np.stack([initial_coefficients("sine", 16, 1, a) for a in (0.05, 0.2)])

    def run(start):
        core = ETDIntegrator(problem, options, fundamental=1)
        core.start(start)
        while core.t < 1.0:
            core.advance(1.0)
        return core

    batch = run(beds)
    assert batch.velocity.shape == (2,) and abs(batch.velocity[0] - batch.velocity[1]) > 1e-2  # two frames
    for i, bed in enumerate(beds):
        alone = run(bed)
        # different step sequences (58 and 15 steps measured), each step's local error below 1e-6 of
        # the bed or of its change: the two runs differ by less than 1e-6 per step of both (6.8e-6 measured)
        bound = 1e-6 * (batch.steps + alone.steps)
        assert np.abs(batch.coefficients()[i] - alone.coefficients()).max() <= bound * np.abs(bed).max()
    # identical beds: the steps and numbers of the bed alone
    same, alone = run(np.stack([beds[0], beds[0]])), run(beds[0])
    assert same.steps == alone.steps and np.array_equal(same.coefficients()[1], alone.coefficients())


# ------------------------------------------------------------------- rejection
@pytest.mark.parametrize("name", STEPPERS)
def test_a_step_that_ends_outside_the_laws_domain_is_rejected_and_retried_smaller(name):
    """The stages of the first trial succeed, the law fails on the bed the step ends on: the step
    is rejected (it is not accepted with a state the next step cannot start from) and retried."""
    model = get_model("no", 4.7)
    problem = _problem(model, 16, 2 * np.pi / K_C)
    calls = {"n": 0}
    stages = METHODS[name].stages
    # the state's N, then the trial: full step, half step, N(half), second half step; then the end state
    fail_at = 1 + (stages - 1) + (stages - 1) + 1 + (stages - 1) + 1

    def remainder(d):
        calls["n"] += 1
        if calls["n"] == fail_at:
            raise LandingPointError("no landing point on this bed")
        return problem.remainder(d)

    options = SpectralOptions(variant=name, dt_initial=0.05)
    core = ETDIntegrator(dataclasses.replace(problem, remainder=remainder), options, fundamental=1)
    core.start(initial_coefficients("sine", 16, 1, 0.1))
    dt = core.advance(1.0)
    assert core.total_rejections == 1 and "no landing point" in core.last_failure
    assert core.steps == 1 and dt == pytest.approx(0.05 * options.min_factor, rel=1e-12)


def test_a_step_below_its_floor_says_where_and_what_to_change():
    model = get_model("no", 4.7)
    problem = _problem(model, 16, 2 * np.pi / K_C)

    start = initial_coefficients("sine", 16, 1, 0.1)

    def remainder(d):
        if not np.array_equal(d, start):  # every stage leaves the domain
            raise LandingPointError("the landing map has no solution")
        return problem.remainder(d)

    core = ETDIntegrator(
        dataclasses.replace(problem, remainder=remainder),
        SpectralOptions(dt_min=1e-6, dt_initial=0.1),
        name="spectral scheme",
    )
    core.start(start)
    with pytest.raises(StepSizeError) as info:
        core.advance(10.0)
    message = str(info.value)
    assert isinstance(info.value, SaltationError)
    assert message.startswith("spectral scheme: the step size fell below dt_min = 1e-06 at t = 0 ")
    assert "no solution" in message and "`n_modes`" in message and "`rtol`" in message


# ------------------------------------------------------------ 1D and 2D agree
def _law_at(name: str, typical: bool):
    """The law at its parameters' typical values (where declared), else at full strength (the far end
    of every range); near onset where it has an unstable band, else at J = 4.8 and k = 4.4934."""
    cls = LAWS[name]
    law = at_strength(name, 1.0)
    if typical:
        values = {
            k: (p.typical if p.typical is not None else law.parameter_values[k]) for k, p in cls.parameters.items()
        }
        law = cls.from_parameters(law.J, **values)
    try:
        cp = lin.critical_point(law)
    except (ValueError, SaltationError):
        return law, K_C
    return law.with_flux(1.1 * cp.J_c), cp.k_c


def _cases():
    out = []
    for name in sorted(LAWS):
        cls = LAWS[name]
        out.append(pytest.param(name, False, id=f"{name}-full"))
        if any(p.typical is not None for p in cls.parameters.values()):
            out.append(pytest.param(name, True, id=f"{name}-typical"))
    return out


#: At most this many 1D steps are compared (a stiff law at full strength takes hundreds to t = 2).
COMPARED_STEPS = 40


@pytest.mark.parametrize(("name", "typical"), _cases())
def test_a_y_independent_bed_takes_the_1d_steps_for_every_law(name, typical):
    law, k = _law_at(name, typical)
    length = 2 * np.pi / k
    one = SpectralETDRK4(law, length, 16)
    one.start(initial_coefficients("sine", 16, 1, 0.1))
    while one.t < 2.0 and one.steps < COMPARED_STEPS:
        one.advance(2.0)
    two = PlanformETDRK4(law, length, 3.0, 16, 4, fundamental=(0, 1))
    bed = np.zeros((4, 16), complex)
    bed[0] = initial_coefficients("sine", 16, 1, 0.1)
    two.start(bed)
    while two.t < one.t:
        two.advance(one.t)
    assert abs(two.steps - one.steps) <= 1, (two.steps, one.steps)
    scale = np.abs(one.coefficients()).max()
    # the same integrator on identical rows: the 1D numbers (0.0 difference measured) up to round-off
    assert np.abs(two.coefficients()[0] - one.coefficients()).max() <= 1e-12 * scale
    assert np.abs(two.coefficients()[1:]).max() <= 1e-13 * scale


def test_critical_slope_creep_in_2d_takes_the_steps_of_1d():
    """Critical-slope creep at s = 0.34, J = 6, 32 modes, a sine of amplitude 0.3 to t = 2: 11 steps in
    1D; the 2D scheme without the stiff-creep shift took thousands."""
    from saltation.models import get_law
    from saltation.planform import simulate_planform
    from saltation.simulation import simulate

    law = get_law("critical-slope-creep", 6.0, inverse_critical_slope=0.34)
    length = 1.3983
    k = 2 * np.pi / length
    r1 = simulate(law, k, t_end=2.0, init=InitialBed("sine", amplitude=0.3), resolution=Resolution(n_modes=32))
    r2 = simulate_planform(
        law, (length, 1.0), (32, 4), init="sine", k=k, amplitude=0.3, t_end=2.0, snapshot_times=(),
        measure_defects=False, fundamental=(0, 1),
    )  # fmt: skip
    assert r1.steps <= 20
    assert abs(r2.steps - r1.steps) <= 1


# ------------------------------------------------------------------- controller
def test_the_controller_is_given_the_order_each_scheme_declares(monkeypatch):
    real = integrator_module.step_factor
    seen: list[int] = []

    def spy(err, order, options):
        seen.append(order)
        return real(err, order, options)

    monkeypatch.setattr(integrator_module, "step_factor", spy)
    model = get_model("no", 4.7)
    for name in STEPPERS:
        seen.clear()
        scheme = SpectralETDRK4(model, 2 * np.pi / K_C, 16, SpectralOptions(variant=name))
        scheme.start(initial_coefficients("sine", 16, 1, 0.1))
        while scheme.t < 1.0:
            scheme.advance(1.0)
        assert seen and set(seen) == {METHODS[name].order}
    # a declared order is the one used: the registry is the only source
    monkeypatch.setitem(METHODS, "hochbruck-ostermann", dataclasses.replace(METHODS["hochbruck-ostermann"], order=3))
    seen.clear()
    scheme = SpectralETDRK4(model, 2 * np.pi / K_C, 16)
    scheme.start(initial_coefficients("sine", 16, 1, 0.1))
    scheme.advance(1.0)
    assert set(seen) == {3}


def test_every_stepper_is_documented_and_offered():
    assert set(VARIANTS) == set(METHODS)
    for name, stepper in METHODS.items():
        assert stepper.name == name and stepper.order >= 1 and stepper.stages >= 2 and stepper.reference
        assert f'"{name}"' in SpectralOptions.__doc__


# ---------------------------------------------------------------------- imports
def test_importing_the_simulator_does_not_load_the_travelling_solver():
    code = (
        "import sys, saltation.simulation, saltation.integrate; "
        "print(sorted(m for m in sys.modules if m.startswith('saltation.travelling')))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
