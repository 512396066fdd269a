"""Benchmark: one steady ripple at J = 4.70, k = k_c with both methods [KBH Sec. V].

Prints, side by side, wall time and the relative error of a1 and of the phase
velocity v against a converged spectral reference (64 modes, tight tolerances).
The paper's scheme (2^9 sites, dt = dx^2/4) needs millions of steps; it is timed
over a fixed number of steps and extrapolated to the steps its steady state
needs, and its accuracy is measured on coarser grids run to the end. Both
facts are printed. Run: ``python benchmarks/bench_simulation.py [--quick]``.
"""

from __future__ import annotations

import argparse
import platform
import time
from typing import Any

import numpy as np

from saltation import get_model
from saltation.linear import critical_point
from saltation.simulation import PaperOptions, Resolution, SpectralOptions, SteadyStateCriterion, simulate
from saltation.simulation._options import simulate_arguments

J = 4.70


def rel(a: float, b: float) -> float:
    return abs(a / b - 1.0)


def settle_time(result, a1_ref: float, v_ref: float, tol: float) -> float:
    """First sample time after which a1 and v stay within ``tol`` of the reference."""
    ok = (np.abs(result.a1 / a1_ref - 1) < tol) & (np.abs(result.phase_velocity / v_ref - 1) < tol)
    bad = np.flatnonzero(~ok)
    i = bad[-1] + 1 if bad.size else 0
    return float(result.times[min(i, result.times.size - 1)])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true", help="fewer paper steps and grids")
    args = parser.parse_args()
    model = get_model("no", J)
    k = critical_point("no").k_c
    print(
        f"machine: {platform.processor() or platform.machine()}, {platform.python_implementation()} "
        f"{platform.python_version()}, numpy {np.__version__}"
    )
    print(f"Nishimori-Ouchi, J = {J}, k = k_c = {k:.6f}, start h = 0.1 cos(kx)")

    t0 = time.perf_counter()
    ref = simulate(
        model,
        k,
        options=SpectralOptions(change_tol=1e-4),
        resolution=Resolution(n_modes=64),
        steady=SteadyStateCriterion(steady_tol=1e-12, max_time=500.0),
    )
    a1_ref, v_ref = ref.diagnostics["a1"], ref.diagnostics["phase_velocity"]
    print(f"reference: a1 = {a1_ref:.15g}, v = {v_ref:.15g} ({ref.status.name}, {time.perf_counter() - t0:.2f} s)")

    rows = []
    runs: list[tuple[str, dict[str, Any]]] = [
        ("spectral, 32 modes, steady_tol 1e-8", {}),
        ("spectral, 32 modes, steady_tol 1e-10", {"steady_tol": 1e-10}),
        ("spectral, 16 modes, steady_tol 1e-10", {"steady_tol": 1e-10, "n_modes": 16}),
    ]
    for label, kwargs in runs:
        best = np.inf
        for _ in range(5):
            t0 = time.perf_counter()
            r = simulate(model, k, **simulate_arguments(**kwargs))
            best = min(best, time.perf_counter() - t0)
        d = r.diagnostics
        rows.append((label, best, rel(d["a1"], a1_ref), rel(d["phase_velocity"], v_ref), r.steps, "measured"))
    spectral_time = next(row[1] for row in rows if row[2] <= 1e-8 and row[3] <= 1e-8)

    # The paper's scheme: time per step on 2^9 sites, steps to settle within 1e-3.
    n_steps = 2000 if args.quick else 20000
    opts = PaperOptions()
    probe = simulate(
        model, k, method="paper", options=opts, t_end=n_steps * opts.dt_factor * (2 * np.pi / k / 512) ** 2
    )
    per_step = probe.wall_time / probe.steps
    t_settle = settle_time(ref, a1_ref, v_ref, 1e-3)
    dt = opts.dt_factor * (2 * np.pi / k / opts.n_sites) ** 2
    steps_needed = int(np.ceil(t_settle / dt))
    paper_time = steps_needed * per_step
    rows.append(
        (
            "paper, 2^9 sites, dt = dx^2/4",
            paper_time,
            np.nan,
            np.nan,
            steps_needed,
            f"extrapolated: {per_step * 1e6:.0f} us/step x {steps_needed} steps to t = {t_settle:.3g}",
        )
    )
    for n_sites in (32,) if args.quick else (32, 64):
        r = simulate(
            model,
            k,
            method="paper",
            options=PaperOptions(n_sites=n_sites),
            t_end=t_settle + 10.0,
            steady=SteadyStateCriterion(steady_tol=1e-6),
        )
        d = r.diagnostics
        rows.append(
            (
                f"paper, {n_sites} sites (run to t = {r.t_end:.3g})",
                r.wall_time,
                rel(d["a1"], a1_ref),
                rel(d["phase_velocity"], v_ref),
                r.steps,
                f"measured; mean height drift {d['mean_height']:.2g}",
            )
        )

    print(f"\n{'run':44s} {'wall s':>10s} {'err a1':>9s} {'err v':>9s} {'steps':>9s}  note")
    for label, wall, ea, ev, steps, note in rows:
        print(f"{label:44s} {wall:10.4g} {ea:9.2g} {ev:9.2g} {steps:9d}  {note}")
    print(
        f"\nspeed ratio (paper to its 1e-3 settle time, extrapolated) / (spectral to 1e-8): "
        f"{paper_time / spectral_time:.3g}x"
    )
    coarse = [row for row in rows if row[0].startswith("paper,") and "sites (run" in row[0]]
    worst = min(max(row[2], row[3]) for row in coarse)
    print(
        f"note: the paper scheme's own error on 2^9 sites is not measured (hours of steps); on the coarser "
        f"grids run to the end its smallest error is {worst:.2g}"
        + (" (> 1e-3), so it may never reach 1e-3 and the ratio is a lower bound." if worst > 1e-3 else ".")
    )


if __name__ == "__main__":
    main()
