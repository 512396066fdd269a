"""The 2D section of the reproduction report: patterns from noise and the stability region.

Its tasks (:func:`planform_tasks`) are one job per 2D run (the model from noise
at J = 4.70 and 5.0 for both relations, with the 1D travelling ripple of the
dominant k and the exact Eckhaus band at that J beside it) and one per flux of
the stability region of straight ripples (existence band, Eckhaus, transverse).
:func:`render_planform` writes them into the report from the store;
:data:`PLANFORM_SECTION` is the section. With ``--quick`` it has no tasks and the
report names the command that computes it instead. :func:`planform_report_data`
computes the same in this process.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np

from ..._status import Outcome
from ...report import ReportOutput, Section, fmt
from ...sweeps import Job

__all__ = [
    "PLANFORM_SECTION",
    "REPORT_FLUXES",
    "planform_region",
    "planform_report_data",
    "planform_run",
    "planform_tasks",
    "render_planform",
    "report_wavelengths",
    "run_from_dataset",
    "write_planform_section",
]

#: Fluxes of the 2D runs of the report.
REPORT_FLUXES = (4.70, 5.0)
#: Critical wavelengths per side of the report's domain for a relation as cheap as Nishimori–Ouchi's; a
#: dearer relation (its ``relative_cost``, e.g. the symmetric relation's implicit landing solve per row)
#: gets a domain whose area shrinks as its cost grows (:func:`report_wavelengths`).
BASE_WAVELENGTHS = 12
#: x modes (and rows) per critical wavelength.
REPORT_MODES_PER_WAVELENGTH = 8
#: End time of the report's runs (L0^2/D).
REPORT_T_END = 60.0
#: Fluxes of the stability region figure.
REGION_FLUXES = (4.62, 4.70, 4.80, 5.0)
#: Relations of the section.
REPORT_MODELS = ("no", "symmetric")
#: Seed of the runs' initial noise.
REPORT_SEED = 1
#: Accuracy of the runs' 2D NUFFT: finufft's low-accuracy mode, 1.2x faster for NO's 96^2 modes. The
#: final beds move by 1e-9 of their size and the phase velocities by 4e-12 (measured against the
#: default round-off accuracy), far below the integrator's step error and the digits the report prints.
REPORT_NUFFT_EPS = 1e-9
#: Estimated seconds on one core (the longest start first): a 2D run of Nishimori–Ouchi's relation on
#: BASE_WAVELENGTHS per side, a region flux.
COST = {"run": 30.0, "region": 4.0}


def report_wavelengths(model: str) -> int:
    """Critical wavelengths per side of the report's 2D domain for ``model``, from the cost its law declares.

    ``BASE_WAVELENGTHS`` halved once for every factor of 4 in ``relative_cost`` (rounded): the run's
    cost per step grows with the domain's area times the cost of one right-hand side, so halving the
    side keeps a law four times as dear within the cost of the cheapest, and the sides stay powers of
    two times the base (96 and 48 modes at 8 per wavelength: sizes the FFTs like). At least 4.
    """
    from ...models import get_model

    cost = max(float(getattr(get_model(model, 5.0), "relative_cost", 1.0)), 1.0)
    halvings = math.floor((math.log2(cost) + 1.0) / 2.0)  # log4(cost) rounded half up: 2x as dear halves
    return max(4, BASE_WAVELENGTHS // 2**halvings)


def _run_cost(model: str) -> float:
    # The estimate scales as the area of the domain times the cost of one right-hand side.
    from ...models import get_model

    n = report_wavelengths(model)
    return COST["run"] * (n / BASE_WAVELENGTHS) ** 2 * float(getattr(get_model(model, 5.0), "relative_cost", 1.0))


def planform_run(
    model: str, J: float, *, t_end: float = REPORT_T_END, wavelengths: int | None = None, seed: int = REPORT_SEED
) -> dict[str, Any]:
    """One 2D run of the report from seeded noise, and beside it the 1D ripple of its k and the Eckhaus band.

    Returns the run's facts: ``result`` (:class:`PlanformResult`), ``k``, ``k_max``,
    ``eckhaus`` (low, high), ``inside``, ``allowed_in_band``, ``v_1d`` (32 modes),
    ``v_1d_same_resolution``, ``a1_1d``, ``size``, ``modes``, ``label``.
    """
    from ...linear import critical_point, unstable_bands
    from ...models import get_model
    from ...planform._run import simulate_planform
    from ...travelling import eckhaus_boundary, travelling_ripple

    n = report_wavelengths(model) if wavelengths is None else int(wavelengths)
    m = get_model(model, float(J))
    k_c = critical_point(m).k_c
    L = n * 2 * math.pi / k_c
    modes = n * REPORT_MODES_PER_WAVELENGTH
    r = simulate_planform(
        m, (L, L), (modes, modes), init="noise", seed=seed, t_end=t_end, sample_interval=2.0, snapshot_times=(),
        nufft_eps=REPORT_NUFFT_EPS, progress=False,
    )  # fmt: skip
    d = r.to_dict()
    k = 2 * math.pi / d["wavelength"]
    lo, hi = eckhaus_boundary(m)
    band = unstable_bands(m)[0]
    try:
        ripple = travelling_ripple(m, k, n_modes=32)
        v1 = ripple.phase_velocity
        a1 = ripple.a1
        # The same resolution as the 2D run (modes per wavelength): separates the
        # truncation error of the 2D grid from the 2D dynamics.
        v1_same = travelling_ripple(m, k, n_modes=REPORT_MODES_PER_WAVELENGTH).phase_velocity
    except ArithmeticError:
        v1 = a1 = v1_same = math.nan
    allowed = 2 * math.pi * np.arange(1, modes) / L
    in_band = allowed[(allowed >= lo) & (allowed <= hi)]
    return {
        "model": model,
        "label": m.label,
        "J": float(J),
        "size": L,
        "modes": modes,
        "result": r,
        "k": k,
        "k_max": band.k_max,
        "eckhaus": (float(lo), float(hi)),
        "inside": bool(lo <= k <= hi),
        "allowed_in_band": in_band,
        "v_1d": float(v1),
        "v_1d_same_resolution": float(v1_same),
        "a1_1d": float(a1),
    }


#: The scalar facts of a run kept in its stored dataset's attributes.
_RUN_FACTS = ("model", "label", "J", "size", "modes", "k", "k_max", "inside", "v_1d", "v_1d_same_resolution", "a1_1d")


def run_job(model: str, J: float, t_end: float, wavelengths: int, seed: int) -> Any:
    """:func:`planform_run` as a stored dataset: the run's CF dataset with the 1D comparison as attributes."""
    from ..._results import plain

    run = planform_run(model, J, t_end=t_end, wavelengths=wavelengths, seed=seed)
    r = run["result"]
    ds = r.to_dataset("saltation reproduce (planform section)")
    ds["allowed_in_band"] = (
        ("allowed",), np.asarray(run["allowed_in_band"], dtype=float),
        {"long_name": "wave numbers of the periodic domain inside the Eckhaus band", "units": "1", "scale": "1/L0"},
    )  # fmt: skip
    for key in _RUN_FACTS:
        value = run[key]
        ds.attrs[f"run_{key}"] = int(value) if isinstance(value, bool | np.bool_) else value
    ds.attrs["run_eckhaus_low"], ds.attrs["run_eckhaus_high"] = run["eckhaus"]
    ds.attrs["run_parameters"] = json.dumps(plain(r.parameters))
    ds.attrs["run_message"] = r.message
    return ds


