"""Benchmark: the 2D continuum model (saltation.planform) [KBH eq. 8 in 2D].

1. Cost of one right-hand side at M x N_y modes against the 1D code times the
   number of rows (``model.nonlinear_remainder`` of every row, one by one): the
   batching gain. Both gain methods ("rows", "nufft2d") are timed, which is how
   ``gain_method="auto"`` was chosen.
2. Accuracy of the quadrature: the same 64 x 64 run from noise with 2 and 4
   takeoff points per mode.
3. The headline run: 256 x 256 modes (32 k_c-wavelengths square), Nishimori–Ouchi
   J = 4.70, from noise (amplitude 1e-3) to t = 100: wall time, steps, RHS.
4. Peak memory of a 512 x 512 run (a few steps, in a child process).
5. ``--symmetric``: the symmetric relation's landing points of every row in one compiled
   call (``Symmetric.landing_points_rows``) against the solver row by row (the base
   class's loop), on the report's symmetric run (48 x 48 modes, J = 5.0, from noise to
   t = 60), the two alternating in fresh processes.

Medians of repeated timings; the machine is shared, so ratios measured in the
same run matter more than absolute times. Run:
``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_planform.py [--quick] [--threads N]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import subprocess
import sys
import time

import numpy as np

from saltation import get_model
from saltation.linear import critical_point
from saltation.planform import PlanformGain, simulate_planform
from saltation.planform._layout import rows_from_coefficients
from saltation.planform._run import planform_initial

J = 4.70


def median_time(f, repeat: int = 5) -> float:
    f()
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        f()
        times.append(time.perf_counter() - t0)
    return float(np.median(times))


def domain(m: int, k_c: float) -> float:
    # 8 x-modes per k_c wavelength: the ripple's harmonics up to 8 k_c.
    return (m / 8) * 2 * np.pi / k_c


def rhs_costs(model, k_c: float, sizes, threads: int) -> None:
    from saltation.planform import PlanformETDRK4
    from saltation.simulation import SpectralETDRK4, SpectralOptions

    print("\n1. cost per right-hand side and per step (median of 3), NO J = 4.70, noise of amplitude 0.1,")
    print("   2 takeoff points per mode; '1D x rows': the 1D code on every row one by one")
    print(
        "   M x N_y    | RHS: 1D x rows | 2D rows  | 2D nufft2d | nufft2d eps 1e-9 | step: 1D x rows | 2D step | gain"
    )
    for m, ny in sizes:
        L = domain(m, k_c)
        c = planform_initial("noise", (ny, m), L, seed=1, amplitude=0.1)
        rows = rows_from_coefficients(c)
        n_quad = 2 * m
        gain_rows = PlanformGain(model, L, L, m, ny, n_quad, "rows")
        gain_2d = PlanformGain(model, L, L, m, ny, n_quad, "nufft2d", threads)
        gain_lo = PlanformGain(model, L, L, m, ny, n_quad, "nufft2d", threads, nufft_eps=1e-9)
        one_d = median_time(lambda r=rows, L=L, n=n_quad: [model.nonlinear_remainder(row, L, n) for row in r], 3)
        t_rows = median_time(lambda g=gain_rows, c=c: g.remainder(c), 3)
        t_nufft = median_time(lambda g=gain_2d, c=c: g.remainder(c), 3)
        t_lo = median_time(lambda g=gain_lo, c=c: g.remainder(c), 3)
        opts = SpectralOptions(n_quad=n_quad, dt_initial=0.5, dt_max=0.5)
        # One accepted step of dt = 0.5 (max_factor cannot raise it): the 1D scheme on one row, times the rows.
        schemes = []
        for row in rows[: min(ny, 8)]:
            s1 = SpectralETDRK4(model, L, m, opts)
            s1.start(row)
            schemes.append(s1)
        t1 = median_time(lambda ss=schemes: [s.advance(1e9) for s in ss], 3) / len(schemes) * ny
        s2 = PlanformETDRK4(model, L, L, m, ny, opts, nthreads=threads)
        s2.start(c)
        t2 = median_time(lambda s=s2: s.advance(1e9), 3)
        print(
            f"   {m:4d} x {ny:<4d} | {one_d * 1e3:10.2f} ms  | {t_rows * 1e3:6.2f} ms | {t_nufft * 1e3:8.2f} ms | "
            f"{t_lo * 1e3:12.2f} ms  | {t1 * 1e3:11.1f} ms  | {t2 * 1e3:5.0f} ms | {t1 / t2:4.2f}x"
        )


def quadrature_accuracy(model, k_c: float) -> None:
    from saltation.simulation import SpectralOptions

    m = ny = 64
    L = domain(m, k_c)
    cases = {
        "4 per mode, eps 1e-14 (default)": ({"n_quad": 4 * m}, None),
        "2 per mode, eps 1e-14": ({"n_quad": 2 * m}, None),
        "2 per mode, eps 1e-9": ({"n_quad": 2 * m}, 1e-9),
        "default, change_tol 1e-4 (reference)": ({"change_tol": 1e-4}, None),
    }
    out = {}
    for name, (opts, eps) in cases.items():
        out[name] = simulate_planform(
            model, (L, L), (m, ny), init="noise", seed=1, t_end=100.0, snapshot_times=(), measure_defects=False,
            options=SpectralOptions(**opts), nufft_eps=eps, gain_method="nufft2d",
        )  # fmt: skip
    ref = out["default, change_tol 1e-4 (reference)"]
    print("\n2. accuracy: 64 x 64 modes from noise to t = 100 (NO J = 4.70), against a 100x tighter step tolerance")
    for name, r in out.items():
        dev = abs(r.final("amplitude") / ref.final("amplitude") - 1)
        print(
            f"   {name:38s}: {r.wall_time:6.2f} s, {r.steps:4d} steps, amplitude {r.final('amplitude'):.12f} "
            f"(rel. dev. {dev:.1e}), v {r.final('phase_velocity'):.9f}"
        )


def headline(model, k_c: float, m: int, ny: int, threads: int, t_end: float, eps: float | None) -> None:
    from saltation.simulation import SpectralOptions

    L = domain(m, k_c)
    print(
        f"\n3. {m} x {ny} modes, {L:.2f} x {L:.2f} L0, noise 1e-3, t = 0..{t_end:g}, 2 quadrature points per mode, "
        f"NUFFT eps {eps or 1e-14:g}"
    )
    r = simulate_planform(
        model,
        (L, L),
        (m, ny),
        init="noise",
        seed=1,
        t_end=t_end,
        options=SpectralOptions(n_quad=2 * m),
        nthreads=threads,
        nufft_eps=eps,
        sample_interval=5.0,
    )
    per_step = r.wall_time / max(r.steps, 1)
    print(
        f"   wall {r.wall_time:.1f} s ({r.parameters['gain_method']}, {threads} finufft threads), {r.steps} steps, "
        f"{r.evaluations} RHS, {r.rejections} rejected; {per_step * 1e3:.0f} ms per step, "
        f"{r.wall_time / r.evaluations * 1e3:.1f} ms per RHS"
    )
    d = r.to_dict()
    print(
        f"   final: wavelength {d['wavelength']:.4f}, mean wavelength {d['mean_wavelength']:.4f}, "
        f"orientation {d['orientation']:.2f} deg, v {d['phase_velocity']:.4f}, defects {d['defects']}, "
        f"straightness {d['straightness']:.4f}, coarsening {d['coarsening']}"
    )


CHILD = """
import resource, sys, numpy as np
from saltation import get_model
from saltation.planform import simulate_planform
from saltation.simulation import SpectralOptions
m = int(sys.argv[1]); L = (m / 8) * 2 * np.pi / 4.4934
r = simulate_planform(get_model("no", 4.7), (L, L), (m, m), init="noise", seed=1, t_end=1e9, max_steps=2,
                      options=SpectralOptions(n_quad=2 * m), snapshot_times=(0.0,))
