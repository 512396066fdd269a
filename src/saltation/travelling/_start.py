"""Where Newton starts when no guess is given.

The comoving problem and Newton from a given start are in :mod:`saltation._ripple`,
below the simulator (whose steady check solves from the simulated state). Without
a guess, :func:`solve_without_guess` starts from a short continuation in amplitude
from the flat bed's linear mode, else from the family in J followed from the
neutral curve, else from a short simulation of the full model;
:func:`saltation.travelling.travelling_ripple` and the first point of
:func:`saltation.travelling.continue_branch` hand it to the lower solver, which
uses it for the first solve only. It follows the family with the
``follow`` handed in (``continue_branch``, whose own first point starts here).
"""

from __future__ import annotations

import contextvars
import dataclasses
from collections.abc import Callable
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._ripple import (
    FLAT_AMPLITUDE,
    NEWTON_MAX_ITERATIONS,
    ComovingProblem,
    TravellingRipple,
    TravellingRippleError,
    amplitude_free,
    failure_message,
    guess_vector,
    newton,
    pack_unknowns,
    standard_free,
)
from .._status import Outcome
from ..models import LandingPointError, SaltationModel

__all__ = ["BranchFollower", "solve_without_guess"]

#: ``follow(model, parameter="J", k=..., stop=..., ...) -> Branch``: :func:`saltation.travelling.continue_branch`,
#: handed in by the callers (it solves its own first point with :func:`solve_without_guess`).
BranchFollower = Callable[..., Any]

#: Initial amplitude and duration (units of L0^2/D) of the short simulation that
#: gives Newton a start when the onset continuation does not reach J.
SIMULATION_GUESS_AMPLITUDE = 0.1
SIMULATION_GUESS_T_END = 200.0
#: A simulated start that decayed below this fraction of GUESS_SMALL_AMPLITUDE is the flat bed, not a ripple.
SIMULATION_GUESS_MIN_AMPLITUDE = 1e-3
#: Fundamental amplitude of the first solve of the amplitude continuation (units of L0/b).
GUESS_SMALL_AMPLITUDE = 1e-2
#: Secant steps in a1^2 of the amplitude continuation towards the target flux.
GUESS_MAX_STEPS = 30
#: The amplitude continuation stops when |J(a1) - J| is below this times |J - J_n|.
GUESS_FLUX_RTOL = 1e-3


