"""Newton solver for travelling ripples :math:`h = H(x - vt)` of the full model.

The comoving problem (unknowns, residual :math:`\\mathrm{rhs}(C) + i\\kappa v C`
[KBH eq. 8] and its exact Jacobian) is :class:`~saltation.travelling.ComovingProblem`
(``_comoving.py``); here is the damped Newton iteration on it, its starts (a
short continuation in amplitude from the flat bed's linear mode, then a short
simulation), and the adaptive resolution of :func:`travelling_ripple`.
"""

from __future__ import annotations

import contextvars
import dataclasses

import numpy as np

from .._errors import SaltationError
from .._validation import check_finite, check_integer, check_positive
from ..diagnostics import DEFAULT_ACCURACY, relative_difference
from ..limits import check_count, check_domain, check_memory, travelling_memory
from ..models import LandingPointError, SaltationModel, get_model, nufft_accuracy, quadrature_size
from ._comoving import (
    ComovingProblem,
    NewtonOutcome,
    amplitude_free,
    pack_unknowns,
    real_rows,
    standard_free,
    unpack_unknowns,
)
from ._result import NewtonStatus, TravellingRipple

__all__ = [
    "TravellingRippleError",
    "newton",
    "refine",
    "resolution_error",
    "travelling_ripple",
]

#: Modes of the first solve of the adaptive resolution.
ADAPTIVE_START_MODES = 16
#: Default cap on the modes of the adaptive resolution.
ADAPTIVE_MAX_MODES = 512
#: Factor on the coarse-fine difference in :func:`resolution_error`.
ERROR_SAFETY = 4.0
#: Floor of an error estimate (relative): round-off of a1 and v.
ERROR_FLOOR = 1e-13
#: Initial amplitude and duration (units of L0^2/D) of the short simulation that
#: gives Newton a start when the onset continuation does not reach J.
SIMULATION_GUESS_AMPLITUDE = 0.1
SIMULATION_GUESS_T_END = 200.0
#: A simulated start that decayed below this fraction of GUESS_SMALL_AMPLITUDE is the flat bed, not a ripple.
SIMULATION_GUESS_MIN_AMPLITUDE = 1e-3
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
#: Fundamental amplitude of the first solve of the amplitude continuation (units of L0/b).
GUESS_SMALL_AMPLITUDE = 1e-2
#: Secant steps in a1^2 of the amplitude continuation towards the target flux.
GUESS_MAX_STEPS = 30
#: The amplitude continuation stops when |J(a1) - J| is below this times |J - J_n|.
GUESS_FLUX_RTOL = 1e-3


class TravellingRippleError(SaltationError):
    """Newton's method for a travelling ripple did not converge."""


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
        return NewtonOutcome(z, [float("inf")], NewtonStatus.DIVERGED, None, 0)
    res = float(np.max(np.abs(r)))
    for it in range(max_iterations + 1):
        history.append(res)
        if not np.isfinite(res):
            return NewtonOutcome(z, history, NewtonStatus.DIVERGED, None, it)
        if res <= tol:
            return NewtonOutcome(z, history, NewtonStatus.CONVERGED, s, it)
        if it == max_iterations:
            break
        _c, v, J = unpack_unknowns(z, mean_height)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        jac = real_rows(np.concatenate([d_c, d_v[:, None], d_J[:, None]], axis=1))[:, free]
        try:
            step = np.linalg.solve(jac, -r)
        except np.linalg.LinAlgError:
            return NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
        if not np.all(np.isfinite(step)):
            return NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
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
            return NewtonOutcome(z, history, NewtonStatus.DIVERGED, s, it)
        z, s, r, res = trial, s_new, r_new, res_new
    return NewtonOutcome(z, history, NewtonStatus.MAX_ITERATIONS, s, max_iterations)


