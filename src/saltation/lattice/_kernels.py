"""Compiled kernels of the lattice model (numba), one step or many per call.

Why numba and not vectorised numpy: the parallel saltation step is a scatter
(every site adds q to one or two cells a height-dependent distance downwind),
which numpy can only do with ``np.bincount``/``np.add.at`` over temporary index
and weight arrays, and random-sequential updates are a true loop over sites.
Measured on the project's 2-core machine (benchmarks/bench_lattice.py, 1024 x
1024, median of 7, other work running): numba 2.1–2.8e8 site-updates/s on one
thread for the parallel rules against 0.8–1.2e7 for the best vectorised numpy
step (22–25x) and ~1e6 for a per-site Python loop (210–265x); random-sequential
1.75–1.94e7 site-updates/s, which numpy cannot express except as that Python loop.
No numpy fallback is kept: numba is a dependency, and the pure-Python
:func:`saltation.lattice.reference_advance` is the slow path the tests use.

Conventions: ``h`` is C-contiguous float64, indexed ``[y, x]`` (1D beds are
one row), the wind blows along +x (the last axis), boundaries are periodic.
Jump rules are coded as integers (``FLOOR``, ``ROUND``, ``SPLIT``) so that one
compiled function serves all three; the branch is the same at every site, so
it costs nothing measurable.
"""

from __future__ import annotations

import math

import numba
import numpy as np
from numba import njit, prange

from ._rules import FLOOR, ROUND, SPLIT

__all__ = ["FLOOR", "ROUND", "SPLIT", "parallel_steps", "sequential_steps", "set_threads"]


#: Threads of the parallel-update kernel; 1 (the default) runs the serial kernel.
_THREADS = [1]


def set_threads(n: int | None = None) -> int:
    """Threads for parallel updates of 2D beds (None: leave as is); return the count in use.

    The default is one thread: on a shared 2-core machine the
    threaded kernel was measured slower than the serial one whenever other
    work ran (benchmarks/bench_lattice.py reports both), and a single thread
    already exceeds 1e8 site-updates per second.
    """
    if n is not None:
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise ValueError(f"threads must be an integer >= 1, got {n!r}")
        n = min(int(n), int(getattr(numba.config, "NUMBA_NUM_THREADS", n)))
        numba.set_num_threads(n)
        _THREADS[0] = n
    return _THREADS[0]


@njit(cache=True, inline="always")
def _land(s, y, x, nx, L, q, jump):
    # Deposit q a distance L >= 0 downwind of (y, x) on a periodic row of s (one site at a time).
    if jump == SPLIT:
        n = math.floor(L)
        f = L - n
        j = x + int(n)
        if j >= nx:
            j %= nx
        j1 = j + 1
        if j1 == nx:
            j1 = 0
        s[y, j] += q * (1.0 - f)
        s[y, j1] += q * f
    else:
        if jump == FLOOR:
            n = math.floor(L)
        else:
            # Round half up (floor(L + 1/2)), the same in every implementation.
            n = math.floor(L + 0.5)
        j = x + int(n)
        if j >= nx:
            j %= nx
        s[y, j] += q


@njit(cache=True)
def _saltate_row(h, s, y, L0, b, q, jump, cell, frac):
    # s[y] = h[y] - q + what lands from h[y] (every flight length from h, the bed before the step).
    # Two passes: landing cells and fractions first (a loop the compiler vectorises), then the
    # scatter; measured 2x faster than one fused loop.
    nx = h.shape[1]
    offset = 0.5 if jump == ROUND else 0.0
    for x in range(nx):
        L = max(L0 + b * h[y, x], 0.0)
        n = math.floor(L + offset)
        frac[x] = L - n
        cell[x] = x + int(n)
        s[y, x] = h[y, x] - q
    if jump == SPLIT:
        for x in range(nx):
            j = cell[x]
            if j >= nx:
                j %= nx
            j1 = j + 1
            if j1 == nx:
                j1 = 0
            f = frac[x]
            s[y, j] += q - q * f
            s[y, j1] += q * f
    else:
        for x in range(nx):
            j = cell[x]
            if j >= nx:
                j %= nx
            s[y, j] += q


