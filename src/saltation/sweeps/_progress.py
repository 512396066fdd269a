"""Progress of a sweep: a tqdm bar (count, rate, ETA) and a one-line summary."""

from __future__ import annotations

import sys
import time
from dataclasses import dataclass
from typing import TextIO

from tqdm.auto import tqdm

from .._output import progress_enabled

__all__ = ["SweepCounts", "SweepProgress"]


@dataclass(frozen=True)
class SweepCounts:
    """What one run of a sweep did.

    Attributes
    ----------
    total : int
        Points of the grid.
    done, failed : int
        Points computed in this run that succeeded / recorded an error.
    skipped : int
        Points already in the store, not recomputed.
    wall_time : float
        Seconds this run took.
    interrupted : bool
        True if the run stopped before every point was finished.
    """

    total: int
    done: int
    failed: int
    skipped: int
    wall_time: float
    interrupted: bool = False

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed - self.skipped

    def summary(self) -> str:
        """One line: points done, failed, skipped and wall time."""
        line = (
            f"sweep: {self.total} points: {self.done} done, {self.failed} failed, "
            f"{self.skipped} skipped (already stored), wall time {self.wall_time:.1f} s"
        )
        if self.interrupted:
            line += f"; interrupted with {self.remaining} pending (re-run to resume)"
        return line


class SweepProgress:
    """Progress bar over the points of a sweep.

    Parameters
    ----------
    total : int
        Points of the grid.
    skipped : int
        Points already finished (the bar starts there).
    enabled : bool
        Draw the bar (on stderr only if it is a terminal); the counts are kept either way.
    file : text stream
        Where the bar goes; stderr by default.
    """

    def __init__(self, total: int, skipped: int, *, enabled: bool = True, file: TextIO | None = None) -> None:
        self.total, self.skipped = total, skipped
        self.done = self.failed = 0
        self._start = time.perf_counter()
        self._bar = tqdm(
            total=total,
            initial=skipped,
            unit="pt",
            desc="sweep",
            # On stderr a bar is drawn only if it is a terminal (in a log file it is noise);
            # a stream handed in explicitly gets it as asked.
            disable=not (enabled and (file is not None or progress_enabled())),
            file=file if file is not None else sys.stderr,
            dynamic_ncols=True,
            smoothing=0.1,
        )

    def update(self, failed: bool) -> None:
        """Count one finished point."""
        if failed:
            self.failed += 1
        else:
            self.done += 1
        self._bar.set_postfix(failed=self.failed, refresh=False)
        self._bar.update(1)

    def close(self, *, interrupted: bool = False) -> SweepCounts:
        """Close the bar and return the counts."""
        self._bar.close()
        return SweepCounts(
            total=self.total,
            done=self.done,
            failed=self.failed,
            skipped=self.skipped,
            wall_time=time.perf_counter() - self._start,
            interrupted=interrupted,
        )
