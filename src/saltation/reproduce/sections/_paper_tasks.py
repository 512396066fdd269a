"""The paper section's tasks [KBH Secs. III–V, Appendix]: its two grids and four jobs per relation.

1. ``points`` (a grid, :func:`points_grid`): both relations x J x k spanning each unstable band; at
   each point the flat-bed linear theory, the weakly nonlinear prediction, the
   travelling ripple (Newton) and the time integration to steady state from a
   sinusoid.
2. ``eckhaus`` (a grid, :func:`eckhaus_grid`): per (relation, J) the exact band of Bloch-stable ripples.
3. per relation: ``series-<m>`` (the weakly nonlinear expansions, the critical
   point, and the expansions at every point of the grid), ``eckhaus-theory-<m>``
   (the unstable band and the weakly nonlinear Eckhaus bands at each J),
   ``jk-<m>`` (the curves of the J-k diagram) and ``a11-<m>`` (Figure 6).

The study's inputs (which fluxes, how many wave numbers) are the paper's.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ...models import get_model
from ...sweeps import GridJob, Job, SweepGrid, Task
from ._paper_analysis import series_values

__all__ = [
    "COST",
    "ECKHAUS_TASK",
    "MODELS",
    "PAPER_FLUXES",
    "QUICK_FLUXES",
    "eckhaus_grid",
    "paper_tasks",
    "points_grid",
]

#: Fluxes of the paper's simulations [KBH Sec. V] (inputs of the study).
PAPER_FLUXES = (4.62, 4.65, 4.70, 4.75, 4.80)
#: A subset for smoke tests.
QUICK_FLUXES = (4.65, 4.80)
#: Wave numbers per band: the paper asks for values "spanning the unstable region".
N_K_FULL, N_K_QUICK = 12, 3
#: Positions across each band (fractions of its width) are kept this far from
#: the neutral edges, where the amplitude vanishes and the approach to the
#: steady state is slowest (sigma -> 0).
BAND_MARGIN = 0.06
#: Fourier modes of the simulations and of the travelling ripples. Different
#: resolutions make the cross-check a convergence check too; near onset the
#: harmonics fall off like a1^n, so 16 modes are converged to round-off.
SIMULATE_MODES, TRAVELLING_MODES = 16, 32
#: Steady-state tolerance of the simulations (full / quick): the amplitude is then
#: within about steady_tol / (2 sigma) of its limit (see SteadyStateCriterion).
STEADY_TOL_FULL, STEADY_TOL_QUICK = 1e-7, 1e-6
#: Modes of the travelling ripples behind the exact Eckhaus edges, and ripples
#: per band that bracket the edges (full / quick).
ECKHAUS_MODES = 16
ECKHAUS_SCAN_FULL, ECKHAUS_SCAN_QUICK = 24, 10
MODELS = ("no", "symmetric")
#: Estimated seconds on one core per unit (the longest start first).
COST = {"points": 2.0, "eckhaus": 8.0, "series": 3.0, "eckhaus-theory": 2.0, "jk": 2.0, "a11": 0.5}


# ----------------------------------------------------------------------- the grids
def eckhaus_task(point: dict[str, Any]) -> dict[str, float]:
    """Exact Eckhaus band at the point's (model, J) from Bloch stability of travelling ripples."""
    from ...travelling import eckhaus_boundary

    options = {n: v for n, v in point["options"].items() if v is not None}
    edges = eckhaus_boundary(get_model(point["model"], point["J"]), **options)
    return {"k_low": float(edges.k_low), "k_high": float(edges.k_high)}


ECKHAUS_TASK = Task(
    "eckhaus", eckhaus_task, ("k_low", "k_high"), {"n_modes": ECKHAUS_MODES, "n_scan": None}, "exact Eckhaus band"
)


def _available(module: str) -> bool:
    import importlib

    try:
        importlib.import_module(f"saltation.{module}")
    except ImportError:
        return False
    return True


def points_grid(*, quick: bool = False, simulate: bool = True, travelling: bool = True) -> SweepGrid:
    """The grid of the study: both relations, the paper's J, k spanning each band."""
    n = N_K_QUICK if quick else N_K_FULL
    tasks: list[str] = ["linear"]
    options: dict[str, Any] = {}
    if _available("weakly_nonlinear"):
        tasks.append("theory")
    if travelling and _available("travelling"):
        tasks.append("travelling")
        options["travelling.n_modes"] = TRAVELLING_MODES
    if simulate and _available("simulation"):
        tasks.append("simulate")
        options["simulate.n_modes"] = SIMULATE_MODES
        options["simulate.amplitude"] = "theory"
        options["simulate.steady_tol"] = STEADY_TOL_QUICK if quick else STEADY_TOL_FULL
    return SweepGrid(
        models=MODELS,
        J=QUICK_FLUXES if quick else PAPER_FLUXES,
        band_fractions=tuple(np.linspace(BAND_MARGIN, 1.0 - BAND_MARGIN, n).round(6)),
        tasks=tuple(tasks),
        options=options,
    )


