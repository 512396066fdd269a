"""Lattice runs as a task of the sweep engine: grids over (L0, b, q or J, D, jump, ...), resumable.

:func:`compare_with_continuum` runs the lattice beside the continuum predictions over such a grid
(its statement, table and figure are :mod:`saltation.lattice`'s).

The sweep engine's grid is (model, J, k) x swept options, built for the
continuum solvers. A lattice point is set by its own options (L0, b, q, D, ...),
so :func:`lattice_sweep` runs the engine on one placeholder (model, J, k) point
(the continuum model just above onset, at k_c) and sweeps the lattice options;
the placeholder dimensions are dropped from the returned dataset. Every point
runs through the same executors (in process, local pool, Dask) and the same
resumable Zarr store as the continuum sweeps.
"""

from __future__ import annotations

import math
import tempfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..lattice._linear import (
    continuum_map,
    creep_diffusivity,
    lattice_critical_point,
    lattice_growth_rate,
    lattice_phase_velocity,
)
from ..lattice._model import LatticeParameters
from ._grid import SweepGrid
from ._run import run_sweep
from ._tasks import Task

__all__ = [
    "compare_with_continuum",
    "LATTICE_TASK",
    "LATTICE_KEYS",
    "lattice_task",
    "lattice_sweep",
    "lattice_grid",
    "lattice_dataset",
    "default_size",
    "default_steps",
]

#: Cells per flight length of the default 1D bed: about a hundred ripples.
CELLS_PER_L0 = 140
#: Default run length in continuum time units L0^2/D_c: ripples form and saturate well before.
TIME_UNITS = 60
#: Accuracy asked of the travelling-ripple solver (far below the lattice's own scatter).
TRAVELLING_TOL = 1e-4

LATTICE_KEYS = (
    "wavelength",
    "wavelength_L0",
    "drift_velocity",
    "drift_velocity_error",
    "drift_velocity_continuum",
    "drift_velocity_continuum_error",
    "direction",
    "rippled",
    "rms",
    "mass_drift",
    "coarsening_time",
    "J",
    "q",
    "size",
    "steps",
    "lattice_J_c",
    "lattice_linear_wavelength_max",
    "lattice_linear_phase_velocity_max",
    "continuum_J_c",
    "linear_wavelength_max",
    "linear_phase_velocity_max",
    "linear_phase_velocity",
    "travelling_phase_velocity",
    "travelling_a1",
    "matched_J",
    "travelling_phase_velocity_matched",
    "travelling_phase_velocity_effective",
)

#: Mean landing offset of each jump rule relative to the flight length L (cells): the floor
#: rule drops the fractional part of L, half a cell on average over a rippled bed.
LANDING_OFFSET = {"split": 0.0, "round": 0.0, "floor": -0.5}

#: CF metadata of the task's outputs (long name, scale); all have units "1".
DESCRIPTIONS: dict[str, tuple[str, str | None]] = {
    "wavelength": ("measured dominant wavelength", "cells"),
    "wavelength_L0": ("measured dominant wavelength", "L0"),
    "drift_velocity": ("measured drift velocity (positive downwind)", "cells per step"),
    "drift_velocity_error": ("standard error of the measured drift velocity", "cells per step"),
    "drift_velocity_continuum": ("measured drift velocity (positive downwind)", "D_c/L0"),
    "drift_velocity_continuum_error": ("standard error of the measured drift velocity", "D_c/L0"),
    "direction": ("drift direction: -1 upwind, +1 downwind, 0 undetermined or no ripples", None),
    "rippled": ("1 if ripples formed (rms > 2 x creep alone), else 0", None),
    "rms": ("final rms height", "lattice height unit"),
    "mass_drift": ("change of the mean height over the run", "lattice height unit"),
    "coarsening_time": ("step from which the wavelength stays within 5% of its final value", "steps"),
    "J": ("mapped flux J = q b L0 / D_c", None),
    "q": ("saltation height per site and step", "lattice height unit"),
    "size": ("sites of the 1D bed", "cells"),
    "steps": ("steps taken", "steps"),
    "lattice_J_c": ("onset flux of the lattice (exact dispersion, parallel split rule)", None),
    "lattice_linear_wavelength_max": ("fastest-growing wavelength of the lattice (split rule)", "L0"),
    "lattice_linear_phase_velocity_max": ("phase velocity of the lattice's fastest-growing mode", "D_c/L0"),
    "continuum_J_c": ("onset flux of the continuum model [KBH eq. 17]", None),
    "linear_wavelength_max": ("fastest-growing wavelength of the continuum model at J", "L0"),
    "linear_phase_velocity_max": ("continuum phase velocity of the fastest-growing mode [KBH eq. 14]", "D_c/L0"),
    "linear_phase_velocity": ("continuum linear phase velocity at the measured wave number", "D_c/L0"),
    "travelling_phase_velocity": ("velocity of the continuum travelling ripple at J and the measured k", "D_c/L0"),
    "travelling_a1": ("amplitude a1 of that travelling ripple", "L0/b"),
    "matched_J": ("continuum flux as far above J_c as the lattice is above its own onset, J J_c / J_c,lattice", None),
    "travelling_phase_velocity_matched": (
        "velocity of the continuum travelling ripple at the matched flux and the measured k",
        "D_c/L0",
    ),
    "travelling_phase_velocity_effective": (
        "velocity of the continuum travelling ripple for the rule's mean flight length (floor: L0 - 1/2)",
        "D_c/L0",
    ),
}


