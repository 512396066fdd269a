r"""The exact long-wave (Eckhaus) coefficient of a travelling ripple's neutral modes.

At Bloch wave number :math:`\mu \to 0` the translation (phase) and mean-height modes
of :math:`B(\mu)` (:mod:`saltation.travelling._bloch`) leave 0 as
:math:`\lambda = \nu\mu + \lambda_2\mu^2 + O(\mu^3)`, :math:`\nu` imaginary (a speed).
The long waves are stable iff :math:`\mathrm{Re}\,\lambda_2 < 0` on both branches:
the exact limit of the scaled growth rate :math:`\mathrm{Re}\,\lambda/\mu^2`, whose
numerical evaluation at small mu loses its digits to round-off (they fall as
:math:`\epsilon/\mu^2`) before its :math:`O(\mu^2)` correction is small. Perturbation
theory of the Taylor coefficients of :math:`B(\mu)` gives it directly
(:meth:`BlochOperator.long_wave`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._ripple import TravellingRipple
from ._bloch import TAYLOR_RADIUS, BlochOperator, long_wave_rate
from ._solve import travelling_ripple

__all__ = ["LongWave", "long_wave_growth"]


@dataclass(frozen=True)
class LongWave:
    """The neutral modes' expansion :math:`\\lambda = \\nu\\mu + \\lambda_2\\mu^2` at one ripple.

    Attributes
    ----------
    nu : ndarray
        The two first-order coefficients (imaginary: the modes' speeds in the comoving frame).
    lambda2 : ndarray
        The two second-order coefficients, in the order of ``nu``.
    growth : float
        max Re lambda2: negative iff the long waves are stable (units of D/L0^2 per (L0 mu)^2).
    error : float
        Bound on ``growth``'s error: its change when the ripple's modes and the Bloch
        modes are doubled, plus the Taylor coefficients' round-off.
    n_modes : int
        The ripple's modes (the Bloch operator has ``n_modes - 1`` per sign).
    """

    nu: np.ndarray
    lambda2: np.ndarray
    growth: float
    error: float
    n_modes: int


def long_wave_growth(ripple: TravellingRipple, *, double: bool = True) -> LongWave:
    """Exact long-wave coefficient Re lambda2 of ``ripple``'s phase and mean modes, with its error.

    Parameters
    ----------
    ripple : TravellingRipple
        A converged ripple; the Bloch operator uses its ``n_modes - 1`` modes per sign.
    double : bool
        Estimate the truncation error by solving the ripple again at twice the modes
        (and the Bloch operator with them); otherwise ``error`` holds the Taylor
        coefficients' round-off only.

    Returns
    -------
    LongWave
    """
    if not isinstance(ripple, TravellingRipple):
        raise TypeError(f"ripple must be a TravellingRipple, got {type(ripple).__name__}")
    op = BlochOperator(ripple, ripple.n_modes - 1)
    nu, lam2, _ = op.long_wave(TAYLOR_RADIUS * ripple.k)
    growth, error = long_wave_rate(op, ripple.k)
    if double:
        fine = travelling_ripple(ripple.model, ripple.k, n_modes=2 * ripple.n_modes, guess=ripple)
        fine_growth, fine_error = long_wave_rate(BlochOperator(fine, fine.n_modes - 1), fine.k)
        error += abs(fine_growth - growth) + fine_error
    return LongWave(nu=nu, lambda2=lam2, growth=growth, error=error, n_modes=ripple.n_modes)
