"""The ordinary-input grid of issue 9: every run must reach its steady ripple.

Both relations, J = 4.62, 4.70, 5.0, 5.5, one and eight wavelengths of k = k_c,
from noise (seeds 0-9) and from a sinusoid of amplitude 1e-4 ... 1e-1: each run
with the defaults (adaptive modes, tol = 1e-8) must end STEADY and agree with
the travelling ripple of the wave number it selected (resolved to 1e-10) to
1e-8 in a1 and v. Prints one line per failure and a summary with timings.
Run: ``OPENBLAS_NUM_THREADS=1 python benchmarks/robustness_sweep.py [--quick]``
(``--quick``: seeds 0-2 and two amplitudes).
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from saltation import get_model
from saltation.diagnostics import relative_difference
from saltation.linear import critical_point
from saltation.simulation import InitialBed, simulate
from saltation.travelling import travelling_ripple

FLUXES = (4.62, 4.70, 5.0, 5.5)
AMPLITUDES = (1e-4, 1e-3, 1e-2, 1e-1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--quick", action="store_true")
    args = parser.parse_args()
    seeds = range(3) if args.quick else range(10)
    amplitudes = AMPLITUDES[::3] if args.quick else AMPLITUDES
    runs = failures = 0
    worst = 0.0
    times: list[float] = []
    references: dict[tuple[str, float, float], object] = {}
    for name in ("no", "symmetric"):
        for J in FLUXES:
            model = get_model(name, J)
            k = critical_point(model).k_c
            for wavelengths in (1, 8):
                inits = [("noise", {"seed": s}) for s in seeds] + [("sine", {"amplitude": a}) for a in amplitudes]
                for init, extra in inits:
                    t0 = time.perf_counter()
                    try:
                        run = simulate(model, k, wavelengths=wavelengths, init=InitialBed(init, **extra))
                    except Exception as exc:  # a failure is what this script looks for
                        failures += 1
                        print(f"FAIL {name} J={J} n={wavelengths} {init} {extra}: {type(exc).__name__}: {exc}")
                        continue
                    times.append(time.perf_counter() - t0)
                    runs += 1
                    d = run.diagnostics
                    key = (name, J, round(d["ripple_k"], 12))
                    if key not in references:
                        references[key] = travelling_ripple(model, d["ripple_k"], tol=1e-10)
                    ref = references[key]
                    err = relative_difference(d["a1"], d["phase_velocity"], ref.a1, ref.phase_velocity)
                    worst = max(worst, err)
                    if run.status.name != "STEADY" or err > 1e-8:
                        failures += 1
                        print(f"FAIL {name} J={J} n={wavelengths} {init} {extra}: {run.status.name} err {err:.1e}")
                        print(f"     {run.message[:300]}")
    t = np.array(times)
    print(
        f"{runs} runs, {failures} failures; largest deviation from the travelling ripple {worst:.2e}; "
        f"wall time per run median {np.median(t):.2f} s, max {t.max():.1f} s, total {t.sum():.0f} s"
    )


if __name__ == "__main__":
    main()
