"""Benchmark of the general saltation law's gain: cost per law, and the hop distribution's accuracy.

Run ``python benchmarks/bench_laws.py``. For every registered law (at a tenth of
each parameter's range, the strength of tests/test_laws.py) it times the
right-hand side at 32, 64 and 128 modes against the Nishimori–Ouchi law's in the
same run (alternately, medians), and for a hop-length distribution it shows how
the gain, the expected pushforward by the characteristic function,
:math:`\\hat g_m = (J/N_q)\\sum_j N_j e^{-i\\kappa_m\\xi_j}\\chi(\\kappa_m, L_j)`, converges with the
quadrature points: geometrically, as the trapezoid rule does for a periodic
analytic integrand. BLAS is pinned to one thread before numpy loads.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from saltation.models import LAWS, SaltationLaw, get_law  # noqa: E402
from saltation.travelling import travelling_ripple  # noqa: E402


def _law(name: str, J: float):
    cls = LAWS[name]
    params = {}
    if issubclass(cls, SaltationLaw):
        for key, p in cls.parameters.items():
            far = p.max if p.max - p.default >= p.default - p.min else p.min
            params[key] = p.default + 0.1 * (far - p.default)
    return get_law(name, J, **params)


def _time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--J", type=float, default=4.8)
    parser.add_argument("--repeat", type=int, default=21)
    args = parser.parse_args()
    k = 4.5
    length = 2 * np.pi / k
    ref = _law("no", args.J)
    ripple = travelling_ripple(ref, k, n_modes=32)
    print(f"rhs per call at J = {args.J}, k = {k}, the NO ripple's profile; median of {args.repeat}; BLAS threads = 1")
    print(f"{'law':24s}" + "".join(f"{n:>22d}" for n in (32, 64, 128)))
    for name in sorted(LAWS):
        law = _law(name, args.J)
        cells = []
        for n in (32, 64, 128):
            c = np.zeros(n, complex)
            c[: ripple.coefficients.size] = ripple.coefficients
            t_law = _time(lambda law=law, c=c: law.rhs(c, length), args.repeat)
            t_no = _time(lambda c=c: ref.rhs(c, length), args.repeat)
            cells.append(f"{t_law * 1e6:8.0f} us ({t_law / t_no:4.1f}x NO)")
        print(f"{name:24s}" + "".join(f"{cell:>22s}" for cell in cells))
    # The hop distribution's gain against its quadrature: the difference to 8 points per mode.
    spread = next(n for n, c in LAWS.items() if issubclass(c, SaltationLaw) and not c.deterministic)
    law = _law(spread, args.J)
    c = ripple.coefficients
    reference = law.gain_coefficients(c, length, 8 * c.size)
    print(f"\n{spread}: gain against quadrature points per mode (max difference to 8 per mode)")
    for per in (2, 3, 4, 6):
        diff = np.abs(law.gain_coefficients(c, length, per * c.size) - reference).max()
        print(f"  {per} points per mode: {diff:.2e}")


if __name__ == "__main__":
    main()