# ------------------------------------------------------------------ guesses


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
    if out.status != NewtonStatus.CONVERGED:
        raise TravellingRippleError(
            f"travelling_ripple: no small-amplitude ripple at k = {problem.k:.6g} (Newton with a1 = "
            f"{GUESS_SMALL_AMPLITUDE:g} and free J stalled at residual {out.history[-1]:.3g}); "
            "raise --modes (n_modes) or give a guess (API)."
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
                "(k outside the existence band); choose --k inside the band or give a guess (API)."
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
            if trial.status == NewtonStatus.CONVERGED:
                z2 = trial.z
                break
            x2 = 0.5 * (x1 + x2)
        if z2 is None:
            break
        pts.append((x2, z2[2 * m + 1] - J, z2))
    raise TravellingRippleError(
        f"travelling_ripple: the amplitude continuation from the flat bed at k = {problem.k:.6g} did not "
        f"reach J = {J:.6g} (last J = {pts[-1][1] + J:.6g} at a1 = {np.sqrt(pts[-1][0]):.4g}); the ripple "
        "is far from onset: raise --modes, give a guess (API: a nearby travelling_ripple), or follow the "
        "branch (saltation branch)."
    )


def _guess_vector(guess, n_modes: int, mean_height: float, J: float) -> np.ndarray:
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


def _failure_message(model: SaltationModel, k: float, n_modes: int, out: NewtonOutcome, tol: float) -> str:
    hist = ", ".join(f"{h:.2e}" for h in out.history[:12])
    return (
        f"travelling_ripple: Newton for the {model.label} ripple at J = {model.J:.6g}, k = {k:.6g} "
        f"with n_modes = {n_modes} did not reach residual {tol:.1e} ({out.status.name.lower()}; "
        f"residual history {hist}). Move --J closer to onset, raise --modes, give a guess "
        "(a nearby travelling_ripple), or follow the family with continue_branch."
    )


def _solve_fixed(
    model: SaltationModel,
    k: float,
    n_modes: int,
    mean_height: float,
    guess,
    residual_tol: float,
    max_iterations: int,
    n_quad: int | None,
) -> TravellingRipple:
    """Newton at one resolution, from ``guess`` or from the onset continuation (then a short simulation)."""
    problem = ComovingProblem(model, k, n_modes, n_quad)
    free = standard_free(problem.M)
    if guess is not None:
        z0 = _guess_vector(guess, n_modes, mean_height, model.J)
        out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status != NewtonStatus.CONVERGED:
            raise TravellingRippleError(_failure_message(model, k, n_modes, out, residual_tol))
        ripple = out.to_ripple(problem, model, mean_height, residual_tol)
        if not ripple.a1 > FLAT_AMPLITUDE:
            raise TravellingRippleError(
                f"travelling_ripple: Newton from the guess converged to the flat bed (a1 = {ripple.a1:.2g}) at "
                f"J = {model.J:.6g}, k = {k:.6g}, not to a ripple: give a guess closer to the ripple (a nearby "
                "travelling_ripple), or no guess"
            )
        return ripple
    onset_error: TravellingRippleError | None = None
    try:
        z0 = _onset_guess(problem, model.J, mean_height, tol=residual_tol, max_iterations=max_iterations)
        z0[2 * problem.M + 1] = model.J
        out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == NewtonStatus.CONVERGED:
            return out.to_ripple(problem, model, mean_height, residual_tol)
        onset_error = TravellingRippleError(_failure_message(model, k, n_modes, out, residual_tol))
    except TravellingRippleError as exc:
        onset_error = exc
    # Far above onset the amplitude continuation's secant in a1^2 misses J: the family in J at
    # this k, followed from the neutral curve by pseudo-arclength continuation (through folds),
    # reaches it as `saltation branch` does (J = 30: 0.06 s at 16 modes, a simulation 5 s).
    from_branch = _branch_guess(model, k, n_modes, mean_height, residual_tol)
    if from_branch is not None:
        return dataclasses.replace(
            from_branch, message=from_branch.message + " (continued in J from the neutral curve at this k)"
        )
    # The branch from the neutral curve need not reach J (it may fold back in J, or the
    # ripple may be far from onset): a short simulation of the full model finds the ripple
    # the dynamics selects at this k, and Newton polishes it.
    sim_guess = _simulation_guess(model, k, n_modes, mean_height)
    if sim_guess is not None:
        z0 = _guess_vector(sim_guess, n_modes, mean_height, model.J)
        out = newton(problem, z0, free, mean_height, tol=residual_tol, max_iterations=max_iterations)
        if out.status == NewtonStatus.CONVERGED:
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
    model: SaltationModel, k: float, n_modes: int, mean_height: float, residual_tol: float
) -> TravellingRipple | None:
    """The ripple at (J, k) at the end of its family in J from the neutral curve, or None if it does not get there."""
    if _IN_BRANCH_GUESS.get():
        return None
    from .. import linear as lin
    from ._branch import BranchStatus
    from ._continuation import continue_branch  # it imports this module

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
        branch = continue_branch(
            model, parameter="J", k=k, stop=model.J, n_modes=n_modes, mean_height=mean_height, stability=False,
            events=(), residual_tol=residual_tol,
        )  # fmt: skip
    except (SaltationError, ValueError, ArithmeticError):
        return None
    finally:
        _IN_BRANCH_GUESS.reset(token)
    if branch.status != BranchStatus.REACHED_LIMIT or not branch.ripples or branch.values[-1] != model.J:
        return None  # it folded back, returned to the flat bed, or stopped short
    end = branch.ripples[-1]
    if not end.a1 > FLAT_AMPLITUDE:
        return None
    # the branch's point carries the family's model at J: the caller's model, its message and status
    problem = ComovingProblem(model, k, n_modes)
    z0 = _guess_vector(end, n_modes, mean_height, model.J)
    out = newton(problem, z0, standard_free(problem.M), mean_height, tol=residual_tol, max_iterations=20)
    if out.status != NewtonStatus.CONVERGED:
        return None
    return out.to_ripple(problem, model, mean_height, residual_tol)


