"""The report section "Drift in physical units": does each law turn downwind, and how fast, in cm/min?

Its tasks (:func:`field_tasks`) are the pieces of :func:`saltation.field.field_comparison`,
each stored on its own: one job per law entry and flux of the speed table, one
per law entry for the flux where its drift reverses (after its speeds, and
those of the entries before it: a law that equals an earlier one shares its
reversal), one per law parameter, flux and end of the range for the parameter
sweeps (fewer fluxes and steps with ``--quick``), and one for the sand preset's
sensitivity. :func:`render_field` writes the sand preset and its sensitivity,
the speed table beside the field speeds, the reversals of every law parameter
and the figures into the report and ``field_speeds.nc`` beside it, from the
store; :data:`FIELD_SECTION` is the section. :func:`field_report_data` computes
the same comparison in this process.
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from ..._sand import FIELD_SPEEDS, FINE_SAND, SandPreset
from ..._status import Outcome
from ...field._speeds import (
    FIELD_FLUXES,
    FLUX_REVERSAL_MODES,
    ORDER_FACTOR,
    STEP_FRACTIONS,
    SWEEP_FLUXES,
    SWEEP_MODES,
    WEAKLY_NONLINEAR_MAX_EPS,
    FieldComparison,
    LawSpeed,
    ParameterSweep,
    field_comparison,
    same_speeds,
)
from ...report import ReportOutput, Section, fmt, fmt_dev
from ...sweeps import Job

__all__ = [
    "FIELD_SECTION",
    "comparison_from_store",
    "field_figure",
    "field_report_data",
    "field_tasks",
    "render_field",
    "speed_figure",
    "write_field_section",
]

#: Steps of the quick report's sweeps (fractions of each parameter's range).
QUICK_FRACTIONS = (0.005, 0.02, 0.1, 0.5, 1.0)
#: Estimated seconds on one core (the longest start first).
COST = {"speed": 0.6, "reversal": 2.5, "sweep": 3.0, "sand": 0.1}


def field_report_data(*, quick: bool = False, sand: SandPreset = FINE_SAND) -> FieldComparison:
    """The comparison of the report, computed in this process (full: sweeps at J = 4.8 and 6.0;
    quick: at J = 6.0 with fewer steps)."""
    from ...models._registry import builtin_law_names

    laws = builtin_law_names()  # the built-in laws, whatever else is installed
    if quick:
        return field_comparison(laws, sweep_fluxes=SWEEP_FLUXES[-1:], fractions=QUICK_FRACTIONS, sand=sand)
    return field_comparison(laws, sand=sand)


# ----------------------------------------------------------------------- the tasks
def _entries() -> list[tuple[str, str, dict[str, float]]]:
    """(label, law, parameters): every built-in law at its defaults, and at each parameter's typical value it
    declares (the report's numbers do not depend on the packages installed beside saltation)."""
    from ...models import law_parameters
    from ...models._registry import builtin_law_names

    out: list[tuple[str, str, dict[str, float]]] = []
    for name in builtin_law_names():
        out.append((name, name, {}))
        for key, spec in law_parameters(name).items():
            typical = getattr(spec, "typical", None)
            if typical is not None and typical != spec.default:
                out.append((f"{name}:{key}={typical:.6g}", name, {key: float(typical)}))
    return out


def _slug(label: str) -> str:
    """A law label as a task key ("name:key=value" -> "name+key=value")."""
    return re.sub(r"[^A-Za-z0-9._=+-]", "+", label)


def _table_fluxes(sand: SandPreset = FINE_SAND) -> list[float]:
    return sorted({*(float(J) for J in FIELD_FLUXES), float(sand.implied_J)})


def speed_job(label: str, law: str, parameters: dict[str, float], J: float) -> dict[str, Any]:
    """One row of the speed table: ``law`` at ``parameters`` and flux ``J``, the fastest mode (a :class:`LawSpeed`)."""
    from ...field._speeds import _onset, _speed_row
    from ...linear import critical_point
    from ...models import NishimoriOuchi, get_law

    J_c = float(critical_point(NishimoriOuchi(J=1.0)).J_c)
    model = get_law(law, float(J), **parameters)
    row = dataclasses.replace(_speed_row(model, FINE_SAND, _onset(model, J_c)), law=label)
    return dataclasses.asdict(row)


def _rows(values: Sequence[Mapping[str, Any]]) -> list[LawSpeed]:
    names = {f.name for f in dataclasses.fields(LawSpeed)}
    return [LawSpeed(**{k: v for k, v in row.items() if k in names}) for row in values]


def reversal_job(label: str, law: str, parameters: dict[str, float], speeds: list[list[str]], needs: dict) -> dict:
    """Where the drift of ``label`` changes sign with J (Brent on v(J) of the fastest mode), or the earlier law it
    equals (``speeds``: the keys of each entry's rows up to this one, in order; ``needs``: their stored rows)."""
    from ...field._speeds import _flux_reversal, _law_at

    by_entry = [_rows([needs[k] for k in keys]) for keys in speeds]
    rows = by_entry[-1]
    earlier = [r[0].law for r in by_entry[:-1]]
    twin = next((name for name, r in zip(earlier, by_entry[:-1], strict=True) if same_speeds(rows, r)), None)
    if twin is not None:
        return {"twin": twin, "reversal": None}
    reversal = _flux_reversal(functools.partial(_law_at, law, parameters), rows)
    return {"twin": None, "reversal": reversal}


def sweep_job(law: str, J: float, parameter: str, target: float, fractions: list[float], n_modes: int) -> dict:
    """One parameter of ``law`` continued from its default towards ``target`` at flux ``J`` (a ParameterSweep):
    one :func:`saltation.travelling.drift_reversal`, adaptive modes up to ``n_modes``."""
    from ...field._speeds import _FAILURES, _sweep
    from ...models import get_law

    base = get_law(law, float(J))
    if not base.parameters:
        raise TypeError(f"law must be a law with parameters to sweep; {law!r} has none")
    try:
        sweep = _sweep(base, parameter, float(target), [float(f) for f in fractions], int(n_modes))
    except _FAILURES as exc:
        return {"sweep": None, "failure": f"{law} {parameter} at J = {J:g}: {exc}"}
    return {"sweep": None if sweep is None else sweep.to_dict(), "failure": ""}


def sand_job() -> dict[str, Any]:
    """The preset's sensitivity (each input across its range) and the onset flux of the Nishimori–Ouchi relation."""
    from ...linear import critical_point
    from ...models import NishimoriOuchi

    return {
        "sensitivity": FINE_SAND.sensitivity(),
        "J_c": float(critical_point(NishimoriOuchi(J=1.0)).J_c),
    }


def _sweep_specs(quick: bool) -> list[tuple[str, float, str, float]]:
    from ...models import law_parameters
    from ...models._registry import builtin_law_names

    specs = []
    for name in builtin_law_names():
        for J in SWEEP_FLUXES[-1:] if quick else SWEEP_FLUXES:
            for key, spec in law_parameters(name).items():
                for target in (spec.min, spec.max):
                    specs.append((name, float(J), key, float(target)))
    return specs


def field_tasks(quick: bool) -> tuple[Job, ...]:
    """The comparison's pieces: speed rows, reversals in J, parameter sweeps, the preset's sensitivity."""
    fluxes = _table_fluxes()
    entries = _entries()
    tasks: list[Job] = [Job("sand", sand_job, {}, COST["sand"])]
    keys: list[list[str]] = []
    for label, law, params in entries:
        mine = []
        for J in fluxes:
            key = f"speed-{_slug(label)}-J{J:.6g}"
            tasks.append(Job(key, speed_job, {"label": label, "law": law, "parameters": params, "J": J}, COST["speed"]))
            mine.append(key)
        keys.append(mine)
        tasks.append(
            Job(
                f"reversal-{_slug(label)}", reversal_job,
                {"label": label, "law": law, "parameters": params, "speeds": [list(k) for k in keys]},
                COST["reversal"], needs=tuple(k for ks in keys for k in ks),
            )
        )  # fmt: skip
    fractions = list(QUICK_FRACTIONS if quick else STEP_FRACTIONS)
    for law, J, key, target in _sweep_specs(quick):
        tasks.append(
            Job(
                f"sweep-{law}-{key}-J{J:g}-to{target:g}", sweep_job,
                {"law": law, "J": J, "parameter": key, "target": target, "fractions": fractions,
                 "n_modes": SWEEP_MODES},
                COST["sweep"],
            )
        )  # fmt: skip
    return tuple(tasks)


def _sweep_from(d: Mapping[str, Any]) -> ParameterSweep:
    from ...travelling import DriftPoint

    names = {f.name for f in dataclasses.fields(DriftPoint)}
    points = tuple(DriftPoint(**{k: v for k, v in p.items() if k in names}) for p in d["points"])
    # a sweep stored before a field was added loads with that field's default
    fields = {f.name for f in dataclasses.fields(ParameterSweep)} - {"points"}
    return ParameterSweep(points=points, **{k: d[k] for k in fields if k in d})


def comparison_from_store(store: Any, quick: bool) -> tuple[FieldComparison, dict[str, Any]]:
    """The :class:`FieldComparison` of the stored tasks, as :func:`field_report_data` would compute it,
    and the stored sand job (sensitivity, onset)."""
    speeds: list[LawSpeed] = []
    reversals: dict[str, float | None] = {}
    sweeps: list[ParameterSweep] = []
    failures: list[str] = [f"{s.key}: {s.error}" for s in store.failures()]
    labels = {t.key: t.kwargs.get("label") for t in store.tasks}
    for key in store.keys:
        value = store.value(key)
        if value is None:
            continue
        if key.startswith("speed-"):
            (row,) = _rows([value])
            if row.message.startswith("no travelling"):
                failures.append(f"{row.law}, J = {row.J:g}: {row.message}")
            speeds.append(row)
        elif key.startswith("reversal-"):
            reversals[labels[key]] = reversals.get(value["twin"]) if value["twin"] else value["reversal"]
        elif key.startswith("sweep-"):
            if value["failure"]:
                failures.append(value["failure"])
            elif value["sweep"] is not None:
                sweeps.append(_sweep_from(value["sweep"]))
    swept = [t.kwargs for t in store.tasks if t.key.startswith("sweep-")]
    fractions = swept[0]["fractions"] if swept else (QUICK_FRACTIONS if quick else STEP_FRACTIONS)
    n_modes = swept[0]["n_modes"] if swept else SWEEP_MODES
    extra = {"n_modes": n_modes, "fractions": tuple(fractions), "flux_reversal_modes": FLUX_REVERSAL_MODES}
    message = "; ".join(failures) if failures else f"{len(speeds)} speeds, {len(sweeps)} parameter sweeps"
    comparison = FieldComparison(
        sand=FINE_SAND, observations=FIELD_SPEEDS, speeds=tuple(speeds), flux_reversals=reversals,
        sweeps=tuple(sweeps), status=Outcome.PARTIAL if failures else Outcome.COMPLETE, message=message,
        extra=extra,
    )  # fmt: skip
    return comparison, store.value("sand") or {}


def _drift_result(sweeps: Sequence[ParameterSweep]):
    """One :class:`saltation.travelling.DriftResult` from the sweeps of one law parameter at one J (both sides)."""
    from ...travelling import DriftResult

    s0 = sweeps[0]
    points = sorted({p.value: p for s in sweeps for p in s.points}.values(), key=lambda p: p.value)
    reversals = [s.reversal for s in sweeps if s.reversal is not None]
    linear = [s.linear_reversal for s in sweeps if s.linear_reversal is not None]
    first = next((s for s in sweeps if s.reversal is not None), None)
    return DriftResult(
        law=s0.law, parameter=s0.parameter, J=s0.J, k=s0.k, reversal=None if first is None else first.reversal,
        reversal_simulation=None, linear_reversal=linear[0] if linear else None, points=tuple(points),
        status=Outcome.REVERSAL if reversals else Outcome.NO_REVERSAL, message="",
        reversal_error=None if first is None else first.reversal_error,
    )  # fmt: skip


def _groups(comparison: FieldComparison) -> dict[tuple[str, str, float], list[ParameterSweep]]:
    groups: dict[tuple[str, str, float], list[ParameterSweep]] = {}
    for s in comparison.sweeps:
        groups.setdefault((s.law, s.parameter, s.J), []).append(s)
    return groups


def field_figure(comparison: FieldComparison):
    """v against each law parameter at each sweep flux: finite amplitude (points) and onset (line), cm/min axis."""
    from ...figures import plot_drift
    from ...figures._common import new_figure

    groups = _groups(comparison)
    fluxes = sorted({key[2] for key in groups})
    rows = sorted({key[:2] for key in groups})
    fig, axes = new_figure(max(len(rows), 1), max(len(fluxes), 1), width=4.6, height=3.3)
    for i, (law, parameter) in enumerate(rows):
        for j, J in enumerate(fluxes):
            ax = axes[i, j]
            if (law, parameter, J) not in groups:
                ax.set_axis_off()
                continue
            plot_drift(_drift_result(groups[(law, parameter, J)]), ax=ax,
                       velocity_unit=comparison.sand.velocity_unit)  # fmt: skip
            ax.legend(fontsize="x-small")
            ax.title.set_fontsize("small")
    return fig


def speed_figure(comparison: FieldComparison):
    """Migration speed (cm/min) of every distinct law at its defaults against J, beside the field speeds.

    One colour per law, one line style per kind of speed; the legend lies below
    the axes (inside, it hid the curves that cross zero between J = 6 and 7).
    """
    from matplotlib.lines import Line2D

    from ...figures._common import new_figure

    fig, axes = new_figure(1, 1, width=6.0, height=5.2)
    ax = axes[0, 0]
    handles, labels = [], []
    for i, rows in enumerate(_distinct(comparison).values()):
        colour = f"C{i % 10}"
        J = [r.J for r in rows]
        ax.plot(J, [r.speed for r in rows], "o-", color=colour, label=f"{rows[0].label} (travelling ripple)")
        ax.plot(J, [r.speed_linear for r in rows], ":", color=colour, label=f"{rows[0].label} (linear)")
        wnl = [(r.J, r.v_weakly_nonlinear * comparison.sand.velocity_unit) for r in rows
               if math.isfinite(r.v_weakly_nonlinear)]  # fmt: skip
        if wnl:
            ax.plot(*zip(*wnl, strict=True), "x", color=colour, label=f"{rows[0].label} (weakly nonlinear)")
        handles.append(Line2D([], [], color=colour, lw=2.5))
        labels.append(rows[0].label)
    for marker, line, word in (("o", "-", "travelling ripple"), ("", ":", "linear, fastest mode"),
                               ("x", "none", "weakly nonlinear")):  # fmt: skip
        handles.append(Line2D([], [], color="0.3", marker=marker, ls=line))
        labels.append(word)
    for obs, style in zip(comparison.observations, ("--", "-."), strict=False):
        ax.axhline(obs.speed, color="k", ls=style, lw=0.8, label=f"field, {obs.wavelength:g} cm ripples")
        handles.append(Line2D([], [], color="k", ls=style, lw=0.8))
        labels.append(f"field, {obs.wavelength:g} cm ripples")
    ax.axhline(0.0, color="0.6", lw=0.6)
    ax.set_yscale("symlog", linthresh=0.1)
    ax.set_xlabel("flux J (dimensionless; fastest-growing mode, default parameters)")
    ax.set_ylabel("migration speed  [cm/min]  (> 0 downwind)")
    ax.legend(handles, labels, fontsize="x-small", ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.14),
              frameon=False)  # fmt: skip
    return fig


