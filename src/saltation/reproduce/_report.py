"""The reproduction report: Markdown and a standalone HTML page (figures embedded).

Every number in the report is read from the dataset handed in (formatted with
:data:`DIGITS` significant digits, deviations with :data:`DEVIATION_DIGITS`), so
the report and ``reproduction.nc`` agree. The document is a
:class:`saltation.report.ReportDocument`: the HTML page is its Markdown rendered
by markdown-it-py, with a table of contents, captions under the figures
(:data:`saltation.figures.FIGURE_CAPTIONS`), the errata's tables and lists. The
paper's printed values come from the package data
(:func:`saltation.reproduce.printed_values`); ``paper=`` names a TeX source to
read the printed expansions from instead.

Adding a section
----------------
The report is the list :data:`SECTIONS` of :class:`ReportSection`, each a name
and a function ``build(context, doc)`` that writes headings, paragraphs, tables
and figures into the :class:`ReportDocument` ``doc`` from the
:class:`ReportContext` (the dataset, figures, printed values ...). Another part
of the program (the lattice model, the 2D model) adds its own with one call::

    from saltation.reproduce import ReportSection, register_section

    def lattice_section(ctx, doc):
        doc.h(2, "Lattice model")
        doc.p("...")
        doc.table(["J", "wavelength"], [[fmt(J), fmt(w)] for J, w in rows])

    register_section(ReportSection("lattice", lattice_section), before="errata")

``ctx.extra`` carries whatever :func:`write_report` received as ``extra=``.
Headings of level 2 and 3 appear in the table of contents.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from ..models import MODELS
from ..report import ReportDocument, code
from ._data import RELATIONS, PrintedValues, errata_text, printed_values
from ._printed import PAPER_ENV, PrintedExpansion, find_paper, read_paper

__all__ = [
    "DIGITS",
    "SECTIONS",
    "ReportContext",
    "ReportDocument",
    "ReportSection",
    "deviation_orders",
    "fmt",
    "register_section",
    "write_report",
]

#: Significant digits of the numbers in the tables.
DIGITS = 6
#: Significant digits of deviations, slopes and timings (their own error is larger).
DEVIATION_DIGITS = 3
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


def fmt(value: Any, digits: int = DIGITS) -> str:
    """A number as in the report's tables, to ``digits`` significant digits (``—`` for missing)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    return "—" if not math.isfinite(v) else f"{v:.{digits}g}"


def fmt_dev(value: Any) -> str:
    """A deviation, slope or time: :data:`DEVIATION_DIGITS` significant digits."""
    return fmt(value, DEVIATION_DIGITS)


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


#: The old name of :class:`ReportDocument`.
_Doc = ReportDocument


def _label(model: str) -> str:
    return MODELS[model].label if model in MODELS else model


@dataclass
class ReportContext:
    """What the sections of the report are built from (see :data:`SECTIONS`).

    Attributes
    ----------
    ds : xarray.Dataset
        The study (``reproduction.nc``).
    out : Path
        The output folder (figures are referred to relative to it).
    models : list of str
    eckhaus, series, figures, timings, sweeps
        As handed to :func:`write_report`.
    printed : mapping
        Printed expansions per relation and quantity (the package data, or a TeX source named by ``paper=``).
    printed_source : str
        Where they came from, in words.
    values : PrintedValues
        Every printed number of the paper (the package data, :func:`~saltation.reproduce.printed_values`).
    captions : dict
        Figure captions by file stem (default :data:`saltation.figures.FIGURE_CAPTIONS`).
    errata : str
        The errata (Markdown).
    extra : dict
        Anything else handed to :func:`write_report` as ``extra=``, for added sections.
    """

    ds: xr.Dataset
    out: Path
    models: list[str]
    eckhaus: xr.Dataset | None = None
    series: Mapping[str, Any] = field(default_factory=dict)
    figures: Mapping[str, Path] = field(default_factory=dict)
    timings: Mapping[str, float] = field(default_factory=dict)
    sweeps: Sequence[Any] = ()
    printed: Mapping[str, Any] = field(default_factory=lambda: dict(printed_values().expansions))
    printed_source: str = field(default_factory=lambda: printed_values().provenance.describe())
    values: PrintedValues = field(default_factory=printed_values)
    captions: Mapping[str, str] = field(default_factory=dict)
    errata: str = ""
    extra: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class ReportSection:
    """One section of the report: a name and ``build(context, doc)``."""

    name: str
    build: Callable[[ReportContext, ReportDocument], None]


