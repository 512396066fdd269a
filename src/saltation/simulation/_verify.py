"""Checking a simulated steady state against the travelling ripple of the same discretisation.

A steady ripple of the spectral simulator is a fixed point of its semi-discrete
equations in the co-moving frame, and so a travelling ripple
(:func:`saltation.travelling.travelling_ripple`) of the same modes and quadrature.
Newton's method started from the simulated state finds that fixed point in a
few iterations, which gives two honest numbers:

* the **time error**: how far the simulated state still is from the fixed point
  it approaches (measured, not estimated);
* the **truncation error** of the fixed point: :func:`saltation.travelling.resolution_error`
  against the same ripple at twice the modes.

A state with several ripples per period is reduced to one ripple of the
dominant wave number first (coefficients ``c_0, c_m, c_2m, ...``), so the check
costs a one-wavelength Newton solve whatever the domain.

The Newton solve is a function handed in (``solve``); by default it is the
travelling-ripple solver from a given start (``saltation._ripple.solve_ripple``,
what :func:`saltation.travelling.travelling_ripple` calls once it has a start).
That solver sits below the simulator and never simulates: the check always hands
it the simulated state as the start. The search for a start without one, which may
simulate, stays in :mod:`saltation.travelling`, above the simulator.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._ripple import TravellingRipple, solve_ripple
from ..diagnostics import relative_difference
from ..models import SaltationModel

#: ``solve(model, k, **keywords)``: a travelling ripple with ``a1``, ``phase_velocity`` and
#: ``error_estimate``; the keywords are those of :func:`saltation.travelling.travelling_ripple`.
RippleSolver = Callable[..., Any]

__all__ = ["SteadyCheck", "check_steady", "dominant_mode"]

#: Factor on the time error in :attr:`SteadyCheck.error_estimate`. The error against
#: the exact ripple is at most the time error plus the distance of the fixed point
#: from the exact ripple (triangle inequality); the truncation error bounds the
#: latter down to the round-off of the fixed points, which Newton knows only to its
#: residual tolerance (near onset, where the amplitude mode is weakly damped, up to
#: a few 1e-13 of a1, with some CPUs and BLAS above ``ERROR_FLOOR``). Doubling the time error
#: covers that round-off whenever the time error exceeds it, and keeps the estimate
#: within about twice the error where the time error dominates.
TIME_ERROR_SAFETY = 2.0


def dominant_mode(coefficients: np.ndarray) -> int:
    """Index ``m >= 1`` of the largest coefficient: the ripple's fundamental in the domain."""
    c = np.abs(np.asarray(coefficients)[1:])
    return int(np.argmax(c)) + 1 if c.size else 1


@dataclass(frozen=True)
class SteadyCheck:
    """Outcome of :func:`check_steady`.

    Attributes
    ----------
    ripple : TravellingRipple or None
        The fixed point (one wavelength of wave number ``k``), or None if none was found.
    fundamental : int
        Ripples per period of the domain (the dominant mode).
    k : float
        The ripple's wave number (1/L0).
    time_error : float
        Relative distance of the simulated a1 and v from the fixed point's; for a
        state that is not yet one ripple per ``L / fundamental``, the relative size
        of the other modes.
    truncation_error : float
        Error estimate of the fixed point (NaN without one), computed when first
        asked for (it solves the ripple again at twice the modes).
    reason : str
        Why there is no ripple, else "".
    """

    ripple: TravellingRipple | None
    fundamental: int
    k: float
    time_error: float
    reason: str = ""

    @property
    def truncation_error(self) -> float:
        return math.nan if self.ripple is None else float(self.ripple.error_estimate)

    @property
    def single_ripple(self) -> bool:
        return self.reason == "" or self.ripple is not None

    @property
    def error_estimate(self) -> float:
        """``TIME_ERROR_SAFETY * time_error + truncation_error`` (relative, a1 and v)."""
        return TIME_ERROR_SAFETY * self.time_error + self.truncation_error


def check_steady(
    model: SaltationModel,
    coefficients: np.ndarray,
    length: float,
    phase_velocity: float,
    *,
    n_quad: int | None = None,
    tol: float,
    resolved_reference: bool = False,
    solve: RippleSolver | None = None,
) -> SteadyCheck:
    """Compare a simulated state with the travelling ripple it approaches.

    Parameters
    ----------
    model : SaltationModel
    coefficients : complex array
        The simulated state (lab frame).
    length : float
        Period of the domain (L0).
    phase_velocity : float
        Simulated drift velocity (D/L0).
    n_quad : int, optional
        Quadrature points of the simulation (the fixed point uses the same rule).
    tol : float
        Requested accuracy; below it the off-period modes count as decayed.
    resolved_reference : bool
        Compare with the ripple resolved to ``tol`` by the adaptive solver
        instead of the fixed point of the same modes (for a scheme whose steady
        state is not that fixed point, such as the paper's finite differences):
        ``time_error`` is then the scheme's whole error.
    solve : callable, optional
        The fixed-point solver, called as
        ``solve(model, k, guess=..., mean_height=..., tol=...)`` (resolved reference) or
        ``solve(model, k, n_modes=..., guess=..., n_quad=..., mean_height=...)``; default
        the travelling-ripple solver from that guess (what
        :func:`saltation.travelling.travelling_ripple` runs with a guess).
    """
    c = np.asarray(coefficients, dtype=complex)
    m = dominant_mode(c)
    k = 2.0 * np.pi * m / length
    amplitude = abs(c[m])
    other = np.abs(np.delete(c[1:], np.arange(m - 1, c.size - 1, m)))
    off = float(other.max()) / amplitude if other.size and amplitude > 0 else 0.0
    if not off <= tol:
        return SteadyCheck(None, m, k, off, f"modes off the {m}-ripple pattern still at {off:.2g} of it")
    reduced = c[::m]
    a1 = 2.0 * abs(reduced[1])
    guess = (reduced, float(phase_velocity))
    h0 = float(reduced[0].real)
    if solve is None:
        solve = solve_ripple
    try:
        if resolved_reference:
            ripple = solve(model, k, guess=guess, tol=tol, mean_height=h0)
        else:
            nq = n_quad // m if n_quad is not None and n_quad % m == 0 else None
            ripple = solve(model, k, n_modes=reduced.size, guess=guess, n_quad=nq, mean_height=h0)
    except (SaltationError, FloatingPointError) as exc:
        return SteadyCheck(None, m, k, math.nan, f"Newton from the simulated state failed ({exc})")
    time_error = relative_difference(a1, phase_velocity, ripple.a1, ripple.phase_velocity)
    return SteadyCheck(ripple, m, k, time_error)
