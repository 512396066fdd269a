"""The travelling ripple of the full model, the public entry point of its solver."""

from __future__ import annotations

import functools

import numpy as np

from .._ripple import ADAPTIVE_MAX_MODES, NEWTON_MAX_ITERATIONS, NEWTON_TOL, TravellingRipple, solve_ripple
from ..diagnostics import DEFAULT_ACCURACY
from ..models import SaltationModel
from ._continuation import continue_branch
from ._start import solve_without_guess

__all__ = ["travelling_ripple"]

#: The first solve without a guess: the onset continuation, else the family in J from the neutral
#: curve (followed by continue_branch), else a short simulation.
_START = functools.partial(solve_without_guess, follow=continue_branch)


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
    return solve_ripple(
        model, k, J=J, n_modes=n_modes, tol=tol, max_modes=max_modes, mean_height=mean_height, guess=guess,
        residual_tol=residual_tol, max_iterations=max_iterations, n_quad=n_quad, start=_START,
    )  # fmt: skip
