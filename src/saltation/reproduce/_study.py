"""``saltation reproduce``: compute every section's tasks into a resumable store, then render the report.

1. Check everything first (the folder, its files, the stores it holds, the
   sections asked for, the scheduler), so a bad argument costs nothing and creates nothing.
2. Compute: the tasks of every chosen section (:data:`~saltation.reproduce.SECTIONS`)
   that are not stored yet, all on one executor (a local pool or Dask), longest first;
   each result is stored as it finishes (``out/sweeps``), so a killed run loses only
   the tasks that were running.
3. Render: ``write_report`` draws the report from the
   store (datasets, figures, ``report.md``, ``report.html``); it computes nothing.

A rerun over a finished folder computes nothing and redraws no figure whose data did not change.
"""

from __future__ import annotations

import functools
import json
import os
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import xarray as xr

from ..report import Section
from ..sweeps import GridJob
from ..sweeps._progress import TaskCounts
from ._selection import STUDY_FILE, held_grid, select_sections, stored_quick
from .sections.paper import (
    COMPARED,
    FILE_KIND,
    MODELS,
    PAPER_FLUXES,
    QUICK_FLUXES,
    eckhaus_grid,
    points_grid,
    theory_at_points,
)

__all__ = [
    "COMPARED",
    "MODELS",
    "OUTPUT_FILES",
    "PAPER_FLUXES",
    "QUICK_FLUXES",
    "Reproduction",
    "check_outputs",
    "eckhaus_grid",
    "points_grid",
    "process_start",
    "reproduce",
    "select_sections",
    "stored_quick",
    "theory_at_points",
]

#: Files ``reproduce`` writes into its output folder that are checked before any work (their kind).
OUTPUT_FILES = (
    "reproduction.nc",
    "eckhaus.nc",
    "lattice_comparison.nc",
    "lattice_convergence.nc",
    "field_speeds.nc",
    "report.md",
    "report.html",
)


@dataclass(frozen=True)
class Reproduction:
    """Everything ``saltation reproduce`` made.

    Attributes
    ----------
    files : dict
        Name -> path of every file written (datasets, figures, report).
    timings : dict
        Seconds per stage of the Run table (its last entry, ``total``, the call's wall time).
    counts : dict
        Section name -> ``TaskCounts`` of this run.
    status : str
        ``"complete"`` or ``"failed"`` (some task recorded an error, in this run or an earlier one).
    message : str
    dataset, eckhaus : xarray.Dataset or None
        ``reproduction.nc`` (the study's points with simulations, travelling ripples and
        theory) and ``eckhaus.nc`` (exact Eckhaus bands per model and J), read when first
        asked for; None without the paper's section.
    """

    files: dict[str, Path]
    timings: dict[str, float]
    counts: dict[str, TaskCounts] = field(default_factory=dict)
    status: str = "complete"
    message: str = ""

    @property
    def success(self) -> bool:
        return self.status == "complete"

    @functools.cached_property
    def dataset(self) -> xr.Dataset | None:
        return self._read("reproduction.nc")

    @functools.cached_property
    def eckhaus(self) -> xr.Dataset | None:
        return self._read("eckhaus.nc")

    def _read(self, name: str) -> xr.Dataset | None:
        from .._output import NETCDF_ENGINE

        if name not in self.files:
            return None
        with xr.open_dataset(self.files[name], engine=NETCDF_ENGINE) as ds:
            return ds.load()


def process_start() -> float:
    """The :func:`time.perf_counter` value at which this process started (Linux), else now.

    The Run table's total starts there, so that it is the command's wall time,
    interpreter start-up and imports included.
    """
    now = time.perf_counter()
    try:
        with open("/proc/self/stat", encoding="ascii") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
        started_ticks = int(fields[19])  # field 22 of stat(5): start time after boot, in clock ticks
        with open("/proc/uptime", encoding="ascii") as fh:
            uptime = float(fh.read().split()[0])
        age = uptime - started_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return now
    return now - age if 0.0 <= age < 86400.0 else now


