"""Phase slips: where and when a crest is created or annihilated.

The crest count of a bed is the winding number of its envelope
(:func:`saltation.dynamics.winding_number`); it changes only where the local
amplitude passes through zero, a point in space-time (a phase slip). Between
two samples whose crest counts differ by ``dN`` there were ``|dN|`` net slips
(a creation and an annihilation in the same interval cancel; sample finely
enough to separate them). Each is placed at one of the ``|dN|`` deepest minima
of the amplitude on the sample nearer the event, refined by a parabola through
:math:`A^2`; its time is where the smallest amplitude of the bed, which falls
linearly to zero at the slip and rises linearly after it, extrapolated from the
two samples on each side reaches its minimum (the intersection of the two lines).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = ["PhaseSlip", "find_slips"]


@dataclass(frozen=True)
class PhaseSlip:
    """One phase slip.

    Attributes
    ----------
    time : float
        When the amplitude vanished (L0^2/D), between ``t_before`` and ``t_after``.
    x : float
        Where (L0), in ``[0, length)``.
    sign : int
        +1: a crest was created; -1: one was annihilated.
    t_before, t_after : float
        The samples that bracket it.
    crests_before, crests_after : int
        Crest counts of those samples.
    depth : float
        Smallest amplitude at the place, on the sample nearer the event, over the
        bed's median amplitude there (small for a resolved slip).
    """

    time: float
    x: float
    sign: int
    t_before: float
    t_after: float
    crests_before: int
    crests_after: int
    depth: float

    def to_dict(self) -> dict[str, Any]:
        return {
            "time": float(self.time),
            "x": float(self.x),
            "sign": int(self.sign),
            "t_before": float(self.t_before),
            "t_after": float(self.t_after),
            "crests_before": int(self.crests_before),
            "crests_after": int(self.crests_after),
            "depth": float(self.depth),
        }


def _line_meeting(t: np.ndarray, a: np.ndarray, i: int) -> float:
    """Time where the lines through samples (i-1, i) and (i+1, i+2) of ``a`` meet, clipped to [t_i, t_{i+1}]."""
    lo, hi = t[i], t[i + 1]
    if i < 1 or i + 2 >= t.size:
        return float(lo if a[i] <= a[i + 1] else hi)
    s1 = (a[i] - a[i - 1]) / (t[i] - t[i - 1])
    s2 = (a[i + 2] - a[i + 1]) / (t[i + 2] - t[i + 1])
    if not (s1 < 0 < s2):
        # Not a V (the dip is not resolved by the samples): the nearer sample.
        return float(lo if a[i] <= a[i + 1] else hi)
    # a[i] + s1 (t - t_i) = a[i+1] + s2 (t - t_{i+1})
    tm = (a[i + 1] - a[i] + s1 * t[i] - s2 * t[i + 1]) / (s1 - s2)
    return float(min(max(tm, lo), hi))


def _deepest_minima(amplitude: np.ndarray, count: int, separation: int) -> list[int]:
    """Indices of the ``count`` deepest local minima of a periodic array, at least ``separation`` apart."""
    n = amplitude.size
    left, right = np.roll(amplitude, 1), np.roll(amplitude, -1)
    candidates = np.flatnonzero((amplitude <= left) & (amplitude <= right))
    candidates = candidates[np.argsort(amplitude[candidates], kind="stable")]
    chosen: list[int] = []
    for j in candidates:
        if all(min(abs(int(j) - c), n - abs(int(j) - c)) >= separation for c in chosen):
            chosen.append(int(j))
        if len(chosen) == count:
            break
    return chosen


def _refined_position(amplitude: np.ndarray, j: int, dx: float) -> float:
    """Position of the minimum near grid index ``j``: vertex of the parabola through A^2 at j-1, j, j+1."""
    n = amplitude.size
    p = amplitude[[(j - 1) % n, j, (j + 1) % n]] ** 2
    curvature = p[0] - 2.0 * p[1] + p[2]
    shift = 0.5 * (p[0] - p[2]) / curvature if curvature > 0 else 0.0
    return float(((j + min(max(shift, -0.5), 0.5)) * dx) % (n * dx))


def find_slips(times: np.ndarray, amplitude: np.ndarray, crests: np.ndarray, length: float, m0: int) -> list[PhaseSlip]:
    """Phase slips of a sampled bed.

    Parameters
    ----------
    times : array, shape (n_t,)
        Increasing sample times.
    amplitude : array, shape (n_t, n_x)
        Local amplitude on an equispaced grid of the periodic domain.
    crests : int array, shape (n_t,)
        Crest counts.
    length : float
        Period (L0).
    m0 : int
        Carrier mode index (sets the least separation of two slips: half a wavelength).

    Returns
    -------
    list of PhaseSlip
        In time order.
    """
    t = np.asarray(times, dtype=float)
    a = np.asarray(amplitude, dtype=float)
    n_crest = np.asarray(crests, dtype=np.int64)
    if a.ndim != 2 or a.shape[0] != t.size or n_crest.shape != t.shape:
        raise ValueError(
            f"times {t.shape}, amplitude {a.shape} and crests {n_crest.shape} must be (n_t,), (n_t, n_x), (n_t,)"
        )
    if t.size > 1 and not np.all(np.diff(t) > 0):
        raise ValueError("times must increase")
    n_x = a.shape[1]
    dx = length / n_x
    separation = max(1, int(n_x / (2 * max(m0, 1))))
    global_min = a.min(axis=1)
    slips: list[PhaseSlip] = []
    for i in np.flatnonzero(np.diff(n_crest) != 0):
        change = int(n_crest[i + 1] - n_crest[i])
        when = _line_meeting(t, global_min, int(i))
        near = int(i) if abs(when - t[i]) <= abs(t[i + 1] - when) else int(i) + 1
        typical = float(np.median(a[near]))
        for j in _deepest_minima(a[near], abs(change), separation):
            depth = float(a[near, j] / typical) if typical > 0 else float("nan")
            slips.append(
                PhaseSlip(
                    time=when,
                    x=_refined_position(a[near], j, dx),
                    sign=1 if change > 0 else -1,
                    t_before=float(t[i]),
                    t_after=float(t[i + 1]),
                    crests_before=int(n_crest[i]),
                    crests_after=int(n_crest[i + 1]),
                    depth=depth,
                )
            )
    return slips
