"""Benchmark: the symmetric simulation with the environment a user has, against one BLAS thread.

``saltation simulate --model symmetric --J 4.7 --k 4.5`` in fresh processes, two
environments alternating in one run: *default* (none of OPENBLAS_NUM_THREADS,
OMP_NUM_THREADS, MKL_NUM_THREADS set, as in a user's shell) and *one thread*
(``OPENBLAS_NUM_THREADS=1``, as the Makefile and CI set). Both on idle cores and
beside two busy processes (``python -c "while True: pass"``, started and stopped
here), which is where a multithreaded BLAS spins for cores it does not get. Each
process's CPU time (user + system, its threads included) comes from
``resource.getrusage(RUSAGE_CHILDREN)`` around it; the wall time is the parent's
clock. Prints the medians and the ratios default / one thread (target: at most
1.2 in CPU and in wall, since the solvers limit their BLAS to one thread
themselves); exit status 1 with ``--check`` when a ratio is above it.

Run: ``.venv/bin/python benchmarks/bench_blas.py [--repeat 5]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

TARGET = 1.2
VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")
CASE = ["simulate", "--model", "symmetric", "--J", "4.7", "--k", "4.5"]


def saltation_command() -> list[str]:
    exe = Path(sys.executable).with_name("saltation")
    return [str(exe)] if exe.exists() else [shutil.which("saltation") or "saltation"]


def environments() -> dict[str, dict[str, str]]:
    default = {k: v for k, v in os.environ.items() if k not in VARIABLES}
    return {"default": default, "one thread": {**default, "OPENBLAS_NUM_THREADS": "1"}}


def timed(command: list[str], env: dict[str, str]) -> tuple[float, float]:
    """(CPU, wall) seconds of one fresh process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime), wall


def measure(repeat: int, busy: int) -> dict[str, list[tuple[float, float]]]:
    command = [*saltation_command(), *CASE]
    envs = environments()
    loops = [subprocess.Popen([sys.executable, "-c", "while True: pass"]) for _ in range(busy)]
    try:
        time.sleep(0.5 if busy else 0.0)
        for env in envs.values():  # warm the file cache and the compiled code once
            subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
        samples: dict[str, list[tuple[float, float]]] = {name: [] for name in envs}
        for i in range(repeat):
            order = list(envs) if i % 2 == 0 else list(reversed(envs))
            for name in order:
                samples[name].append(timed(command, envs[name]))
        return samples
    finally:
        for loop in loops:
            loop.terminate()
            loop.wait()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="runs of each environment per load (default 5)")
    parser.add_argument("--check", action="store_true", help=f"exit 1 when a ratio is above {TARGET}")
    args = parser.parse_args(argv)
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"saltation {' '.join(CASE)}; medians of {args.repeat}, environments alternating")
    worst = 0.0
    for label, busy in (("idle cores", 0), ("beside two busy processes", 2)):
        samples = measure(args.repeat, busy)
        cpu = {name: statistics.median(s[0] for s in runs) for name, runs in samples.items()}
        wall = {name: statistics.median(s[1] for s in runs) for name, runs in samples.items()}
        r_cpu, r_wall = cpu["default"] / cpu["one thread"], wall["default"] / wall["one thread"]
        worst = max(worst, r_cpu, r_wall)
        print(
            f"{label}: default {cpu['default']:.3g} s CPU / {wall['default']:.3g} s wall, "
            f"OPENBLAS_NUM_THREADS=1 {cpu['one thread']:.3g} s CPU / {wall['one thread']:.3g} s wall; "
            f"ratio {r_cpu:.3g} CPU, {r_wall:.3g} wall (target <= {TARGET})"
        )
    return 1 if args.check and worst > TARGET else 0


if __name__ == "__main__":
    sys.exit(main())
