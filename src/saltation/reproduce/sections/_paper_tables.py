"""The paper section's text: its figures and tables, written from what the store holds."""

from __future__ import annotations

import functools
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..._status import Outcome
from ...models import MODELS as LAWS_BY_NAME
from ...report import ReportDocument, ReportOutput, fmt, fmt_dev
from ...report._document import code
from ...sweeps._jobstore import TaskStore
from .._data import RELATIONS, PrintedValues
from ._paper_analysis import PHASES, ROWS, deviation_orders, difference, k_dimension
from ._paper_tasks import MODELS

__all__ = [
    "comparison_tables",
    "critical_section",
    "cross_check",
    "deviations",
    "draw_figures",
    "eckhaus_section",
    "failures",
    "figures_section",
    "printed_band",
    "printed_section",
    "relation_label",
]


def relation_label(model: str) -> str:
    return LAWS_BY_NAME[model].label if model in LAWS_BY_NAME else model


def draw_figures(
    store: TaskStore, ds: xr.Dataset, eck: xr.Dataset | None, series: Mapping[str, Any], out: ReportOutput
) -> dict[str, Path]:
    """Figures 2–6 and the J–k diagram (PNG and PDF), each drawn only if what it shows changed."""
    from ...figures import figure6, paper_figures
    from ...figures._paper import PAPER_FIGURES, jk_diagram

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


def critical_section(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
    doc.h(2, "Critical points")
    doc.table(
        ["relation", "k_c", "J_c"],
        [[relation_label(m), fmt(ds.attrs.get(f"k_c_{m}")), fmt(ds.attrs.get(f"J_c_{m}"))] for m in models],
    )


def figures_section(doc: ReportDocument, figures: Mapping[str, Path], out: ReportOutput) -> None:
    if not figures:
        return
    doc.h(2, "Figures")
    from ...figures._captions import FIGURE_CAPTIONS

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


def comparison_tables(doc: ReportDocument, ds: xr.Dataset, models: list[str], printed: Mapping) -> None:
    doc.h(2, "Numerics vs theory vs printed values")
    doc.p(
        "Per point: sim = time integration to steady state, tw = travelling ripple (Newton), "
        "wnl = the program's weakly nonlinear expansion, printed = the paper's printed expansion at the same "
        "(ε, q). Phases θ in radians, convention h = h0 + Σ aₙ cos(n(kx − φ) + θₙ)."
    )
    kdim = k_dimension(ds)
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
            doc.h(3, f"{relation_label(m)}: {', '.join(label for _, label, _ in group)}")
            doc.table(header, rows)


def cross_check(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
    if not any(f"simulate_{k}" in ds and f"travelling_{k}" in ds for k, _, _ in ROWS):
        return
    doc.h(2, "Cross-check: time integration vs travelling ripple")
    rows = []
    for m in models:
        row = [relation_label(m)]
        for key, _, _ in ROWS:
            if f"simulate_{key}" in ds and f"travelling_{key}" in ds:
                d = difference(ds[f"simulate_{key}"], ds[f"travelling_{key}"], key).sel(model=m)
                row.append(fmt_dev(float(np.nanmax(np.abs(d))) if np.isfinite(d).any() else float("nan")))
            else:
                row.append("—")
        rows.append(row)
    doc.table(["relation"] + [f"max abs Δ {label}" for _, label, _ in ROWS], rows)


def deviations(doc: ReportDocument, ds: xr.Dataset, models: list[str]) -> None:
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
        doc.h(3, relation_label(m))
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


def eckhaus_section(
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
        doc.h(3, relation_label(m))
        if theory is not None:
            header += ["printed low", "printed high", "(A-13) low", "(A-13) high", "rederived low", "rederived high"]
            printed = values.number("stable_fraction", m) if m in RELATIONS else None
            where = f" ({', '.join((printed.equation, *printed.also))})" if printed is not None else ""
            no_band = "— (its formulas give no band here)"
            a13_text = fmt(theory["a13_stable_fraction"]) if theory["a13_status"] == Outcome.DEFINED else no_band
            doc.p(
                f"{relation_label(m)}: stable fraction q_E/q0 — printed {printed.printed if printed else '—'}{where}, "
                f"(A-13) re-evaluated {a13_text}, rederived {fmt(theory['rederived_stable_fraction'])}."
            )
        if eckhaus is not None:
            header += ["exact low", "exact high"]
        doc.table(header, rows)


def failures(doc: ReportDocument, ds: xr.Dataset, store: TaskStore) -> None:
    failed = ds.status == 2
    jobs = store.failures()
    if not bool(failed.any()) and not jobs:
        return
    doc.h(2, "Points that failed")
    rows = []
    for idx in np.argwhere(np.asarray(failed)):
        p = ds.isel({"model": idx[0], "J": idx[1], k_dimension(ds): idx[2]})
        rows.append([str(p.model.item()), fmt(p.J), fmt(float(p.wavenumber)), str(p.error.item())])
    if rows:
        doc.table(["relation", "J", "k", "error"], rows)
    if jobs:
        doc.table(["task", "error"], [[code(s.key), s.error] for s in jobs])


def printed_section(doc: ReportDocument, printed: Mapping, source: str, values: PrintedValues) -> None:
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
            rows.append([relation_label(m), f"({e.equation})", name, code(e.tex), read, remark])
    doc.table(["relation", "eq.", "quantity", "printed", "read as", "convention, note"], rows)
    doc.h(3, "Other printed numbers")
    doc.p(f"Every other number printed in Sections III, IV and the Appendix, {values.provenance.describe()}.")
    doc.table(
        ["where", "relation", "quantity", "printed", "convention", "note"],
        [
            [
                ", ".join((n.equation, *n.also)),
                "both" if n.relation == "both" else relation_label(n.relation),
                n.quantity,
                n.printed,
                n.convention,
                n.note,
            ]
            for n in values.numbers
        ],
    )