def run_from_dataset(ds: Any) -> dict[str, Any]:
    """The run of a stored :func:`run_job` dataset, as :func:`planform_run` returns it."""
    from ...planform._result import SERIES, PlanformResult

    a = ds.attrs
    final = np.asarray(ds.final_real.values) + 1j * np.asarray(ds.final_imag.values)
    rate = a.get("coarsening_rate")
    result = PlanformResult(
        status=Outcome(int(ds.status.values)),
        message=str(a.get("run_message", "")),
        parameters=json.loads(a["run_parameters"]),
        length_x=float(a["length_x"]),
        length_y=float(a["length_y"]),
        times=np.asarray(ds.time.values, dtype=float),
        series={name: np.asarray(ds[name].values, dtype=float) for name in SERIES},
        snapshot_times=np.asarray(ds.snapshot_time.values, dtype=float),
        snapshots=np.zeros((0, *final.shape), dtype=complex),
        final_coefficients=final,
        t_end=float(a["t_end"]),
        steps=int(a["steps"]),
        evaluations=int(a["evaluations"]),
        rejections=int(a["rejections"]),
        coarsening_rate=float(rate) if isinstance(rate, int | float | np.number) else math.nan,
        coarsening=bool(a["coarsening"]),
        wall_time=float(a["wall_time"]) if isinstance(a.get("wall_time"), int | float | np.number) else math.nan,
    )
    run: dict[str, Any] = {key: a[f"run_{key}"] for key in _RUN_FACTS}
    run.update(
        model=str(run["model"]), label=str(run["label"]), J=float(run["J"]), modes=int(run["modes"]),
        inside=bool(run["inside"]), result=result,
        eckhaus=(float(a["run_eckhaus_low"]), float(a["run_eckhaus_high"])),
        allowed_in_band=np.asarray(ds.allowed_in_band.values, dtype=float),
    )  # fmt: skip
    return run


