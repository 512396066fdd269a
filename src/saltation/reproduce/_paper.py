"""The paper's section of the report [KBH Secs. III–V, Appendix]: its tasks and its renderer.

Tasks (:func:`paper_tasks`):

1. ``points`` (a grid): both relations x J x k spanning each unstable band; at
   each point the flat-bed linear theory, the weakly nonlinear prediction, the
   travelling ripple (Newton) and the time integration to steady state from a
   sinusoid.
2. ``eckhaus`` (a grid): per (relation, J) the exact band of Bloch-stable ripples.
3. per relation: ``series-<m>`` (the weakly nonlinear expansions, the critical
   point, and the expansions at every point of the grid), ``eckhaus-theory-<m>``
   (the unstable band and the weakly nonlinear Eckhaus bands at each J),
   ``jk-<m>`` (the curves of the J-k diagram) and ``a11-<m>`` (Figure 6).

The renderer (:func:`render_paper`) reads them back, writes ``reproduction.nc``
and ``eckhaus.nc``, draws Figures 2–6 and the J–k diagram and writes the
comparison tables; it computes nothing. The study's inputs (which fluxes, how
many wave numbers) are the paper's; every result is computed.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..models import MODELS as LAWS_BY_NAME
from ..models import get_model
from ..report import ReportDocument, ReportOutput, Section, code, fmt, fmt_dev
from ..sweeps import GridJob, Job, SweepGrid, Task, TaskStore
from ._data import RELATIONS, PrintedValues, printed_values

__all__ = [
    "COMPARED",
    "ECKHAUS_TASK",
    "MODELS",
    "PAPER_FLUXES",
    "PAPER_SECTION",
    "QUICK_FLUXES",
    "ROWS",
    "deviation_orders",
    "eckhaus_grid",
    "numerics",
    "paper_tasks",
    "points_grid",
    "render_paper",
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
#: (dataset key, label, name of the printed expansion)
ROWS = (
    ("a1", "εM = a₁", "amplitude_squared"),
    ("phase_velocity", "v_ph", "phase_velocity"),
    ("r2", "M₂/M²", "r2"),
    ("theta2", "θ₂", "theta2_over_pi"),
    ("r3", "M₃/M³", "r3"),
    ("theta3", "θ₃", "theta3_over_pi"),
)
PHASES = ("theta2", "theta3")
#: Kind of the NetCDF files (``saltation_file_kind``).
FILE_KIND = "reproduction"
#: Estimated seconds on one core per unit (the longest start first).
COST = {"points": 2.0, "eckhaus": 8.0, "series": 3.0, "eckhaus-theory": 2.0, "jk": 2.0, "a11": 0.5}


# ----------------------------------------------------------------------- the grids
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


# ----------------------------------------------------------------------- the jobs
def series_job(model: str, fluxes: list[float], wavenumbers: list[list[float]]) -> dict[str, Any]:
    """The weakly nonlinear expansions of ``model``, its critical point, and the expansions at the grid's points.

    ``wavenumbers[j][n]`` is the n-th wave number at ``fluxes[j]``. Returns
    ``{"critical": {k_c, J_c}, "series": {k_c, J_c, q0, <expansion>: {power: coefficients}},
    "eps", "q", "values": {quantity: [[...]]}}`` [KBH eqs. 38–42, 49–53].
    """
    from .. import linear as lin
    from ..weakly_nonlinear import series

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
    out.update(_series_values(s, fluxes, wavenumbers))
    return out


def eckhaus_theory_job(model: str, fluxes: list[float]) -> dict[str, Any]:
    """At each J: the primary unstable band, and the Eckhaus bands of the Appendix's (A-13) and the rederived theory.

    Also the Appendix's constants (k_c, J_c, q0) and both stable fractions.
    """
    from .. import linear as lin
    from ..weakly_nonlinear import appendix_constants, eckhaus_printed, eckhaus_rederived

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
    """The curves of the J–k diagram of ``model`` (:func:`saltation.figures.jk_curves`)."""
    from ..figures import jk_curves

    return jk_curves(model, fluxes, wavenumbers)


def a11_job(model: str) -> dict[str, Any]:
    """Both sides of eq. (A-11) for Figure 6 (:func:`saltation.figures._paper.a11_sides`)."""
    from ..figures._paper import a11_sides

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


# ----------------------------------------------------------------------- analysis
def _kdim(ds: xr.Dataset) -> str:
    """The third dimension of a study: ``band_fraction`` (or ``k`` for a grid of wave numbers)."""
    return str(ds.wavenumber.dims[2])


def _wrap(d: np.ndarray) -> np.ndarray:
    return (d + np.pi) % (2.0 * np.pi) - np.pi


def numerics(ds: xr.Dataset, key: str) -> xr.DataArray:
    """The numerical steady state of ``key``: time integration, else the travelling ripple."""
    sim, tw = f"simulate_{key}", f"travelling_{key}"
    if sim in ds and tw in ds:
        return ds[sim].where(np.isfinite(ds[sim]), ds[tw])
    if sim in ds:
        return ds[sim]
    if tw in ds:
        return ds[tw]
    return xr.full_like(ds.wavenumber, np.nan)


def _difference(a: xr.DataArray, b: xr.DataArray, key: str) -> xr.DataArray:
    d = a - b
    return xr.apply_ufunc(_wrap, d) if key in PHASES else d


def deviation_orders(ds: xr.Dataset, theory: str = "series") -> dict[str, dict[str, dict[str, Any]]]:
    """How abs(numerics - theory) grows with J - J_c, per relation and quantity.

    For each J the deviation is the r.m.s. over the band's points; the order is
    the least-squares slope of log(deviation) against log(J - J_c) (so an error
    O(eps^n) has slope n/2).

    Returns ``{model: {quantity: {"deviation": [...per J], "slope": s, "eps_order": 2 s}}}``.
    """
    out: dict[str, dict[str, dict[str, Any]]] = {}
    for m in np.asarray(ds.model):
        m = str(m)
        j_c = float(ds.attrs.get(f"J_c_{m}", np.nan))
        x = np.log(np.asarray(ds.J, dtype=float) - j_c)
        out[m] = {}
        for key, _, _ in ROWS:
            tvar = f"{theory}_{key}"
            if tvar not in ds:
                continue
            d = _difference(numerics(ds, key), ds[tvar], key).sel(model=m)
            rms = np.sqrt((d**2).mean(_kdim(ds), skipna=True))
            dev = np.asarray(rms, dtype=float)
            ok = np.isfinite(dev) & (dev > 0) & np.isfinite(x)
            slope = float(np.polyfit(x[ok], np.log(dev[ok]), 1)[0]) if ok.sum() >= 2 else float("nan")
            out[m][key] = {"deviation": dev.tolist(), "slope": slope, "eps_order": 2.0 * slope}
    return out


def theory_at_points(ds: xr.Dataset, series: Mapping[str, Any]) -> xr.Dataset:
    """Add the weakly nonlinear expansions at every point: ``series_<quantity>`` [KBH eqs. 38–42, 49–53].

    ``series`` maps each model of ``ds`` to its :class:`~saltation.weakly_nonlinear.WeaklyNonlinearSeries`.
    Also adds the coordinates ``eps = sqrt(J - J_c)`` and ``q = (k - k_c)/eps`` per relation.
    """
    held = set(np.asarray(ds.model).astype(str))
    fluxes = [float(J) for J in np.asarray(ds.J)]
    out = {
        str(m): _series_values(s, fluxes, np.asarray(ds.wavenumber.sel(model=m)).tolist())
        for m, s in series.items()
        if str(m) in held
    }
    return _with_series(ds, out)


def _series_values(s: Any, fluxes: list[float], wavenumbers: list[list[float]]) -> dict[str, Any]:
    """``eps``, ``q`` and the expansions of ``s`` at the points ``(fluxes[j], wavenumbers[j][n])``."""
    shape = (len(fluxes), len(wavenumbers[0]) if wavenumbers else 0)
    eps, q = np.full(shape, np.nan), np.full(shape, np.nan)
    values = {name: np.full(shape, np.nan) for name in COMPARED}
    for j, J in enumerate(fluxes):
        e = float(np.sqrt(J - s.J_c)) if J > s.J_c else np.nan
        for n, k in enumerate(wavenumbers[j]):
            qq = (k - s.k_c) / e
            eps[j, n], q[j, n] = e, qq
            m2 = s.amplitude_squared(e, qq)
            values["a1"][j, n] = e * np.sqrt(m2) if m2 > 0 else np.nan
            values["phase_velocity"][j, n] = s.phase_velocity(e, qq)
            values["r2"][j, n] = s.r2(e, qq)
            values["r3"][j, n] = s.r3(e, qq)
            values["theta2"][j, n] = np.pi * s.theta2_over_pi(e, qq)
            values["theta3"][j, n] = np.pi * s.theta3_over_pi(e, qq)
    return {"eps": eps, "q": q, "values": values}


def _with_series(ds: xr.Dataset, stored: Mapping[str, Mapping[str, Any]]) -> xr.Dataset:
    """``ds`` with the stored expansions at its points: ``series_*`` variables, ``eps`` and ``q`` coordinates."""
    from .._metadata import annotate

    shape = ds.wavenumber.shape
    eps = np.full(shape, np.nan)
    q = np.full(shape, np.nan)
    out = {name: np.full(shape, np.nan) for name in COMPARED}
    for i, m in enumerate(np.asarray(ds.model).astype(str)):
        if m not in stored:
            continue
        eps[i] = np.asarray(stored[m]["eps"], dtype=float)
        q[i] = np.asarray(stored[m]["q"], dtype=float)
        for name in COMPARED:
            out[name][i] = np.asarray(stored[m]["values"][name], dtype=float)
    dims = tuple(str(d) for d in ds.wavenumber.dims)
    ds = ds.assign_coords(eps=(dims, eps), q=(dims, q))
    for name, values in out.items():
        ds[f"series_{name}"] = (
            dims,
            values,
            {"source": "weakly nonlinear expansion, saltation.weakly_nonlinear.series"},
        )
    annotate(ds)
    return ds


def series_from(value: Mapping[str, Any]) -> Any:
    """The :class:`~saltation.weakly_nonlinear.WeaklyNonlinearSeries` of a stored ``series-<m>`` job."""
    from ..weakly_nonlinear import Series, WeaklyNonlinearSeries

    s = value["series"]
    terms = {
        name: Series({int(n): np.asarray(c, dtype=float) for n, c in s[name].items()})
        for name in WeaklyNonlinearSeries.names
    }
    return WeaklyNonlinearSeries(model=s["model"], k_c=s["k_c"], J_c=s["J_c"], q0=s["q0"], **terms)


# ----------------------------------------------------------------------- rendering
def _label(model: str) -> str:
    return LAWS_BY_NAME[model].label if model in LAWS_BY_NAME else model


def study_datasets(store: TaskStore, quick: bool) -> tuple[xr.Dataset, xr.Dataset | None, dict[str, Any]]:
    """The study as ``reproduction.nc`` holds it, the Eckhaus bands as ``eckhaus.nc``, and the stored series.

    Read from the store only: the points grid with the stored expansions at its
    points (``series_*``, ``eps``, ``q``) and the critical points as attributes.
    """
    from .._output import provenance_attributes

    grid = points_grid(quick=quick)
    ds = store.grid("points")
    stored = {m: store.value(f"series-{m}") for m in MODELS}
    have = {m: v for m, v in stored.items() if v is not None}
    ds = _with_series(ds, have)
    parameters: dict[str, Any] = {"quick": int(quick), "fluxes": list(grid.J), "n_wavenumbers": len(grid.k_coordinate)}
    for m in MODELS:
        crit = (have.get(m) or {}).get("critical", {})
        parameters[f"k_c_{m}"] = crit.get("k_c", math.nan)
        parameters[f"J_c_{m}"] = crit.get("J_c", math.nan)
    command = f"saltation reproduce{' --quick' if quick else ''}"
    ds.attrs.update(provenance_attributes(command, parameters, kind=FILE_KIND))
    ds.attrs["title"] = "Surface instability in windblown sand: reproduction of the numerical study"
    eck = None
    if any(isinstance(t, GridJob) and t.name == "eckhaus" for t in store.tasks):
        eck = store.grid("eckhaus").isel(band_fraction=0, drop=True)
        eck.attrs.update(provenance_attributes(command, parameters, kind=FILE_KIND))
        eck.attrs["title"] = "Exact Eckhaus bands (Bloch stability of travelling ripples)"
    return ds, eck, {m: series_from(v) for m, v in have.items()}


def render_paper(store: TaskStore, doc: ReportDocument, out: ReportOutput) -> dict[str, Path]:
    """The paper's part of the report, from the store: datasets, figures and tables."""
    ds, eck, series = study_datasets(store, out.quick)
    files = {"reproduction.nc": out.dataset("reproduction.nc", ds)}
    if eck is not None:
        files["eckhaus.nc"] = out.dataset("eckhaus.nc", eck)
    models = [str(m) for m in np.asarray(ds.model)]
    printed = out.options.get("printed") or dict(printed_values().expansions)
    source = out.options.get("printed_source") or printed_values().provenance.describe()
    values: PrintedValues = printed_values()
    doc.p(
        f"Relations: {', '.join(_label(m) for m in models)}; J = {', '.join(fmt(j) for j in np.asarray(ds.J))}; "
        f"{ds.sizes[_kdim(ds)]} wave numbers across each unstable band; tasks: {ds.attrs.get('tasks', '')}. "
        f"Paper: {ds.attrs.get('references', '')}."
    )
    _critical_section(doc, ds, models)
    figures = _figures(store, ds, eck, series, out) if out.options.get("figures", True) else {}
    files.update(figures)
    _figures_section(doc, figures, out)
    _comparison_tables(doc, ds, models, printed)
    _cross_check(doc, ds, models)
    _deviations(doc, ds, models)
    _eckhaus_section(doc, store, ds, models, eck, values)
    _failures(doc, ds, store)
    _printed_section(doc, printed, source, values)
    return files


