"""Floquet–Bloch and Eckhaus stability for every registered law, against the weakly nonlinear theory.

The weakly nonlinear sideband theory carries the conserved mean height where it
enters at leading order (``saltation.weakly_nonlinear.mean_mode_feedback``):
there the full Bloch spectrum, the three-mode sideband problem and a long-domain
time integration agree that every ripple near onset is unstable; elsewhere the
exact Eckhaus band converges to the amplitude equation's. No law is named: each
is taken from the registry at a strength computed from its own parameter ranges.
"""

from __future__ import annotations

import numpy as np
import pytest

import saltation.linear as lin
from _laws import STRENGTH, at_strength
from saltation import PeriodicProfile
from saltation._status import Outcome
from saltation.models import LAWS
from saltation.simulation import Output, Resolution, SpectralOptions, SteadyStateCriterion, simulate
from saltation.travelling import ComovingProblem, eckhaus_boundary, travelling_ripple
from saltation.travelling._bloch import bloch_matrices
from saltation.weakly_nonlinear import eckhaus_rederived, mean_mode_feedback, mean_mode_sidebands

# The module's fixtures are shared by its tests: under xdist (--dist loadgroup) they run on one
# worker, so each is computed once, not once per worker.
pytestmark = pytest.mark.xdist_group("law_stability")

ALL = sorted(LAWS)


@pytest.fixture(scope="module")
def onsets():
    """(law at onset, critical point) of every registered law."""
    out = {}
    for name in ALL:
        law = at_strength(name, STRENGTH)
        cp = lin.critical_point(law)
        out[name] = (law.with_flux(cp.J_c), cp)
    return out


@pytest.fixture(scope="module")
def rederived(onsets):
    """The amplitude equation's Eckhaus analysis (:func:`eckhaus_rederived`) of every law at onset."""
    return {name: eckhaus_rederived(onsets[name][0]) for name in ALL}


@pytest.fixture(scope="module")
def feedback(onsets, rederived):
    """(law at onset, critical point, mean-mode feedback) of every registered law: the feedback that
    :func:`eckhaus_rederived` computed (test_rederived_carries_the_feedback_of_its_ripple)."""
    return {name: (*onsets[name], rederived[name].mean_mode_feedback) for name in ALL}


def test_rederived_carries_the_feedback_of_its_ripple(onsets, rederived):
    # The feedback the tests below read from the Eckhaus analysis is mean_mode_feedback's of the
    # critical ripple: called alone, for the law where the mean mode enters and one where it does not.
    entering = [n for n in ALL if rederived[n].mean_mode_feedback.enters]
    for name in (entering[0], next(n for n in ALL if n not in entering)):
        law, cp = onsets[name]
        alone = mean_mode_feedback(law, cp.k_c)
        carried = rederived[name].mean_mode_feedback
        scale = float(np.abs(alone.coupling).max()) + alone.error
        assert np.abs(carried.coupling - alone.coupling).max() <= 1e-9 * scale
        assert carried.enters == alone.enters and carried.order == pytest.approx(alone.order, rel=1e-9)


def _sand_flux(law, k: float, amplitude: float, n: int = 256) -> float:
    """Mean sand flux of the bed a cos(kx): J <N (T - xi)> (+ the mean nonlinear creep flux)."""
    length = 2 * np.pi / k
    c = np.zeros(8, complex)
    c[1] = amplitude / 2
    profile = PeriodicProfile(c, length)
    xi = np.arange(n) * (length / n)
    h = profile(xi)
    landing = law.landing_points(xi, h, profile)
    rate = law.takeoff_rate(xi, h, profile)
    flux = law.J * float(np.mean(rate * (landing - xi)))
    if law.nonlinear_creep:
        flux += float(np.mean(law.creep_flux(h, profile(xi, 1))[0]))
    return flux


