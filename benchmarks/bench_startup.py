"""Benchmark: how quickly the ``saltation`` command starts.

Times, in fresh processes and in the same run (the cases alternate, so a change
of load touches all of them alike),

* ``saltation --help`` (target: at most 0.3 s of CPU on a 2-core machine),
* ``saltation --version``,
* ``saltation linear --model no --json`` (a whole command: NumPy, SciPy's
  optimisers and the critical point; target: at most 0.7 s of CPU),

against ``python -c "import numpy"``, the floor of any scientific Python
command, and ``python -c "import scipy.optimize"``, the floor of ``linear``
(SciPy's root finders). Each process's CPU time (user + system, its threads
included) comes from ``resource.getrusage(RUSAGE_CHILDREN)`` around it; the
wall time is the parent's clock. Prints medians and their ratio to ``import
numpy``, and with ``--json FILE`` writes every sample. Exit status 1 with
``--check`` when a target is missed.

Run: ``.venv/bin/python benchmarks/bench_startup.py [--repeat 15] [--json startup.json]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import resource
import shutil
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: Target CPU seconds by case (None: measured, no target).
TARGETS = {"help": 0.3, "version": None, "linear": 0.7, "import numpy": None, "import scipy.optimize": None}


def saltation_command() -> list[str]:
    """The console script of this interpreter's environment (what a user runs), else ``-m saltation``."""
    script = Path(sys.executable).with_name("saltation")
    if script.is_file() and os.access(script, os.X_OK):
        return [str(script)]
    found = shutil.which("saltation")
    return [found] if found else [sys.executable, "-m", "saltation"]


def cases() -> dict[str, list[str]]:
    program = saltation_command()
    return {
        "help": [*program, "--help"],
        "version": [*program, "--version"],
        "linear": [*program, "linear", "--model", "no", "--json"],
        "import numpy": [sys.executable, "-c", "import numpy"],
        # What ``linear`` cannot go below while SciPy finds its roots (brentq, minimize_scalar).
        "import scipy.optimize": [sys.executable, "-c", "import scipy.optimize"],
    }


def run_once(argv: list[str]) -> tuple[float, float]:
    """(CPU seconds, wall seconds) of one fresh process running ``argv``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    done = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, check=False)
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if done.returncode != 0:
        raise SystemExit(f"bench_startup: {' '.join(argv)} failed ({done.returncode}): {done.stderr.decode()[-500:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, wall


def machine() -> dict[str, object]:
    load = os.getloadavg() if hasattr(os, "getloadavg") else (float("nan"),) * 3
    return {
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
        "python": f"{platform.python_implementation()} {platform.python_version()}",
        "platform": platform.platform(),
        "load_average": [round(x, 2) for x in load],
        "OPENBLAS_NUM_THREADS": os.environ.get("OPENBLAS_NUM_THREADS"),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeat", type=int, default=15, help="runs of each case (default 15)")
    parser.add_argument("--json", metavar="FILE", help="write the machine, every sample and the medians")
    parser.add_argument("--check", action="store_true", help="exit 1 if a median misses its target")
    args = parser.parse_args(argv)
    if args.repeat < 1:
        parser.error(f"--repeat must be >= 1, got {args.repeat}")
    table = cases()
    for argv_ in table.values():  # one untimed run each: the files are in the page cache for all
        run_once(argv_)
    samples: dict[str, dict[str, list[float]]] = {name: {"cpu": [], "wall": []} for name in table}
    for _ in range(args.repeat):
        for name, argv_ in table.items():
            cpu, wall = run_once(argv_)
            samples[name]["cpu"].append(cpu)
            samples[name]["wall"].append(wall)
    floor = statistics.median(samples["import numpy"]["cpu"])
    floor_wall = statistics.median(samples["import numpy"]["wall"])
    info = machine()
    print(
        f"machine: {info['processor']}, {info['cpus']} CPUs, {info['python']}, load {info['load_average']}; "
        f"medians of {args.repeat} fresh processes, alternating"
    )
    print(f"{'case':<22} {'CPU s':>7} {'wall s':>7} {'CPU / numpy':>12} {'target':>8}")
    medians: dict[str, dict[str, float | bool | None]] = {}
    missed = []
    for name in table:
        cpu = statistics.median(samples[name]["cpu"])
        wall = statistics.median(samples[name]["wall"])
        target = TARGETS[name]
        met = None if target is None else cpu <= target
        if met is False:
            missed.append(name)
        medians[name] = {
            "cpu": cpu,
            "wall": wall,
            "cpu_ratio": cpu / floor,
            "wall_ratio": wall / floor_wall,
            "target_cpu": target,
            "met": met,
        }
        mark = "" if target is None else f"<= {target:g}" + (" ok" if met else " MISSED")
        print(f"{name:<22} {cpu:7.3f} {wall:7.3f} {cpu / floor:12.2f} {mark:>8}")
    if args.json:
        record = {"machine": info, "repeat": args.repeat, "commands": table, "samples": samples, "medians": medians}
        Path(args.json).write_text(json.dumps(record, indent=2) + "\n", encoding="utf-8")
        print(f"wrote {args.json}")
    return 1 if args.check and missed else 0


if __name__ == "__main__":
    sys.exit(main())
