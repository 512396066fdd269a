"""A sweep over relations, fluxes and wave numbers on a local process pool.

The ``if __name__ == "__main__":`` guard is needed: every worker process imports
this file, and without the guard each would start a sweep of its own.
Run: ``python examples/sweep_on_a_pool.py`` (writes ``sweep/`` here).
"""

from saltation.sweeps import SweepGrid, run_sweep

GRID = SweepGrid(
    models=("no", "symmetric"),
    J=(4.65, 4.8),
    band_fractions=(0.25, 0.5, 0.75),
    tasks=("linear", "travelling"),
    options={"travelling.n_modes": 16},
)

if __name__ == "__main__":
    result = run_sweep(GRID, "sweep", workers=2, progress=False)
    print(result.message)
    ds = result.dataset
    print(ds.travelling_phase_velocity.sel(model="no").values)