def planform_region(model: str, J: float) -> dict[str, Any]:
    """One flux of the stability region of straight ripples (:func:`saltation.planform.stability_region`)."""
    from ...planform._transverse import stability_region

    region = stability_region(model, (float(J),))
    return {key: np.asarray(v) if isinstance(v, np.ndarray) else v for key, v in region.items()}


def _merge_regions(parts: list[dict[str, Any]]) -> dict[str, Any]:
    """One relation's stability region from its stored fluxes (in order)."""
    keys = ("k_low", "k_high", "eckhaus_low", "eckhaus_high", "transverse_low", "transverse_high", "d_perp", "J")
    region: dict[str, Any] = {key: np.concatenate([np.asarray(p[key], dtype=float) for p in parts]) for key in keys}
    region.update(model=parts[0]["model"], label=parts[0]["label"])
    return region


def planform_tasks(quick: bool) -> tuple[Job, ...]:
    """One job per 2D run and per flux of the stability region; none with ``--quick``."""
    if quick:
        return ()
    runs = [
        Job(f"run-{m}-J{J:g}", run_job,
            {"model": m, "J": float(J), "t_end": REPORT_T_END, "wavelengths": report_wavelengths(m),
             "seed": REPORT_SEED}, _run_cost(m))
        for m in REPORT_MODELS for J in REPORT_FLUXES
    ]  # fmt: skip
    regions = [
        Job(f"region-{m}-J{J:g}", planform_region, {"model": m, "J": float(J)}, COST["region"])
        for m in REPORT_MODELS
        for J in REGION_FLUXES
    ]
    return (*runs, *regions)


def planform_report_data(
    models=REPORT_MODELS,
    fluxes=REPORT_FLUXES,
    *,
    t_end: float = REPORT_T_END,
    wavelengths: dict[str, int] | None = None,
    region_fluxes=REGION_FLUXES,
    seed: int = REPORT_SEED,
    progress: bool = False,
) -> dict[str, Any]:
    """Runs and measurements of the report's 2D section, computed in this process (``{"runs", "regions", "t_end"}``).

    With the defaults this takes a few minutes on one core: four 2D integrations to
    t = 60 and the transverse stability at four fluxes.
    """
    from ...planform._transverse import stability_region

    sizes = {m: report_wavelengths(m) for m in models} | dict(wavelengths or {})
    runs = [planform_run(m, J, t_end=t_end, wavelengths=sizes[m], seed=seed) for m in models for J in fluxes]
    regions = [stability_region(m, region_fluxes, progress=progress) for m in models] if region_fluxes else []
    return {"runs": runs, "regions": regions, "t_end": t_end}


