"""Benchmark: ``saltation reproduce`` from an empty folder (full, ``--quick``, the paper's sections alone) and a rerun.

Each case runs the command in a fresh process (``python -m saltation.cli reproduce
--out DIR``) and reports its wall time, the processor seconds of the process and its
workers (``os.wait4`` of the command, which collects its children), the machine's
load average before and after, and the Run table's total (which must be the
command's wall time). The rerun repeats the full case over its finished folder:
nothing is computed, no figure is drawn again.

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_reproduce.py [--cases full,quick,paper,rerun] [--workers N]``.
On a busy machine the wall times grow with the load; the CPU times do not (much).
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

CASES = {
    "full": [],
    "quick": ["--quick"],
    "paper": ["--sections", "paper"],
}


def run(out: Path, extra: list[str], workers: int) -> dict[str, float]:
    """One command in a fresh process: wall time, CPU seconds (with its workers), Run-table total."""
    command = [sys.executable, "-m", "saltation.cli", "reproduce", "--out", str(out), "--workers", str(workers), *extra]
    env = {**os.environ, "MPLBACKEND": "Agg", "OPENBLAS_NUM_THREADS": "1"}
    load = os.getloadavg()[0]
    start = time.perf_counter()
    proc = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    _, status, usage = os.wait4(proc.pid, 0)
    wall = time.perf_counter() - start
    stdout, stderr = proc.stdout.read(), proc.stderr.read()  # type: ignore[union-attr]
    if os.waitstatus_to_exitcode(status) != 0:
        raise SystemExit(f"{' '.join(command)} failed:\n{stderr}")
    md = (out / "report.md").read_text(encoding="utf-8")
    total = float(re.search(r"\| total \(the command's wall time\) \| ([0-9.e+-]+) \|", md).group(1))  # type: ignore[union-attr]
    done = sum(int(n) for n in re.findall(r"^\w+: \d+ tasks: (\d+) done", stderr, re.M))
    children = sum(
        float(x) for x in re.findall(r"\| compute: \w+ \| [^|]+ \| [^|]+ \| ([0-9.e+-]+) \|", md)
    )  # the workers' CPU, from the Run table (a pool's workers are not this process's children)
    del stdout
    return {
        "wall": wall,
        "cpu_main": usage.ru_utime + usage.ru_stime,
        "cpu_workers": children,
        "total": total,
        "done": done,
        "load_before": load,
        "load_after": os.getloadavg()[0],
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--cases", default="full,quick,paper,rerun", help="comma-separated: full, quick, paper, rerun")
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--keep", default=None, help="keep the output folders under this directory")
    args = parser.parse_args()
    cases = [c.strip() for c in args.cases.split(",")]
    print(
        f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores visible, "
        f"{args.workers} workers; Python {platform.python_version()}"
    )
    root = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="bench-reproduce-"))
    root.mkdir(parents=True, exist_ok=True)
    try:
        print(
            f"{'case':8} {'wall [s]':>9} {'table total':>12} {'CPU main':>9} {'CPU workers':>12} {'computed':>9} load"
        )
        for case in cases:
            if case == "rerun":
                out = root / "full"
                if not (out / "report.md").is_file():
                    run(out, CASES["full"], args.workers)
                r = run(out, CASES["full"], args.workers)
            else:
                out = root / case
                shutil.rmtree(out, ignore_errors=True)
                r = run(out, CASES[case], args.workers)
            print(
                f"{case:8} {r['wall']:9.1f} {r['total']:12.1f} {r['cpu_main']:9.1f} {r['cpu_workers']:12.1f} "
                f"{r['done']:9d} {r['load_before']:.1f} -> {r['load_after']:.1f}",
                flush=True,
            )
    finally:
        if not args.keep:
            shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    main()