def _flux_curvature(law, k: float, a: float, n: int = 256) -> tuple[float, float, float, float]:
    """dQ/d(a^2) at a = 0, the difference quotients d(a) and d(a/2), and a bound on its round-off.

    Q is even in a (a -> -a shifts the bed by half a period, n/2 grid points), so
    d(a) = (Q(a) - Q(0)) / a^2 = q2 + q4 a^2 + O(a^4), and Richardson's (4 d(a/2) - d(a)) / 3
    removes q4. Each Q is J times a mean of n landing distances of order one: its round-off is
    below n eps |Q| (summation, the worst case), amplified by 2/a^2 in d(a), by 8/a^2 in d(a/2)
    and so by (4 * 8 + 2) / 3 / a^2 in the extrapolation.
    """
    q0 = _sand_flux(law, k, 0.0, n)
    d_full = (_sand_flux(law, k, a, n) - q0) / a**2
    d_half = (_sand_flux(law, k, a / 2, n) - q0) / (a / 2) ** 2
    roundoff = n * float(np.finfo(float).eps) * abs(q0)
    return (4 * d_half - d_full) / 3, d_full, d_half, 34 / 3 * roundoff / a**2


def test_mean_mode_enters_where_ripples_change_the_sand_flux_and_the_hop_feels_the_mean(feedback):
    """The mechanism: a slowly modulated ripple train drives the mean height through the amplitude
    dependence of its sand flux Q(a^2) (F ~ kappa dQ/da^2), and the mean height feeds back through the
    growth rate's dependence on it (G ~ dL/dh0). The mean mode enters at leading order iff both act."""
    threshold = 1e-6  # |dQ/da^2| and |dL/dh0| of the registered laws are 0 (by construction) or >= 1
    entering = []
    for name in ALL:
        law, cp, fb = feedback[name]
        # a = 0.02: the round-off bound (<= 4e-8 for |Q| <= 25) stays 25x below the threshold,
        # and the a^2 term of d(a) is 3e-3 of dQ/da^2 (symmetric; 1e-3 shadowing)
        dq, d_full, d_half, noise = _flux_curvature(law, cp.k_c, 0.02)
        assert noise < threshold / 25, (name, noise)
        # a genuine a^2 law: Q - Q0 ~ a^p gives d(a) / d(a/2) = 2^(p-2); rel 1e-2 pins p to 2 +- 0.015
        assert d_full == pytest.approx(d_half, rel=1e-2, abs=noise)
        problem = ComovingProblem(law, cp.k_c, 8)
        dh0 = 1e-4
        # central difference: truncation O(dh0^2), round-off ~ eps |L| / dh0 < 1e-10, both << threshold
        dL = (problem.linear_symbol(dh0, law.J) - problem.linear_symbol(-dh0, law.J)) / (2 * dh0)
        both = abs(dq) > threshold and abs(dL) > threshold
        assert fb.enters == both, (name, dq, dL, fb)
        if fb.enters:
            entering.append(name)
    # at least one registered law (shadowing between its exact limits) is of this kind
    assert entering


def test_rederived_eckhaus_status_follows_the_mean_branch(feedback, rederived):
    for name in ALL:
        _law, _cp, fb = feedback[name]
        er = rederived[name]
        if fb.enters and fb.mean_branch_growth > 0:
            assert er.status is Outcome.UNSTABLE_AT_ONSET and er.stable_fraction == 0.0  # set, not computed: exact
            assert "mean height" in er.message and np.isfinite(er.stable_fraction_without_mean)
        else:
            assert er.status is Outcome.BAND and 0 < er.stable_fraction < 1
            # without the mean mode the fraction is the same number, not a recomputation: exact
            assert er.stable_fraction == er.stable_fraction_without_mean or fb.enters


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_three_mode_theory_converges_to_bloch_near_onset(name, feedback):
    """The unscaled (sideband, sideband, mean) problem against the full Floquet-Bloch spectrum at the
    same mu = k/N: the relative error falls like eps as J -> J_c."""
    law, cp, _fb = feedback[name]
    errors = []
    for rel in (0.01, 0.0025):
        model = law.with_flux(cp.J_c * (1 + rel))
        n = round(cp.k_c / (0.15 * np.sqrt(rel * cp.J_c)))  # sidebands at mu = 0.15 eps
        ripple = travelling_ripple(model, cp.k_c, n_modes=16)
        bloch = np.linalg.eigvals(bloch_matrices(ripple, np.array([cp.k_c / n]))[0]).real.max()
        theory = mean_mode_sidebands(model, cp.k_c, n)
        assert theory.mu == pytest.approx(cp.k_c / n)
        errors.append(abs(theory.growth - bloch) / abs(bloch))
    assert errors[1] < 0.05
    assert errors[1] < 0.6 * errors[0] or errors[1] < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("name", ALL)
