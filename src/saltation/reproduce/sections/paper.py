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

import math
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ...report import ReportDocument, ReportOutput, Section, fmt
from ...sweeps import GridJob
from ...sweeps._jobstore import TaskStore
from .._data import PrintedValues, printed_values
from ._paper_analysis import (
    COMPARED,
    ROWS,
    deviation_orders,
    k_dimension,
    numerics,
    series_from,
    theory_at_points,
    with_series,
)
from ._paper_tables import (
    comparison_tables,
    critical_section,
    cross_check,
    deviations,
    draw_figures,
    eckhaus_section,
    failures,
    figures_section,
    printed_section,
    relation_label,
)
from ._paper_tasks import (
    ECKHAUS_TASK,
    MODELS,
    PAPER_FLUXES,
    QUICK_FLUXES,
    eckhaus_grid,
    paper_tasks,
    points_grid,
)

__all__ = [
    "COMPARED",
    "ECKHAUS_TASK",
    "FILE_KIND",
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
    "series_from",
    "study_datasets",
    "theory_at_points",
]

#: Kind of the NetCDF files (``saltation_file_kind``).
FILE_KIND = "reproduction"


def study_datasets(store: TaskStore, quick: bool) -> tuple[xr.Dataset, xr.Dataset | None, dict[str, Any]]:
    """The study as ``reproduction.nc`` holds it, the Eckhaus bands as ``eckhaus.nc``, and the stored series.

    Read from the store only: the points grid with the stored expansions at its
    points (``series_*``, ``eps``, ``q``) and the critical points as attributes.
    """
    from ..._output import provenance_attributes

    grid = points_grid(quick=quick)
    ds = store.grid("points")
    stored = {m: store.value(f"series-{m}") for m in MODELS}
    have = {m: v for m, v in stored.items() if v is not None}
    ds = with_series(ds, have)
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
        f"Relations: {', '.join(relation_label(m) for m in models)}; "
        f"J = {', '.join(fmt(j) for j in np.asarray(ds.J))}; "
        f"{ds.sizes[k_dimension(ds)]} wave numbers across each unstable band; tasks: {ds.attrs.get('tasks', '')}. "
        f"Paper: {ds.attrs.get('references', '')}."
    )
    critical_section(doc, ds, models)
    figures = draw_figures(store, ds, eck, series, out) if out.options.get("figures", True) else {}
    files.update(figures)
    figures_section(doc, figures, out)
    comparison_tables(doc, ds, models, printed)
    cross_check(doc, ds, models)
    deviations(doc, ds, models)
    eckhaus_section(doc, store, ds, models, eck, values)
    failures(doc, ds, store)
    printed_section(doc, printed, source, values)
    return files


#: The paper's section: Secs. III–V and the Appendix.
PAPER_SECTION = Section(
    "paper", "the paper's numerical study, Figures 2–6 and the Eckhaus bands", paper_tasks, render_paper
)
