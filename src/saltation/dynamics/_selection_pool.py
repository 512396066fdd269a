"""The seeds of a selection study on a local process pool, in order.

This pool repeats what the sweep engine's local executor (``saltation.sweeps``: fork server,
one-thread BLAS, the cores this process may use) does; the sweep engine sits above the science
packages, which may not import it, so the studies of this package keep their own small pool until
they run on a shared time-run driver below both.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

from .._validation import check_integer

__all__ = ["check_seeds", "pool_map"]


def _cpu_count() -> int:
    # The cores this process may use, as the sweep engine counts them (the engine sits above this package).
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def pool_map(function: Any, items: list[Any], workers: int | None) -> list[Any]:
    """``function`` over ``items`` on a local process pool (fork server, one-thread BLAS), in order."""
    n = min(_cpu_count() if workers is None else check_integer("workers", workers), len(items))
    if n <= 1:
        return [function(item) for item in items]
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor

    ctx = multiprocessing.get_context("forkserver")
    added = [v for v in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS") if v not in os.environ]
    os.environ.update(dict.fromkeys(added, "1"))
    try:
        with ProcessPoolExecutor(max_workers=n, mp_context=ctx) as pool:
            return list(pool.map(function, items))
    finally:
        for v in added:
            os.environ.pop(v, None)


def check_seeds(seeds: int | Sequence[int]) -> list[int]:
    seed_list = list(range(check_integer("seeds", seeds))) if isinstance(seeds, int) else [int(s) for s in seeds]
    if not seed_list:
        raise ValueError("seeds must not be empty")
    return seed_list
