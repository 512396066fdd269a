"""The 2D model as a sweep task: :data:`PLANFORM_TASK` for :class:`saltation.sweeps.SweepGrid`.

``SweepGrid(..., tasks=(PLANFORM_TASK,))`` runs, at every (model, J, k) point, a 2D
field from noise on a domain of ``wavelengths_x x wavelengths_y`` ripples of that k,
on a local process pool or a Dask cluster like the 1D tasks (the function is module
level and its point is plain data, so it pickles to any worker).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

from ._tasks import Task

__all__ = ["PLANFORM_KEYS", "PLANFORM_TASK", "planform_task"]

#: Scalars a 2D sweep point returns (the final measurements).
PLANFORM_KEYS = (
    "wavelength",
    "mean_wavelength",
    "orientation",
    "phase_velocity",
    "amplitude",
    "defects",
    "straightness",
    "coarsening_rate",
    "t_end",
    "steps",
)


def planform_task(point: Mapping[str, Any]) -> dict[str, float]:
    """A 2D run from noise at the point's (model, J) on a domain of ripples of its k."""
    from ..models import get_model
    from ..planform._run import simulate_planform

    options = {key: value for key, value in point["options"].items() if value is not None}
    k = float(point["k"])
    nx = int(options.get("wavelengths_x", 8))
    ny = int(options.get("wavelengths_y", 8))
    per = int(options.get("modes_per_wavelength", 8))
    length = 2.0 * math.pi / k
    r = simulate_planform(
        get_model(point["model"], float(point["J"])),
        (nx * length, ny * length),
        (nx * per, ny * per),
        init="noise",
        seed=int(options.get("seed", 1)),
        t_end=float(options.get("t_end", 100.0)),
        sample_interval=float(options.get("sample_interval", 5.0)),
        snapshot_times=(),
    )
    d = r.to_dict()
    return {key: d[key] for key in PLANFORM_KEYS}


#: The sweep task (pass the object itself in ``SweepGrid(tasks=...)``).
PLANFORM_TASK = Task(
    name="planform",
    function=planform_task,
    keys=PLANFORM_KEYS,
    options={
        "wavelengths_x": 8,
        "wavelengths_y": 8,
        "modes_per_wavelength": 8,
        "t_end": 100.0,
        "seed": 1,
        "sample_interval": 5.0,
    },
    description="2D field from noise on a domain of ripples of k: wavelength, orientation, drift, defects",
)