def _summary(ctx: ReportContext, doc: ReportDocument) -> None:
    ds = ctx.ds
    doc.p(
        f"saltation {ds.attrs.get('saltation_version', '?')}, written {datetime.now(UTC):%Y-%m-%d %H:%M} UTC"
        f"{' (quick grid)' if ds.attrs.get('quick') else ''}. Relations: {', '.join(_label(m) for m in ctx.models)}; "
        f"J = {', '.join(fmt(j) for j in np.asarray(ds.J))}; {ds.sizes[_kdim(ds)]} wave numbers across each "
        f"unstable band; tasks: {ds.attrs.get('tasks', '')}. Paper: {ds.attrs.get('references', '')}."
    )
    for s in ctx.sweeps:
        doc.p(f"{s.counts.summary()} — {s.executor}.")


def _run_section(ctx: ReportContext, doc: ReportDocument) -> None:
    if not ctx.timings:
        return
    doc.h(2, "Run")
    doc.table(["stage", "wall time [s]"], [[k, fmt_dev(v)] for k, v in ctx.timings.items()])
    if "elapsed" in ctx.ds:
        el = ctx.ds["elapsed"]
        doc.p(
            f"Per point: mean {fmt_dev(float(el.mean()))} s, max {fmt_dev(float(el.max()))} s "
            "(all tasks of a point together)."
        )


def _critical_section(ctx: ReportContext, doc: ReportDocument) -> None:
    doc.h(2, "Critical points")
    doc.table(
        ["relation", "k_c", "J_c"],
        [[_label(m), fmt(ctx.ds.attrs.get(f"k_c_{m}")), fmt(ctx.ds.attrs.get(f"J_c_{m}"))] for m in ctx.models],
    )


def _figures_section(ctx: ReportContext, doc: ReportDocument) -> None:
    pngs = {k: v for k, v in ctx.figures.items() if str(v).endswith(".png")}
    if not pngs:
        return
    doc.h(2, "Figures")
    from ..figures import FIGURE_CAPTIONS

    doc.p(
        "Points: steady states of the time integration (filled) and travelling ripples (open); curves: the "
        "program's weakly nonlinear expansions (eqs. 38–42, symmetric 49–53). Under each figure: which figure "
        "of the paper it redraws and what it shows. PDF versions beside the PNGs."
    )
    for name, path in pngs.items():
        stem = name.removesuffix(".png")
        known = FIGURE_CAPTIONS.get(stem)
        label = known.label if known is not None else stem
        caption = ctx.captions.get(stem, known.text if known is not None else "")
        doc.image(label, Path(path), Path(path).relative_to(ctx.out).as_posix(), caption)


def _errata_section(ctx: ReportContext, doc: ReportDocument) -> None:
    doc.h(2, "Errata")
    if not ctx.errata:
        doc.p("No errata were found.")
        return
    # The errata file's own title is replaced by this section's heading.
    doc.markdown_text(ctx.errata, shift=1, drop_title=True)


#: The sections of the report, in order; extend with :func:`register_section`.
SECTIONS: list[ReportSection] = [
    ReportSection("summary", _summary),
    ReportSection("run", _run_section),
    ReportSection("critical points", _critical_section),
    ReportSection("figures", _figures_section),
    ReportSection("comparison", lambda c, d: _comparison_tables(d, c.ds, c.models, c.printed)),
    ReportSection("cross-check", lambda c, d: _cross_check(d, c.ds, c.models)),
    ReportSection("deviations", lambda c, d: _deviations(d, c.ds, c.models)),
    ReportSection("eckhaus", lambda c, d: _eckhaus_section(d, c.ds, c.models, c.eckhaus, c.values)),
    ReportSection("failures", lambda c, d: _failures(d, c.ds)),
    ReportSection("printed", lambda c, d: _printed_section(d, c.printed, c.printed_source, c.values)),
    ReportSection("errata", _errata_section),
]