def _onset_guess(
    problem: ComovingProblem, J: float, mean_height: float, *, tol: float, max_iterations: int
) -> np.ndarray:
    """A start for Newton at flux ``J`` by a short continuation in amplitude.

    The flat bed's exact linear symbol gives the neutral flux :math:`J_n(k)` and
    phase velocity; a solve at a small prescribed amplitude with J free gives the
    Landau-type coefficient :math:`b = (J(a_1) - J_n)/a_1^2`; secant steps in
    :math:`a_1^2` then reach the target J [KBH eqs. 36, 38].
    """
    m = problem.M
    lin = problem.linear_symbol(mean_height, 1.0)
    # the J-independent part: the creep symbol, and a creep flux's linearisation at this mean height
    local = problem.linear_symbol(mean_height, 0.0) if problem.creep_flux else problem.creep[1]
    creep = float(local.real)
    salt = lin - local
    if salt.real <= 0:
        raise TravellingRippleError(
            f"travelling_ripple: at k = {problem.k:.6g} saltation does not destabilise the flat bed "
            f"(Re S(k) = {salt.real:.3g} <= 0), so no ripple bifurcates; choose k inside the unstable band."
        )
    J_n = -creep / salt.real
    v_n = -float((creep + J_n * salt).imag) / problem.kappa[1]
    free = amplitude_free(m)

    def solve_at(a1, start):
        z = start.copy()
        z[0] = a1 / 2.0
        return newton(problem, z, free, mean_height, tol=tol, max_iterations=max_iterations)

    c = np.zeros(m + 1, complex)
    c[0] = mean_height
    c[1] = GUESS_SMALL_AMPLITUDE / 2.0
    out = solve_at(GUESS_SMALL_AMPLITUDE, pack_unknowns(c, v_n, J_n))
    if out.status != Outcome.CONVERGED:
        raise TravellingRippleError(
            f"travelling_ripple: no small-amplitude ripple at k = {problem.k:.6g} (Newton with a1 = "
            f"{GUESS_SMALL_AMPLITUDE:g} and free J stalled at residual {out.history[-1]:.3g}); "
            "raise `n_modes` or give a `guess`."
        )
    # Secant iteration on f(a1^2) = J(a1) - J, starting from (0, J_n - J).
    pts = [(0.0, J_n - J, None), (GUESS_SMALL_AMPLITUDE**2, out.z[2 * m + 1] - J, out.z)]
    for _ in range(GUESS_MAX_STEPS):
        (x0, f0, _), (x1, f1, z1) = pts[-2], pts[-1]
        assert z1 is not None  # every point after the first holds its Newton solution
        if abs(f1) <= GUESS_FLUX_RTOL * abs(J - J_n) or f1 == 0.0:
            return z1
        if f1 == f0:
            break
        x2 = x1 - f1 * (x1 - x0) / (f1 - f0)
        if x2 <= 0:
            raise TravellingRippleError(
                f"travelling_ripple: no ripple of wave number k = {problem.k:.6g} at J = {J:.6g}: the "
                f"small-amplitude branch from the neutral flux J_n(k) = {J_n:.6g} turns away from J "
                "(k outside the existence band); choose `k` inside the band or give a `guess`."
            )
        # Limit growth of a1 per step so that Newton's start stays close.
        x2 = min(x2, 4.0 * x1)
        z2 = None
        for _halving in range(8):
            ratio = np.sqrt(x2 / x1)
            start = z1.copy()
            # Harmonic n scales as a1^n near onset [KBH eq. 31].
            powers = ratio ** np.arange(1, m + 1)
            start[:m] *= powers
            start[m : 2 * m] *= powers
            trial = solve_at(np.sqrt(x2), start)
            if trial.status == Outcome.CONVERGED:
                z2 = trial.z
                break
            x2 = 0.5 * (x1 + x2)
        if z2 is None:
            break
        pts.append((x2, z2[2 * m + 1] - J, z2))
    raise TravellingRippleError(
        f"travelling_ripple: the amplitude continuation from the flat bed at k = {problem.k:.6g} did not "
        f"reach J = {J:.6g} (last J = {pts[-1][1] + J:.6g} at a1 = {np.sqrt(pts[-1][0]):.4g}); the ripple "
        "is far from onset: raise `n_modes`, give a `guess` (a nearby travelling_ripple), or follow the "
        "branch (saltation branch)."
    )


def solve_without_guess(
    model: SaltationModel,
    k: float,
    n_modes: int,
    mean_height: float,
    residual_tol: float,
    max_iterations: int,
    n_quad: int | None,
    *,
    follow: BranchFollower,
) -> TravellingRipple:
    """Newton at one resolution from the onset continuation, else the branch in J, else a short simulation.

    ``follow`` follows the family in J from the neutral curve (``continue_branch``).
    """
    problem = ComovingProblem(model, k, n_modes, n_quad)
    free = standard_free(problem.M)
    onset_error: TravellingRippleError | None = None
    try:
        z0 = _onset_guess(problem, model.J, mean_height, tol=residual_tol, max_iterations=max_iterations)
        z0[2 * problem.M + 1] = model.J
        out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == Outcome.CONVERGED:
            return out.to_ripple(problem, model, mean_height, residual_tol)
        onset_error = TravellingRippleError(failure_message(model, k, n_modes, out, residual_tol))
    except TravellingRippleError as exc:
        onset_error = exc
    # Far above onset the amplitude continuation's secant in a1^2 misses J: the family in J at
    # this k, followed from the neutral curve by pseudo-arclength continuation (through folds),
    # reaches it as `saltation branch` does (J = 30: 0.06 s at 16 modes, a simulation 5 s).
    from_branch = _branch_guess(model, k, n_modes, mean_height, residual_tol, follow)
    if from_branch is not None:
        return dataclasses.replace(
            from_branch, message=from_branch.message + " (continued in J from the neutral curve at this k)"
        )
    # The branch from the neutral curve need not reach J (it may fold back in J, or the
    # ripple may be far from onset): a short simulation of the full model finds the ripple
    # the dynamics selects at this k, and Newton polishes it.
    sim_guess = _simulation_guess(model, k, n_modes, mean_height)
    if sim_guess is not None:
        z0 = guess_vector(sim_guess, n_modes, mean_height, model.J)
        out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == Outcome.CONVERGED:
            ripple = out.to_ripple(problem, model, mean_height, residual_tol)
            if ripple.a1 > GUESS_SMALL_AMPLITUDE * SIMULATION_GUESS_MIN_AMPLITUDE:
                return dataclasses.replace(ripple, message=ripple.message + " (started from a short simulation)")
    raise TravellingRippleError(
        f"{onset_error} A short simulation at this k (t <= {SIMULATION_GUESS_T_END:g}) did not give a start either."
    )


