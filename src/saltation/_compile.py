"""Compile saltation's numba kernels into numba's on-disk cache: ``python -m saltation._compile``.

The kernels are compiled at their first call and cached beside their modules
(``cache=True``), so only the first process after an install pays for it (about
4 s on the project's 2-core machine). ``make install`` runs this once, so that the
first study does not compile them in each of its worker processes. Each kernel is
called with the argument types its callers pass, which is what numba's cache is
keyed on.
"""

from __future__ import annotations

import time


def compile_kernels() -> float:
    """Call every compiled kernel once on a tiny problem; return the seconds it took."""
    import numpy as np

    from .lattice import advance, set_threads
    from .models import Symmetric

    start = time.perf_counter()
    bed = np.linspace(0.0, 1.0, 32).reshape(4, 8)
    for update in ("parallel", "sequential"):
        advance(bed, 1, L0=2.5, b=1.0, q=0.1, D=0.5, jump="split", update=update, seed=0)
    # The threaded kernel of 2D beds, which set_threads(n > 1) selects for beds of at least
    # THREAD_MIN_SITES sites (where numba has a second thread: else the serial one runs).
    threads = set_threads()
    try:
        set_threads(2)
        big = np.zeros((128, 128))
        advance(big, 1, L0=2.5, b=1.0, q=0.1, D=0.5, jump="split", update="parallel", seed=0)
    finally:
        set_threads(threads)
    length, n = 2.0, 8
    xi = np.arange(n) * (length / n)
    coefficients = np.zeros((2, 4), dtype=complex)
    coefficients[:, 1] = 0.01
    heights = 0.02 * np.cos(2.0 * np.pi * xi / length)[None, :].repeat(2, axis=0)
    Symmetric(5.0).landing_points_rows(xi, heights, coefficients, length)
    return time.perf_counter() - start


if __name__ == "__main__":
    print(f"saltation: numba kernels compiled and cached in {compile_kernels():.1f} s")