def register_section(section: ReportSection, *, before: str | None = None) -> None:
    """Add ``section`` to :data:`SECTIONS` (at the end, or before the section named ``before``).

    A section of the same name is replaced, so registering twice (a module
    imported again) does not duplicate it.
    """
    if not isinstance(section, ReportSection):
        raise TypeError(f"section must be a ReportSection, got {section!r}")
    names = [s.name for s in SECTIONS]
    if section.name in names:
        SECTIONS[names.index(section.name)] = section
        return
    if before is None:
        SECTIONS.append(section)
        return
    if before not in names:
        raise ValueError(f"before must name a section, one of {', '.join(map(repr, names))}; got {before!r}")
    SECTIONS.insert(names.index(before), section)


def _printed_values(paper: str | Path | None) -> tuple[Mapping[str, Mapping[str, PrintedExpansion]], str]:
    """The printed expansions and where they come from, in words.

    From the TeX file ``paper`` if given, else from ``$SALTATION_PAPER`` if set,
    else the package data. A file named but holding no printed expansion is a ValueError.
    """
    if paper is not None:
        return read_paper(paper, name="paper"), f"read from {Path(paper).name}"
    path = find_paper()
    if path is not None:
        return read_paper(path, name=PAPER_ENV), f"read from {path.name} (${PAPER_ENV})"
    pv = printed_values()
    return dict(pv.expansions), pv.provenance.describe()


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
    sections: Sequence[ReportSection] | None = None,
    extra: Mapping[str, Any] | None = None,
) -> dict[str, Path]:
    """Write ``report.md`` and ``report.html`` into ``out`` (atomically); return their paths.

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
        Figure files (PNG ones are shown, with their captions).
    timings : mapping, optional
        Seconds per stage.
    sweeps : sequence of SweepResult
        For the run summary lines.
    paper : path, optional
        A TeX source of the paper to read the printed expansions from; default
        ``$SALTATION_PAPER`` if set, else the printed values shipped with the package.
        The other printed numbers are always the package's.
    errata : path, optional
        An errata file in the format of the shipped one (:func:`~saltation.reproduce.errata_text`); default that one.
    sections : sequence of ReportSection, optional
        The sections, in order (default :data:`SECTIONS`).
    extra : mapping, optional
        Handed to the sections as ``context.extra``.

    Raises
    ------
    ValueError
        If ``paper`` (or ``$SALTATION_PAPER``) names a file that is missing or holds no printed
        expansion, or ``errata`` names no file.
    """
    from .._output import write_text_atomic
    from ..figures import FIGURE_CAPTIONS

    out = Path(out)
    printed, source = _printed_values(paper)
    if errata is not None:
        errata_path = Path(errata)
        if not errata_path.is_file():
            raise ValueError(f"errata must name a Markdown file; got {str(errata)!r}, which does not exist")
        errata_md = errata_path.read_text(encoding="utf-8")
    else:
        errata_md = errata_text()
    out.mkdir(parents=True, exist_ok=True)
    captions = {stem: c.text for stem, c in FIGURE_CAPTIONS.items()}
    ctx = ReportContext(
        ds=ds, out=out, models=[str(m) for m in np.asarray(ds.model)], eckhaus=eckhaus, series=series or {},
        figures=dict(figures or {}), timings=dict(timings or {}), sweeps=sweeps, printed=printed,
        printed_source=source, values=printed_values(), captions=captions, errata=errata_md,
        extra=dict(extra or {}),
    )  # fmt: skip
    doc = ReportDocument()
    doc.h(1, "Surface instability in windblown sand: reproduction")
    for section in SECTIONS if sections is None else sections:
        section.build(ctx, doc)
    md = write_text_atomic(doc.markdown(), out / "report.md")
    page = write_text_atomic(doc.html("saltation: reproduction of Kurtze, Both & Hong"), out / "report.html")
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
    for m in models:
        sub = ds.sel(model=m)
        for group in (ROWS[:2], ROWS[2:4], ROWS[4:]):
            header = ["J", "k", "q"]
            for _key, label, _ in group:
                header += [f"{label} sim", f"{label} tw", f"{label} wnl", f"{label} printed"]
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
                            fmt(_printed_value(printed, m, key, eps, q)),
                        ]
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
                row.append(fmt_dev(float(np.nanmax(np.abs(d))) if np.isfinite(d).any() else float("nan")))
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
            rows.append([label, *(fmt_dev(v) for v in o["deviation"]), fmt_dev(o["slope"]), fmt_dev(o["eps_order"])])
        doc.h(3, _label(m))
        doc.table(["quantity", *(f"J = {j}" for j in fluxes), "slope", "order in ε"], rows)