def test_exact_eckhaus_band_for_every_law(name, feedback, rederived):
    """Where the mean mode does not destabilise, the exact band (Bloch) tends to the amplitude equation's
    fraction as J -> J_c; where it does, no ripple is Bloch-stable near onset."""
    law, cp, _ = feedback[name]
    er = rederived[name]
    if er.status is Outcome.UNSTABLE_AT_ONSET:
        edges = eckhaus_boundary(law, cp.J_c * 1.01, n_modes=12, n_scan=8)
        assert edges.status == Outcome.NO_BAND and not edges.stable_band
        assert np.isnan(edges.k_low) and edges.max_scaled_growth > 0 and "grows at" in edges.message
        return
    fractions = []
    for delta in (0.004, 0.002, 0.001):
        J = cp.J_c * (1 + delta)
        lo, hi = eckhaus_boundary(law, J, n_modes=12)
        ex_lo, ex_hi = er.existence_band(J)  # k_c -+ eps q0
        fractions.append((hi - lo) / (ex_hi - ex_lo))
    fr = np.array(fractions)
    err = np.abs(fr - er.stable_fraction)
    assert err[0] > err[1] > err[2]
    assert abs(2 * fr[2] - fr[1] - er.stable_fraction) < 3e-3  # Richardson in J/J_c - 1


@pytest.mark.slow
def test_time_integration_confirms_the_mean_mode_instability(feedback):
    """A long-domain run seeded with the Bloch mode at mu = k/N grows at the Bloch rate (3 %)."""
    name = next(n for n in ALL if feedback[n][2].enters)
    law = at_strength(name, 0.2)
    cp = lin.critical_point(law)
    model = law.with_flux(cp.J_c * 1.04)
    n, per = 60, 6
    ripple = travelling_ripple(model, cp.k_c, n_modes=per)
    lam, vectors = np.linalg.eig(bloch_matrices(ripple, np.array([ripple.k / n]))[0])
    top = int(np.argmax(lam.real))
    assert lam[top].real > 1e-3  # unstable at this mu
    mode, nb = vectors[:, top], (vectors.shape[0] - 1) // 2
    size = n * (per - 1) + 1 + n
    c = np.zeros(size, complex)
    c[: n * (per - 1) + 1 : n] = ripple.coefficients
    scale = 1e-5 / np.abs(mode).max()
    for j, m in enumerate(range(-nb, nb + 1)):
        index = m * n + 1  # wave number (m n + 1) mu = m k + mu; negative ones are the conjugates
        if 0 <= index < size:
            c[index] += scale * mode[j]
        elif 0 < -index < size:
            c[-index] += scale * np.conj(mode[j])
    run = simulate(
        model, ripple.k, wavelengths=n, init=c, t_end=60.0, options=SpectralOptions(change_tol=1e-3),
        resolution=Resolution(n_modes=size, verify=False), output=Output(snapshot_interval=3.0, time_error=False),
        steady=SteadyStateCriterion(steady_tol=1e-300, check_interval=1e9),
    )  # fmt: skip
    s = run.snapshots
    off = (np.arange(s.shape[1]) % n) != 0  # every mode that is not a harmonic of the ripple
    size_t = np.sqrt((np.abs(s[:, off]) ** 2).sum(axis=1))
    late = run.snapshot_times > 20.0
    growth = np.polyfit(run.snapshot_times[late], np.log(size_t[late]), 1)[0]
    assert growth == pytest.approx(lam[top].real, rel=0.03)