@njit(cache=True)
def _creep_row(s, out, y, ym, yp, D):
    # out[y] = s + D (stencil mean - s): (h_{i-1} + h_{i+1})/2 in 1D (ym = yp = -1),
    # (1/6) nearest + (1/12) diagonal neighbours in 2D (rows ym and yp of s).
    nx = s.shape[1]
    c0 = 1.0 - D
    if ym < 0:
        c2 = 0.5 * D
        for x in range(1, nx - 1):
            out[y, x] = c0 * s[y, x] + c2 * (s[y, x - 1] + s[y, x + 1])
        out[y, 0] = c0 * s[y, 0] + c2 * (s[y, nx - 1] + s[y, 1])
        out[y, nx - 1] = c0 * s[y, nx - 1] + c2 * (s[y, nx - 2] + s[y, 0])
        return
    c6 = D / 6.0
    c12 = D / 12.0
    for x in range(1, nx - 1):
        near = s[ym, x] + s[yp, x] + s[y, x - 1] + s[y, x + 1]
        diag = s[ym, x - 1] + s[ym, x + 1] + s[yp, x - 1] + s[yp, x + 1]
        out[y, x] = c0 * s[y, x] + c6 * near + c12 * diag
    for x in (0, nx - 1):
        xm = x - 1 if x > 0 else nx - 1
        xp = x + 1 if x < nx - 1 else 0
        near = s[ym, x] + s[yp, x] + s[y, xm] + s[y, xp]
        diag = s[ym, xm] + s[ym, xp] + s[yp, xm] + s[yp, xp]
        out[y, x] = c0 * s[y, x] + c6 * near + c12 * diag


@njit(cache=True)
def _creep_all(s, out, D):
    ny = s.shape[0]
    if ny == 1:
        _creep_row(s, out, 0, -1, -1, D)
        return
    for y in range(ny):
        _creep_row(s, out, y, y - 1 if y > 0 else ny - 1, y + 1 if y < ny - 1 else 0, D)


#: Steps per synchronisation of the threaded kernel: each thread advances its block of rows
#: with this many halo rows on each side, so the threads meet once per HALO_STEPS steps
#: instead of twice per step. On a loaded 2-core machine a barrier per step made the
#: threaded kernel ~20x slower than one thread under load (a descheduled thread stalls
#: every barrier); the redundant halo work is HALO_STEPS / rows-per-block (~6% at 512 x 512).
HALO_STEPS = 16


@njit(cache=True, parallel=True)
def _parallel_steps_threaded(h, steps, L0, b, q, D, jump, blocks):
    ny, nx = h.shape
    a = h.copy()
    out = np.empty_like(h)
    edges = np.linspace(0, ny, blocks + 1).astype(np.int64)
    done = 0
    while done < steps:
        k = min(HALO_STEPS, steps - done)
        for blk in prange(blocks):
            y0 = edges[blk]
            y1 = edges[blk + 1]
            m = y1 - y0 + 2 * k
            loc = np.empty((m, nx))
            sal = np.empty((m, nx))
            cell = np.empty(nx, np.int64)
            frac = np.empty(nx)
            for i in range(m):
                yy = (y0 - k + i) % ny
                for x in range(nx):
                    loc[i, x] = a[yy, x]
            # After local step j the rows [j, m - j) are exact; saltation is row-local,
            # creep needs one row on each side.
            for j in range(1, k + 1):
                for i in range(j - 1, m - j + 1):
                    _saltate_row(loc, sal, i, L0, b, q, jump, cell, frac)
                for i in range(j, m - j):
                    _creep_row(sal, loc, i, i - 1, i + 1, D)
            for i in range(k, m - k):
                for x in range(nx):
                    out[y0 - k + i, x] = loc[i, x]
        a, out = out, a
        done += k
    return a


@njit(cache=True)
def _saltate_into(h, y, buf, slot, L0, b, q, jump, cell, frac):
    # _saltate_row, writing row y of the saltated bed into row ``slot`` of ``buf``.
    nx = h.shape[1]
    offset = 0.5 if jump == ROUND else 0.0
    for x in range(nx):
        L = max(L0 + b * h[y, x], 0.0)
        n = math.floor(L + offset)
        frac[x] = L - n
        cell[x] = x + int(n)
        buf[slot, x] = h[y, x] - q
    if jump == SPLIT:
        for x in range(nx):
            j = cell[x]
            if j >= nx:
                j %= nx
            j1 = j + 1
            if j1 == nx:
                j1 = 0
            f = frac[x]
            buf[slot, j] += q - q * f
            buf[slot, j1] += q * f
    else:
        for x in range(nx):
            j = cell[x]
            if j >= nx:
                j %= nx
            buf[slot, j] += q


