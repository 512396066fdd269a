"""Edges of a band in one parameter: a scan brackets the sign changes, a bracketed root polishes each.

A band is where a scalar function of the parameter is negative (a scaled growth
rate for a band of stable ripples, minus a squared amplitude for a band of
existence). Every band edge of the program is found here, by the same two steps:

1. the caller evaluates the function (or only its sign) on a scan of the
   parameter, in whatever order its solves need (each ripple from its neighbour);
2. each edge of the band is the root of the function between the last scan point
   inside and the first outside, found by Brent's method, whose bracket gives the
   root's error.

An edge that the scan does not cross (the band reaches the scan's end) is the
limit handed in for that side, with the distance to the last scanned point as its
error (the edge lies between them), or the scan's end itself if no limit is given.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass

import numpy as np
from scipy import optimize

__all__ = ["BandEdges", "ROOT_RTOL", "band_edges", "root_error"]

#: Relative tolerance of the bracketed root: a few ulps (scipy's brentq floor is 4 eps).
ROOT_RTOL = 4 * float(np.finfo(float).eps)


@dataclass(frozen=True)
class BandEdges:
    """A band ``k_low < k < k_high`` with a bound on each edge's error.

    Unpacks and indexes as the pair ``(k_low, k_high)``.

    Attributes
    ----------
    k_low, k_high : float
        The edges.
    k_low_error, k_high_error : float
        Bounds on ``|edge - true edge|`` of the function handed in: Brent's final
        bracket, or the distance to the last scanned point where the band reaches
        the scan's end.
    """

    k_low: float
    k_high: float
    k_low_error: float
    k_high_error: float

    def __iter__(self) -> Iterator[float]:
        return iter((self.k_low, self.k_high))

    def __getitem__(self, index: int) -> float:
        return (self.k_low, self.k_high)[index]

    def __len__(self) -> int:
        return 2

    @property
    def errors(self) -> tuple[float, float]:
        return self.k_low_error, self.k_high_error


def root_error(x: float, xtol: float, rtol: float = ROOT_RTOL) -> float:
    """Bound on the error of a root returned by :func:`scipy.optimize.brentq` at ``xtol``, ``rtol``.

    Brent's method stops when the bracket around its iterate is shorter than
    ``xtol + rtol |x|``; the root lies in that bracket.
    """
    return float(xtol + rtol * abs(x))


def band_edges(
    f: Callable[[float], float],
    ks: Sequence[float] | np.ndarray,
    values: Sequence[float] | np.ndarray,
    *,
    xtol: float,
    rtol: float = ROOT_RTOL,
    around: int | None = None,
    limits: tuple[float, float] | None = None,
) -> BandEdges | None:
    """The band where ``f < 0``, from its values on a scan and a bracketed root at each edge.

    Parameters
    ----------
    f : callable
        The function of the parameter; called only inside the two brackets.
    ks : array
        The scan, increasing.
    values : array
        ``f`` (or a number of the same sign) at each scan point.
    xtol, rtol : float
        Absolute and relative tolerance of each root.
    around : int, optional
        The band is the run of negative values that contains this scan point
        (``None`` if ``f`` is not negative there); by default it runs from the
        first negative value to the last.
    limits : (float, float), optional
        Where the band ends on each side when the scan stays inside up to its end
        (e.g. the edges of the existence band, which the scan stays short of).

    Returns
    -------
    BandEdges or None
        None if no scanned value is negative.
    """
    ks = np.asarray(ks, dtype=float)
    values = np.asarray(values, dtype=float)
    if ks.shape != values.shape or ks.ndim != 1 or ks.size < 2:
        raise ValueError(f"ks and values must be 1D of one length >= 2, got shapes {ks.shape} and {values.shape}")
    inside = values < 0
    if around is None:
        run = np.flatnonzero(inside)
        if run.size == 0:
            return None
        first, last = int(run[0]), int(run[-1])
    else:
        if not inside[around]:
            return None
        first = last = int(around)
        while first > 0 and inside[first - 1]:
            first -= 1
        while last < ks.size - 1 and inside[last + 1]:
            last += 1
    edges: list[float] = []
    errors: list[float] = []
    for side, (out, ins) in enumerate(((first - 1, first), (last + 1, last))):
        if out < 0 or out >= ks.size:
            end = float(ks[ins]) if limits is None else float(limits[side])
            edges.append(end)
            errors.append(abs(end - float(ks[ins])))
            continue
        a, b = sorted((float(ks[out]), float(ks[ins])))
        root = float(optimize.brentq(f, a, b, xtol=xtol, rtol=rtol))
        edges.append(root)
        errors.append(root_error(root, xtol, rtol))
    return BandEdges(edges[0], edges[1], errors[0], errors[1])
