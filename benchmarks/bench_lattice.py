"""Benchmark of the lattice model: site-updates per second, numba against vectorised numpy and a per-site loop.

Run ``python benchmarks/bench_lattice.py``. Every rate is the median of
``--repeat`` timings in the same run (the machine is shared and noisy). Goals
(issue 12): >= 1e8 site-updates/s for the parallel rules on a 1024 x 1024 bed,
>= 1e7 for random-sequential updates, and the ratio to a straightforward
per-site Python loop of the same rules (``saltation.lattice.reference_advance``).

The vectorised-numpy step below is the best plain-numpy formulation found
(landing cells and weights as arrays, the scatter by ``np.bincount``, creep by
``np.roll``); it is here to justify the choice of numba, not part of the package.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numba  # noqa: E402
import numpy as np  # noqa: E402

from saltation.lattice import JUMPS, advance, reference_advance, set_threads  # noqa: E402

PARAMS = {"L0": 10.5, "b": 2.0, "q": 0.1, "D": 0.8}


def numpy_step(h: np.ndarray, L0: float, b: float, q: float, D: float, jump: str) -> np.ndarray:
    """One parallel step in vectorised numpy (2D, wind along the last axis)."""
    ny, nx = h.shape
    L = np.maximum(L0 + b * h, 0.0)
    n = np.floor(L + 0.5) if jump == "round" else np.floor(L)
    base = np.arange(ny)[:, None] * nx
    x = np.arange(nx)[None, :]
    cell = (base + (x + n.astype(np.int64)) % nx).ravel()
    if jump == "split":
        f = (L - n).ravel()
        nxt = (base + (x + n.astype(np.int64) + 1) % nx).ravel()
        gain = np.bincount(cell, q * (1.0 - f), h.size) + np.bincount(nxt, q * f, h.size)
    else:
        gain = q * np.bincount(cell, minlength=h.size)
    s = h - q + gain.reshape(h.shape)
    near = np.roll(s, 1, 0) + np.roll(s, -1, 0) + np.roll(s, 1, 1) + np.roll(s, -1, 1)
    up, down = np.roll(s, 1, 0), np.roll(s, -1, 0)
    diag = np.roll(up, 1, 1) + np.roll(up, -1, 1) + np.roll(down, 1, 1) + np.roll(down, -1, 1)
    return s + D * (near / 6.0 + diag / 12.0 - s)


def rate(fn, sites: int, repeat: int) -> float:
    """Median site-updates per second of ``fn`` (which advances ``sites`` site-steps)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return sites / float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--size", type=int, default=1024)
    parser.add_argument("--steps", type=int, default=20)
    parser.add_argument("--repeat", type=int, default=5)
    args = parser.parse_args()
    rng = np.random.default_rng(1)
    N = args.size
    h = 0.5 * rng.standard_normal((N, N))
    small = 0.5 * rng.standard_normal((32, 32))
    print(
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores visible, numpy {np.__version__}, "
        f"numba {numba.__version__}; {N} x {N} bed, L0 = 10.5, b = 2, q = 0.1, D = 0.8; median of {args.repeat}"
    )
    print(f"\n{'rule':<8}{'numba 1 thread':>16}{'numba 2 threads':>17}{'numpy':>12}{'Python loop':>14}"
          f"{'numba/loop':>12}{'numba/numpy':>13}")  # fmt: skip
    for jump in JUMPS:
        advance(h, 1, **PARAMS, jump=jump)  # compile (cached after the first run)
        set_threads(1)
        one = rate(lambda j=jump: advance(h, args.steps, **PARAMS, jump=j), h.size * args.steps, args.repeat)
        set_threads(2)
        advance(h, 1, **PARAMS, jump=jump)
        two = rate(lambda j=jump: advance(h, args.steps, **PARAMS, jump=j), h.size * args.steps, args.repeat)
        set_threads(1)
        vec = rate(lambda j=jump: numpy_step(h, **PARAMS, jump=j), h.size, args.repeat)
        loop = rate(lambda j=jump: reference_advance(small, 1, **PARAMS, jump=j), small.size, 3)
        best = max(one, two)
        print(f"{jump:<8}{one:>16.3g}{two:>17.3g}{vec:>12.3g}{loop:>14.3g}{best / loop:>12.3g}{best / vec:>13.3g}")
    print("\nrandom-sequential (one thread; h.size events per step, sites drawn with replacement):")
    for jump in JUMPS:
        advance(h[:8, :8], 1, **PARAMS, jump=jump, update="sequential", seed=0)
        seq = rate(lambda j=jump: advance(h, 2, **PARAMS, jump=j, update="sequential", seed=0), 2 * h.size, args.repeat)
        loop = rate(
            lambda j=jump: reference_advance(small, 1, **PARAMS, jump=j, update="sequential", seed=0), small.size, 3
        )
        print(f"  {jump:<6} numba {seq:.3g} site-updates/s, Python loop {loop:.3g}, ratio {seq / loop:.3g}")
    print("\n1D, 4096 sites, split, parallel:")
    line = 0.5 * rng.standard_normal(4096)
    advance(line, 1, **PARAMS)
    r1 = rate(lambda: advance(line, 2000, **PARAMS), line.size * 2000, args.repeat)
    print(f"  numba {r1:.3g} site-updates/s (20000 steps: {4096 * 20000 / r1:.2f} s)")


if __name__ == "__main__":
    main()