def _span(values: Any) -> str:
    """``values`` as "a … b" (smallest to largest, as printed in the report), or one value when they all print alike."""
    lo, hi = fmt(float(np.nanmin(values))), fmt(float(np.nanmax(values)))
    return lo if lo == hi else f"{lo} … {hi}"


def _why_outside(run: dict[str, Any]) -> str:
    lo, hi = run["eckhaus"]
    k = run["k"]
    if not math.isfinite(lo):
        return "no Bloch-stable ripple exists at this J"
    if run["allowed_in_band"].size == 0:
        return "no wave number of the periodic domain (2 pi m / L_x) lies in the band: a larger domain is needed"
    side = "below" if k < lo else "above"
    return (
        f"k = {k:.5g} lies {side} the band [{lo:.5g}, {hi:.5g}]: the pattern selected from noise the fastest-growing "
        f"mode (k_max = {run['k_max']:.5g}) or its neighbour on the domain's grid and had not yet left the "
        "Eckhaus-unstable range by t_end (Eckhaus instability acts on times ~ 1/growth, long near onset)"
    )


def render_planform(store: Any, doc: Any, out: ReportOutput) -> dict[str, Path]:
    """Report section "Ripples in two dimensions", from the store (see :data:`PLANFORM_SECTION`)."""
    doc.h(2, "Ripples in two dimensions")
    if not store.keys:
        doc.p(
            "Not computed in a --quick run (minutes of 2D integration): the full `saltation reproduce` adds "
            "it, or `saltation simulate --size LX LY --J 4.7 --init noise --eckhaus` runs one field."
        )
        return {}
    stored = {key: store.value(key) for key in store.keys}
    runs = [run_from_dataset(v) for k, v in stored.items() if k.startswith("run-") and v is not None]
    by_model: dict[str, list[dict[str, Any]]] = {}
    for k, v in stored.items():
        if k.startswith("region-") and v is not None:
            by_model.setdefault(str(v["model"]), []).append(v)
    t_end = max((float(t.kwargs["t_end"]) for t in store.tasks if t.key.startswith("run-")), default=REPORT_T_END)
    data = {"runs": runs, "regions": [_merge_regions(p) for p in by_model.values()], "t_end": t_end}
    missing = [s.key for s in store.failures()]
    files = write_planform_section(data, doc, out)
    if missing:
        doc.p(f"Not computed (the task failed; see its stored error): {', '.join(missing)}.")
    return files