def test_mean_mode_sidebands_validates_its_input(feedback):
    law, cp, _ = feedback[ALL[0]]
    model = law.with_flux(cp.J_c * 1.01)
    with pytest.raises(ValueError, match="wavelengths"):
        mean_mode_sidebands(model, cp.k_c, 1)
    with pytest.raises(ValueError, match="no small-amplitude ripple"):
        mean_mode_sidebands(model, 2 * cp.k_c, 16)


def test_eckhaus_edges_unpack_and_report(feedback):
    law, cp, _ = feedback[next(n for n in ALL if not feedback[n][2].enters)]
    edges = eckhaus_boundary(law, cp.J_c * 1.02, n_modes=12, n_scan=8)
    lo, hi = edges
    assert lo < cp.k_c < hi and edges.stable_band and edges.max_scaled_growth < 0
    d = edges.to_dict()
    assert d["status"] == "BAND" and d["k_low"] == lo


@pytest.mark.parametrize("name", sorted(n for n, c in LAWS.items() if not c.printed_appendix))
def test_the_papers_appendix_refuses_a_general_law(name):
    from saltation.weakly_nonlinear import eckhaus_printed

    with pytest.raises(ValueError, match="eckhaus_rederived"):
        eckhaus_printed(at_strength(name, STRENGTH))
    with pytest.raises(ValueError, match="no and symmetric"):
        eckhaus_printed(name)


@pytest.mark.parametrize("name", ALL)
def test_cauchy_integrals_stay_inside_the_laws_analytic_radius(name):
    """The weakly nonlinear coefficients do not change when the Cauchy circle is halved: the circle lies
    where the law's landing map is analytic (at 20 deg the shadowing law once gave a wrong cubic term),
    from the test strength to the far end of each range wherever the bed has an onset."""
    from saltation.weakly_nonlinear._interactions import CAUCHY_RADIUS, interaction_coefficient

    checked = 0
    for fraction in (STRENGTH, 0.3, 1.0):
        law = at_strength(name, fraction)
        try:
            cp = lin.critical_point(law)
        except ValueError:
            continue  # no onset at this strength (e.g. widely spread hops): no weakly nonlinear theory
        model, length = law.with_flux(cp.J_c), 2 * np.pi / cp.k_c
        for modes, powers, out in (((1,), (2,), 2), ((1, -1), (2, 1), 1)):
            full = interaction_coefficient(model, length, modes, powers, out, radius=CAUCHY_RADIUS)
            half = interaction_coefficient(model, length, modes, powers, out, radius=CAUCHY_RADIUS / 2)
            assert abs(full - half) <= 1e-7 * abs(half), (fraction, modes, full, half)
        checked += 1
    assert checked >= 1


def test_cli_eckhaus_for_a_general_law_has_no_printed_part(capsys):
    import json

    from saltation.cli import main

    name = next(n for n, c in sorted(LAWS.items()) if c.parameters)
    ((key, p),) = list(LAWS[name].parameters.items())[:1]
    value = p.default + STRENGTH * ((p.max if p.max - p.default >= p.default - p.min else p.min) - p.default)
    code = main(["eckhaus", "--law", name, "--param", f"{key}={value!r}", "--json"])
    out, err = capsys.readouterr()
    assert code == 0, err
    data = json.loads(out)
    assert data["printed"] is None and data["rederived"]["stable_fraction"] >= 0
    assert data["law_parameters"] == {key: value}


@pytest.mark.parametrize("name", ALL)
def test_transverse_stability_runs_for_every_law_with_the_exact_phase_diffusion(name):
    """Every law's hops run along the wind and its creep is -(k^2 + l^2) across it, so a straight
    ripple's transverse translation e^{ily} H'(x) decays at exactly l^2: d_perp = 1."""
    from saltation.planform import transverse_stability

    law = at_strength(name, STRENGTH)
    cp = lin.critical_point(law)
    ripple = travelling_ripple(law.with_flux(1.04 * cp.J_c), cp.k_c, n_modes=16)
    t = transverse_stability(ripple, n_ell=4, n_mu=8)
    assert t.d_perp == pytest.approx(1.0, abs=1e-8)
    # the l = 0 column is the 1D analysis itself (copied, so exact)
    np.testing.assert_array_equal(t.growth[:, 0], t.bloch_1d.growth)
