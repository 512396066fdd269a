"""Small studies of the report's own sections (seconds, not minutes), for tests of rendering and resuming.

Each section here is the real one (its renderer) with fewer, smaller tasks of the
real task functions. Run as a script (``python tests/_small_study.py OUT SECTION``)
it reproduces into OUT, as ``saltation reproduce`` does, on two workers.
"""

from __future__ import annotations

import sys

from saltation.lattice._compare import comparison_options
from saltation.report import Section
from saltation.reproduce.sections.field import (
    FIELD_SECTION,
    QUICK_FRACTIONS,
    reversal_job,
    sand_job,
    speed_job,
    sweep_job,
)
from saltation.reproduce.sections.lattice import LATTICE_SECTION, convergence_job
from saltation.reproduce.sections.planform import PLANFORM_SECTION, planform_region, run_job
from saltation.sweeps import GridJob, Job
from saltation.sweeps._lattice import lattice_grid

#: Three lattice runs of 4000 steps (split and floor rules; two flight lengths) and one convergence run.
LATTICE_GRID = {"L0": (10.5, 20.5), "flux": (6.5,), "jump": ("split", "floor"), "amplitude": (1.0,), "steps": 4000}


def lattice_tasks(quick: bool) -> tuple:
    grid = GridJob("lattice_comparison", lattice_grid(comparison_options(LATTICE_GRID)), cost=1.0)
    return (grid, Job("convergence-L0=10.5", convergence_job, {"L0": 10.5}, 1.0))


def field_tasks(quick: bool) -> tuple:
    speeds = [f"speed-no-J{J:g}" for J in (4.7, 4.8, 5.0)]
    return (
        Job("sand", sand_job, {}),
        *(Job(k, speed_job, {"label": "no", "law": "no", "parameters": {}, "J": J}, 1.0)
          for k, J in zip(speeds, (4.7, 4.8, 5.0), strict=True)),
        Job("reversal-no", reversal_job, {"label": "no", "law": "no", "parameters": {}, "speeds": [speeds]},
            needs=tuple(speeds)),
        Job("sweep-slope-ejection-alpha-J6-to4", sweep_job,
            {"law": "slope-ejection", "J": 6.0, "parameter": "alpha", "target": 4.0,
             "fractions": list(QUICK_FRACTIONS), "n_modes": 16}, 2.0),
        Job("sweep-slope-ejection-alpha-J6-to-4", sweep_job,
            {"law": "slope-ejection", "J": 6.0, "parameter": "alpha", "target": -4.0,
             "fractions": list(QUICK_FRACTIONS), "n_modes": 16}, 2.0),
    )  # fmt: skip


def planform_tasks(quick: bool) -> tuple:
    return (
        Job("run-no-J4.8", run_job, {"model": "no", "J": 4.8, "t_end": 8.0, "wavelengths": 4, "seed": 1}, 2.0),
        Job("region-no-J4.7", planform_region, {"model": "no", "J": 4.7}, 1.0),
    )


SMALL = {
    "lattice": Section("lattice", LATTICE_SECTION.title, lattice_tasks, LATTICE_SECTION.render),
    "field": Section("field", FIELD_SECTION.title, field_tasks, FIELD_SECTION.render),
    "planform": Section("planform", PLANFORM_SECTION.title, planform_tasks, PLANFORM_SECTION.render),
}


def main(out: str, names: str) -> None:
    from saltation.reproduce import reproduce

    reproduce(out, sections=[SMALL[n] for n in names.split(",")], workers=2, progress=True)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
