"""Steady-state detection from the fundamental's amplitude and phase drift."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ._options import SteadyStateCriterion

__all__ = ["SteadyStateDetector"]


@dataclass
class SteadyStateDetector:
    """Accumulates samples ``(t, a1, phi)`` and decides when the ripple is stationary.

    The phase ``phi`` of the fundamental comes unwrapped from the scheme (which
    tracks it every step), and the phase velocity of each window is its drift
    ``dphi / (k dt)`` [KBH Sec. V].

    Parameters
    ----------
    criterion : SteadyStateCriterion
        Tolerances.
    k : float
        Wave number of the ripple (1/L0).
    """

    criterion: SteadyStateCriterion
    k: float
    times: list[float] = field(default_factory=list)
    amplitudes: list[float] = field(default_factory=list)
    phases: list[float] = field(default_factory=list)
    velocities: list[float] = field(default_factory=list)
    _good_windows: int = 0

    def add(self, t: float, a1: float, phi: float) -> None:
        """Record a sample (``phi`` unwrapped, radians)."""
        if self.times:
            dt = t - self.times[-1]
            v = (phi - self.phases[-1]) / (self.k * dt) if dt > 0 else math.nan
            with_rate = self._window_ok(dt, a1, self.amplitudes[-1], v)
            self._good_windows = self._good_windows + 1 if with_rate else 0
        else:
            v = math.nan
        self.times.append(t)
        self.amplitudes.append(a1)
        self.phases.append(phi)
        self.velocities.append(v)

    def _window_ok(self, dt: float, a1: float, a1_prev: float, v: float) -> bool:
        tol = self.criterion.steady_tol
        if dt <= 0 or not (a1 > 0 and a1_prev > 0) or not math.isfinite(v):
            return False
        rate = abs(math.log(a1 / a1_prev)) / dt
        v_prev = self.velocities[-1]
        if not math.isfinite(v_prev):
            return False
        return rate < tol and abs(v - v_prev) <= tol * max(1.0, abs(v))

    def reset(self) -> None:
        """Require ``windows`` new steady windows before :attr:`steady` holds again."""
        self._good_windows = 0

    def due(self, t: float) -> bool:
        """Whether a sample should be taken at time ``t``."""
        return not self.times or t - self.times[-1] >= self.criterion.check_interval

    @property
    def steady(self) -> bool:
        return self._good_windows >= self.criterion.windows

    @property
    def flat(self) -> bool:
        return bool(self.amplitudes) and self.amplitudes[-1] < self.criterion.flat_tol

    @property
    def phase_velocity(self) -> float:
        """Drift velocity of the last window (NaN before two samples)."""
        return self.velocities[-1] if self.velocities else math.nan
