"""The reproduction report: Markdown and a standalone HTML page (figures embedded).

Every number in the report is read from the dataset handed in (formatted with
:data:`DIGITS` significant digits), so the report and ``reproduction.nc`` agree.
"""

from __future__ import annotations

import base64
import html
import math
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..models import MODELS
from ._printed import find_paper, printed_expansions

__all__ = ["DIGITS", "deviation_orders", "fmt", "write_report"]

#: Significant digits of the numbers in the tables.
DIGITS = 6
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


def fmt(value: Any) -> str:
    """A number as in the report's tables (``—`` for missing)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    return "—" if not math.isfinite(v) else f"{v:.{DIGITS}g}"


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
    """How |numerics - theory| grows with J - J_c, per relation and quantity.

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


# --------------------------------------------------------------- documents
class _Doc:
    """A report as blocks, rendered both as Markdown and as HTML."""

    def __init__(self) -> None:
        self.blocks: list[tuple] = []

    def h(self, level: int, text: str) -> None:
        self.blocks.append(("h", level, text))

    def p(self, text: str) -> None:
        self.blocks.append(("p", text))

    def table(self, header: Sequence[str], rows: Sequence[Sequence[str]]) -> None:
        self.blocks.append(("table", list(header), [list(r) for r in rows]))

    def image(self, title: str, path: Path, relative: str) -> None:
        self.blocks.append(("img", title, path, relative))

    def verbatim_markdown(self, text: str) -> None:
        self.blocks.append(("md", text))

    def markdown(self) -> str:
        out: list[str] = []
        for b in self.blocks:
            if b[0] == "h":
                out.append("#" * b[1] + " " + b[2])
            elif b[0] == "p":
                out.append(b[1])
            elif b[0] == "table":
                out.append("| " + " | ".join(b[1]) + " |")
                out.append("|" + "|".join("---" for _ in b[1]) + "|")
                out.extend("| " + " | ".join(r) + " |" for r in b[2])
            elif b[0] == "img":
                out.append(f"![{b[1]}]({b[3]})")
            elif b[0] == "md":
                out.append(b[1].strip())
            out.append("")
        return "\n".join(out)

    def html(self, title: str) -> str:
        e = html.escape
        body: list[str] = []
        for b in self.blocks:
            if b[0] == "h":
                body.append(f"<h{b[1]}>{e(b[2])}</h{b[1]}>")
            elif b[0] == "p":
                body.append(f"<p>{e(b[1])}</p>")
            elif b[0] == "table":
                head = "".join(f"<th>{e(c)}</th>" for c in b[1])
                rows = "".join("<tr>" + "".join(f"<td>{e(c)}</td>" for c in r) + "</tr>" for r in b[2])
                body.append(f"<table><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table>")
            elif b[0] == "img":
                data = base64.b64encode(Path(b[2]).read_bytes()).decode("ascii")
                body.append(
                    f'<figure><img alt="{e(b[1])}" src="data:image/png;base64,{data}"/>'
                    f"<figcaption>{e(b[1])}</figcaption></figure>"
                )
            elif b[0] == "md":
                body.append(f'<pre class="md">{e(b[1].strip())}</pre>')
        style = (
            "body{font-family:sans-serif;max-width:1200px;margin:2em auto;padding:0 1em}"
            "table{border-collapse:collapse;font-size:0.85em;margin:1em 0}"
            "td,th{border:1px solid #bbb;padding:2px 6px;text-align:right}"
            "img{max-width:100%}pre.md{white-space:pre-wrap;background:#f6f6f6;padding:1em}"
        )
        return (
            f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{e(title)}</title>'
            f"<style>{style}</style></head><body>\n" + "\n".join(body) + "\n</body></html>\n"
        )


def _label(model: str) -> str:
    return MODELS[model].label if model in MODELS else model


def _find_errata(errata: str | Path | None) -> Path | None:
    if errata is not None:
        p = Path(errata)
        return p if p.is_file() else None
    candidates = [Path.cwd() / "docs" / "errata.md", Path(__file__).resolve().parents[3] / "docs" / "errata.md"]
    return next((p for p in candidates if p.is_file()), None)


