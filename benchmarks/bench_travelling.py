"""Benchmark of the travelling-ripple solver: Newton, continuation points, Bloch stability.

Run ``python benchmarks/bench_travelling.py``. BLAS is pinned to one thread before
numpy loads (the matrices are small; threads only add overhead and contention),
so the figures are for one core. Goals (issue 5): < 1 ms per continuation point
at 32 modes, a 200-point branch with its stability in < 2 s.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from saltation.models import get_law  # noqa: E402
from saltation.travelling import (  # noqa: E402
    bloch_stability,
    continue_branch,
    eckhaus_boundary,
    travelling_ripple,
)


def median_of(fn, repeat: int) -> float:
    """Median wall time of ``repeat`` calls (the machine is shared: the median is robust to bursts)."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def _law(spec: str, J: float):
    name, _, rest = spec.partition(":")
    params = {kv.split("=")[0]: float(kv.split("=")[1]) for kv in rest.split(",") if kv}
    return get_law(name, J, **params)


def continuation_ratio(spec: str, J: float, n_modes: int, repeat: int) -> float:
    """Median ms per point of 200-point k-branches, law and NO timed alternately; prints and returns the ratio.

    Alternating the two within one loop exposes both to the same load on a
    shared machine, so the ratio of medians is steadier than either time.
    """
    models = {"no": _law("no", J), spec: _law(spec, J)}
    times: dict[str, list[float]] = {key: [] for key in models}
    for m in models.values():  # warm caches and imports
        continue_branch(m, n_modes=n_modes, n_points=20, max_step=0.004, stability=False)
    for _ in range(repeat):
        for key, m in models.items():
            t0 = time.perf_counter()
            b = continue_branch(m, n_modes=n_modes, n_points=200, max_step=0.004, stability=False)
            times[key].append((time.perf_counter() - t0) / len(b))
    no, law = float(np.median(times["no"])), float(np.median(times[spec]))
    print(f"  continuation point, {n_modes} modes: NO {no * 1e3:.3f} ms, {spec} {law * 1e3:.3f} ms", end="")
    print(f": ratio {law / no:.2f}")
    return law / no


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--J", type=float, default=4.8)
    parser.add_argument("--modes", dest="n_modes", type=int, default=32)
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument(
        "--law",
        dest="laws",
        action="append",
        default=None,
        metavar="NAME[:KEY=VALUE,...]",
        help="A registered law with parameters (repeatable; default: no, symmetric).",
    )
    parser.add_argument(
        "--ratio",
        dest="ratios",
        action="append",
        default=None,
        metavar="NAME[:KEY=VALUE,...]",
        help="Cost of a continuation point of this law over a Nishimori-Ouchi point at the same modes, "
        "the two timed alternately in one run (repeatable; the README's table).",
    )
    args = parser.parse_args()
    print(f"J = {args.J}, n_modes = {args.n_modes}, median of {args.repeat}; BLAS threads = 1")
    if args.ratios:
        for spec in args.ratios:
            continuation_ratio(spec, args.J, args.n_modes, args.repeat)
        return
    for spec in args.laws or ["no", "symmetric"]:
        name, _, rest = spec.partition(":")
        params = {kv.split("=")[0]: float(kv.split("=")[1]) for kv in rest.split(",") if kv}
        model = get_law(name, args.J, **params)
        cold = median_of(lambda m=model: travelling_ripple(m, 4.5, n_modes=args.n_modes), args.repeat)
        r = travelling_ripple(model, 4.5, n_modes=args.n_modes)
        warm = median_of(lambda m=model, g=r: travelling_ripple(m, 4.52, n_modes=args.n_modes, guess=g), args.repeat)
        full = median_of(lambda rr=r: bloch_stability(rr), args.repeat)
        # A 200-point branch across the band (small steps so that it has 200 points).
        t_branch = median_of(
            lambda m=model: continue_branch(m, n_modes=args.n_modes, n_points=200, max_step=0.004, stability=False),
            args.repeat,
        )
        t_stab = median_of(
            lambda m=model: continue_branch(m, n_modes=args.n_modes, n_points=200, max_step=0.004, stability=True),
            args.repeat,
        )
        b = continue_branch(model, n_modes=args.n_modes, n_points=200, max_step=0.004, stability=False)
        n = len(b)
        t_eck = median_of(lambda m=model: eckhaus_boundary(m, n_modes=16), 1)
        print(f"\n{model.label} {params or ''} (k = 4.5, a1 = {r.a1:.4f}, Newton iterations {r.iterations}):")
        print(f"  travelling_ripple from the flat bed (amplitude continuation + Newton): {cold * 1e3:8.2f} ms")
        print(f"  travelling_ripple from a neighbour's guess:                          {warm * 1e3:8.2f} ms")
        print(f"  bloch_stability, full operator, {r.n_modes - 1} modes per sign, refined:     {full * 1e3:8.2f} ms")
        print(f"  branch of {n} points, no stability: {t_branch:6.3f} s = {t_branch / n * 1e3:6.2f} ms/point "
              f"(mean corrector iterations {np.mean(b.corrector_iterations):.2f})")  # fmt: skip
        print(f"  branch of {n} points with Bloch stability: {t_stab:6.3f} s = {t_stab / n * 1e3:6.2f} ms/point")
        print(f"  eckhaus_boundary at J = {args.J} (16 modes):                          {t_eck:8.3f} s")


if __name__ == "__main__":
    main()