def default_size(L0: float) -> int:
    """Default 1D bed: a multiple of 256 cells holding ~140 flight lengths (~100 ripples)."""
    return int(256 * math.ceil(CELLS_PER_L0 * L0 / 256))


def default_steps(L0: float, D: float) -> int:
    """Default run length: 60 continuum time units L0^2/D_c."""
    return math.ceil(TIME_UNITS * L0**2 / creep_diffusivity(D, 1))


def _fastest_lattice_mode(p: LatticeParameters) -> float:
    k = np.linspace(1e-3, np.pi, 8192)
    return float(k[int(np.argmax(lattice_growth_rate(p, k)))])


def lattice_task(point: Mapping[str, Any]) -> dict[str, float]:
    """One 1D lattice run and, beside it, the continuum predictions at its mapped J.

    Options: ``L0, b, D`` and either ``q`` or ``flux`` (the mapped J, then
    :math:`q = J D_c / (b L_0)`), ``jump``, ``update``, ``size``, ``steps``,
    ``seed``, ``amplitude``, and ``continuum`` (also compute linear theory and
    the travelling ripple at the measured wave number).
    """
    from .. import linear as st
    from ..lattice._run import run_lattice

    o = {**LATTICE_OPTIONS, **point["options"]}
    L0, b, D = float(o["L0"]), float(o["b"]), float(o["D"])
    if (o.get("q") is None) == (o.get("flux") is None):
        raise ValueError("give exactly one of the options q and flux")
    q = float(o["q"]) if o.get("q") is not None else float(o["flux"]) * creep_diffusivity(D, 1) / (b * L0)
    size = int(o["size"]) if o.get("size") is not None else default_size(L0)
    steps = int(o["steps"]) if o.get("steps") is not None else default_steps(L0, D)
    r = run_lattice(
        size,
        L0=L0,
        b=b,
        q=q,
        D=D,
        jump=o.get("jump") or "split",
        update=o.get("update") or "parallel",
        steps=steps,
        seed=int(o.get("seed") or 0),
        amplitude=float(o.get("amplitude") or 0.1),
    )
    d = r.to_dict()
    cmap = continuum_map(r.parameters)
    v, err = r.mean_drift_velocity
    rippled = r.status.name == "RIPPLED"
    out: dict[str, float] = {
        "wavelength": d["wavelength"] if rippled else math.nan,
        "wavelength_L0": d["wavelength"] / cmap.length_unit if rippled else math.nan,
        "drift_velocity": v,
        "drift_velocity_error": err,
        "drift_velocity_continuum": v / cmap.velocity_unit,
        "drift_velocity_continuum_error": err / cmap.velocity_unit,
        "direction": {"upwind": -1.0, "downwind": 1.0}.get(r.direction, 0.0),
        "rippled": float(rippled),
        "rms": d["rms"],
        "mass_drift": d["mass_drift"],
        "coarsening_time": d["coarsening_time"],
        "J": cmap.J,
        "q": q,
        "size": float(size),
        "steps": float(r.steps),
    }
    if not o.get("continuum"):
        return out
    crit = lattice_critical_point(L0=L0, b=b, D=D)
    split = LatticeParameters(L0=L0, b=b, q=q, D=D)
    k_lat = _fastest_lattice_mode(split)
    model = cmap.model()
    bands = st.unstable_bands(model)
    out.update(
        lattice_J_c=crit.J_c,
        lattice_linear_wavelength_max=2 * np.pi / k_lat / cmap.length_unit,
        lattice_linear_phase_velocity_max=float(lattice_phase_velocity(split, k_lat)) / cmap.velocity_unit,
        continuum_J_c=st.critical_point("no").J_c,
    )
    if bands:
        band = max(bands, key=lambda bd: bd.sigma_max)
        out["linear_wavelength_max"] = 2 * np.pi / band.k_max
        out["linear_phase_velocity_max"] = float(st.phase_velocity(model, band.k_max))
    if rippled:
        K = 2 * np.pi / out["wavelength_L0"]
        out["linear_phase_velocity"] = float(st.phase_velocity(model, K))
        out["matched_J"] = cmap.J * out["continuum_J_c"] / crit.J_c
        for key, flux in (("", cmap.J), ("_matched", out["matched_J"])):
            ripple = _travelling(flux, K)
            if ripple is not None:
                out[f"travelling_phase_velocity{key}"] = float(ripple.diagnostics["phase_velocity"])
                if not key:
                    out["travelling_a1"] = float(ripple.diagnostics["a1"])
        # The same ripple in units of the rule's mean flight length L_eff (J and k scale with it,
        # velocities with 1/L_eff), converted back to units of D_c/L0.
        factor = (L0 + LANDING_OFFSET[str(o.get("jump") or "split")]) / L0
        if factor == 1.0:
            out["travelling_phase_velocity_effective"] = out.get("travelling_phase_velocity", math.nan)
        else:
            ripple = _travelling(cmap.J * factor, K * factor)
            if ripple is not None:
                out["travelling_phase_velocity_effective"] = float(ripple.diagnostics["phase_velocity"]) / factor
    return out