def _distinct(comparison: FieldComparison) -> dict[str, list[LawSpeed]]:
    """Laws whose speed rows differ (a law at zero strength equals the relation it reduces to: one entry)."""
    by_law: dict[str, list[LawSpeed]] = {}
    for s in comparison.speeds:
        by_law.setdefault(s.law, []).append(s)
    distinct: dict[str, list[LawSpeed]] = {}
    for law, rows in by_law.items():
        same = next((d for d, ref in distinct.items() if same_speeds(rows, ref)), None)
        if same is None:
            distinct[law] = rows
    return distinct


def _near_text(rows: Sequence[LawSpeed]) -> str:
    """Rows grouped by law: "`law` at J = a … b (c … d cm/min, direction)"."""
    parts = []
    for law in dict.fromkeys(r.law for r in rows):
        mine = [r for r in rows if r.law == law]
        J = f"{mine[0].J:.3g}" + (f" … {mine[-1].J:.3g}" if len(mine) > 1 else "")
        c = f"{mine[0].speed:+.3g}" + (f" … {mine[-1].speed:+.3g}" if len(mine) > 1 else "")
        parts.append(f"`{law}` at J = {J} ({c} cm/min, {'/'.join(dict.fromkeys(r.direction for r in mine))})")
    return ", ".join(parts)


