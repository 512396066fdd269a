"""Peak memory of each solver against its estimate in saltation.limits (one fresh process per run).

Prints ``solver size measured estimate ratio``: the measured figure is the
growth of the peak resident set (``ru_maxrss``) over the process's peak after
imports and a small warm-up run, so it counts what the run itself allocates.

    python benchmarks/bench_memory.py            # moderate sizes, about a minute
"""

from __future__ import annotations

import subprocess
import sys

RUNS = [
    ("travelling", 128),
    ("travelling", 192),
    ("simulate", 65536),
    ("paper", 4096),
    ("planform", 64),
    ("planform", 128),
    ("lattice", 200_000),
]

CHILD = r"""
import math, resource, sys
import numpy as np
import saltation as st
from saltation import limits
from saltation.lattice import run_lattice
from saltation.planform import simulate_planform
from saltation.simulation import Output, PaperOptions, Resolution, simulate
from saltation.travelling import travelling_ripple

def peak():
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024  # KiB on Linux

kind, n = sys.argv[1], int(sys.argv[2])
m = st.NishimoriOuchi(4.7)
travelling_ripple(m, 4.49, n_modes=12)
simulate(m, 4.49, t_end=0.1, resolution=Resolution(n_modes=8, verify=False))
simulate_planform(m, (2.8, 2.0), (8, 4), seed=1, t_end=0.1, measure_defects=False)
run_lattice(64, L0=10.5, b=2.0, q=0.1, D=0.8, steps=4, seed=1)
base = peak()
length = 2 * math.pi / 4.49
if kind == "travelling":
    travelling_ripple(m, 4.49, n_modes=n)
    estimate = limits.travelling_memory(n)
elif kind == "simulate":
    simulate(m, 4.49, t_end=0.05, resolution=Resolution(n_modes=n, verify=False), output=Output(max_snapshots=2))
    estimate = limits.spectral_memory(n, snapshots=2)
elif kind == "paper":
    dt = 0.25 * (length / n) ** 2
    simulate(m, 4.49, method="paper", options=PaperOptions(n_sites=n), t_end=3 * dt,
             resolution=Resolution(verify=False), output=Output(max_snapshots=2))
    estimate = limits.paper_memory(n, amplitude=0.1, length=length, snapshots=2)
elif kind == "planform":
    simulate_planform(m, (2.8 * n / 16, 2.8 * n / 16), (n, n), seed=1, t_end=0.05, measure_defects=False)
    estimate = limits.planform_memory(n, n)
else:
    run_lattice(n, L0=10.5, b=2.0, q=0.1, D=0.8, steps=400, seed=1)
    estimate = limits.lattice_memory(n, snapshots=200, samples=400)
measured = peak() - base
print(f"{kind:11s} {n:>9d} {measured / 2**20:10.1f} MiB {estimate / 2**20:10.1f} MiB {estimate / measured:6.2f}")
"""


def main() -> None:
    print(f"{'solver':11s} {'size':>9s} {'measured':>14s} {'estimate':>14s} {'ratio':>6s}")
    for kind, n in RUNS:
        out = subprocess.run([sys.executable, "-c", CHILD, kind, str(n)], capture_output=True, text=True, check=False)
        print(out.stdout.strip() or f"{kind} {n}: failed: {out.stderr.strip().splitlines()[-1:]}")


if __name__ == "__main__":
    main()