def _figures(
    store: TaskStore, ds: xr.Dataset, eck: xr.Dataset | None, series: Mapping[str, Any], out: ReportOutput
) -> dict[str, Path]:
    """Figures 2–6 and the J–k diagram (PNG and PDF), each drawn only if what it shows changed."""
    from ..figures import figure6, jk_diagram, paper_figures
    from ..figures._paper import PAPER_FIGURES

    shown = ds.drop_vars([v for v in ("elapsed", "error") if v in ds])
    coefficients = {m: store.value(f"series-{m}")["series"] for m in series}
    paths: dict[str, Path] = {}
    if len(series) == len(MODELS):
        drawn: dict[str, Any] = {}

        def draw(stem: str) -> Any:
            # The six figures are drawn together, the first time one of them is needed.
            if not drawn:
                drawn.update(paper_figures(ds, series=series))
            return drawn[stem]

        for stem in PAPER_FIGURES:
            paths[f"{stem}.png"] = out.figure(
                stem, functools.partial(draw, stem), inputs={"ds": shown, "series": coefficients},
                formats=("png", "pdf"),
            )  # fmt: skip
    sides = {m: store.value(f"a11-{m}") for m in MODELS}
    if all(v is not None for v in sides.values()):
        paths["fig6_a11.png"] = out.figure(
            "fig6_a11", lambda: figure6(MODELS, sides=sides), inputs=sides, formats=("png", "pdf")
        )
    curves = {m: store.value(f"jk-{m}") for m in MODELS}
    if all(v is not None for v in curves.values()):
        paths["stability_jk.png"] = out.figure(
            "stability_jk", lambda: jk_diagram(ds, eck, curves=curves),
            inputs={"ds": shown[["wavenumber"]], "eckhaus": None if eck is None else eck.drop_vars(
                [v for v in ("elapsed", "error") if v in eck]), "curves": curves},
            formats=("png", "pdf"),
        )  # fmt: skip
    return {name: path for name, path in paths.items()}


