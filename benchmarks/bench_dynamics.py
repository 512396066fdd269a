"""Benchmark of a long bed: the right-hand side, one bed from noise, and ten seeds as one batch.

Run ``python benchmarks/bench_dynamics.py`` (``--t-end 100`` for a quick look). The case is
``saltation simulate --J 4.7 --wavelengths 256 --modes 2048 --init noise --t-end 1000``
(NO at k_c, 8 modes per wavelength): it prints

* the right-hand side (``nonlinear_remainder``) at 2048 modes, median of many calls, wall and CPU;
* one bed by that command in a fresh process (seeds 1, 2, ...): steps, right-hand sides,
  seconds (median over ``--repeat`` seeds, wall and CPU);
* ten seeds as one batch (a state of shape (10, 2048), one step size for all) on the
  exponential integrator of :mod:`saltation.integrate`, against the single bed of the same
  run, where that integrator takes batches (else it says so).

Timings are medians; CPU seconds are given beside wall seconds because a shared machine's
wall clock measures its other load. BLAS is pinned to one thread before numpy loads.
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import json  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402

from saltation import critical_point, get_model  # noqa: E402
from saltation.simulation import initial_coefficients  # noqa: E402

WAVELENGTHS, MODES, J = 256, 2048, 4.70


def _clock(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def rhs_benchmark(model, length: float, calls: int) -> tuple[float, float]:
    c = initial_coefficients("noise", MODES, WAVELENGTHS, 0.1, seed=1)
    model.nonlinear_remainder(c, length)
    walls, cpus = [], []
    for _ in range(calls):
        _, w, p = _clock(lambda: model.nonlinear_remainder(c, length))
        walls.append(w)
        cpus.append(p)
    return statistics.median(walls), statistics.median(cpus)


def single_bed(t_end: float, seed: int) -> tuple[dict, float, float]:
    """The command itself in a fresh process: its JSON, wall seconds and CPU seconds."""
    argv = [sys.executable, "-m", "saltation", "simulate", "--J", str(J), "--wavelengths", str(WAVELENGTHS)]
    argv += ["--modes", str(MODES), "--init", "noise", "--t-end", f"{t_end:g}", "--seed", str(seed), "--json"]
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    w = time.perf_counter()
    proc = subprocess.run(argv, check=True, capture_output=True, text=True)
    wall = time.perf_counter() - w
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    return json.loads(proc.stdout), wall, cpu


def batch_of_seeds(model, length: float, t_end: float, seeds: list[int]):
    """Ten beds as one (batch, modes) state on saltation.integrate's integrator, or None if it takes no batch."""
    try:
        from saltation._fourier import wavenumbers
        from saltation.integrate import ETDIntegrator, SemilinearProblem
    except ImportError:
        return None
    kappa = wavenumbers(MODES, length)
    L = np.asarray(model.linear_symbol(kappa), dtype=complex)
    L[0] = 0.0
    problem = SemilinearProblem(linear=L, remainder=lambda d: model.nonlinear_remainder(d, length), kappa=kappa)
    integrator = ETDIntegrator(problem, fundamental=WAVELENGTHS)
    c0 = np.array([initial_coefficients("noise", MODES, WAVELENGTHS, None, seed=s) for s in seeds])
    integrator.start(c0)

    def run():
        while integrator.t < t_end:
            integrator.advance(t_end)
        return integrator

    return _clock(run)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--t-end", type=float, default=1000.0)
    parser.add_argument("--repeat", type=int, default=1, help="seeds of the single-bed run (median)")
    parser.add_argument("--calls", type=int, default=200, help="right-hand sides timed")
    parser.add_argument("--no-batch", action="store_true")
    args = parser.parse_args()
    model = get_model("no", J)
    k = critical_point(model).k_c
    length = WAVELENGTHS * 2 * np.pi / k
    wall, cpu = rhs_benchmark(model, length, args.calls)
    print(f"NO, J = {J}, k_c = {k:.6f}, {WAVELENGTHS} wavelengths, {MODES} modes (8 per wavelength)")
    print(f"right-hand side: {1e3 * wall:.3f} ms wall, {1e3 * cpu:.3f} ms CPU (median of {args.calls})")
    runs = [single_bed(args.t_end, seed) for seed in range(1, args.repeat + 1)]
    w = statistics.median(r[1] for r in runs)
    c = statistics.median(r[2] for r in runs)
    result = runs[0][0]
    print(
        f"one bed to t = {args.t_end:g} (saltation simulate, seed 1): {result['steps']} steps, "
        f"{result['evaluations']} right-hand sides, {w:.1f} s wall, {c:.1f} s CPU "
        f"({1e3 * c / result['evaluations']:.2f} ms CPU per right-hand side; median of {len(runs)})"
    )
    if args.no_batch:
        return
    batch = batch_of_seeds(model, length, args.t_end, list(range(1, 11)))
    if batch is None:
        print("ten seeds as one batch: saltation.integrate is not available in this installation")
        return
    integrator, bw, bc = batch
    print(
        f"ten seeds as one batch: {integrator.steps} steps, {integrator.evaluations} batch right-hand sides, "
        f"{bw:.1f} s wall, {bc:.1f} s CPU = {bw / w:.2f}x (wall) / {bc / c:.2f}x (CPU) one bed"
    )


if __name__ == "__main__":
    main()
