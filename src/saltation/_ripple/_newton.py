"""Damped Newton on the comoving problem, and the solve at one resolution from a guess.

The comoving problem (unknowns, residual :math:`\\mathrm{rhs}(C) + i\\kappa v C`
[KBH eq. 8] and its exact Jacobian) is :class:`ComovingProblem` (``_comoving.py``).
Here is the damped Newton iteration on it and :func:`solve_from_guess`, Newton at
one resolution from a given start. Finding a start where none is given (the
onset continuation, the branch from the neutral curve, a short simulation) is
the business of :mod:`saltation.travelling`, above the simulator.
"""

from __future__ import annotations

import numpy as np

from .._errors import SaltationError
from .._status import Outcome
from .._threads import one_blas_thread
from .._validation import check_finite
from ..models import LandingPointError, SaltationModel
from ._comoving import ComovingProblem, NewtonOutcome, pack_unknowns, real_rows, standard_free, unpack_unknowns
from ._result import TravellingRipple

__all__ = ["TravellingRippleError", "failure_message", "guess_vector", "newton", "solve_from_guess"]

#: A converged solution whose fundamental amplitude a1 is below this is the flat bed (c = 0
#: solves the comoving problem for every v), not a ripple: near onset a1 ~ sqrt(J - J_n), so
#: a real ripple this small would need J within 1e-20 of J_n, below double precision.
FLAT_AMPLITUDE = 1e-10
#: Default Newton tolerance on the max-norm of the comoving residual.
NEWTON_TOL = 1e-12
#: Default cap on Newton iterations of one solve.
NEWTON_MAX_ITERATIONS = 20
#: Step halvings tried when a Newton step raises the residual or fails in the landing map.
NEWTON_BACKTRACKS = 6


class TravellingRippleError(SaltationError):
    """Newton's method for a travelling ripple did not converge."""


@one_blas_thread  # the Jacobians and landing sums are small dense products (saltation._threads)
def newton(
    problem: ComovingProblem,
    z0: np.ndarray,
    free: np.ndarray,
    mean_height: float,
    *,
    tol: float,
    max_iterations: int,
) -> NewtonOutcome:
    """Damped Newton on the comoving residual over the unknowns ``free`` of z."""
    z = z0.astype(float, copy=True)
    history: list[float] = []

    def evaluate(zz, guess=None):
        c, v, J = unpack_unknowns(zz, mean_height)
        s = problem.state(c, guess)
        return s, real_rows(problem.residual(s, v, J))

    try:
        s, r = evaluate(z)
    except (LandingPointError, FloatingPointError):
        return NewtonOutcome(z, [float("inf")], Outcome.DIVERGED, None, 0)
    res = float(np.max(np.abs(r)))
    for it in range(max_iterations + 1):
        history.append(res)
        if not np.isfinite(res):
            return NewtonOutcome(z, history, Outcome.DIVERGED, None, it)
        if res <= tol:
            return NewtonOutcome(z, history, Outcome.CONVERGED, s, it)
        if it == max_iterations:
            break
        _c, v, J = unpack_unknowns(z, mean_height)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        jac = real_rows(np.concatenate([d_c, d_v[:, None], d_J[:, None]], axis=1))[:, free]
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return NewtonOutcome(z, history, Outcome.DIVERGED, s, it)
        if not np.all(np.isfinite(step)):
            return NewtonOutcome(z, history, Outcome.DIVERGED, s, it)
        # Backtrack only when the full step fails; near the root it is always taken.
        scale = 1.0
        for _ in range(NEWTON_BACKTRACKS + 1):
            trial = z.copy()
            trial[free] += scale * step
            try:
                s_new, r_new = evaluate(trial, s)
                res_new = float(np.max(np.abs(r_new)))
            except (LandingPointError, FloatingPointError):
                res_new = float("inf")
            if np.isfinite(res_new) and (res_new < res or res_new <= tol or (scale == 1.0 and res_new < 4 * res)):
                break
            scale *= 0.5
        else:
            return NewtonOutcome(z, history, Outcome.DIVERGED, s, it)
        z, s, r, res = trial, s_new, r_new, res_new
    return NewtonOutcome(z, history, Outcome.MAX_ITERATIONS, s, max_iterations)


