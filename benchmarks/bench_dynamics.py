"""Benchmark of a long bed: the right-hand side, one bed from noise, and ten seeds as one batch.

Run ``python benchmarks/bench_dynamics.py`` (``--t-end 100`` for a quick look). The case is
``saltation simulate --J 4.7 --wavelengths 256 --modes 2048 --init noise --t-end 1000``
(NO at k_c, 8 modes per wavelength): it prints

* the right-hand side (``nonlinear_remainder``) at 2048 modes, median of many calls, wall and CPU,
  with the NUFFT at its size's floor and at ``--nufft-eps``;
* one bed by that command in a fresh process (seeds 1, 2, ...): steps, right-hand sides,
  seconds (median over ``--repeat`` seeds, wall and CPU), and the same with ``--nufft-eps``
  (1e-9: landing sums to that accuracy instead of the size's floor), alternating with it;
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
from saltation.simulation._run import initial_coefficients  # noqa: E402

WAVELENGTHS, MODES, J = 256, 2048, 4.70


def _clock(fn):
    w, c = time.perf_counter(), time.process_time()
    out = fn()
    return out, time.perf_counter() - w, time.process_time() - c


def rhs_benchmark(model, length: float, calls: int, nufft_eps: float = 0.0) -> tuple[float, float]:
    c = initial_coefficients("noise", MODES, WAVELENGTHS, 0.1, seed=1)
    model.nonlinear_remainder(c, length, nufft_eps=nufft_eps)
    walls, cpus = [], []
    for _ in range(calls):
        _, w, p = _clock(lambda: model.nonlinear_remainder(c, length, nufft_eps=nufft_eps))
        walls.append(w)
        cpus.append(p)
    return statistics.median(walls), statistics.median(cpus)


def single_bed(t_end: float, seed: int, nufft_eps: float | None = None) -> tuple[dict, float, float]:
    """The command itself in a fresh process: its JSON, wall seconds and CPU seconds."""
    argv = [sys.executable, "-m", "saltation", "simulate", "--J", str(J), "--wavelengths", str(WAVELENGTHS)]
    argv += ["--modes", str(MODES), "--init", "noise", "--t-end", f"{t_end:g}", "--seed", str(seed), "--json"]
    if nufft_eps is not None:
        argv += ["--nufft-eps", f"{nufft_eps:g}"]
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
    parser.add_argument("--nufft-eps", type=float, default=1e-9, help="the looser NUFFT accuracy timed")
    args = parser.parse_args()
    model = get_model("no", J)
    k = critical_point(model).k_c
    length = WAVELENGTHS * 2 * np.pi / k
    print(f"NO, J = {J}, k_c = {k:.6f}, {WAVELENGTHS} wavelengths, {MODES} modes (8 per wavelength)")
    for eps in (0.0, args.nufft_eps):
        wall, cpu = rhs_benchmark(model, length, args.calls, eps)
        what = f"NUFFT eps {eps:g}" if eps else "NUFFT at its size's floor"
        print(f"right-hand side, {what}: {1e3 * wall:.3f} ms wall, {1e3 * cpu:.3f} ms CPU (median of {args.calls})")
    # The default and the looser NUFFT alternate seed by seed, so a change of the machine's load hits both.
    timed: dict[float | None, list] = {None: [], args.nufft_eps: []}
    for seed in range(1, args.repeat + 1):
        for eps in timed:
            timed[eps].append(single_bed(args.t_end, seed, eps))
    w = c = 0.0
    for eps, runs in timed.items():
        result = runs[0][0]
        wall_s, cpu_s = statistics.median(r[1] for r in runs), statistics.median(r[2] for r in runs)
        if eps is None:
            w, c = wall_s, cpu_s
        flag = f" --nufft-eps {eps:g}" if eps is not None else ""
        print(
            f"one bed to t = {args.t_end:g} (saltation simulate{flag}, seed 1): {result['steps']} steps, "
            f"{result['evaluations']} right-hand sides, {wall_s:.1f} s wall, {cpu_s:.1f} s CPU "
            f"({1e3 * cpu_s / result['evaluations']:.2f} ms CPU per right-hand side; median of {len(runs)})"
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
