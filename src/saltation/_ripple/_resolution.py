"""The adaptive resolution of a travelling ripple and its error estimate.

A ripple is solved at ``ADAPTIVE_START_MODES`` modes, then again at twice the
modes started from the coarser one, until :func:`resolution_error` of the
coarser solution meets the requested accuracy. Every solve after the first
starts from the previous ripple; the first starts from the caller's guess, or,
without one, from the ``start`` handed in (:func:`saltation.travelling.travelling_ripple`
hands in its search for a start, which may simulate).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable

import numpy as np

from .._status import Outcome
from .._threads import one_blas_thread
from .._validation import check_finite, check_integer, check_positive
from ..diagnostics import DEFAULT_ACCURACY, relative_difference
from ..limits import check_count, check_domain, check_memory, travelling_memory
from ..models import SaltationModel, get_model
from ..models._base import nufft_accuracy, quadrature_size
from ._newton import NEWTON_MAX_ITERATIONS, NEWTON_TOL, solve_from_guess
from ._result import TravellingRipple, set_error_estimator

__all__ = ["RippleStart", "refine", "resolution_error", "solve_ripple"]

#: Modes of the first solve of the adaptive resolution.
ADAPTIVE_START_MODES = 16
#: Default cap on the modes of the adaptive resolution.
ADAPTIVE_MAX_MODES = 512
#: Factor on the coarse-fine difference in :func:`resolution_error`.
ERROR_SAFETY = 4.0
#: Floor of an error estimate (relative): round-off of a1 and v.
ERROR_FLOOR = 1e-13

#: ``start(model, k, n_modes, mean_height, residual_tol, max_iterations, n_quad)``: the ripple at one
#: resolution found without a guess.
RippleStart = Callable[[SaltationModel, float, int, float, float, int, int | None], TravellingRipple]


def _first_solve(
    model: SaltationModel,
    k: float,
    n_modes: int,
    mean_height: float,
    guess,
    residual_tol: float,
    max_iterations: int,
    n_quad: int | None,
    start: RippleStart | None,
) -> TravellingRipple:
    """Newton at one resolution from ``guess``, or without one from ``start``."""
    if guess is not None:
        return solve_from_guess(model, k, n_modes, mean_height, guess, residual_tol, max_iterations, n_quad)
    if start is None:
        raise ValueError(
            "guess must be a TravellingRipple or a tuple (coefficients, phase_velocity) when no start is given, "
            "got None"
        )
    return start(model, k, n_modes, mean_height, residual_tol, max_iterations, n_quad)


def resolution_error(coarse: TravellingRipple, fine: TravellingRipple) -> float:
    """Error estimate of ``coarse`` from the same ripple at a finer resolution ``fine``.

    ``ERROR_SAFETY * max(|da1| / a1, |dv| / max(|v|, 1))``, never below
    ``ERROR_FLOOR`` (round-off) nor the accuracy of the NUFFTs either solve used
    (``nufft_accuracy``). With ``fine`` at twice the modes, the error of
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
    return solve_from_guess(
        ripple.model, ripple.k, n, ripple.mean_height, ripple, NEWTON_TOL, NEWTON_MAX_ITERATIONS, n_quad
    )


@one_blas_thread  # the starts and the Newton solves: small dense products (saltation._threads)
def solve_ripple(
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
    start: RippleStart | None = None,
) -> TravellingRipple:
    """The travelling ripple of wave number ``k``, from ``guess`` or else from ``start``.

    The arguments and the result are those of :func:`saltation.travelling.travelling_ripple`,
    which calls this with its search for a start; ``start`` (see :data:`RippleStart`) gives
    the first solve when there is no ``guess``. With a guess, nothing here simulates.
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
        return _first_solve(model, k, n_modes, mean_height, guess, residual_tol, max_iterations, n_quad, start)
    if n_quad is not None:
        raise ValueError("n_quad needs n_modes: the adaptive resolution sets the quadrature with the modes")
    # The adaptive resolution's last solve uses up to max_modes.
    check_memory(travelling_memory(max_modes), label="max_modes", value=max_modes, what="the travelling-ripple solver")
    n = ADAPTIVE_START_MODES
    coarse = _first_solve(model, k, n, mean_height, guess, residual_tol, max_iterations, None, start)
    while True:
        fine = solve_from_guess(model, k, 2 * n, mean_height, coarse, residual_tol, max_iterations, None)
        err = resolution_error(coarse, fine)
        if err <= tol or 4 * n > max_modes:
            break
        coarse, n = fine, 2 * n
    if err <= tol:
        note = f"; resolved with {n} modes to an estimated relative error {err:.1e} <= tol {tol:.1e}"
    else:
        note = (
            f"; NOT resolved to tol {tol:.1e}: estimated relative error {err:.1e} with {n} modes "
            f"(the most that max_modes = {max_modes} allows with its check at {2 * n}); raise `max_modes` "
            "or loosen `tol`"
        )
    # A solve that misses tol is no success, whatever Newton did: status, success and message agree.
    status = coarse.status if err <= tol or coarse.status != Outcome.CONVERGED else Outcome.UNRESOLVED
    return dataclasses.replace(coarse, status=status, message=coarse.message + note, estimate=err, tol=tol)


def _estimate_error(ripple: TravellingRipple) -> float:
    """:func:`resolution_error` of ``ripple`` against itself at twice the modes."""
    return resolution_error(ripple, refine(ripple))


# the ripple's error_estimate when no adaptive resolution set one
set_error_estimator(_estimate_error)