def _normalise_phase(c: np.ndarray) -> np.ndarray:
    """Shift the profile so that c_1 is real and positive (the phase condition)."""
    c = np.asarray(c, dtype=complex).copy()
    if abs(c[1]) > 0:
        rot = np.exp(-1j * np.angle(c[1]) * np.arange(c.size))
        c *= rot
    c[1] = abs(c[1])
    return c


def _resize(c: np.ndarray, n_modes: int) -> np.ndarray:
    out = np.zeros(n_modes, complex)
    n = min(n_modes, c.size)
    out[:n] = c[:n]
    return out


def guess_vector(guess, n_modes: int, mean_height: float, J: float) -> np.ndarray:
    """Newton's start z from ``guess`` at ``n_modes`` modes: resized, the phase normalised, the mean height set."""
    if isinstance(guess, TravellingRipple):
        c, v = guess.coefficients, guess.phase_velocity
    elif isinstance(guess, tuple) and len(guess) == 2:
        c, v = guess
    else:
        raise TypeError(
            f"guess must be a TravellingRipple or a tuple (coefficients, phase_velocity), got {type(guess).__name__}"
        )
    c = np.asarray(c)
    if c.ndim != 1 or c.size < 2 or c.dtype.kind not in "iufc":
        raise TypeError(
            f"guess coefficients must be a 1D array of at least 2 numbers, got shape {c.shape} of {c.dtype.name}"
        )
    if not np.all(np.isfinite(c)):
        raise ValueError("guess coefficients must be finite")
    if not np.any(np.abs(c[1:]) > 0):
        raise ValueError(
            "guess is the flat bed (coefficients c_1, c_2, ... all zero), which solves the comoving problem for "
            "every phase velocity: give a ripple's coefficients (a TravellingRipple, or c_1 != 0), or no guess"
        )
    c = _normalise_phase(_resize(c.astype(complex), n_modes))
    c[0] = mean_height
    return pack_unknowns(c, check_finite("guess phase velocity", v), J)


def failure_message(model: SaltationModel, k: float, n_modes: int, out: NewtonOutcome, tol: float) -> str:
    """Why Newton did not converge, with its residual history and what to change."""
    hist = ", ".join(f"{h:.2e}" for h in out.history[:12])
    return (
        f"travelling_ripple: Newton for the {model.label} ripple at J = {model.J:.6g}, k = {k:.6g} "
        f"with n_modes = {n_modes} did not reach residual {tol:.1e} ({out.status.name.lower()}; "
        f"residual history {hist}). Move `J` closer to onset, raise `n_modes`, give a `guess` "
        "(a nearby travelling_ripple), or follow the family with continue_branch."
    )


def solve_from_guess(
    model: SaltationModel,
    k: float,
    n_modes: int,
    mean_height: float,
    guess,
    residual_tol: float,
    max_iterations: int,
    n_quad: int | None,
) -> TravellingRipple:
    """Newton at one resolution from ``guess`` (a TravellingRipple or ``(coefficients, phase_velocity)``)."""
    problem = ComovingProblem(model, k, n_modes, n_quad)
    free = standard_free(problem.M)
    z0 = guess_vector(guess, n_modes, mean_height, model.J)
    out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
    if out.status != Outcome.CONVERGED:
        raise TravellingRippleError(failure_message(model, k, n_modes, out, residual_tol))
    ripple = out.to_ripple(problem, model, mean_height, residual_tol)
    if not ripple.a1 > FLAT_AMPLITUDE:
        raise TravellingRippleError(
            f"travelling_ripple: Newton from the guess converged to the flat bed (a1 = {ripple.a1:.2g}) at "
            f"J = {model.J:.6g}, k = {k:.6g}, not to a ripple: give a guess closer to the ripple (a nearby "
            "travelling_ripple), or no guess"
        )
    return ripple