def _crossing(sweep: ParameterSweep, target: float, velocity_unit: float) -> float | None:
    """The parameter value where the speed reaches ``target`` (cm/min), by linear interpolation between steps."""
    pts = [(p.value, p.phase_velocity * velocity_unit) for p in sweep.points]
    for (x0, c0), (x1, c1) in itertools.pairwise(pts):
        if (c0 - target) * (c1 - target) <= 0 and c0 != c1:
            return x0 + (target - c0) * (x1 - x0) / (c1 - c0)
    return None


def _reversal_text(sweep: ParameterSweep) -> str:
    """The sweep's reversal as `drift_reversal` prints it (digits its error supports, ± the error), or —."""
    if sweep.reversal is None:
        return "—"
    return sweep.reversal_text or f"{fmt(sweep.reversal)} (no error estimate)"


def render_field(store: Any, doc: Any, out: ReportOutput) -> dict[str, Path]:
    """Report section "Drift in physical units", from the store (see :data:`FIELD_SECTION`)."""
    comparison, sand_job_value = comparison_from_store(store, out.quick)
    return write_field_section(comparison, doc, out, sand_job_value)


def write_field_section(
    comparison: FieldComparison, doc: Any, out: ReportOutput, stored: Mapping[str, Any] | None = None
) -> dict[str, Path]:
    """Write "Drift in physical units" from ``comparison`` into ``doc`` and ``field_speeds.nc`` into ``out``.

    ``stored``: the sand job's value (the preset's sensitivity and the onset J_c); computed here if not given.
    """
    from ..._output import provenance_attributes

    stored = dict(stored) if stored else sand_job()
    quick = out.quick
    sand = comparison.sand
    J_c = float(stored["J_c"])
    doc.h(2, "Drift in physical units: the laws beside the field speeds")
    obs = comparison.observations
    doc.p(
        "Real ripples move downwind: "
        + "; ".join(f"{fmt(o.wavelength)} cm ripples at {fmt(o.speed)} cm/min" for o in obs)
        + f" under winds of about {fmt(obs[0].wind_speed)} m/s ({obs[0].source}). The model's speeds are in "
        "D/L0 (> 0 downwind); the units below are computed from physical inputs by `saltation.field.SandPreset`, "
        f"preset `FINE_SAND` ({sand.name}), whose docstring gives each source and marks each choice."
    )
    doc.table(
        ["unit", "value", "from"],
        [
            ["L0 (flight length)", f"{fmt(sand.L0)} cm",
             f"{fmt(sand.ripple_wavelength)} cm field ripples = λ_c, the critical wavelength (KBH Sec. III)"],
            ["b (height sensitivity of the flight)", fmt(sand.b), f"cot of the impact angle {fmt(sand.impact_angle)}°"],
            ["D (creep coefficient)", f"{fmt(sand.D)} cm²/min",
             f"creep load (fraction {fmt(sand.creep_fraction)} of Bagnold's {fmt(sand.transport_rate)} cm²/min "
             f"at u* = {fmt(sand.shear_velocity)} m/s) carried at the angle of repose {fmt(sand.repose_angle)}° "
             "(a choice)"],
            ["D/L0 (velocity unit)", f"{fmt(sand.velocity_unit)} cm/min", ""],
            ["L0²/D (time unit)", f"{fmt(sand.time_unit)} min", ""],
            ["L0/b (height unit)", f"{fmt(sand.L0 / sand.b)} cm", ""],
            ["implied J = b q_s / D", fmt(sand.implied_J),
             "hopping flux (the rest of the load) over creep [KBH eq. 6]; "
             + ("above" if sand.implied_J > J_c else "below") + f" the onset J_c = {fmt(J_c)}"],
        ],
    )  # fmt: skip
    rows = []
    for key, s in stored["sensitivity"].items():
        lo, hi = s["range"]
        rows.append([key, fmt(s["value"]), f"{fmt(lo)} … {fmt(hi)}", *(f"{fmt(a)} … {fmt(b)}" for a, b in
                     (s["L0"], s["D"], s["velocity_unit"], s["implied_J"]))])  # fmt: skip
    doc.p(
        "Sensitivity: each input moved across its documented range, the others fixed. Every speed below "
        "scales with D/L0, so its uncertainty is this column's (D is the least certain unit, a factor of a "
        "few either way)."
    )
    doc.table(["input", "value", "range", "L0 [cm]", "D [cm²/min]", "D/L0 [cm/min]", "implied J"], rows)
    distinct = _distinct(comparison)
    same_as = {s.law: d for s in comparison.speeds for d, ref in distinct.items()
               if s.law != d and same_speeds([r for r in comparison.speeds if r.law == s.law], ref)}  # fmt: skip
    doc.p(
        "Speeds at the fastest-growing mode, every law at its default parameters (and at a parameter's "
        "typical value where the law declares one, as `name:key=value`)"
        + (
            " (" + ", ".join(sorted(f"`{a}`" for a in same_as)) + " equal "
            + ", ".join(sorted({f"`{b}`" for b in same_as.values()}))
            + " there within their error estimates and are not repeated)"
            if same_as else ""
        )
        + ": v the travelling ripple (its estimated relative error and modes), v_lin the linear phase velocity, "
        f"v_wnl the weakly nonlinear prediction (within {fmt(100 * WEAKLY_NONLINEAR_MAX_EPS)} % of onset), "
        "then the same in cm/min, the "
        "wavelength, the crest-to-trough height 2a1·L0/b and the e-folding time 1/σ_max of the flat bed."
    )  # fmt: skip
    table = []
    for law, rows_ in distinct.items():
        for r in rows_:
            table.append([
                f"`{law}`", fmt(r.J), fmt(r.v, abs(r.v) * r.error_estimate), f"{r.error_estimate:.1e} ({r.n_modes})",
                fmt(r.v_linear),
                fmt(r.v_weakly_nonlinear) if math.isfinite(r.v_weakly_nonlinear) else "—",
                f"{r.speed:+.3g}", f"{r.speed_linear:+.3g}", fmt(r.wavelength, digits=3), fmt(r.height, digits=2),
                fmt(r.growth_time, digits=3), r.direction,
            ])  # fmt: skip
    doc.table(
        ["law", "J", "v [D/L0]", "error (modes)", "v_lin", "v_wnl", "speed [cm/min]", "linear speed [cm/min]",
         "wavelength [cm]", "height [cm]", "growth time [min]", "drift"],
        table,
    )  # fmt: skip
    for law, J_rev in comparison.flux_reversals.items():
        if law in distinct and J_rev is not None:
            where = "" if ":" in law else " at its defaults"
            rows_ = distinct[law]
            after = next(r for r in rows_ if r.J > J_rev)
            lin_signs = {np.sign(r.v_linear) for r in rows_ if math.isfinite(r.v_linear)}
            lin = (
                "its linear phase velocity stays "
                + ("upwind" if lin_signs == {-1.0} else "downwind")
                + " at every J of the table"
                if len(lin_signs) == 1
                else "its linear phase velocity changes sign too"
            )
            modes = comparison.extra.get("flux_reversal_modes", "?")
            doc.p(f"`{law}`{where} turns {after.direction} as J rises through J = {fmt(J_rev)} (Brent's method "
                  f"on v(J) of the fastest mode, {modes} modes); {lin}.")  # fmt: skip
    field = obs[0]
    near = [r for r in comparison.order_of_field() if r.law in distinct]
    target = field.speed
    doc.p(
        f"Magnitude: the 10 cm ripples' {fmt(target)} cm/min is {fmt_dev(target / sand.velocity_unit)} D/L0. "
        + (
            f"Within a factor {fmt(ORDER_FACTOR)} of it at default parameters: " + _near_text(near) + ". "
            if near else f"No law at its defaults comes within a factor {fmt(ORDER_FACTOR)} of it. "
        )
        + (
            "Downwind ones: " + _near_text([r for r in near if r.v > 0]) + ". "
            if any(r.v > 0 for r in near) else "None of them moves downwind. "
        )
        + "The D that would make each default law's ripple at the implied J move at the field's speed: "
        + ", ".join(
            f"`{law}` {fmt(target * sand.L0 / abs(r.v))} cm²/min"
            for law, rows_ in distinct.items() for r in rows_ if r.J == sand.implied_J and math.isfinite(r.v)
        )
        + f" (preset: {fmt(sand.D)} cm²/min)."
    )  # fmt: skip
    if len(obs) > 1:
        big = obs[1]
        doc.p(
            f"Size: at fixed D, b and J every speed scales as D/L0 and every length as L0, so a ripple "
            f"{fmt_dev(big.wavelength / field.wavelength)}× longer moves {fmt_dev(big.wavelength / field.wavelength)}× "
            f"slower; the field ripples are {fmt_dev(big.wavelength / field.wavelength)}× longer and "
            f"{fmt_dev(field.speed / big.speed)}× slower. (The {fmt(big.wavelength)} cm ripples are granule ripples of "
            "coarser grains, outside one sand's single L0; the scaling is the model's only statement about them.)"
        )
    if comparison.sweeps:
        doc.h(3, "Where does each law turn the drift?")
        doc.p(
            "Each law parameter continued from its default towards each end of its range, at the fastest mode of "
            "the default (k), by `drift_reversal` (as `saltation drift --max-modes "
            f"{comparison.extra.get('n_modes', '?')}`), shown on a geometric grid (steps from 0.2 % of the range) "
            "and where the branch ended, with the continuation's outcome. A sign change of v is located on the "
            f"continued branch, {comparison.extra.get('n_modes', '?')} modes at most (adaptive), at each "
            "resolution, and extrapolated in the modes: the reversal is printed with the digits its own error "
            "estimate supports, and that estimate; the last error column is the largest estimated relative error "
            "of v on the branch."
        )
        vu = sand.velocity_unit
        rows = []
        for sw in comparison.sweeps:
            speeds = [p.phase_velocity * vu for p in sw.points]
            reach = _crossing(sw, target, vu)
            end = sw.points[-1].value if sw.end_value is None else sw.end_value
            rows.append([
                f"`{sw.law}`", sw.parameter, fmt(sw.J), f"{fmt(sw.default)} → {fmt(end)}", fmt(sw.k),
                _reversal_text(sw), sw.turns or "no reversal",
                "—" if sw.linear_reversal is None else fmt(sw.linear_reversal),
                f"{min(speeds):+.3g} … {max(speeds):+.3g}",
                "—" if reach is None else f"≈ {reach:.3g}", f"{sw.error_estimate:.1e}", sw.end,
            ])  # fmt: skip
        doc.table(
            ["law", "parameter", "J", "swept", "k", "reversal ± its error", "turns", "linear reversal",
             "speed [cm/min]", f"reaches +{fmt(target)} cm/min at", "relative error of v", "sweep ended"],
            rows,
        )  # fmt: skip
    if comparison.message and comparison.status.name != "COMPLETE":
        doc.p(f"Not computed: {comparison.message}.")
    ds = comparison.to_dataset()
    ds.attrs.update(provenance_attributes("saltation reproduce (field speeds section)", kind="field_speeds"))
    files = {"field_speeds.nc": out.dataset("field_speeds.nc", ds)}
    if quick:
        # The quick report keeps to the paper's figures (as the 2D and lattice sections do).
        doc.p(
            "The figures of this section (speed against J in cm/min; v against each law parameter at onset and "
            "at finite amplitude) are in the full report (`saltation reproduce` without `--quick`)."
        )
        return files
    shown = comparison.to_dict()
    path = out.figure("field_speeds", lambda: speed_figure(comparison), inputs=shown, dpi=120)
    files[path.name] = path
    doc.image("Migration speed against J in cm/min", path, out.relative(path),
              "Every distinct law at its defaults: travelling ripple (points), linear phase velocity (dotted) and "
              "weakly nonlinear prediction near onset (crosses) of the fastest mode, in cm/min with the preset's "
              "units; black: the field speeds.")  # fmt: skip
    if comparison.sweeps:
        path = out.figure("field_drift", lambda: field_figure(comparison), inputs=shown, dpi=110)
        files[path.name] = path
        doc.image("Drift against each law parameter", path, out.relative(path),
                  "Points: finite-amplitude travelling ripples on the continued branch; line: onset theory (linear "
                  "phase velocity of the fastest mode); dashed/dotted: the reversals; right axis: cm/min.")  # fmt: skip
    return files


#: The laws' drift in physical units beside the field speeds.
FIELD_SECTION = Section("field", "every law's drift in cm/min beside the field speeds", field_tasks, render_field)