def _simulation_guess(model: SaltationModel, k: float, n_modes: int, mean_height: float):
    """(coefficients, phase velocity) of a short simulation from a sine, or None if it decays or fails."""
    # inside the function: the simulator imports travelling_ripple for its steady check (from a guess)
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


def resolution_error(coarse: TravellingRipple, fine: TravellingRipple) -> float:
    """Error estimate of ``coarse`` from the same ripple at a finer resolution ``fine``.

    ``ERROR_SAFETY * max(|da1| / a1, |dv| / max(|v|, 1))``, never below
    ``ERROR_FLOOR`` (round-off) nor the accuracy of the NUFFTs either solve used
    (:func:`saltation.models.nufft_accuracy`). With ``fine`` at twice the modes, the error of
    ``coarse`` is ``|da1|`` to within a factor ``1 - 2^-p`` for convergence of any
    order ``p >= 1`` (spectral for smooth ripples, algebraic beyond a fold), so
    the estimate bounds it with room to spare (tests/test_adaptive.py checks it
    against a run at four times the modes).
    """
    difference = relative_difference(coarse.a1, coarse.phase_velocity, fine.a1, fine.phase_velocity)
    floor = max(ERROR_FLOOR, nufft_accuracy(coarse.n_modes), nufft_accuracy(fine.n_modes))
    return float(max(ERROR_SAFETY * difference, floor))


def refine(ripple: TravellingRipple, n_modes: int | None = None) -> TravellingRipple:
    """The same ripple solved at ``n_modes`` (default twice its modes), started from it."""
    if not isinstance(ripple, TravellingRipple):
        raise TypeError(f"ripple must be a TravellingRipple, got {type(ripple).__name__}")
    n = 2 * ripple.n_modes if n_modes is None else check_integer("n_modes", n_modes, minimum=3)
    check_memory(travelling_memory(n), label="n_modes", value=n, what="the travelling-ripple solver")
    n_quad = None if ripple.n_quad in (0, quadrature_size(ripple.n_modes)) else 2 * ripple.n_quad
    return _solve_fixed(
        ripple.model, ripple.k, n, ripple.mean_height, ripple, NEWTON_TOL, NEWTON_MAX_ITERATIONS, n_quad
    )