#: Set while a start is sought by continuation in J: the branch's own first solve (just inside
#: the neutral curve) does not seek one the same way again.
_IN_BRANCH_GUESS: contextvars.ContextVar[bool] = contextvars.ContextVar("in_branch_guess", default=False)


def _branch_guess(
    model: SaltationModel, k: float, n_modes: int, mean_height: float, residual_tol: float, follow: BranchFollower
) -> TravellingRipple | None:
    """The ripple at (J, k) at the end of its family in J from the neutral curve, or None if it does not get there."""
    if _IN_BRANCH_GUESS.get():
        return None
    from .. import linear as lin

    J_n = float(np.ravel(lin.neutral_flux(model, k))[0])
    if not (np.isfinite(J_n) and J_n * 1.01 < model.J):
        return None
    try:
        # the family's first point just inside the neutral curve (continue_branch's START_OFFSET) must
        # come from the onset continuation in ~1 ms; where the bifurcation is subcritical it does not,
        # and the short simulation below is the quicker start
        _onset_guess(ComovingProblem(model.with_flux(J_n * 1.01), k, n_modes), J_n * 1.01, mean_height,
                     tol=residual_tol, max_iterations=NEWTON_MAX_ITERATIONS)  # fmt: skip
    except (TravellingRippleError, LandingPointError, FloatingPointError, ValueError):
        return None
    token = _IN_BRANCH_GUESS.set(True)
    try:
        branch = follow(
            model, parameter="J", k=k, stop=model.J, n_modes=n_modes, mean_height=mean_height, stability=False,
            events=(), residual_tol=residual_tol,
        )  # fmt: skip
    except (SaltationError, ValueError, ArithmeticError):
        return None
    finally:
        _IN_BRANCH_GUESS.reset(token)
    if branch.status != Outcome.REACHED_LIMIT or not branch.ripples or branch.values[-1] != model.J:
        return None  # it folded back, returned to the flat bed, or stopped short
    end = branch.ripples[-1]
    if not end.a1 > FLAT_AMPLITUDE:
        return None
    # the branch's point carries the family's model at J: the caller's model, its message and status
    problem = ComovingProblem(model, k, n_modes)
    z0 = guess_vector(end, n_modes, mean_height, model.J)
    out = newton(problem, z0, standard_free(problem.M), mean_height, tol=residual_tol, max_iterations=20)
    if out.status != Outcome.CONVERGED:
        return None
    return out.to_ripple(problem, model, mean_height, residual_tol)


def _simulation_guess(model: SaltationModel, k: float, n_modes: int, mean_height: float):
    """(coefficients, phase velocity) of a short simulation from a sine, or None if it decays or fails."""
    # loaded on first use: only this last-resort start runs the simulator (whose steady check
    # solves the ripple from the simulated state with saltation._ripple, below both)
    from ..simulation import Resolution, simulate

    init = np.zeros(n_modes, complex)
    init[0] = mean_height
    init[1] = SIMULATION_GUESS_AMPLITUDE / 2.0
    try:
        run = simulate(model, k, t_end=SIMULATION_GUESS_T_END, init=init, resolution=Resolution(n_modes=n_modes))
    except (SaltationError, FloatingPointError):
        return None
    v = run.diagnostics["phase_velocity"]
    if not (run.final_coefficients.size > 1 and abs(run.final_coefficients[1]) > 0 and np.isfinite(v)):
        return None
    return run.final_coefficients, float(v)