@njit(cache=True)
def _creep_slots(buf, out, y, sm, sy, sp, D):
    # 2D creep of row y from the saltated rows in slots sm (y - 1), sy (y), sp (y + 1) of buf.
    nx = buf.shape[1]
    c0 = 1.0 - D
    c6 = D / 6.0
    c12 = D / 12.0
    for x in range(1, nx - 1):
        near = buf[sm, x] + buf[sp, x] + buf[sy, x - 1] + buf[sy, x + 1]
        diag = buf[sm, x - 1] + buf[sm, x + 1] + buf[sp, x - 1] + buf[sp, x + 1]
        out[y, x] = c0 * buf[sy, x] + c6 * near + c12 * diag
    for x in (0, nx - 1):
        xm = x - 1 if x > 0 else nx - 1
        xp = x + 1 if x < nx - 1 else 0
        near = buf[sm, x] + buf[sp, x] + buf[sy, xm] + buf[sy, xp]
        diag = buf[sm, xm] + buf[sm, xp] + buf[sp, xm] + buf[sp, xp]
        out[y, x] = c0 * buf[sy, x] + c6 * near + c12 * diag


@njit(cache=True)
def _parallel_steps_serial(h, steps, L0, b, q, D, jump):
    # Row by row in place: the saltated rows live in a rolling buffer (slots y % 3, plus the
    # first and last rows for the periodic wrap), so each step reads and writes the bed once
    # (measured ~1.25x faster than a full saltated copy at 512 x 512; same operations, same result).
    ny, nx = h.shape
    a = h.copy()
    cell = np.empty(nx, np.int64)
    frac = np.empty(nx)
    if ny == 1:
        s = np.empty_like(h)
        for _ in range(steps):
            _saltate_row(a, s, 0, L0, b, q, jump, cell, frac)
            _creep_row(s, a, 0, -1, -1, D)
        return a
    buf = np.empty((5, nx))  # slots 0-2 rolling; 3: row ny - 1; 4: row 0
    for _ in range(steps):
        _saltate_into(a, ny - 1, buf, 3, L0, b, q, jump, cell, frac)
        _saltate_into(a, 0, buf, 4, L0, b, q, jump, cell, frac)
        if ny > 2:
            _saltate_into(a, 1, buf, 1, L0, b, q, jump, cell, frac)
        for y in range(ny):
            sy = 4 if y == 0 else (3 if y == ny - 1 else y % 3)
            sm = 3 if y == 0 else (4 if y == 1 else (y - 1) % 3)
            if y == ny - 1:
                sp = 4
            elif y + 1 == ny - 1:
                sp = 3
            else:
                sp = (y + 1) % 3
                if y + 1 >= 2:
                    _saltate_into(a, y + 1, buf, sp, L0, b, q, jump, cell, frac)
            _creep_slots(buf, a, y, sm, sy, sp, D)
    return a


#: Below this many sites a step is too short to be worth waking the thread pool.
THREAD_MIN_SITES = 16384


def parallel_steps(h: np.ndarray, steps: int, L0: float, b: float, q: float, D: float, jump: int) -> np.ndarray:
    """``steps`` parallel steps (saltation from the bed before the step, then creep); a new array."""
    h = np.ascontiguousarray(h, dtype=np.float64)
    threads = _THREADS[0]
    # Threads only when every block is much taller than its halo (else the halo work dominates).
    if threads > 1 and h.shape[0] >= 4 * HALO_STEPS * threads and h.size >= THREAD_MIN_SITES:
        return _parallel_steps_threaded(h, steps, L0, b, q, D, jump, threads)
    return _parallel_steps_serial(h, steps, L0, b, q, D, jump)


@njit(cache=True)
def _sequential_saltation(a, picks, L0, b, q, jump):
    nx = a.shape[1]
    for p in picks:
        y = p // nx
        x = p - y * nx
        L = L0 + b * a[y, x]
        if L < 0.0:
            L = 0.0
        a[y, x] -= q
        _land(a, y, x, nx, L, q, jump)


def sequential_steps(
    h: np.ndarray, steps: int, L0: float, b: float, q: float, D: float, jump: int, rng: np.random.Generator
) -> np.ndarray:
    """``steps`` random-sequential steps; a new array.

    One step is ``h.size`` saltation events, each at a site drawn uniformly (with
    replacement) from ``rng`` and using the bed as it is at that moment, then one
    parallel creep step. The picks of a step are drawn as one array,
    ``rng.integers(0, h.size, h.size)``, so any implementation given the same
    generator state makes the same moves.
    """
    a = np.array(h, dtype=np.float64, order="C", copy=True)
    s = np.empty_like(a)
    n = a.size
    for _ in range(steps):
        picks = rng.integers(0, n, n)
        _sequential_saltation(a, picks, L0, b, q, jump)
        _creep_all(a, s, D)
        a, s = s, a
    return a
