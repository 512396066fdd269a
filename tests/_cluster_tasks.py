"""Synthetic tasks for the cluster tests (tests/test_cluster.py): a nap instead of physics.

A Dask worker imports this module by name to run :func:`nap` (the worker processes
get this folder on ``PYTHONPATH``). Each nap logs its start and end with the name of
the worker that ran it, so a test can see which tasks a killed worker lost and
where Dask ran them again; it sleeps ``$SALTATION_TEST_NAP`` seconds (set for the
cluster's workers only: a local run of the same tasks is instant), and returns
numbers a test can check without running anything.

Run as a script (``python tests/_cluster_tasks.py reproduce ... --sections naps``) it is
``saltation`` with the section :func:`naps_section` of ``$SALTATION_TEST_NAPS`` tasks
among the report's sections, so the command line's own error handling is under test.
"""

from __future__ import annotations

import math
import os
import sys
import time
from pathlib import Path
from typing import Any

#: Seconds each nap sleeps (only where this is set: the cluster's workers).
NAP_ENV = "SALTATION_TEST_NAP"
#: The script's section: how many tasks, the log they write, the worker that holds one (see :func:`nap`).
COUNT_ENV, LOG_ENV, HOLD_ENV = "SALTATION_TEST_NAPS", "SALTATION_TEST_NAP_LOG", "SALTATION_TEST_NAP_HOLD"
#: Longest a held task waits for the test to kill its worker.
HOLD_SECONDS = 60.0


def worker_name() -> str:
    """The name of the Dask worker running this, or ``local``."""
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):  # not on a Dask worker
        return "local"


def _log(path: str, line: str) -> None:
    # One short write in append mode: lines of two workers do not interleave.
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(line + "\n")


def read_log(path: str | Path) -> list[tuple[str, int, str]]:
    """The log's ``(event, index, worker)`` entries, in order (a line being written is left out)."""
    *lines, _ = Path(path).read_text(encoding="utf-8").split("\n")
    return [(event, int(index), worker) for event, index, worker in (line.split() for line in lines)]


def expected(index: int) -> dict[str, Any]:
    """What :func:`nap` returns for ``index``."""
    return {"index": index, "square": index * index, "root": math.sqrt(index)}


def nap(index: int, log: str = "", hold: str = "") -> dict[str, Any]:
    """Sleep ``$SALTATION_TEST_NAP`` seconds, then return :func:`expected` of ``index``.

    ``hold``: on the worker of that name, once it has finished a task of this log,
    the next task logs ``hold`` and waits (up to :data:`HOLD_SECONDS`) to be killed:
    the kill then lands in the middle of a task, whatever the machine's load.
    """
    name = worker_name()
    if log:
        _log(log, f"start {index} {name}")
    time.sleep(float(os.environ.get(NAP_ENV, "0")))
    if log and hold and name == hold and any(e == "end" and w == name for e, _, w in read_log(log)):
        _log(log, f"hold {index} {name}")
        time.sleep(HOLD_SECONDS)
    if log:
        _log(log, f"end {index} {name}")
    return expected(index)


def naps_section(count: int, log: str = "", hold: str = ""):
    """A report section of ``count`` naps (``log``, ``hold``: see :func:`nap`); it writes their values
    as ``naps.nc`` and a table."""
    import numpy as np
    import xarray as xr

    from saltation.report import Section
    from saltation.sweeps import Job

    def tasks(quick: bool) -> tuple:
        return tuple(Job(f"nap-{i:03d}", nap, {"index": i, "log": log, "hold": hold}) for i in range(count))

    def render(store, doc, out) -> dict:
        values = [store.value(k) for k in store.keys]
        got = [v for v in values if v is not None]
        ds = xr.Dataset(
            {q: ("index", np.array([v[q] for v in got], dtype=float)) for q in ("square", "root")},
            coords={"index": [v["index"] for v in got]},
            attrs={"title": "naps"},
        )
        doc.h(2, "Naps")
        doc.table(["index", "square", "root"], [[str(v["index"]), str(v["square"]), f"{v['root']:.6f}"] for v in got])
        return {"naps.nc": out.dataset("naps.nc", ds)}

    return Section("naps", "naps", tasks, render)


def points_section():
    """A report section of the paper's quick grid with its theory tasks only (linear and weakly
    nonlinear: a second of work); it writes the grid as ``points.nc`` and a table of amplitudes."""
    from saltation.report import Section
    from saltation.reproduce._study import points_grid
    from saltation.sweeps import GridJob

    def tasks(quick: bool) -> tuple:
        return (GridJob("points", points_grid(quick=True, simulate=False, travelling=False)),)

    def render(store, doc, out) -> dict:
        ds = store.grid("points")
        doc.h(2, "Points")
        rows = ds.theory_a1.to_dataframe().reset_index()
        doc.table([str(c) for c in rows.columns], [[str(v) for v in row] for row in rows.itertuples(index=False)])
        return {"points.nc": out.dataset("points.nc", ds.drop_vars("elapsed"))}

    return Section("points", "the paper's quick grid, theory only", tasks, render)


if __name__ == "__main__":
    # The tasks under this module's name, not __main__'s: the workers import them by it.
    import _cluster_tasks
    from saltation.cli import main
    from saltation.reproduce import _sections

    own = _cluster_tasks.naps_section(
        int(os.environ[COUNT_ENV]), os.environ.get(LOG_ENV, ""), os.environ.get(HOLD_ENV, "")
    )
    _sections.SECTIONS = (*_sections.SECTIONS, own)
    sys.exit(main(sys.argv[1:]))
