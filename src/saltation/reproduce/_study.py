"""The paper's numerical study [KBH Sec. V] as two sweeps, plus theory and figures.

1. ``points``: both relations x J x k spanning each unstable band; at each point
   the flat-bed linear theory, the weakly nonlinear prediction, the travelling
   ripple (Newton) and the time integration to steady state from a sinusoid.
2. ``eckhaus``: per (relation, J) the exact band of Bloch-stable ripples.

The study's inputs (which fluxes, how many wave numbers) are the paper's; every
result is computed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .. import linear as lin
from ..models import get_model
from ..sweeps import SweepGrid, SweepResult, Task, run_sweep, write_netcdf

__all__ = [
    "PAPER_FLUXES",
    "QUICK_FLUXES",
    "Reproduction",
    "eckhaus_grid",
    "points_grid",
    "reproduce",
    "theory_at_points",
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
#: Quantities compared between numerics and theory.
COMPARED = ("a1", "phase_velocity", "r2", "theta2", "r3", "theta3")


def eckhaus_task(point: dict[str, Any]) -> dict[str, float]:
    """Exact Eckhaus band at the point's (model, J) from Bloch stability of travelling ripples."""
    from ..travelling import eckhaus_boundary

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


def theory_at_points(ds: xr.Dataset, series: dict[str, Any]) -> xr.Dataset:
    """Add the weakly nonlinear expansions at every point: ``series_<quantity>`` [KBH eqs. 38–42, 49–53].

    Also adds the coordinates ``eps = sqrt(J - J_c)`` and ``q = (k - k_c)/eps``
    per relation.
    """
    shape = ds.wavenumber.shape
    eps = np.full(shape, np.nan)
    q = np.full(shape, np.nan)
    out = {name: np.full(shape, np.nan) for name in COMPARED}
    for i, m in enumerate(np.asarray(ds.model)):
        s = series[str(m)]
        for j, J in enumerate(np.asarray(ds.J)):
            e = float(np.sqrt(J - s.J_c)) if J > s.J_c else np.nan
            for n, k in enumerate(np.asarray(ds.wavenumber[i, j])):
                qq = (k - s.k_c) / e
                eps[i, j, n], q[i, j, n] = e, qq
                m2 = s.amplitude_squared(e, qq)
                out["a1"][i, j, n] = e * np.sqrt(m2) if m2 > 0 else np.nan
                out["phase_velocity"][i, j, n] = s.phase_velocity(e, qq)
                out["r2"][i, j, n] = s.r2(e, qq)
                out["r3"][i, j, n] = s.r3(e, qq)
                out["theta2"][i, j, n] = np.pi * s.theta2_over_pi(e, qq)
                out["theta3"][i, j, n] = np.pi * s.theta3_over_pi(e, qq)
    dims = tuple(str(d) for d in ds.wavenumber.dims)
    ds = ds.assign_coords(eps=(dims, eps), q=(dims, q))
    for name, values in out.items():
        ds[f"series_{name}"] = (
            dims,
            values,
            {"source": "weakly nonlinear expansion, saltation.weakly_nonlinear.series"},
        )
    from .._metadata import annotate

    annotate(ds)
    return ds


@dataclass(frozen=True)
class Reproduction:
    """Everything ``saltation reproduce`` made.

    Attributes
    ----------
    dataset : xarray.Dataset
        The study's points with simulations, travelling ripples and theory.
    eckhaus : xarray.Dataset or None
        Exact Eckhaus bands per (model, J).
    files : dict
        Name -> path of every file written (dataset, figures, report).
    timings : dict
        Seconds spent in each stage.
    sweeps : list of SweepResult
    status : str
        ``"complete"`` or ``"failed"`` (some point recorded an error).
    message : str
    """

    dataset: xr.Dataset
    eckhaus: xr.Dataset | None
    files: dict[str, Path]
    timings: dict[str, float]
    sweeps: list[SweepResult] = field(default_factory=list)
    status: str = "complete"
    message: str = ""


#: Files ``reproduce`` writes into its output folder (checked before any work).
OUTPUT_FILES = ("reproduction.nc", "eckhaus.nc", "report.md", "report.html")
#: Kind of the NetCDF files (``saltation_file_kind``).
FILE_KIND = "reproduction"


def _held_grid(path: Path) -> str | None:
    """The grid id of the Zarr store at ``path``, or None if there is no complete store."""
    import zarr

    try:
        held = zarr.open_group(str(path), mode="r").attrs.get("grid_id")
    except Exception:  # a missing or half-created store holds no grid
        return None
    return None if held is None else str(held)


