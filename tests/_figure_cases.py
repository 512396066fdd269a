"""Every figure function of the package, drawn from small runs: for the checks of tests/test_figures.py.

:func:`small_runs` computes the inputs (a few seconds each: short simulations, a
three-point branch, a 2D bed of 4 x 3 wavelengths, small lattices, the field
speeds of two relations); :func:`every_figure` yields ``(name, Figure)`` for
each figure function, with the figures of the report's sections.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import replace
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from saltation import get_model
from saltation._status import Outcome


def drift_result(law: str = "slope-ejection", J: float = 4.8):
    """A drift result of two points around a reversal, as :func:`saltation.travelling.drift_reversal` returns."""
    from saltation.travelling import DriftPoint, DriftResult

    points = tuple(
        DriftPoint(value=a, a1=0.2, phase_velocity=v, linear_phase_velocity=v + 0.1, k_fastest=4.5)
        for a, v in ((0.0, -0.5), (0.05, -0.1), (0.1, 0.2))
    )
    return DriftResult(
        law=law, parameter="alpha", J=J, k=4.5, reversal=0.07, reversal_simulation=None, linear_reversal=0.05,
        points=points, status=Outcome.REVERSAL, message="",
    )  # fmt: skip


def region(label: str = "Nishimori–Ouchi") -> dict[str, Any]:
    """A stability region as :func:`saltation.planform.stability_region` returns (made up, of its shape)."""
    J = np.array([4.62, 4.7, 4.8])
    return {
        "J": J, "k_low": J - 0.5, "k_high": J - 0.1, "eckhaus_low": J - 0.4, "eckhaus_high": J - 0.2,
        "transverse_low": J - 0.39, "transverse_high": J - 0.21, "label": label, "d_perp": np.ones(J.size),
    }  # fmt: skip


def small_runs(directory) -> dict[str, Any]:
    """The inputs of :func:`every_figure`, computed small."""
    from saltation.field import field_comparison
    from saltation.figures._paper import theory_series
    from saltation.lattice import run_lattice
    from saltation.planform import simulate_planform
    from saltation.simulation import Output, Resolution, simulate
    from saltation.sweeps import SweepGrid, compare_with_continuum, run_sweep
    from saltation.travelling import continue_branch

    model = get_model("no", 4.8)
    grid = SweepGrid(models=("no", "symmetric"), J=(4.65, 4.8), band_fractions=(0.03, 0.5, 0.97), tasks=("linear",))
    beds = []
    # Beds of different sizes side by side, as in the report (the symmetric relation's is smaller).
    for name, n, J in (("no", 4, 4.7), ("no", 4, 5.0), ("symmetric", 2, 4.7)):
        m = get_model(name, J)
        side = n * 2 * math.pi / 4.4934
        r = simulate_planform(m, (side, side), (8 * n, 8 * n), init="noise", seed=1, t_end=3.0,
                              sample_interval=1.0, snapshot_times=(1.0, 3.0))  # fmt: skip
        beds.append({"result": r, "label": m.label, "J": J})
    lattice_grid = {"L0": (10.5,), "flux": (6.5,), "jump": ("split", "floor"), "amplitude": (1.0,),
                    "size": 512, "steps": 2000}  # fmt: skip
    # Field speeds at the report's fluxes (J up to 7: where the Nishimori–Ouchi speed crosses zero), no
    # sweeps; the law-parameter sweeps are made-up drift results of the same form.
    field = field_comparison(laws=["no"], sweep_fluxes=(), implied_flux=False)
    return {
        "simulation": simulate(
            model,
            4.5,
            t_end=2.0,
            resolution=Resolution(n_modes=8),
            output=Output(snapshot_interval=0.25, max_snapshots=9),
        ),
        "branch": continue_branch(get_model("no", 4.7), start=4.45, stop=4.5, n_points=3, n_modes=10, n_mu=4),
        "planform": beds[0]["result"],
        "beds": beds,
        "lattice_1d": run_lattice(64, L0=10.5, b=2.0, q=0.1, D=0.8, steps=20, seed=1),
        "lattice_2d": run_lattice((16, 16), L0=3.0, b=1.0, q=0.1, D=0.1, steps=8, seed=1),
        "lattice_comparison": compare_with_continuum(lattice_grid, workers=1),
        "study": run_sweep(grid, directory, workers=1, progress=False).dataset,
        "field": field,
        # the weakly nonlinear curves of the paper's figures, once for every figure that draws them
        "series": theory_series(("no", "symmetric")),
    }


def _field_with_sweeps(field):
    """``field`` with parameter sweeps of two laws at one flux (made-up points, the real drift-result form)."""
    from saltation.field import ParameterSweep

    sweeps = []
    for law, parameter in (("slope-ejection", "alpha"), ("gamma-hops", "spread")):
        d = drift_result(law, 6.0)
        sweeps.append(
            ParameterSweep(
                law=law, parameter=parameter, J=6.0, k=d.k, default=0.0, target=0.1, points=d.points,
                error_estimate=1e-6, reversal=d.reversal, linear_reversal=d.linear_reversal, turns="downwind",
                end="range",
            )
        )  # fmt: skip
    return replace(field, sweeps=tuple(sweeps))


def every_figure(runs: dict[str, Any]) -> Iterator[tuple[str, Figure]]:
    """``(name, figure)`` for every figure function of the package, on ``runs`` (:func:`small_runs`)."""
    import saltation.figures as figures
    from saltation.dynamics import dynamics_figure, measure_simulation
    from saltation.lattice import animate_lattice, comparison_figure, lattice_figure
    from saltation.planform import animate_planform, planform_figure, plot_top_view, stability_region_figure
    from saltation.planform._figures import defects_figure, fields_figure, plot_stability_region, wavelength_figure
    from saltation.reproduce.sections.dynamics import eckhaus_figure, modulation_figure, selection_figure
    from saltation.reproduce.sections.field import field_figure, speed_figure

    ds = runs["study"]
    models = tuple(str(m) for m in ds.model.values)
    yield "simulation_figure", figures.simulation_figure(runs["simulation"])
    yield "animate_simulation", figures.animate_simulation(runs["simulation"])._fig
    yield "stability_diagram", figures.stability_diagram("no")
    yield "stability_diagram J", figures.stability_diagram("symmetric", J=4.7)
    yield "branch_figure", figures.branch_figure(runs["branch"])
    yield "travelling_diagram", figures.travelling_diagram("symmetric", [4.62, 4.7], n_modes=10)
    yield "plot_drift", figures.plot_drift(drift_result(), velocity_unit=0.4).figure
    yield "figure6", figures.figure6(models)
    yield from figures.paper_figures(ds, series=runs["series"]).items()
    from saltation.figures._paper import jk_diagram

    yield "jk_diagram", jk_diagram(ds)
    yield "planform_figure", planform_figure(runs["planform"])
    yield "animate_planform", animate_planform(runs["planform"])._fig
    yield "plot_top_view", plot_top_view(runs["planform"]).figure
    yield "plot_stability_region", plot_stability_region(region()).figure
    yield "stability_region_figure", stability_region_figure([region(), region("symmetric")])
    yield "planform_fields", fields_figure(runs["beds"])
    yield "planform_defects", defects_figure(runs["beds"])
    yield "planform_wavelength", wavelength_figure(runs["beds"])
    for name in ("lattice_1d", "lattice_2d"):
        yield name, lattice_figure(runs[name])
        yield f"animate {name}", animate_lattice(runs[name])._fig
    yield "lattice_comparison", comparison_figure(runs["lattice_comparison"])
    yield "field_speeds", speed_figure(runs["field"])
    yield "field_drift", field_figure(_field_with_sweeps(runs["field"]))
    yield "dynamics_figure", dynamics_figure(measure_simulation(runs["simulation"]), title="a short run")
    # the report section's figures, on numbers of the size its runs give
    k = np.linspace(4.30, 4.69, 17)
    slipped = (k < 4.36) | (k > 4.53)
    k_final = np.where(slipped, 4.45, k)
    yield "dynamics_eckhaus", eckhaus_figure(k, k_final, slipped, (4.3616, 4.5284), (4.2932, 4.7003))
    t = np.geomspace(1.0, 1000.0, 60)
    yield (
        "dynamics_selection",
        selection_figure(
            4.40 + 0.02 * np.sin(np.arange(10.0)), 4.4934, (4.3616, 4.5284), t, 1.3 + 0.1 * np.log1p(t / 100)
        ),
    )
    t = np.linspace(0.0, 3000.0, 100)
    yield (
        "dynamics_modulation",
        modulation_figure(
            t, 1e-9 * np.exp(t / 500), 1e-10 * np.exp(t / 600), 0.0151 * np.arange(1, 40), 1e-6 / np.arange(1, 40) ** 2
        ),
    )