def travelling_ripple(
    model: str | SaltationModel,
    k: float,
    *,
    J: float | None = None,
    n_modes: int | None = None,
    tol: float = DEFAULT_ACCURACY,
    max_modes: int = ADAPTIVE_MAX_MODES,
    mean_height: float = 0.0,
    guess: TravellingRipple | tuple[np.ndarray, float] | None = None,
    residual_tol: float = NEWTON_TOL,
    max_iterations: int = NEWTON_MAX_ITERATIONS,
    n_quad: int | None = None,
) -> TravellingRipple:
    """The travelling ripple of wave number ``k`` of the full model [KBH eq. 8].

    Solves :math:`\\mathrm{rhs}(C) + i\\kappa_m v C_m = 0` for the coefficients C and
    the phase velocity v by Newton's method with the exact Jacobian, the mean
    height fixed and the phase fixed by Im C_1 = 0.

    The resolution is adaptive: from ``ADAPTIVE_START_MODES`` modes, the ripple is
    solved again at twice the modes (started from the coarser one), and the
    modes are doubled until :func:`resolution_error` of the coarser solution is
    at most ``tol``; the coarser solution is returned with that
    ``error_estimate`` (so the estimate is sharp, not a bound on a better
    answer). ``n_modes`` forces the size (the estimate is then computed when
    first asked for).

    Parameters
    ----------
    model : SaltationModel or name
        Saltation relation with its flux J (a name needs ``J``).
    k : float
        Ripple wave number (1/L0), > 0; the period is 2 pi / k.
    J : float, optional
        Flux; replaces the model's.
    n_modes : int, optional
        Force this many coefficients c_0..c_{n_modes-1} (>= 3); default adaptive.
    tol : float
        Requested relative accuracy of a1 and v (see :func:`resolution_error`).
    max_modes : int
        Most modes the adaptive resolution may use.
    mean_height : float
        Mean height C_0 (units of L0/b); irrelevant for the symmetric relation.
    guess : TravellingRipple or (coefficients, phase_velocity), optional
        Newton's start (any number of modes; phase normalised). By default a
        short continuation in amplitude from the flat bed's linear mode, and if
        that does not reach J, a short simulation at this k.
    residual_tol : float
        Max-norm of the residual at which Newton stops.
    max_iterations : int
        Newton iterations before giving up.
    n_quad : int, optional
        Quadrature points in xi (only with ``n_modes``).

    Returns
    -------
    TravellingRipple
        With ``n_modes`` and ``error_estimate``; its message says whether ``tol`` was met.

    Raises
    ------
    TravellingRippleError
        If Newton does not converge; the message gives the residual history.
    """
    model = get_model(model, J) if (J is not None or not isinstance(model, SaltationModel)) else model
    k = check_positive("k", k)
    mean_height = check_finite("mean_height", mean_height)
    tol = check_domain("tol", tol)  # below TOL_MIN no error estimate can meet it
    residual_tol = check_positive("residual_tol", residual_tol)
    max_iterations = check_count("max_iterations", max_iterations)
    max_modes = check_integer("max_modes", max_modes, minimum=2 * ADAPTIVE_START_MODES)
    if n_modes is not None:
        n_modes = check_integer("n_modes", n_modes, minimum=3)
        need = travelling_memory(n_modes)
        if n_quad is not None:
            # the phase matrices and the landing directions grow with the quadrature points (4 n_modes by default)
            n_quad = check_integer("n_quad", n_quad, minimum=2 * n_modes)
            need *= max(1.0, n_quad / quadrature_size(n_modes))
            check_memory(need, label="n_quad", value=n_quad, what="the travelling-ripple solver")
        check_memory(need, label="n_modes", value=n_modes, what="the travelling-ripple solver")
        return _solve_fixed(model, k, n_modes, mean_height, guess, residual_tol, max_iterations, n_quad)
    if n_quad is not None:
        raise ValueError("n_quad needs n_modes: the adaptive resolution sets the quadrature with the modes")
    # The adaptive resolution's last solve uses up to max_modes.
    check_memory(travelling_memory(max_modes), label="max_modes", value=max_modes, what="the travelling-ripple solver")
    n = ADAPTIVE_START_MODES
    coarse = _solve_fixed(model, k, n, mean_height, guess, residual_tol, max_iterations, None)
    while True:
        fine = _solve_fixed(model, k, 2 * n, mean_height, coarse, residual_tol, max_iterations, None)
        err = resolution_error(coarse, fine)
        if err <= tol or 4 * n > max_modes:
            break
        coarse, n = fine, 2 * n
    if err <= tol:
        note = f"; resolved with {n} modes to an estimated relative error {err:.1e} <= tol {tol:.1e}"
    else:
        note = (
            f"; NOT resolved to tol {tol:.1e}: estimated relative error {err:.1e} with {n} modes "
            f"(the most that max_modes = {max_modes} allows with its check at {2 * n}); raise --max-modes "
            "or loosen --tol"
        )
    # A solve that misses tol is no success, whatever Newton did: status, success and message agree.
    status = coarse.status if err <= tol or coarse.status != NewtonStatus.CONVERGED else NewtonStatus.UNRESOLVED
    return dataclasses.replace(coarse, status=status, message=coarse.message + note, estimate=err, tol=tol)