def check_outputs(out: str | Path, *, quick: bool = False, overwrite: bool = False) -> dict[str, bool]:
    """Check the output folder of :func:`reproduce` before any work; return which stores to start afresh.

    Raises ValueError (one line, naming ``out``) for a folder that cannot be
    written, a file in it of another kind, or a sweep store of another grid (an
    earlier ``--quick`` run, say), unless ``overwrite``.
    """
    from .._output import check_output_dir

    out = check_output_dir(out, option="out", contents=OUTPUT_FILES, overwrite=overwrite)
    for name in OUTPUT_FILES:
        target = out / name
        if target.is_file() and name.endswith(".nc") and not overwrite:
            from .._output import LEGACY_KIND, file_kind

            held = file_kind(target)
            if held not in (FILE_KIND, "sweep", LEGACY_KIND):
                raise ValueError(
                    f"out {str(target)!r} exists and is {'a ' + repr(held) if held else 'not a reproduction'} file; "
                    "choose another folder or pass --overwrite"
                )
    fresh = {}
    for name, grid in (("points", points_grid(quick=quick)), ("eckhaus", eckhaus_grid(quick=quick))):
        store = out / "sweeps" / f"{name}.zarr"
        held = _held_grid(store) if store.exists() else None
        fresh[name] = held is not None and held != grid.grid_id
        if fresh[name] and not overwrite:
            raise ValueError(
                f"out {str(out)!r} holds a {name} sweep of another grid (a {'full' if quick else '--quick'} run?); "
                "choose another folder, or pass --overwrite to recompute it"
            )
    return fresh


def reproduce(
    out: str | Path = "reproduction",
    *,
    quick: bool = False,
    workers: int | None = None,
    scheduler: Any = None,
    progress: bool = True,
    figures: bool = True,
    paper: str | Path | None = None,
    errata: str | Path | None = None,
    overwrite: bool = False,
) -> Reproduction:
    """Rerun the paper's numerical study and write dataset, figures and report into ``out``.

    Everything is checked first (the folder, its files, the sweeps it holds, the
    scheduler), so a bad argument costs nothing and creates nothing.

    Parameters
    ----------
    out : str or Path
        Output directory; re-running resumes its sweeps.
    quick : bool
        A small grid (2 fluxes x 3 wave numbers, looser steady-state test) for smoke tests.
    workers : int, optional
        Local worker processes (default: the machine's cores).
    scheduler : str or distributed.Client, optional
        Run the sweeps on this Dask cluster instead (``pip install saltation[cluster]``).
        An address that does not answer within
        :data:`saltation.sweeps.SCHEDULER_TIMEOUT` seconds raises ConnectionError.
    progress : bool
        Progress bars (only when stderr is a terminal) and summaries on stderr.
    figures : bool
        Draw Figures 2–6 and the J–k diagram (PNG and PDF).
    paper : path, optional
        A TeX source of the paper to read the printed expansions from (default:
        ``$SALTATION_PAPER`` if set, else the printed values shipped with the
        package, :func:`saltation.reproduce.printed_values`); a file that holds
        none is refused (ValueError) before anything runs.
    errata : path, optional
        An errata file in the format of the shipped one (default: that one, :func:`saltation.reproduce.errata_text`).
    overwrite : bool
        Replace files of another kind in ``out`` and recompute sweeps of another grid.

    Raises
    ------
    saltation._output.OutputInUseError
        A ValueError, at once, if another run holds ``out`` (its lock file
        ``.saltation.lock`` names the pid and command line). Temporary files
        that a killed run left in ``out`` and ``out/figures`` are removed, and
        damaged points of the sweep stores are computed again.
    """
    from .._output import output_lock, remove_stale_temporaries
    from ..sweeps import DaskExecutor

    if workers is not None:
        from .._validation import check_integer

        workers = check_integer("workers", workers)
    from ._report import _printed_values

    _printed_values(paper)  # a paper (or $SALTATION_PAPER) without printed expansions is refused before any work
    fresh = check_outputs(out, quick=quick, overwrite=overwrite)
    out = Path(out)
    # One connection for both sweeps, made before any file exists.
    executor = DaskExecutor(scheduler) if isinstance(scheduler, str) else None
    try:
        # One run per folder (a second is refused here, before any work); then what a killed run left.
        with output_lock(out):
            for folder in (out, out / "figures"):
                remove_stale_temporaries(folder, locked=True)
            return _reproduce(out, quick, workers, scheduler, executor, progress, figures, paper, errata, fresh)
    finally:
        if executor is not None:
            executor.close()


