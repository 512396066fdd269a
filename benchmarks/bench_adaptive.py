"""Benchmark: the cost of adaptive resolution at the paper's points (issue 9).

At both relations, J = 4.62 ... 4.80 and three wave numbers across each band,
times in the same run

* ``travelling_ripple`` at a fixed 32 modes (saltation 0.1's default) against the
  adaptive default, which also computes its error estimate;
* ``simulate`` at a fixed 32 modes stopping at the steady-state criterion alone
  (``verify=False``, 0.1's behaviour) against the adaptive default, which verifies
  the steady state against the travelling ripple of the same and twice the modes;

and prints the medians of the per-point ratios with the modes chosen and the
largest error estimate. Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_adaptive.py [--quick]``.
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from saltation import get_model
from saltation.linear import unstable_bands
from saltation.simulation import Resolution, simulate
from saltation.travelling import travelling_ripple

FLUXES = (4.62, 4.65, 4.70, 4.75, 4.80)
FRACTIONS = (0.2, 0.5, 0.8)


def best_of(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="one J per relation, one repeat")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    fluxes = FLUXES[2:3] if args.quick else FLUXES
    repeat = 1 if args.quick else args.repeat
    print(
        f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, numpy {np.__version__}; median of {repeat} per point"
    )
    ratios: dict[str, list[float]] = {"travelling": [], "simulate": []}
    worst = 0.0
    modes: dict[str, set[int]] = {"travelling": set(), "simulate": set()}
    for name in ("no", "symmetric"):
        for J in fluxes:
            model = get_model(name, J)
            band = unstable_bands(model)[0]
            for f in FRACTIONS:
                k = band.k_low + f * (band.k_high - band.k_low)
                fixed = best_of(lambda m=model, k=k: travelling_ripple(m, k, n_modes=32), repeat)
                adaptive_ripple = travelling_ripple(model, k)
                adaptive = best_of(lambda m=model, k=k: travelling_ripple(m, k).error_estimate, repeat)
                ratios["travelling"].append(adaptive / fixed)
                modes["travelling"].add(adaptive_ripple.n_modes)
                worst = max(worst, adaptive_ripple.error_estimate)
                sim_fixed = best_of(
                    lambda m=model, k=k: simulate(m, k, resolution=Resolution(n_modes=32, verify=False)), repeat
                )
                run = simulate(model, k)
                sim_adaptive = best_of(lambda m=model, k=k: simulate(m, k), repeat)
                ratios["simulate"].append(sim_adaptive / sim_fixed)
                modes["simulate"].add(run.n_modes)
                worst = max(worst, run.error_estimate)
                print(
                    f"{name:9s} J = {J:.2f} k = {k:.4f}: travelling {fixed * 1e3:6.1f} -> {adaptive * 1e3:6.1f} ms "
                    f"({adaptive_ripple.n_modes} modes), "
                    f"simulate {sim_fixed * 1e3:6.1f} -> {sim_adaptive * 1e3:6.1f} ms "
                    f"({run.n_modes} modes, {run.status.name}, est {run.error_estimate:.1e})"
                )
    for key, values in ratios.items():
        print(
            f"{key}: adaptive / fixed-32 time, median {np.median(values):.2f} (range {min(values):.2f}-"
            f"{max(values):.2f}); modes chosen {sorted(modes[key])}"
        )
    print(f"largest error estimate: {worst:.2e} (tol 1e-8)")


if __name__ == "__main__":
    main()