def _travelling(J: float, K: float):
    from ..models import NishimoriOuchi
    from ..travelling import travelling_ripple

    try:
        return travelling_ripple(NishimoriOuchi(J), K, tol=TRAVELLING_TOL)
    except Exception:  # no travelling ripple at this (J, k): left NaN, the lattice value stands alone
        return None


LATTICE_OPTIONS: dict[str, Any] = {
    "L0": 10.5,
    "b": 2.0,
    "q": None,
    "flux": None,
    "D": 0.8,
    "jump": "split",
    "update": "parallel",
    "size": None,
    "steps": None,
    "seed": 0,
    "amplitude": 0.1,
    "continuum": False,
}

#: The lattice as a task of the sweep engine (pass it in ``SweepGrid(tasks=...)``).
LATTICE_TASK = Task("lattice", lattice_task, LATTICE_KEYS, LATTICE_OPTIONS, "1D lattice run (+ continuum predictions)")


def _placeholder() -> tuple[float, float]:
    # The engine's grid needs one continuum (J, k) inside an unstable band: just above onset, at k_c.
    from ..linear import critical_point

    crit = critical_point("no")
    return 1.1 * crit.J_c, crit.k_c


def lattice_sweep(
    options: Mapping[str, Any],
    *,
    directory: str | Path | None = None,
    name: str = "lattice",
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = False,
    overwrite: bool = False,
):
    """Run 1D lattice runs over a grid of options through the sweep engine; return one dataset.

    Parameters
    ----------
    options : mapping
        :data:`LATTICE_OPTIONS` names; a tuple or list of values is swept (a
        dimension of the result), a scalar is used everywhere. Example:
        ``{"L0": (6.5, 10.5), "flux": (5.5, 6.5), "jump": ("split", "floor"), "b": 2.0, "D": 0.8}``.
    directory : str or Path, optional
        Where the resumable store ``<name>.zarr`` and ``<name>.nc`` go; re-running
        with the same options resumes. Default: a temporary folder (not resumable).
    workers, scheduler, progress, overwrite
        As for :func:`saltation.sweeps.run_sweep`.

    Returns
    -------
    xarray.Dataset
        Dims: the swept options; variables :data:`LATTICE_KEYS` plus ``status``,
        ``error``, ``elapsed``.
    """
    grid = lattice_grid(options)
    if directory is None:
        with tempfile.TemporaryDirectory(prefix="saltation-lattice-") as tmp:
            result = run_sweep(grid, tmp, name=name, workers=workers, scheduler=scheduler, progress=progress)
            ds = result.dataset.load()
    else:
        result = run_sweep(
            grid, directory, name=name, workers=workers, scheduler=scheduler, progress=progress, overwrite=overwrite
        )
        ds = result.dataset.load()
    return lattice_dataset(ds)


