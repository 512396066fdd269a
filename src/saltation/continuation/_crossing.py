"""A sign change of a scalar function between two parameter values, with its error.

Where a quantity is the root of a function of one parameter that is not a
solution curve (the linear phase velocity of the fastest mode, a phase velocity
measured by time integration, the drift of the fastest mode's ripple in J), its
root between two values of opposite sign is the edge of the band where the
function has the sign of the first end: :func:`band_edges` on the two-point scan,
the one bracketed root of the program, with its bound on the error.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from ._band_edges import ROOT_RTOL, band_edges

__all__ = ["Crossing", "crossing"]


@dataclass(frozen=True)
class Crossing:
    """Where a function changes sign: ``value``, with ``|value - root| <= error``."""

    value: float
    error: float


def crossing(
    f: Callable[[float], float],
    a: float,
    b: float,
    *,
    xtol: float,
    rtol: float = ROOT_RTOL,
    fa: float | None = None,
    fb: float | None = None,
) -> Crossing:
    """The root of ``f`` between ``a`` and ``b``, where it has opposite signs.

    Parameters
    ----------
    f : callable
        The function; called only inside the bracket (and at its ends when their values are not given).
    a, b : float
        The bracket, in either order.
    xtol, rtol : float
        Absolute and relative tolerance of the root.
    fa, fb : float, optional
        ``f(a)`` and ``f(b)`` where the caller has them.

    Raises
    ------
    ValueError
        If ``f`` has the same sign at both ends.
    """
    fa = f(a) if fa is None else fa
    fb = f(b) if fb is None else fb
    if fa == 0.0:
        return Crossing(float(a), 0.0)
    if fb == 0.0:
        return Crossing(float(b), 0.0)
    if (fa < 0) == (fb < 0):
        raise ValueError(f"no sign change between {a!r} (f = {fa!r}) and {b!r} (f = {fb!r})")
    (lo, f_lo), (hi, f_hi) = sorted(((float(a), fa), (float(b), fb)))
    # the band where sign * f < 0 starts at lo and ends at the root
    sign = 1.0 if f_lo < 0 else -1.0
    edges = band_edges(lambda x: sign * f(x), [lo, hi], [sign * f_lo, sign * f_hi], xtol=xtol, rtol=rtol, around=0)
    assert edges is not None  # sign * f_lo < 0 by construction
    return Crossing(edges.k_high, edges.k_high_error)