def check_outputs(
    out: str | Path, *, quick: bool = False, overwrite: bool = False, sections: Sequence[Section] | None = None
) -> set[str]:
    """Check the output folder of :func:`reproduce` before any work; return the grids to start afresh.

    Raises ValueError (one line, naming ``out``) for a folder that cannot be
    written, a file in it that saltation did not write there (not in the
    folder's record, :class:`saltation._output.OwnedFolder`), a file of another
    kind, or a store of another study (an earlier ``--quick`` run, say), unless ``overwrite``.
    """
    from .._output import check_output_dir, check_owned_folder, file_kind
    from ._sections import section_tasks

    out = check_output_dir(out, option="out", contents=OUTPUT_FILES, overwrite=overwrite)
    # A file saltation did not write there (the user's notes, a report of their own) is refused first.
    check_owned_folder(out, option="out", overwrite=overwrite)
    for name in OUTPUT_FILES:
        target = out / name
        if target.is_file() and name.endswith(".nc") and not overwrite:
            held = file_kind(target)
            if held not in (FILE_KIND, "sweep", "lattice", "field_speeds"):
                raise ValueError(
                    f"out {str(target)!r} exists and is {'a ' + repr(held) if held else 'not a reproduction'} file; "
                    "choose another folder or pass `overwrite`"
                )
    fresh: set[str] = set()
    other = "a full" if quick else "a --quick"
    for section in select_sections(None) if sections is None else sections:
        # The grids: a store of another grid is another study's (jobs of other inputs are simply computed again).
        for task in section_tasks(section, quick):
            if not isinstance(task, GridJob):
                continue
            store = out / "sweeps" / f"{task.name}.zarr"
            held = held_grid(store) if store.exists() else None
            if held is not None and held != task.grid.grid_id:
                if not overwrite:
                    raise ValueError(
                        f"out {str(out)!r} holds a {task.name} sweep of another grid ({other} run?); "
                        "choose another folder, or pass `overwrite` to recompute it"
                    )
                fresh.add(task.name)
    return fresh


def reproduce(
    out: str | Path = "reproduction",
    *,
    quick: bool = False,
    workers: int | None = None,
    scheduler: Any = None,
    scheduler_timeout: float | None = None,
    progress: bool = True,
    figures: bool = True,
    paper: str | Path | None = None,
    errata: str | Path | None = None,
    overwrite: bool = False,
    sections: str | Iterable[str | Section] | None = None,
    started: float | None = None,
    bars: bool | None = None,
) -> Reproduction:
    """Rerun the paper's numerical study and the other sections; write datasets, figures and report into ``out``.

    Everything is checked first (the folder, its files, the stores it holds, the
    sections, the scheduler), so a bad argument costs nothing and creates nothing.

    Parameters
    ----------
    out : str or Path
        Output directory; re-running resumes: only tasks not yet stored are computed.
    quick : bool
        A small grid (2 fluxes x 3 wave numbers, looser steady-state test; the 2D and
        lattice sections name their commands instead) for smoke tests.
    workers : int, optional
        Local worker processes (default: the machine's cores; 1 runs in this process).
    scheduler : str or distributed.Client, optional
        Run the tasks on this Dask cluster instead (``pip install saltation[cluster]``).
        An address that does not answer within ``scheduler_timeout`` seconds raises ConnectionError.
    scheduler_timeout : float, optional
        Seconds to wait for ``scheduler`` to answer, in (0, 3600] (default
        :data:`saltation.sweeps.SCHEDULER_TIMEOUT`).
    progress : bool
        Progress bars per section (only when stderr is a terminal) and summaries on stderr.
    bars : bool, optional
        Progress bars, separately from the summaries (default: as ``progress``).
    figures : bool
        Draw the figures (PNG, and PDF for the paper's).
    paper : path, optional
        A TeX source of the paper to read the printed expansions from (default:
        ``$SALTATION_PAPER`` if set, else the printed values shipped with the
        package, :func:`saltation.reproduce.printed_values`); a file that holds
        none is refused (ValueError) before anything runs.
    errata : path, optional
        An errata file in the format of the shipped one (default: that one, :func:`saltation.reproduce.errata_text`).
    overwrite : bool
        Write into an ``out`` that holds files saltation did not write there (they are
        left alone unless named as one of its outputs), replace files of another kind
        in ``out`` and recompute stores of another study.
    sections : str or sequence, optional
        The sections to compute and render, by name (``"paper,lattice"``) or ``"all"``;
        default every section of :data:`saltation.reproduce.SECTIONS` but those on request
        (the dynamics of long beds). :class:`~saltation.report.Section` objects make a study
        of one's own sections.
    started : float, optional
        :func:`time.perf_counter` at the command's start (the Run table's total runs from there; default: now).

    Raises
    ------
    saltation._output.OutputInUseError
        A ValueError, at once, if another run holds ``out`` (its lock file
        ``.saltation.lock`` names the pid and command line). Temporary files
        that a killed run left in ``out`` and ``out/figures`` are removed, and
        damaged tasks of the stores are computed again.
    """
    from .._output import OwnedFolder, output_lock, remove_stale_temporaries
    from ..sweeps import DaskExecutor, make_executor

    start = time.perf_counter() if started is None else started
    if workers is not None:
        from .._validation import check_integer

        workers = check_integer("workers", workers, minimum=1)
    if scheduler_timeout is not None:
        from ..limits import check_domain

        scheduler_timeout = check_domain("scheduler_timeout", scheduler_timeout)
    chosen = select_sections(sections)
    from ._report import _printed_values

    _printed_values(paper)  # a paper (or $SALTATION_PAPER) without printed expansions is refused before any work
    fresh = check_outputs(out, quick=quick, overwrite=overwrite, sections=chosen)
    out = Path(out)
    # One connection for every task, made before any file exists.
    if isinstance(scheduler, str):
        executor = DaskExecutor(scheduler, **({} if scheduler_timeout is None else {"timeout": scheduler_timeout}))
    else:
        # Persistent: the workers that computed the tasks then write the figures.
        executor = make_executor(workers, scheduler, persistent=True)
    try:
        # One run per folder (a second is refused here, before any work); then what a killed run left.
        with output_lock(out):
            for folder in (out, out / "figures"):
                remove_stale_temporaries(folder, locked=True)
            owned = OwnedFolder(out)
            if overwrite:  # the user's files that --overwrite let stay beside: not asked about again
                owned.accept_foreign()
            # Recorded before the first write: a run killed at any point leaves a folder that is its own.
            owned.claim(trees=("sweeps",))
            shown = progress if bars is None else bool(bars)
            return _reproduce(out, quick, chosen, executor, (progress, shown), figures, paper, errata, fresh, start)
    finally:
        executor.close()


