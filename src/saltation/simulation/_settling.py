"""The answers of a run stopped before a steady state: a1 and v measured from its own series.

A run that ends at ``t_end``, at ``max_steps`` or on Ctrl-C has no verified
steady state, but its samples still say where it stands. :func:`settling` reads
them: the phase velocity of the last sampling window (the fundamental's phase
drift ``dphi / (k dt)`` over it, [KBH Sec. V]), the amplitude at the last sample,
and how much each changed over the last two windows: ``v`` from one window
to the next, ``a1`` from its value at the end (the largest distance). The change is
the estimate the numbers are given with: how far the value at the end still
moves per window. A
short last window (a run stopped just after a sample) measures the drift at
the end itself; its difference from the window-mean before it is then the
estimate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["SETTLED_CHANGE", "Settling", "settling"]

#: A run counts as settled where a1 and v each changed by less than this fraction
#: of themselves over its last two windows: their change is then their estimate.
SETTLED_CHANGE = 1e-3


@dataclass(frozen=True)
class Settling:
    """Where a run's series stands at its end (:func:`settling`).

    Attributes
    ----------
    a1, phase_velocity : float
        Amplitude at the last sample; mean drift velocity over the last window (NaN without one).
    a1_change, velocity_change : float
        Their change over the last two windows (NaN where the series is too short: ``reason`` says why).
    t_from, t_to : float
        The span of the last two windows (of the last one where there is only one).
    settled : bool
        Both changes known and below :data:`SETTLED_CHANGE` of their values.
    reason : str
        Why a change is missing, else "".
    """

    a1: float
    phase_velocity: float
    a1_change: float
    velocity_change: float
    t_from: float
    t_to: float
    settled: bool
    reason: str = ""

    def describe(self) -> str:
        """One sentence: settled or not, with the numbers and the window."""
        from .._numbers import format_error, format_number

        window = f"over the last samples, t = {self.t_from:.6g} to {self.t_to:.6g}"
        if not math.isfinite(self.phase_velocity):
            return f"no phase velocity measured: {self.reason}"
        a1 = format_number(self.a1, self.a1_change if self.a1_change > 0 else None, digits=6)
        v = format_number(self.phase_velocity, self.velocity_change if self.velocity_change > 0 else None, digits=6)
        if self.settled:
            return f"settled {window}: a1 = {a1}, v = {v} (their change between the samples)"
        changes = [
            f"a1 by {format_error(self.a1_change)}" if math.isfinite(self.a1_change) else "",
            f"v by {format_error(self.velocity_change)}" if math.isfinite(self.velocity_change) else "",
        ]
        changed = " and ".join(c for c in changes if c)
        tail = f"; {self.reason}" if self.reason else ""
        return f"not settled: a1 = {a1}, v = {v}" + (f"; {changed} {window}" if changed else "") + tail


def _windows(times: np.ndarray, velocities: np.ndarray) -> list[tuple[float, float, float]]:
    """The sampling windows ``(t_start, t_end, v)`` ending the series, back to the first without a velocity."""
    out: list[tuple[float, float, float]] = []
    for i in range(times.size - 1, 0, -1):
        v, start, end = float(velocities[i]), float(times[i - 1]), float(times[i])
        if not (math.isfinite(v) and end > start):
            break  # the first sample, or the start of a newly tracked fundamental
        out.append((start, end, v))
    return out[::-1]


def settling(times: np.ndarray, a1: np.ndarray, velocities: np.ndarray) -> Settling:
    """The run's a1 and v at its end, measured from its samples, with their change over the last two windows.

    Parameters
    ----------
    times, a1, velocities : arrays
        The series of a :class:`~saltation.simulation.SimulationResult` (``velocities``:
        the drift velocity of the window ending at each sample, NaN where none).
    """
    times, a1, velocities = (np.asarray(x, dtype=float) for x in (times, a1, velocities))
    if times.size == 0:
        nan = math.nan
        return Settling(nan, nan, nan, nan, nan, nan, False, "the run took no sample")
    windows = _windows(times, velocities)
    a_end = float(a1[-1])
    if not windows:
        t = float(times[-1])
        return Settling(a_end, math.nan, math.nan, math.nan, t, t, False, "the run ended before a sampling window")
    start, end, v = windows[-1]
    if len(windows) < 2:
        a_change = abs(a_end - float(a1[int(np.searchsorted(times, start))]))
        reason = "one sampling window: the change of v needs two (a longer run, or a shorter `check_interval`)"
        return Settling(a_end, v, a_change, math.nan, start, end, False, reason)
    # The last two windows: v's change between them, a1's largest distance from its end value over
    # them (a short last window, a run stopped just after a sample, would understate it on its own).
    start = windows[-2][0]
    a_before = [float(a1[int(np.searchsorted(times, w[0]))]) for w in windows[-2:]]
    a_change = max(abs(a_end - a) for a in a_before)
    v_change = abs(v - windows[-2][2])
    settled = a_change <= SETTLED_CHANGE * abs(a_end) and v_change <= SETTLED_CHANGE * abs(v)
    return Settling(a_end, v, a_change, v_change, start, end, settled)
