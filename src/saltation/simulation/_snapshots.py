"""The stored profiles of a run and its sampled series (a1, phase, velocity, mean, landing slope)."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

__all__ = ["Series", "Snapshots", "spread"]


def spread(reduced: np.ndarray, m: int) -> np.ndarray:
    """Coefficients of one ripple repeated ``m`` times over the domain (``c_{m j} = reduced_j``)."""
    out = np.zeros(m * (reduced.size - 1) + 1, dtype=complex)
    out[::m] = reduced
    return out


class Snapshots:
    """Profiles (coefficients) at every ``stride``-th sample, or at exact multiples of ``interval``.

    When more than ``max_snapshots`` accrue, every other one is dropped and the
    stride (or the interval) doubled, so the kept ones stay evenly spaced. The
    profiles at multiples of ``interval`` come from the scheme's landing on those
    times (:meth:`Scheme.land`), not from shortened steps, so storing them does not
    change the run.
    """

    def __init__(self, max_snapshots: int, interval: float | None) -> None:
        self.max_snapshots = int(max_snapshots)
        self.interval = interval
        self.times: list[float] = []
        self.profiles: list[np.ndarray] = []
        self.stride = 1
        self.samples = 0
        #: Profiles are stored spread over this many identical ripples (a run refined on one of them).
        self.ripples = 1

    def store(self, t: float, c: np.ndarray) -> None:
        self.times.append(t)
        self.profiles.append(spread(c, self.ripples) if self.ripples > 1 else c)
        if len(self.profiles) > self.max_snapshots:
            del self.times[1::2], self.profiles[1::2]
            if self.interval is None:
                self.stride *= 2
            else:
                self.interval *= 2.0

    def at_sample(self, t: float, c: np.ndarray) -> None:
        """A sample was taken: keep every ``stride``-th profile when no interval is set."""
        if self.interval is None and self.samples % self.stride == 0:
            self.store(t, c)
        self.samples += 1

    def next_time(self) -> float:
        """When the next evenly spaced profile is due; inf without an interval."""
        return math.inf if self.interval is None else len(self.times) * self.interval

    def store_due(self, t: float, land: Callable[[float], np.ndarray]) -> None:
        """Store the profiles due up to the scheme's time ``t``, each from ``land(time)``.

        A due time within round-off of ``t`` is stored as ``t`` (the run's own state).
        """
        while self.interval is not None:
            due = self.next_time()
            if due > t * (1.0 + 1e-12):
                return
            at = t if due >= t * (1.0 - 1e-12) else due
            self.store(at, land(at))

    def finish(self, t: float, final: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Times and profiles (zero-padded to the final modes), the final state included."""
        if not self.times or self.times[-1] < t:
            self.times.append(t)
            self.profiles.append(final)
        out = np.zeros((len(self.profiles), final.size), dtype=complex)
        for i, c in enumerate(self.profiles):
            out[i, : c.size] = c
        return np.asarray(self.times), out


class Series:
    """The samples of a run: fundamental amplitude, unwrapped phase, drift velocity, mean height."""

    def __init__(self) -> None:
        self.times: list[float] = []
        self.a1: list[float] = []
        self.phases: list[float] = []
        self.velocities: list[float] = []
        self.means: list[float] = []
        #: Smallest dT/dxi of the landing map seen (< 0: it folded).
        self.min_slope = math.inf

    def add(self, t: float, a1: float, phase: float, velocity: float, mean: float, slope: float) -> None:
        self.times.append(t)
        self.a1.append(a1)
        self.phases.append(phase)
        self.velocities.append(velocity)
        self.means.append(mean)
        self.min_slope = min(self.min_slope, slope)

    def extend(self, other: Series) -> None:
        """Append a continuing run's samples (its first is this run's last if they coincide)."""
        skip = 1 if other.times and self.times and other.times[0] <= self.times[-1] else 0
        self.times += other.times[skip:]
        self.a1 += other.a1[skip:]
        self.phases += other.phases[skip:]
        self.velocities += other.velocities[skip:]
        self.means += other.means[skip:]
        self.min_slope = min(self.min_slope, other.min_slope)