def _reproduce(
    out: Path,
    quick: bool,
    chosen: tuple[Section, ...],
    executor: Any,
    progress: tuple[bool, bool],
    figures: bool,
    paper: str | Path | None,
    errata: str | Path | None,
    fresh: set[str],
    start: float,
) -> Reproduction:
    from .._output import package_version

    __version__ = package_version()
    from .._output import write_text_atomic
    from ..sweeps import ProcessExecutor, run_tasks
    from ._report import RunStage, write_report
    from ._sections import section_tasks

    stages = [RunStage("start-up (interpreter, imports, checks)", time.perf_counter() - start)]
    (out / "sweeps").mkdir(parents=True, exist_ok=True)
    write_text_atomic(
        json.dumps({"quick": bool(quick), "saltation_version": __version__}) + "\n", out / "sweeps" / STUDY_FILE
    )
    t = time.perf_counter()
    groups = {s.name: section_tasks(s, quick) for s in chosen}
    # A rerun computes what is missing and what failed (a failure may have been the machine's, or fixed since).
    counts = run_tasks(
        groups,
        out / "sweeps",
        executor=executor,
        progress=progress[0],
        bars=progress[1],
        overwrite=fresh,
        retry_failed=True,
    )
    compute = time.perf_counter() - t
    for name, c in counts.items():
        detail = f"{c.done} done, {c.failed} failed, {c.skipped} stored before, of {c.total} tasks"
        stages.append(
            RunStage(f"compute: {name}", c.wall_time, detail, c.worker_time, part_of_total=False, cpu_time=c.cpu_time)
        )
    workers = getattr(executor, "workers", 1)
    stages.append(RunStage(f"compute (all sections, {workers} workers)", compute, "", None))
    files = write_report(
        out, sections=chosen, quick=quick, paper=paper, errata=errata, figures=figures, counts=counts,
        stages=stages, executor=executor.describe(), started=start, progress=progress[0],
        # (a Dask cluster's workers may not see this file system: its figures are written here)
        saver=executor if isinstance(executor, ProcessExecutor) and executor.workers > 1 else None,
    )  # fmt: skip
    failed = sum(c.failed + c.stored_failed for c in counts.values())
    timings = {s.name: s.wall_time for s in stages}
    timings["total"] = time.perf_counter() - start
    message = "; ".join(c.summary() for c in counts.values())
    return Reproduction(
        files=files, timings=timings, counts=counts, status="failed" if failed else "complete", message=message
    )