def write_planform_section(data: dict[str, Any], doc: Any, out: ReportOutput) -> dict[str, Path]:
    """Write the section's text, table and figures from ``data`` (as :func:`planform_report_data` returns it)."""
    from ...planform._figures import defects_figure, fields_figure, stability_region_figure, wavelength_figure

    runs = data["runs"]
    doc.p(
        "The 2D bed h_t = ∇²h + J(∂ξ/∂x − 1) with grains hopping along the wind within each row, integrated "
        f"from seeded noise (amplitude 1e-3) to t = {fmt(data['t_end'])} by the 1D simulator's ETDRK4 "
        "(`saltation.planform`). The dominant wavelength and orientation are the peak of the structure "
        "factor; the drift is the least-squares phase velocity of all modes; defects are crest ends plus "
        "Y-junctions of the crest skeleton. Each is set beside the 1D travelling ripple of the same k (at the "
        f"2D run's {REPORT_MODES_PER_WAVELENGTH} modes per wavelength, and converged with 32) and the exact "
        "Eckhaus band at that J."
    )
    rows = []
    notes = []
    for run in runs:
        d = run["result"].to_dict()
        lo, hi = run["eckhaus"]
        rows.append(
            [
                run["label"], fmt(run["J"]), f"{fmt(run['size'], digits=4)}² ({run['modes']}²)", fmt(d["wavelength"]),
                fmt(run["k"]), fmt(d["orientation"], digits=3), fmt(d["phase_velocity"]),
                fmt(run.get("v_1d_same_resolution", math.nan)), fmt(run["v_1d"]),
                str(d["defects"]), fmt(d["straightness"], digits=4), "yes" if d["coarsening"] else "no",
                f"[{fmt(lo)}, {fmt(hi)}]", "yes" if run["inside"] else "no",
            ]
        )  # fmt: skip
        if not run["inside"]:
            notes.append(f"{run['label']}, J = {fmt(run['J'])}: outside the Eckhaus band because {_why_outside(run)}.")
    doc.table(
        [
            "relation", "J", "domain [L0] (modes)", "wavelength [L0]", "k", "orientation [deg]", "drift v (2D)",
            "v, 1D ripple at k, same modes per wavelength", "v, 1D ripple at k, 32 modes", "defects",
            "straightness", "coarsening", "Eckhaus band", "k inside",
        ],
        rows,
    )  # fmt: skip
    for text in notes:
        doc.p(text)
    if not notes:
        doc.p("Every dominant wave number lies inside the exact Eckhaus band of its J.")
    files: dict[str, Path] = {}
    shown = [
        {"label": r["label"], "J": r["J"], "times": r["result"].times, "series": r["result"].series,
         "final": np.stack([r["result"].final_coefficients.real, r["result"].final_coefficients.imag]),
         "size": [r["result"].length_x, r["result"].length_y]}
        for r in runs
    ]  # fmt: skip
    path = out.figure("planform_fields", lambda: fields_figure(runs), inputs=shown)
    files[path.name] = path
    doc.image("2D fields from noise", path, out.relative(path),
              "Top views at t_end (wind from the left), crest skeleton in white.")  # fmt: skip
    path = out.figure("planform_defects", lambda: defects_figure(runs), inputs=shown)
    files[path.name] = path
    doc.image("Defects against time", path, out.relative(path), "")
    path = out.figure("planform_wavelength", lambda: wavelength_figure(runs), inputs=shown)
    files[path.name] = path
    doc.image("Mean wavelength against time", path, out.relative(path),
              "Coarsening would show as a mean wavelength that keeps growing.")  # fmt: skip
    if data["regions"]:
        regions = data["regions"]
        path = out.figure("planform_stability", lambda: stability_region_figure(regions), inputs=regions)
        files[path.name] = path
        d_perp = np.concatenate([np.asarray(r["d_perp"]) for r in regions])
        dev = [
            float(np.nanmax(np.abs(np.concatenate([r["transverse_low"] - r["eckhaus_low"],
                                                   r["transverse_high"] - r["eckhaus_high"]]))))
            for r in regions
        ]  # fmt: skip
        doc.p(
            "Transverse Floquet–Bloch stability of the straight ripple (perturbations e^{iμx+iℓy}p(x)): within a "
            "row the perturbation is the 1D one, so the operator is the 1D Bloch operator plus the model's "
            "y-creep, −ℓ² on the diagonal. The bending (zigzag) mode relaxes with transverse phase diffusion "
            f"D⊥ = {_span(d_perp)} (finite difference in ℓ), "
            "so straight ripples are never zigzag-unstable in this model; the transverse boundary (sign of the "
            "largest growth/(μ²+ℓ²) over ℓ > 0) coincides with the Eckhaus boundary to "
            f"{', '.join(fmt(x, digits=2) for x in dev)} in k (the ℓ grid's resolution)."
        )
        doc.image("Stability region of straight ripples", path, out.relative(path),
                  "Grey: ripples exist (σ > 0); blue: Eckhaus-stable (exact Bloch); red: the transverse "
                  "boundary over all μ and ℓ > 0.")  # fmt: skip
    return files


#: The 2D model's section: runs from noise and the stability region of straight ripples.
PLANFORM_SECTION = Section(
    "planform", "the 2D model from noise and the stability region of straight ripples", planform_tasks,
    render_planform,
)  # fmt: skip
