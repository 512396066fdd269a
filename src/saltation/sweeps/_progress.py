"""Progress of a run: tqdm bars (count, rate, ETA) and one-line summaries, for a sweep or for groups of tasks."""

from __future__ import annotations

import math
import sys
import time
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, TextIO

from .._output import progress_enabled

__all__ = ["GroupBars", "SweepCounts", "SweepProgress", "TaskCounts", "print_summaries"]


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
        # tqdm loads with the first bar: importing the package does not pay for it.
        from tqdm.auto import tqdm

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


@dataclass(frozen=True)
class TaskCounts:
    """What one run did for one group of tasks.

    ``done``/``failed``: units computed in this run; ``skipped``: already stored;
    ``wall_time``: seconds from the start of the run until the group's last unit
    finished (groups run side by side); ``worker_time``: seconds its units took on
    the workers, summed; ``cpu_time``: processor seconds they took, summed (what a
    busy machine does not inflate); ``stored_failed``: units among the skipped ones
    that an earlier run stored as failed.
    """

    group: str
    total: int
    done: int
    failed: int
    skipped: int
    wall_time: float
    worker_time: float
    interrupted: bool = False
    cpu_time: float = math.nan
    stored_failed: int = 0

    @property
    def remaining(self) -> int:
        return self.total - self.done - self.failed - self.skipped

    def summary(self) -> str:
        line = (
            f"{self.group}: {self.total} tasks: {self.done} done, {self.failed} failed, "
            f"{self.skipped} skipped (already stored), wall time {self.wall_time:.1f} s"
        )
        if self.interrupted:
            line += f"; interrupted with {self.remaining} pending (re-run to resume)"
        return line


class GroupBars:
    """One tqdm bar per group (count, rate, ETA), on stderr only if it is a terminal.

    ``sizes`` maps each group to its units, total and already stored (the bar starts there).
    """

    def __init__(self, sizes: Mapping[str, tuple[int, int]], *, enabled: bool, stream: Any) -> None:
        from tqdm.auto import tqdm

        show = enabled and (stream is not None or progress_enabled())
        width = max((len(n) for n in sizes), default=0)
        self._bars = {
            name: tqdm(
                total=total,
                initial=skipped,
                unit="task",
                desc=name.ljust(width),
                position=i,
                leave=True,
                disable=not show,
                file=stream if stream is not None else sys.stderr,
                dynamic_ncols=True,
                smoothing=0.1,
            )
            for i, (name, (total, skipped)) in enumerate(sizes.items())
        }
        self._failed = dict.fromkeys(sizes, 0)

    def update(self, name: str, failed: bool) -> None:
        bar = self._bars[name]
        if failed:
            self._failed[name] += 1
            bar.set_postfix(failed=self._failed[name], refresh=False)
        bar.update(1)

    def close(self) -> None:
        for bar in self._bars.values():
            bar.close()
        self._bars = {}


def print_summaries(counts: Mapping[str, TaskCounts], progress: bool, out: Any) -> None:
    """One summary line per group on ``out``, if ``progress``."""
    if progress:
        for c in counts.values():
            print(c.summary(), file=out)