def _printed_band(values: PrintedValues, constants: Any, model: str, J: float) -> tuple[float, float]:
    """The Appendix's Eckhaus band as printed: k_c ± f ε q0 with the printed fraction f [KBH eqs. A-15, A-16].

    The printed f is set on the program's k_c, J_c and q0 (they agree with the
    printed ones to the printed digits), with ε = (J − J_c)^(1/2).
    """
    if model not in RELATIONS or J <= constants.J_c:
        return float("nan"), float("nan")
    half = values.value("stable_fraction", model) * math.sqrt(J - constants.J_c) * constants.q0
    return constants.k_c - half, constants.k_c + half


def _eckhaus_section(
    doc: _Doc, ds: xr.Dataset, models: list[str], eckhaus: xr.Dataset | None, values: PrintedValues
) -> None:
    from .. import linear as lin
    from ..models import get_model

    doc.h(2, "Stability diagram and Eckhaus boundaries")
    doc.p(
        "Bands of Eckhaus-stable ripples at each flux: printed = the Appendix's band as printed, "
        "k_c ± f ε q0 with the paper's printed fraction f (Sec. IV, eqs. A-15, A-16) and the program's k_c, "
        "J_c, q0; (A-13) = the Appendix's formula (A-13) re-evaluated with the program's constants; "
        "rederived = the program's own weakly nonlinear sideband analysis; exact = the band of Bloch-stable "
        "travelling ripples of the full model."
    )
    try:
        from ..weakly_nonlinear import appendix_constants, eckhaus_printed, eckhaus_rederived

        wnl: dict[str, tuple[Any, Any, Any]] = {
            m: (appendix_constants(m), eckhaus_printed(m), eckhaus_rederived(m)) for m in models
        }
    except ImportError:  # pragma: no cover - theory module absent
        wnl = {}
    for m in models:
        rows = []
        for J in np.asarray(ds.J, dtype=float):
            band = max(lin.unstable_bands(get_model(m, float(J))), key=lambda b: b.sigma_max)
            row = [fmt(J), fmt(band.k_low), fmt(band.k_high)]
            if m in wnl:
                constants, a13, rederived = wnl[m]
                row += [fmt(v) for v in _printed_band(values, constants, m, float(J))]
                for e in (a13, rederived):
                    lo, hi = e.eckhaus_band(float(J))
                    row += [fmt(lo), fmt(hi)]
            if eckhaus is not None and m in np.asarray(eckhaus.model):
                p = eckhaus.sel(model=m, J=J)
                row += [fmt(p.eckhaus_k_low), fmt(p.eckhaus_k_high)]
            rows.append(row)
        header = ["J", "unstable k_low", "unstable k_high"]
        doc.h(3, _label(m))
        if m in wnl:
            header += ["printed low", "printed high", "(A-13) low", "(A-13) high", "rederived low", "rederived high"]
            _, a13, rederived = wnl[m]
            printed = values.number("stable_fraction", m) if m in RELATIONS else None
            where = f" ({', '.join((printed.equation, *printed.also))})" if printed is not None else ""
            a13_text = fmt(a13.stable_fraction) if a13.status == 0 else "— (its formulas give no band here)"
            doc.p(
                f"{_label(m)}: stable fraction q_E/q0 — printed {printed.printed if printed else '—'}{where}, "
                f"(A-13) re-evaluated {a13_text}, rederived {fmt(rederived.stable_fraction)}."
            )
        if eckhaus is not None:
            header += ["exact low", "exact high"]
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