def _reproduce(
    out: Path,
    quick: bool,
    workers: int | None,
    scheduler: Any,
    executor: Any,
    progress: bool,
    figures: bool,
    paper: str | Path | None,
    errata: str | Path | None,
    fresh: dict[str, bool],
) -> Reproduction:
    from .._output import provenance_attributes
    from ._report import write_report

    timings: dict[str, float] = {}
    t0 = time.perf_counter()
    grid = points_grid(quick=quick)
    where = {"workers": workers, "scheduler": scheduler if executor is None else None, "executor": executor}
    res = run_sweep(grid, out / "sweeps", name="points", progress=progress, overwrite=fresh["points"], **where)
    timings["points sweep"] = time.perf_counter() - t0
    sweeps = [res]
    eck = None
    if _available("travelling"):
        t = time.perf_counter()
        eres = run_sweep(
            eckhaus_grid(quick=quick), out / "sweeps", name="eckhaus", progress=progress,
            overwrite=fresh["eckhaus"], **where,
        )  # fmt: skip
        timings["eckhaus sweep"] = time.perf_counter() - t
        eck = eres.dataset.isel(band_fraction=0, drop=True)
        sweeps.append(eres)
    t = time.perf_counter()
    series: dict[str, Any] = {}
    ds = res.dataset
    if _available("weakly_nonlinear"):
        from ..figures._paper import theory_series

        series = theory_series(MODELS)
        ds = theory_at_points(ds, series)
    parameters: dict[str, Any] = {"quick": int(quick), "fluxes": list(grid.J), "n_wavenumbers": len(grid.k_coordinate)}
    for m in MODELS:
        crit = lin.critical_point(m)
        parameters[f"k_c_{m}"], parameters[f"J_c_{m}"] = crit.k_c, crit.J_c
    command = f"saltation reproduce --out {out}{' --quick' if quick else ''}"
    ds.attrs.update(provenance_attributes(command, parameters, kind=FILE_KIND))
    ds.attrs["title"] = "Surface instability in windblown sand: reproduction of the numerical study"
    timings["theory"] = time.perf_counter() - t
    files: dict[str, Path] = {"dataset": write_netcdf(ds, out / "reproduction.nc")}
    if eck is not None:
        eck.attrs.update(provenance_attributes(command, parameters, kind=FILE_KIND))
        eck.attrs["title"] = "Exact Eckhaus bands (Bloch stability of travelling ripples)"
        files["eckhaus dataset"] = write_netcdf(eck, out / "eckhaus.nc")
    t = time.perf_counter()
    figure_files: dict[str, Path] = {}
    if figures:
        figure_files = _figures(ds, eck, series, out / "figures")
        files.update(figure_files)
    timings["figures"] = time.perf_counter() - t
    timings["total"] = time.perf_counter() - t0
    t = time.perf_counter()
    # The lattice model's comparison with the continuum adds its section (before the errata).
    from ..lattice import register_report_section as register_lattice_section

    register_lattice_section()
    report = write_report(
        ds, out, eckhaus=eck, series=series, figures=figure_files, timings=timings, sweeps=sweeps, paper=paper,
        errata=errata,
    )  # fmt: skip
    files.update(report)
    timings["report"] = time.perf_counter() - t
    failed = sum(int((s.dataset.status == 2).sum()) for s in sweeps)
    message = "; ".join(s.counts.summary() for s in sweeps)
    return Reproduction(
        dataset=ds, eckhaus=eck, files=files, timings=timings, sweeps=sweeps,
        status="failed" if failed else "complete", message=message,
    )  # fmt: skip


def _figures(ds: xr.Dataset, eck: xr.Dataset | None, series: dict[str, Any], directory: Path) -> dict[str, Path]:
    from ..figures import save_figure
    from ..figures._paper import figure6, jk_diagram, paper_figures

    figs = paper_figures(ds, series=series) if series else {}
    if series:
        figs["fig6_a11"] = figure6(tuple(str(m) for m in np.asarray(ds.model)))
    figs["stability_jk"] = jk_diagram(ds, eck)
    paths: dict[str, Path] = {}
    for stem, fig in figs.items():
        for suffix in ("png", "pdf"):
            paths[f"{stem}.{suffix}"] = save_figure(fig, directory / f"{stem}.{suffix}")
    return paths