def _critical_section(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
    doc.h(2, "Critical points")
    doc.table(
        ["relation", "k_c", "J_c"],
        [[_label(m), fmt(ds.attrs.get(f"k_c_{m}")), fmt(ds.attrs.get(f"J_c_{m}"))] for m in models],
    )


def _figures_section(doc: ReportDocument, figures: Mapping[str, Path], out: ReportOutput) -> None:
    if not figures:
        return
    doc.h(2, "Figures")
    from ..figures import FIGURE_CAPTIONS

    doc.p(
        "Points: steady states of the time integration (filled) and travelling ripples (open); curves: the "
        "program's weakly nonlinear expansions (eqs. 38–42, symmetric 49–53). Under each figure: which figure "
        "of the paper it redraws and what it shows. PDF versions beside the PNGs."
    )
    for name, path in figures.items():
        stem = name.removesuffix(".png")
        known = FIGURE_CAPTIONS.get(stem)
        label = known.label if known is not None else stem
        doc.image(label, Path(path), out.relative(path), known.text if known is not None else "")


def _printed_value(printed: Mapping, model: str, key: str, eps: float, q: float) -> float:
    name = dict((r[0], r[2]) for r in ROWS)[key]
    expansion = printed.get(model, {}).get(name)
    if expansion is None:
        return float("nan")
    v = expansion(eps, q)
    if key == "a1":
        return eps * math.sqrt(v) if v > 0 else float("nan")
    if key in PHASES:
        return math.pi * v
    return v


def _comparison_tables(doc: ReportDocument, ds: xr.Dataset, models: list[str], printed: Mapping) -> None:
    doc.h(2, "Numerics vs theory vs printed values")
    doc.p(
        "Per point: sim = time integration to steady state, tw = travelling ripple (Newton), "
        "wnl = the program's weakly nonlinear expansion, printed = the paper's printed expansion at the same "
        "(ε, q). Phases θ in radians, convention h = h0 + Σ aₙ cos(n(kx − φ) + θₙ)."
    )
    kdim = _kdim(ds)
    for m in models:
        sub = ds.sel(model=m).transpose("J", kdim, ...)
        # Plain arrays (J, k) of every column: the table's cells without an xarray lookup per cell.
        cols = {
            str(name): np.asarray(sub[name].values, dtype=float)
            for name in sub.data_vars
            if sub[name].ndim == 2 and sub[name].dtype.kind in "fiu"
        }
        eps = np.asarray(sub.eps.values, dtype=float) if "eps" in sub.coords else None
        qs = np.asarray(sub.q.values, dtype=float) if "q" in sub.coords else None
        wavenumbers = np.asarray(sub.wavenumber.values, dtype=float)
        fluxes = np.asarray(sub.J)
        for group in (ROWS[:2], ROWS[2:4], ROWS[4:]):
            header = ["J", "k", "q"]
            for _key, label, _ in group:
                header += [f"{label} sim", f"{label} tw", f"{label} wnl", f"{label} printed"]
            rows = []
            for j, J in enumerate(fluxes):
                for n in range(sub.sizes[kdim]):
                    e = float(eps[j, n]) if eps is not None else float("nan")
                    q = float(qs[j, n]) if qs is not None else float("nan")
                    row = [fmt(J), fmt(float(wavenumbers[j, n])), fmt(q)]
                    for key, _, _ in group:
                        row += [
                            fmt(cols[f"{source}_{key}"][j, n]) if f"{source}_{key}" in cols else "—"
                            for source in ("simulate", "travelling", "series")
                        ]
                        row.append(fmt(_printed_value(printed, m, key, e, q)))
                    rows.append(row)
            doc.h(3, f"{_label(m)}: {', '.join(label for _, label, _ in group)}")
            doc.table(header, rows)


def _cross_check(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
    if not any(f"simulate_{k}" in ds and f"travelling_{k}" in ds for k, _, _ in ROWS):
        return
    doc.h(2, "Cross-check: time integration vs travelling ripple")
    rows = []
    for m in models:
        row = [_label(m)]
        for key, _, _ in ROWS:
            if f"simulate_{key}" in ds and f"travelling_{key}" in ds:
                d = _difference(ds[f"simulate_{key}"], ds[f"travelling_{key}"], key).sel(model=m)
                row.append(fmt_dev(float(np.nanmax(np.abs(d))) if np.isfinite(d).any() else float("nan")))
            else:
                row.append("—")
        rows.append(row)
    doc.table(["relation"] + [f"max abs Δ {label}" for _, label, _ in ROWS], rows)


def _deviations(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
    orders = deviation_orders(ds)
    if not any(orders.values()):
        return
    doc.h(2, "Deviations from the weakly nonlinear theory as J grows")
    doc.p(
        "r.m.s. over each band of |numerics − expansion| at each J, and the slope of log(deviation) against "
        "log(J − J_c): an error of order εⁿ has slope n/2."
    )
    fluxes = [fmt(j) for j in np.asarray(ds.J)]
    for m in models:
        rows = []
        for key, label, _ in ROWS:
            if key not in orders[m]:
                continue
            o = orders[m][key]
            rows.append([label, *(fmt_dev(v) for v in o["deviation"]), fmt_dev(o["slope"]), fmt_dev(o["eps_order"])])
        doc.h(3, _label(m))
        doc.table(["quantity", *(f"J = {j}" for j in fluxes), "slope", "order in ε"], rows)


def printed_band(values: PrintedValues, constants: Mapping[str, float], model: str, J: float) -> tuple[float, float]:
    """The Appendix's Eckhaus band as printed: k_c ± f ε q0 with the printed fraction f [KBH eqs. A-15, A-16].

    The printed f is set on the program's k_c, J_c and q0 (``constants``, they
    agree with the printed ones to the printed digits), with ε = (J − J_c)^(1/2).
    """
    if model not in RELATIONS or J <= constants["J_c"]:
        return float("nan"), float("nan")
    half = values.value("stable_fraction", model) * math.sqrt(J - constants["J_c"]) * constants["q0"]
    return constants["k_c"] - half, constants["k_c"] + half


def _eckhaus_section(
    doc: ReportDocument,
    store: TaskStore,
    ds: xr.Dataset,
    models: list[str],
    eckhaus: xr.Dataset | None,
    values: PrintedValues,
) -> None:
    doc.h(2, "Stability diagram and Eckhaus boundaries")
    doc.p(
        "Bands of Eckhaus-stable ripples at each flux: printed = the Appendix's band as printed, "
        "k_c ± f ε q0 with the paper's printed fraction f (Sec. IV, eqs. A-15, A-16) and the program's k_c, "
        "J_c, q0; (A-13) = the Appendix's formula (A-13) re-evaluated with the program's constants; "
        "rederived = the program's own weakly nonlinear sideband analysis; exact = the band of Bloch-stable "
        "travelling ripples of the full model."
    )
    for m in models:
        theory = store.value(f"eckhaus-theory-{m}")
        by_J = {} if theory is None else {row["J"]: row for row in theory["rows"]}
        rows = []
        for J in np.asarray(ds.J, dtype=float):
            t = by_J.get(float(J))
            row = [fmt(J), *(fmt(v) for v in (t["unstable"] if t else (math.nan, math.nan)))]
            if theory is not None and t is not None:
                row += [fmt(v) for v in printed_band(values, theory["constants"], m, float(J))]
                row += [fmt(v) for v in (*t["a13"], *t["rederived"])]
            if eckhaus is not None and m in np.asarray(eckhaus.model):
                p = eckhaus.sel(model=m, J=J)
                row += [fmt(p.eckhaus_k_low), fmt(p.eckhaus_k_high)]
            rows.append(row)
        header = ["J", "unstable k_low", "unstable k_high"]
        doc.h(3, _label(m))
        if theory is not None:
            header += ["printed low", "printed high", "(A-13) low", "(A-13) high", "rederived low", "rederived high"]
            printed = values.number("stable_fraction", m) if m in RELATIONS else None
            where = f" ({', '.join((printed.equation, *printed.also))})" if printed is not None else ""
            no_band = "— (its formulas give no band here)"
            a13_text = fmt(theory["a13_stable_fraction"]) if theory["a13_status"] == 0 else no_band
            doc.p(
                f"{_label(m)}: stable fraction q_E/q0 — printed {printed.printed if printed else '—'}{where}, "
                f"(A-13) re-evaluated {a13_text}, rederived {fmt(theory['rederived_stable_fraction'])}."
            )
        if eckhaus is not None:
            header += ["exact low", "exact high"]
        doc.table(header, rows)


def _failures(doc: ReportDocument, ds: xr.Dataset, store: TaskStore) -> None:
    failed = ds.status == 2
    jobs = store.failures()
    if not bool(failed.any()) and not jobs:
        return
    doc.h(2, "Points that failed")
    rows = []
    for idx in np.argwhere(np.asarray(failed)):
        p = ds.isel({"model": idx[0], "J": idx[1], _kdim(ds): idx[2]})
        rows.append([str(p.model.item()), fmt(p.J), fmt(float(p.wavenumber)), str(p.error.item())])
    if rows:
        doc.table(["relation", "J", "k", "error"], rows)
    if jobs:
        doc.table(["task", "error"], [[code(s.key), s.error] for s in jobs])


def _printed_section(doc: ReportDocument, printed: Mapping, source: str, values: PrintedValues) -> None:
    doc.h(2, "Printed expansions")
    doc.p(
        f"The paper's printed expansions (eqs. 37–42, symmetric 48–53), {source}: each as printed and as "
        "read, in the convention it is printed in. The program's values beside them are in the errata."
    )
    rows = []
    for m, exps in printed.items():
        for name, e in exps.items():
            # TeX and Python as typed: code spans (Markdown would eat the backslash of "\,")
            read = code(e.expression) if e.expression else f"does not parse: {e.error}"
            remark = "; ".join(x for x in (e.convention, e.note) if x)
            rows.append([_label(m), f"({e.equation})", name, code(e.tex), read, remark])
    doc.table(["relation", "eq.", "quantity", "printed", "read as", "convention, note"], rows)
    doc.h(3, "Other printed numbers")
    doc.p(f"Every other number printed in Sections III, IV and the Appendix, {values.provenance.describe()}.")
    doc.table(
        ["where", "relation", "quantity", "printed", "convention", "note"],
        [
            [
                ", ".join((n.equation, *n.also)),
                "both" if n.relation == "both" else _label(n.relation),
                n.quantity,
                n.printed,
                n.convention,
                n.note,
            ]
            for n in values.numbers
        ],
    )


#: The paper's section: Secs. III–V and the Appendix.
PAPER_SECTION = Section(
    "paper", "the paper's numerical study, Figures 2–6 and the Eckhaus bands", paper_tasks, render_paper
)