def write_report(
    ds: xr.Dataset,
    out: str | Path,
    *,
    eckhaus: xr.Dataset | None = None,
    series: Mapping[str, Any] | None = None,
    figures: Mapping[str, Path] | None = None,
    timings: Mapping[str, float] | None = None,
    sweeps: Sequence[Any] = (),
    paper: str | Path | None = None,
    errata: str | Path | None = None,
) -> dict[str, Path]:
    """Write ``report.md`` and ``report.html`` into ``out``; return their paths.

    Parameters
    ----------
    ds : xarray.Dataset
        The study (see :func:`saltation.reproduce.reproduce`).
    out : path
        Output directory (figures are referred to relative to it).
    eckhaus : xarray.Dataset, optional
        Exact Eckhaus bands per (model, J).
    series : mapping, optional
        Weakly nonlinear expansions per model.
    figures : mapping name -> path, optional
        Figure files (PNG ones are shown).
    timings : mapping, optional
        Seconds per stage.
    sweeps : sequence of SweepResult
        For the run summary lines.
    paper, errata : path, optional
        TeX source of the paper (printed values) and docs/errata.md.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    series = series or {}
    figures = dict(figures or {})
    paper_path = Path(paper) if paper is not None else find_paper()
    printed = printed_expansions(paper_path) if paper_path is not None and paper_path.is_file() else {}
    doc = _Doc()
    models = [str(m) for m in np.asarray(ds.model)]
    doc.h(1, "Surface instability in windblown sand: reproduction")
    doc.p(
        f"saltation {ds.attrs.get('saltation_version', '?')}, written {datetime.now(UTC):%Y-%m-%d %H:%M} UTC"
        f"{' (quick grid)' if ds.attrs.get('quick') else ''}. Relations: {', '.join(_label(m) for m in models)}; "
        f"J = {', '.join(fmt(j) for j in np.asarray(ds.J))}; {ds.sizes[_kdim(ds)]} wave numbers across each unstable "
        f"band; tasks: {ds.attrs.get('tasks', '')}."
    )
    for s in sweeps:
        doc.p(f"{s.counts.summary()} — {s.executor}.")
    if timings:
        doc.table(["stage", "wall time [s]"], [[k, f"{v:.2f}"] for k, v in timings.items()])
        if "elapsed" in ds:
            el = ds["elapsed"]
            doc.p(
                f"Per point: mean {fmt(float(el.mean()))} s, max {fmt(float(el.max()))} s "
                f"(all tasks of a point together)."
            )
    doc.h(2, "Critical points")
    doc.table(
        ["relation", "k_c", "J_c"],
        [[_label(m), fmt(ds.attrs.get(f"k_c_{m}")), fmt(ds.attrs.get(f"J_c_{m}"))] for m in models],
    )
    pngs = {k: v for k, v in figures.items() if str(v).endswith(".png")}
    if pngs:
        doc.h(2, "Figures")
        doc.p(
            "Points: steady states of the time integration (filled) and travelling ripples (open); curves: the "
            "program's weakly nonlinear expansions (eqs. 38–42, symmetric 49–53). PDF versions beside the PNGs."
        )
        for name, path in pngs.items():
            doc.image(name.removesuffix(".png"), Path(path), Path(path).relative_to(out).as_posix())
    _comparison_tables(doc, ds, models, printed)
    _cross_check(doc, ds, models)
    _deviations(doc, ds, models)
    _eckhaus_section(doc, ds, models, eckhaus)
    _failures(doc, ds)
    _printed_section(doc, printed, series)
    errata_path = _find_errata(errata)
    doc.h(2, "Errata")
    if errata_path is not None:
        doc.verbatim_markdown(errata_path.read_text(encoding="utf-8"))
    else:
        doc.p("docs/errata.md was not found.")
    md = out / "report.md"
    md.write_text(doc.markdown(), encoding="utf-8")
    page = out / "report.html"
    page.write_text(doc.html("saltation: reproduction of Kurtze, Both & Hong"), encoding="utf-8")
    return {"report.md": md, "report.html": page}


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


def _comparison_tables(doc: _Doc, ds: xr.Dataset, models: list[str], printed: Mapping) -> None:
    doc.h(2, "Numerics vs theory vs printed values")
    doc.p(
        "Per point: sim = time integration to steady state, tw = travelling ripple (Newton), "
        "wnl = the program's weakly nonlinear expansion, printed = the paper's printed expansion at the same "
        "(ε, q). Phases θ in radians, convention h = h0 + Σ aₙ cos(n(kx − φ) + θₙ)."
    )
    have_printed = bool(printed)
    for m in models:
        sub = ds.sel(model=m)
        for group in (ROWS[:2], ROWS[2:4], ROWS[4:]):
            header = ["J", "k", "q"]
            for _key, label, _ in group:
                header += [f"{label} sim", f"{label} tw", f"{label} wnl"] + (
                    [f"{label} printed"] if have_printed else []
                )
            rows = []
            for J in np.asarray(sub.J):
                pt = sub.sel(J=J)
                for n in range(sub.sizes[_kdim(ds)]):
                    p = pt.isel({_kdim(ds): n})
                    eps = float(p.eps) if "eps" in p.coords else float("nan")
                    q = float(p.q) if "q" in p.coords else float("nan")
                    row = [fmt(J), fmt(float(p.wavenumber)), fmt(q)]
                    for key, _, _ in group:
                        row += [
                            fmt(p[f"simulate_{key}"]) if f"simulate_{key}" in p else "—",
                            fmt(p[f"travelling_{key}"]) if f"travelling_{key}" in p else "—",
                            fmt(p[f"series_{key}"]) if f"series_{key}" in p else "—",
                        ]
                        if have_printed:
                            row.append(fmt(_printed_value(printed, m, key, eps, q)))
                    rows.append(row)
            doc.h(3, f"{_label(m)}: {', '.join(label for _, label, _ in group)}")
            doc.table(header, rows)


def _cross_check(doc: _Doc, ds: xr.Dataset, models: list[str]) -> None:
    if not any(f"simulate_{k}" in ds and f"travelling_{k}" in ds for k, _, _ in ROWS):
        return
    doc.h(2, "Cross-check: time integration vs travelling ripple")
    rows = []
    for m in models:
        row = [_label(m)]
        for key, _, _ in ROWS:
            if f"simulate_{key}" in ds and f"travelling_{key}" in ds:
                d = _difference(ds[f"simulate_{key}"], ds[f"travelling_{key}"], key).sel(model=m)
                row.append(fmt(float(np.nanmax(np.abs(d))) if np.isfinite(d).any() else float("nan")))
            else:
                row.append("—")
        rows.append(row)
    doc.table(["relation"] + [f"max abs Δ {label}" for _, label, _ in ROWS], rows)


def _deviations(doc: _Doc, ds: xr.Dataset, models: list[str]) -> None:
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
            rows.append([label, *(fmt(v) for v in o["deviation"]), fmt(o["slope"]), fmt(o["eps_order"])])
        doc.h(3, _label(m))
        doc.table(["quantity", *(f"J = {j}" for j in fluxes), "slope", "order in ε"], rows)


def _eckhaus_section(doc: _Doc, ds: xr.Dataset, models: list[str], eckhaus: xr.Dataset | None) -> None:
    from .. import linear as lin
    from ..models import get_model

    doc.h(2, "Stability diagram and Eckhaus boundaries")
    try:
        from ..weakly_nonlinear import eckhaus_printed, eckhaus_rederived

        wnl: dict[str, tuple[Any, Any]] = {m: (eckhaus_printed(m), eckhaus_rederived(m)) for m in models}
    except ImportError:  # pragma: no cover - theory module absent
        wnl = {}
    for m in models:
        rows = []
        for J in np.asarray(ds.J, dtype=float):
            band = max(lin.unstable_bands(get_model(m, float(J))), key=lambda b: b.sigma_max)
            row = [fmt(J), fmt(band.k_low), fmt(band.k_high)]
            for e in wnl.get(m, ()):
                lo, hi = e.eckhaus_band(float(J))
                row += [fmt(lo), fmt(hi)]
            if eckhaus is not None and m in np.asarray(eckhaus.model):
                p = eckhaus.sel(model=m, J=J)
                row += [fmt(p.eckhaus_k_low), fmt(p.eckhaus_k_high)]
            rows.append(row)
        header = ["J", "unstable k_low", "unstable k_high"]
        if m in wnl:
            header += ["printed (A-13) low", "printed high", "rederived low", "rederived high"]
            p_, r_ = wnl[m]
            doc.p(
                f"{_label(m)}: stable fraction of q0 — Appendix as printed {fmt(p_.stable_fraction)}, "
                f"rederived {fmt(r_.stable_fraction)}."
            )
        if eckhaus is not None:
            header += ["exact low", "exact high"]
        doc.h(3, _label(m))
        doc.table(header, rows)


def _failures(doc: _Doc, ds: xr.Dataset) -> None:
    failed = ds.status == 2
    if not bool(failed.any()):
        return
    doc.h(2, "Points that failed")
    rows = []
    for idx in np.argwhere(np.asarray(failed)):
        p = ds.isel({"model": idx[0], "J": idx[1], _kdim(ds): idx[2]})
        rows.append([str(p.model.item()), fmt(p.J), fmt(float(p.wavenumber)), str(p.error.item())])
    doc.table(["relation", "J", "k", "error"], rows)


def _printed_section(doc: _Doc, printed: Mapping, series: Mapping[str, Any]) -> None:
    if not printed:
        doc.h(2, "Printed expansions")
        doc.p(
            "The paper's TeX source was not found, so the printed values are left out of the tables: "
            "pass `--paper FILE` or set `SALTATION_PAPER`. The errata table below still lists them."
        )
        return
    doc.h(2, "Printed expansions as read from the paper")
    rows = []
    for m, exps in printed.items():
        for name, e in exps.items():
            rows.append([_label(m), f"({e.equation})", name, e.tex, e.expression or f"does not parse: {e.error}"])
    doc.table(["relation", "eq.", "quantity", "printed", "read as"], rows)