def lattice_grid(options: Mapping[str, Any]) -> SweepGrid:
    """The sweep grid of :func:`lattice_sweep`: one placeholder (model, J, k) point, the lattice options swept."""
    opts = {k: (tuple(v) if isinstance(v, list | tuple | np.ndarray) else v) for k, v in dict(options).items()}
    J, k = _placeholder()
    return SweepGrid(models=("no",), J=(J,), k=(k,), tasks=(LATTICE_TASK,), options=opts)


def lattice_dataset(ds):
    """The dataset of :func:`lattice_sweep` from the sweep's (the store's) dataset of :func:`lattice_grid`.

    The placeholder dimensions are dropped, the outputs lose their ``lattice_`` prefix
    and get their CF metadata.
    """
    ds = ds.isel(model=0, J=0, k=0, drop=True)
    ds = ds.drop_vars([v for v in ("wavenumber",) if v in ds.variables])
    # An output that is also a swept option (q, size, steps) is the coordinate itself: drop the copy.
    ds = ds.drop_vars([f"lattice_{key}" for key in LATTICE_KEYS if key in ds.coords and f"lattice_{key}" in ds])
    ds = ds.rename({f"lattice_{key}": key for key in LATTICE_KEYS if f"lattice_{key}" in ds})
    for key, (long_name, scale) in DESCRIPTIONS.items():
        if key in ds:
            ds[key].attrs.update(long_name=long_name, units="1")
            if scale:
                ds[key].attrs["scale"] = scale
    return ds


def _as_tuple(values: float | Sequence[float]) -> tuple:
    return tuple(values) if isinstance(values, list | tuple | np.ndarray) else (values,)


def compare_with_continuum(
    grid: dict[str, Any] | None = None,
    *,
    b: float = 2.0,
    D: float = 0.8,
    seed: int = 1,
    directory: str | Path | None = None,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = False,
    overwrite: bool = False,
):
    """The lattice's onset, wavelength and drift beside the continuum predictions, as a dataset.

    Parameters
    ----------
    grid : dict, optional
        Lattice options to sweep (see :func:`saltation.sweeps.lattice_sweep`);
        ``flux`` is the mapped J, :math:`q = J D_c / (b L_0)`. Default
        ``DEFAULT_COMPARISON``.
    b, D, seed
        Fixed lattice parameters of every run.
    directory, workers, scheduler, progress, overwrite
        As for :func:`saltation.sweeps.lattice_sweep` (a directory makes it resumable).

    Returns
    -------
    xarray.Dataset
        Dims: the swept options; the lattice's measurements (``wavelength_L0``,
        ``drift_velocity_continuum`` with its error, ``direction``, ``rippled``)
        beside ``lattice_J_c``, ``continuum_J_c``, ``linear_*`` and
        ``travelling_phase_velocity`` (and ``_matched``); the attribute
        ``statement`` holds :func:`saltation.lattice.comparison_statement`.
    """
    from ..lattice._compare import comparison_options, comparison_statement

    options = comparison_options(grid, b=b, D=D, seed=seed)
    ds = lattice_sweep(
        options,
        directory=directory,
        name="lattice_comparison",
        workers=workers,
        scheduler=scheduler,
        progress=progress,
        overwrite=overwrite,
    )
    ds.attrs["title"] = "saltation: the lattice model beside the continuum model"
    ds.attrs["statement"] = comparison_statement(ds)
    return ds