print(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, r.steps, r.wall_time)
"""


def memory(m: int) -> None:
    out = subprocess.run([sys.executable, "-c", CHILD, str(m)], capture_output=True, text=True, check=True)
    mb, steps, wall = out.stdout.split()
    print(f"\n4. {m} x {m} modes: peak resident memory {float(mb):.0f} MB over {steps} steps ({float(wall):.1f} s)")


SYMMETRIC_CHILD = """
import sys, time
from saltation.models import Symmetric
from saltation.models._base import SaltationModel
from saltation.reproduce.sections.planform import planform_run
if sys.argv[1] == "rows":
    Symmetric.landing_points_rows = SaltationModel.landing_points_rows
t = time.perf_counter()
r = planform_run("symmetric", 5.0)["result"]
print(time.perf_counter() - t, r.steps, r.evaluations)
"""


def symmetric_rows(repeat: int) -> None:
    walls: dict[str, list[float]] = {"compiled": [], "rows": []}
    for _ in range(repeat):
        for case in walls:
            out = subprocess.run([sys.executable, "-c", SYMMETRIC_CHILD, case], capture_output=True, text=True,
                                 check=True)  # fmt: skip
            wall, steps, rhs = out.stdout.split()
            walls[case].append(float(wall))
    a, b = float(np.median(walls["compiled"])), float(np.median(walls["rows"]))
    head = f"symmetric J = 5.0, 48 x 48 modes to t = 60 ({steps} steps, {rhs} right-hand sides)"
    print(f"\n5. {head}, median of {repeat}:")
    print(f"   landing points of all rows compiled {a:.2f} s, row by row {b:.2f} s: ratio {a / b:.2f}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="small sizes only, a short headline run")
    parser.add_argument("--threads", type=int, default=1, help="finufft threads of the headline run")
    parser.add_argument("--baseline", action="store_true", help="also the headline run at NUFFT eps 1e-14")
    parser.add_argument("--symmetric", type=int, default=0, metavar="N",
                        help="only case 5: the symmetric rows compiled against row by row, N alternations")  # fmt: skip
    args = parser.parse_args()
    if args.symmetric:
        symmetric_rows(args.symmetric)
        return
    model = get_model("no", J)
    k_c = critical_point("no").k_c
    load = " ".join(f"{x:.2f}" for x in os.getloadavg())
    print(
        f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, numpy {np.__version__}; load average {load}"
    )
    sizes = [(32, 16), (64, 64), (128, 128)] if args.quick else [(32, 16), (64, 64), (128, 128), (256, 256)]
    rhs_costs(model, k_c, sizes, 1)
    if not args.quick:
        quadrature_accuracy(model, k_c)
    size = (64, 64) if args.quick else (256, 256)
    t_end = 20.0 if args.quick else 100.0
    headline(model, k_c, *size, args.threads, t_end, 1e-9)
    if args.baseline:
        headline(model, k_c, *size, args.threads, t_end, None)
    memory(128 if args.quick else 512)
    print(f"\n(this process: peak {resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024:.0f} MB)")


if __name__ == "__main__":
    main()
