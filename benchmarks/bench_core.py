"""Benchmark: the shared core against an earlier commit's code, in the same run.

Two costs, each timed in fresh interpreters for this checkout and for a baseline
revision (default ``f42908c``, the last commit before the integrator and the
continuation engine became one core), alternately, so both see the same load:

1. one step of the 2D model (:func:`saltation.planform.simulate_planform`) at
   256 x 256 modes, Nishimori–Ouchi J = 4.70, from noise of amplitude 0.1 to a
   fixed time: wall time over the steps taken, with the 2D NUFFT gain at accuracy
   1e-9 in both (the baseline's row-by-row gain asks finufft for 1e-14, which
   finufft >= 2.6 refuses at this size);
2. one point of a 1D continuation (:func:`saltation.travelling.continue_branch`,
   200 points in k, 32 modes, J = 4.8, no stability): wall time over the points.

The baseline is checked out with ``git worktree`` into a temporary folder and
imported from its ``src`` folder; nothing of it is installed. Prints the median
of each and the ratio now / baseline (< 1: faster now).

Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_core.py [--baseline REV] [--repeat N]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

#: The timed code, run by each interpreter; it uses only API that both revisions have.
CHILD = r"""
import json, sys, time
import numpy as np
from saltation import get_model
from saltation.planform import simulate_planform
from saltation.travelling import continue_branch

case = sys.argv[1]
if case == "planform":
    model = get_model("no", 4.70)
    side = 32 * 2 * np.pi / 4.4934  # 32 critical wavelengths square: 8 modes per wavelength
    def run(t_end):
        return simulate_planform(model, (side, side), (256, 256), seed=1, amplitude=0.1, t_end=t_end,
                                 sample_interval=t_end, measure_defects=False, gain_method="nufft2d", nufft_eps=1e-9)
    run(0.02)  # imports, plans, first-call costs
    t0 = time.perf_counter()
    r = run(0.5)
    print(json.dumps({"seconds": (time.perf_counter() - t0) / r.steps, "count": int(r.steps)}))
else:
    model = get_model("no", 4.8)
    continue_branch(model, n_modes=32, n_points=20, max_step=0.004, stability=False)
    t0 = time.perf_counter()
    b = continue_branch(model, n_modes=32, n_points=200, max_step=0.004, stability=False)
    print(json.dumps({"seconds": (time.perf_counter() - t0) / len(b), "count": len(b)}))
"""


def _time(src: Path, case: str) -> dict:
    env = {**os.environ, "PYTHONPATH": str(src), "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}
    with tempfile.TemporaryDirectory() as cwd:  # not the checkout: its src must not shadow PYTHONPATH
        out = subprocess.run(
            [sys.executable, "-c", CHILD, case], env=env, cwd=cwd, capture_output=True, text=True, check=False
        )
    if out.returncode != 0:
        raise SystemExit(f"{case} at {src} failed:\n{out.stderr[-2000:]}")
    return json.loads(out.stdout.strip().splitlines()[-1])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--baseline", default="f42908c", help="git revision to compare with [f42908c]")
    parser.add_argument("--repeat", type=int, default=5, help="interpreters per case and revision [5]")
    parser.add_argument("--cases", default="planform,continuation")
    args = parser.parse_args()
    print(f"{platform.processor() or platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    print(f"numpy {np.__version__}; load average {os.getloadavg()[0]:.2f}")
    with tempfile.TemporaryDirectory() as tmp:
        base = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base), args.baseline],
                       check=True, capture_output=True)  # fmt: skip
        try:
            revision = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"],
                                      check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
            dirty = subprocess.run(["git", "-C", str(ROOT), "status", "--porcelain", "--untracked-files=no"],
                                   check=True, capture_output=True, text=True).stdout.strip()  # fmt: skip
            if dirty:
                revision += "+changes"
            for case in args.cases.split(","):
                times: dict[str, list[float]] = {"now": [], "baseline": []}
                counts = {}
                for _ in range(args.repeat):
                    for key, src in (("now", ROOT / "src"), ("baseline", base / "src")):
                        result = _time(src, case)
                        times[key].append(result["seconds"])
                        counts[key] = result["count"]
                now, old = float(np.median(times["now"])), float(np.median(times["baseline"]))
                unit, scale = ("ms per step", 1e3) if case == "planform" else ("ms per point", 1e3)
                print(
                    f"{case}: {revision} {now * scale:.2f} / {args.baseline} {old * scale:.2f} {unit} "
                    f"(medians of {args.repeat}; {counts['now']} / {counts['baseline']} per run): "
                    f"ratio {now / old:.3f}"
                )
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)], check=False)
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