def eckhaus_grid(*, quick: bool = False) -> SweepGrid:
    """One point per (relation, J): the exact Eckhaus band."""
    return SweepGrid(
        models=MODELS,
        J=QUICK_FLUXES if quick else PAPER_FLUXES,
        band_fractions=(0.5,),
        tasks=(ECKHAUS_TASK,),
        options={"n_scan": ECKHAUS_SCAN_QUICK if quick else ECKHAUS_SCAN_FULL},
    )


# ----------------------------------------------------------------------- the jobs
def series_job(model: str, fluxes: list[float], wavenumbers: list[list[float]]) -> dict[str, Any]:
    """The weakly nonlinear expansions of ``model``, its critical point, and the expansions at the grid's points.

    ``wavenumbers[j][n]`` is the n-th wave number at ``fluxes[j]``. Returns
    ``{"critical": {k_c, J_c}, "series": {k_c, J_c, q0, <expansion>: {power: coefficients}},
    "eps", "q", "values": {quantity: [[...]]}}`` [KBH eqs. 38–42, 49–53].
    """
    from ... import linear as lin
    from ...weakly_nonlinear import series

    s = series(model)
    crit = lin.critical_point(model)
    out: dict[str, Any] = {
        "critical": {"k_c": float(crit.k_c), "J_c": float(crit.J_c)},
        "series": {
            "model": s.model, "k_c": float(s.k_c), "J_c": float(s.J_c), "q0": float(s.q0),
            **{name: {str(n): np.asarray(c, dtype=float) for n, c in getattr(s, name).terms.items()}
               for name in s.names},
        },
    }  # fmt: skip
    out.update(series_values(s, fluxes, wavenumbers))
    return out


def eckhaus_theory_job(model: str, fluxes: list[float]) -> dict[str, Any]:
    """At each J: the primary unstable band, and the Eckhaus bands of the Appendix's (A-13) and the rederived theory.

    Also the Appendix's constants (k_c, J_c, q0) and both stable fractions.
    """
    from ... import linear as lin
    from ...weakly_nonlinear import appendix_constants, eckhaus_printed, eckhaus_rederived

    c, a13, rederived = appendix_constants(model), eckhaus_printed(model), eckhaus_rederived(model)
    rows = []
    for J in fluxes:
        band = max(lin.unstable_bands(get_model(model, float(J))), key=lambda b: b.sigma_max)
        rows.append(
            {
                "J": float(J),
                "unstable": [float(band.k_low), float(band.k_high)],
                "a13": [float(v) for v in a13.eckhaus_band(float(J))],
                "rederived": [float(v) for v in rederived.eckhaus_band(float(J))],
            }
        )
    return {
        "constants": {"k_c": float(c.k_c), "J_c": float(c.J_c), "q0": float(c.q0)},
        "a13_status": int(a13.status),
        "a13_stable_fraction": float(a13.stable_fraction),
        "rederived_stable_fraction": float(rederived.stable_fraction),
        "rows": rows,
    }


def jk_job(model: str, fluxes: list[float], wavenumbers: list[list[float]]) -> dict[str, Any]:
    """The curves of the J–k diagram of ``model`` (``jk_curves``)."""
    from ...figures._paper import jk_curves

    return jk_curves(model, fluxes, wavenumbers)


def a11_job(model: str) -> dict[str, Any]:
    """Both sides of eq. (A-11) for Figure 6 (:func:`saltation.figures._paper.a11_sides`)."""
    from ...figures._paper import a11_sides

    return a11_sides(model)


def paper_tasks(quick: bool) -> tuple[Job | GridJob, ...]:
    """Everything the paper's section shows: the two grids and four jobs per relation."""
    grid = points_grid(quick=quick)
    tasks: list[Job | GridJob] = [GridJob("points", grid, cost=COST["points"])]
    if _available("travelling"):
        tasks.append(GridJob("eckhaus", eckhaus_grid(quick=quick), cost=COST["eckhaus"]))
    fluxes = [float(J) for J in grid.J]
    for i, m in enumerate(MODELS):
        wn = np.asarray(grid.wavenumbers[i]).tolist()
        tasks += [
            Job(f"series-{m}", series_job, {"model": m, "fluxes": fluxes, "wavenumbers": wn}, COST["series"]),
            Job(f"eckhaus-theory-{m}", eckhaus_theory_job, {"model": m, "fluxes": fluxes}, COST["eckhaus-theory"]),
            Job(f"jk-{m}", jk_job, {"model": m, "fluxes": fluxes, "wavenumbers": wn}, COST["jk"]),
            Job(f"a11-{m}", a11_job, {"model": m}, COST["a11"]),
        ]
    return tuple(tasks)
