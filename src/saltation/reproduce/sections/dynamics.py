"""The dynamics section of a report: what a long bed does beyond the stable band.

:func:`dynamics_tasks` lists the section's work: the Eckhaus test by simulation
at wave numbers across NO's band of growing modes at J = 4.70 (a sweep grid of
the ``dynamics`` task, ``dynamics_eckhaus.zarr``), one job per seed of NO's
wavelength selection from noise, and one job for the shadowing law's
mean-height modulation. :func:`render_dynamics` writes their tables, statement
and figures from the store and computes nothing; :data:`DYNAMICS_SECTION` is
the section (:class:`saltation.report.Section`). A quick report leaves the
section's runs out and names the commands that compute them.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from ...dynamics._lattice_case import LATTICE_FLUX_RATIO, lattice_case
from ...dynamics._selection_plan import SELECTION_FLUX_RATIO, SelectionCase, selection_plan, shared_study
from ...dynamics._selection_result import SelectionRun, WavelengthSelection, selection_study
from ...dynamics._selection_run import select_wavelength
from ...dynamics._selection_table import TABLE_HEADERS, table_rows
from ...models._registry import builtin_law_names
from ...report import ReportOutput, Section
from ...sweeps import GridJob, Job

__all__ = [
    "DYNAMICS_SECTION",
    "ECKHAUS_WAVENUMBERS",
    "dynamics_tasks",
    "eckhaus_figure",
    "modulation_figure",
    "modulation_job",
    "render_dynamics",
    "lattice_selection_job",
    "selection_cases_job",
    "selection_figure",
    "selection_job",
    "selection_key",
    "selection_studies",
]

#: NO at J = 4.70 on 128 wavelengths: the wave numbers of the Eckhaus test (across the band of growing
#: modes, 4.293 < k < 4.700), the last time and the settling time of a run that slipped.
ECKHAUS_J = 4.70
ECKHAUS_WAVENUMBERS = (
    4.30, 4.32, 4.34, 4.35, 4.37, 4.40, 4.43, 4.46, 4.49, 4.52, 4.54, 4.55, 4.57, 4.60, 4.63, 4.66, 4.69,
)  # fmt: skip
ECKHAUS_OPTIONS = {"wavelengths": 128, "t_end": 2000.0, "settle_time": 500.0}
#: Seeds, fastest-mode wavelengths and last time of NO's wavelength selection.
SELECTION_SEEDS, SELECTION_WAVELENGTHS, SELECTION_T_END = 10, 256, 1000.0
#: The shadowing bed: impact angle (degrees), flux over onset, wavelengths of k_c, last time.
SHADOWING_ANGLE, SHADOWING_FLUX_RATIO, SHADOWING_WAVELENGTHS, SHADOWING_T_END = 70.0, 1.01, 300, 3000.0
#: Estimated seconds on one core of a point or job (the longest start first).
COST = {"eckhaus": 120.0, "selection": 60.0, "modulation": 1500.0}


def selection_key(spec: str) -> str:
    """The store key stem of a selection case (``"no"``, ``"critical-slope-creep_inverse_critical_slope=0.34"``)."""
    return spec.replace(":", "_").replace(",", "_")


def selection_cases_job(flux_ratio: float, wavelengths: int, t_end: float) -> dict[str, Any]:
    """The selection table's cases (``selection_plan``) with the fastest mode and the
    exact band of each one that runs, and the lattice's: plain values for the store."""
    from ... import linear as lin
    from ...dynamics._eckhaus import exact_band

    cases = []
    for case in selection_plan(builtin_law_names(), flux_ratio=flux_ratio):
        entry: dict[str, Any] = {"label": case.label, "spec": case.spec, "J": case.model.J, "runs_of": case.runs_of}
        if case.runs_of is None:
            entry["k_fastest"] = float(lin.unstable_bands(case.model)[0].k_max)
            entry["band"] = list(exact_band(case.model))
        cases.append(entry)
    lattice = lattice_case(wavelengths=int(wavelengths), t_end=float(t_end))
    return {
        "cases": cases,
        "lattice": {
            "label": lattice.label,
            "J": lattice.J,
            "k_fastest": lattice.k_fastest,
            "band": list(lattice.band()),
            "size": lattice.size,
            "steps": lattice.steps,
        },
    }


def selection_job(law: str, flux_ratio: float, seed: int, wavelengths: int, t_end: float) -> dict[str, Any]:
    """One seed of one law's wavelength selection at ``flux_ratio`` times its onset: plain values for the store."""
    from ... import linear as lin
    from ...models import get_model

    base = get_model(law, 1.0)
    model = base.with_flux(float(flux_ratio) * lin.critical_point(base).J_c)
    return select_wavelength(model, seed=int(seed), wavelengths=int(wavelengths), t_end=float(t_end)).to_dict()


def lattice_selection_job(seed: int, wavelengths: int, t_end: float) -> dict[str, Any]:
    """One seed of the lattice's wavelength selection (``lattice_case``)."""
    return lattice_case(wavelengths=int(wavelengths), t_end=float(t_end)).run(int(seed)).to_dict()


def modulation_job(angle: float, flux_ratio: float, wavelengths: int, t_end: float) -> dict[str, Any]:
    """The shadowing law's mean-height modulation (:func:`mean_height_modulation`): plain values for the store."""
    from ... import linear as lin
    from ...dynamics._eckhaus import dynamics_options
    from ...dynamics._modulation import mean_height_modulation
    from ...models import get_law

    base = get_law("shadowing", 1.0, impact_angle=float(angle))
    cp = lin.critical_point(base)
    model = base.with_flux(float(flux_ratio) * cp.J_c)
    # Step tolerance 1e-3: the mean branch turns slowly (|Im lambda| < 0.25 at mu_1..3), error ~2e-4.
    res = mean_height_modulation(
        model, cp.k_c, wavelengths=int(wavelengths), t_end=float(t_end), options=dynamics_options(change_tol=1e-3)
    )
    return {
        **res.to_dict(),
        "times": res.times,
        "mean_variance": res.mean_variance,
        "amplitude_variance": res.amplitude_variance,
        "final_spectrum": res.spectrum[-1],
        "mu": res.mu,
    }


def dynamics_tasks(quick: bool) -> tuple[Job | GridJob, ...]:
    """The Eckhaus grid, NO's selection seeds and the shadowing run; none with ``quick``."""
    if quick:
        return ()
    from ...sweeps import SweepGrid

    grid = SweepGrid(
        models=("no",), J=(ECKHAUS_J,), k=ECKHAUS_WAVENUMBERS, tasks=("dynamics",), options=dict(ECKHAUS_OPTIONS)
    )
    jobs: list[Job | GridJob] = [GridJob("dynamics_eckhaus", grid, cost=COST["eckhaus"])]
    common = {"wavelengths": SELECTION_WAVELENGTHS, "t_end": SELECTION_T_END}
    jobs.append(Job("selection-cases", selection_cases_job, {"flux_ratio": SELECTION_FLUX_RATIO, **common}, 10.0))
    for case in selection_plan(builtin_law_names(), flux_ratio=SELECTION_FLUX_RATIO):
        if case.runs_of is None:
            for seed in range(SELECTION_SEEDS):
                kwargs = {"law": case.spec, "flux_ratio": SELECTION_FLUX_RATIO, "seed": seed, **common}
                key = f"selection-{selection_key(case.spec)}-seed={seed}"
                jobs.append(Job(key, selection_job, kwargs, COST["selection"]))
    for seed in range(SELECTION_SEEDS):
        jobs.append(Job(f"selection-lattice-seed={seed}", lattice_selection_job, {"seed": seed, **common}, 10.0))
    kwargs = {
        "angle": SHADOWING_ANGLE,
        "flux_ratio": SHADOWING_FLUX_RATIO,
        "wavelengths": SHADOWING_WAVELENGTHS,
        "t_end": SHADOWING_T_END,
    }
    jobs.append(Job("modulation-shadowing", modulation_job, kwargs, COST["modulation"]))
    return tuple(jobs)


def eckhaus_figure(k: np.ndarray, k_final: np.ndarray, slipped: np.ndarray, band: tuple[float, float], growing):
    """Final against initial wave number, the exact band shaded; slipped runs filled."""
    from ...figures._common import new_figure

    fig, axes = new_figure(nrows=1, ncols=1, width=5.5, height=4.2)
    ax = axes[0, 0]
    ax.axhspan(band[0], band[1], color="tab:green", alpha=0.15, label="exact Bloch band")
    ax.axvspan(band[0], band[1], color="tab:green", alpha=0.08)
    ax.plot([growing[0], growing[1]], [growing[0], growing[1]], color="0.6", lw=0.8, label="k_final = k")
    kept = ~slipped
    ax.plot(k[kept], k_final[kept], "o", mfc="white", color="tab:blue", label="kept its crests (t = 2000)")
    ax.plot(k[slipped], k_final[slipped], "o", color="tab:red", label="slipped")
    ax.set_xlim(growing[0], growing[1])
    ax.set_xlabel("initial k  [1/L0]")
    ax.set_ylabel("final k  [1/L0]")
    ax.legend(loc="upper left", fontsize=8)
    return fig


def selection_figure(k_final: np.ndarray, k_fastest: float, band: tuple[float, float], times, wavelength):
    """Histogram of the final wave numbers (fastest mode and band marked) and the mean wavelength against time."""
    from ...figures._common import new_figure

    fig, axes = new_figure(nrows=1, ncols=2, width=4.6, height=3.6)
    ax = axes[0, 0]
    ax.axvspan(band[0], band[1], color="tab:green", alpha=0.15, label="exact Bloch band")
    ax.hist(k_final, bins=12, color="tab:blue", label="final k")
    ax.axvline(k_fastest, color="k", ls="--", lw=1, label="fastest mode")
    ax.set_xlabel("final k  [1/L0]")
    ax.set_ylabel("seeds  [count]")
    ax.legend(loc="upper left", fontsize=8)
    ax = axes[0, 1]
    ax.plot(times, wavelength, color="k", label="mean over seeds")
    ax.set_xscale("log")
    ax.set_xlabel("t  [L0²/D]")
    ax.set_ylabel("mean wavelength  [L0]")
    ax.legend(loc="lower right", fontsize=8)
    return fig


def modulation_figure(times, mean_variance, amplitude_variance, mu, spectrum):
    """The shadowing bed: variances of the mean height and of A against time, and the final modulation spectrum."""
    from ...figures._common import new_figure

    fig, axes = new_figure(nrows=1, ncols=2, width=4.6, height=3.6)
    ax = axes[0, 0]
    ax.semilogy(times, mean_variance, color="tab:blue", label="mean height")
    ax.semilogy(times, amplitude_variance, color="tab:red", label="amplitude A")
    ax.set_xlabel("t  [L0²/D]")
    ax.set_ylabel("variance along the bed  [(L0/b)²]")
    ax.legend(loc="lower right", fontsize=8)
    ax = axes[0, 1]
    ax.loglog(mu, np.maximum(spectrum, np.finfo(float).tiny), "o-", ms=3, color="k", label="mean height, final")
    ax.set_xlabel("modulation wave number μ  [1/L0]")
    ax.set_ylabel("power  [(L0/b)²]")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def selection_studies(store: Any) -> list[WavelengthSelection]:
    """The selection table's studies from the stored cases and seeds (a case without stored seeds is left out)."""
    from ...models import get_model

    plan = store.value("selection-cases") if "selection-cases" in store.keys else None
    if plan is None:
        return []

    def runs(prefix: str) -> list[SelectionRun]:
        values = [store.value(key) for key in store.keys if key.startswith(f"{prefix}-seed=")]
        return [SelectionRun.from_dict(v) for v in values if v is not None]

    studies: dict[str, WavelengthSelection] = {}
    for case in plan["cases"]:
        model = get_model(case["spec"], float(case["J"]))
        if case["runs_of"] is not None:
            if case["runs_of"] in studies:
                studies[case["label"]] = shared_study(
                    SelectionCase(case["label"], model, case["runs_of"]), studies[case["runs_of"]]
                )
            continue
        found = runs(f"selection-{selection_key(case['spec'])}")
        if found:
            studies[case["label"]] = selection_study(
                case["label"], model, found, J=model.J, k_fastest=case["k_fastest"], band=tuple(case["band"])
            )
    out = list(studies.values())
    lattice = plan["lattice"]
    found = runs("selection-lattice")
    if found:
        out.append(
            selection_study(
                lattice["label"],
                None,
                found,
                J=lattice["J"],
                k_fastest=lattice["k_fastest"],
                band=tuple(lattice["band"]),
            )
        )
    return out


def render_dynamics(store: Any, doc: Any, out: ReportOutput) -> dict[str, Path]:
    """The dynamics section, from the store (see :data:`DYNAMICS_SECTION`)."""
    doc.h(2, "Long beds: phase slips and wavelength selection")
    if not store.tasks:
        doc.p(
            "The quick report leaves out the long-bed runs (about an hour on 2 cores): `saltation reproduce` "
            "without `--quick` computes them, as do `saltation eckhaus-test --law no --J 4.7 --k K` for one wave "
            "number and `saltation wavelength-selection` for the selection table."
        )
        return {}
    files: dict[str, Path] = {}
    ds = store.grid("dynamics_eckhaus")
    k = np.asarray(ds.k.values, dtype=float)

    def var(name: str) -> np.ndarray:
        return np.asarray(ds[f"dynamics_{name}"].values, dtype=float).reshape(-1)

    slipped, inside = var("slipped") > 0, var("inside_band") > 0
    band = (float(np.nanmax(var("k_low"))), float(np.nanmax(var("k_high"))))
    from ... import linear as lin
    from ...models import get_model

    growing_band = lin.unstable_bands(get_model("no", ECKHAUS_J))[0]
    agree = int(np.count_nonzero(var("agrees") > 0))
    errors = var("growth_error")
    compared = np.isfinite(errors)
    doc.p(
        f"A uniform train of 128 NO ripples at J = {ECKHAUS_J:g} plus noise of amplitude 1e-4, integrated to "
        f"t = 2000 (a run that slipped, until its crest count kept its value for 500): {agree} of {k.size} "
        f"wave numbers behave as the exact band [{band[0]:.4f}, {band[1]:.4f}] of Floquet–Bloch says (slipped "
        "exactly outside it, ended inside it). The growth of Bloch's leading sideband before the first slip "
        "agrees with its Bloch rate to "
        + (f"{100 * float(np.nanmax(errors)):.1f} % at worst" if np.any(compared) else "(no rate above 1e-3)")
        + " where that rate exceeds 1e-3."
    )
    rows = []
    first = var("first_slip_time")
    for i in range(k.size):
        rows.append(
            [
                f"{k[i]:.2f}",
                "inside" if inside[i] else "outside",
                f"{first[i]:.0f}" if slipped[i] else "none",
                f"{var('bloch_growth')[i]:.4g}",
                f"{var('measured_growth')[i]:.4g}",
                f"{100 * errors[i]:.1f} %" if compared[i] else "",
                f"{var('k_final')[i]:.4f}",
            ]
        )
    doc.table(["k", "band", "first slip", "Bloch rate", "measured", "difference", "final k"], rows)
    path = out.figure(
        "dynamics_eckhaus",
        lambda: eckhaus_figure(k, var("k_final"), slipped, band, (growing_band.k_low, growing_band.k_high)),
        inputs={"k": k, "k_final": var("k_final"), "slipped": slipped, "band": list(band)},
        dpi=120,
    )
    files[path.name] = path
    doc.image(
        "Final against initial wave number",
        path,
        out.relative(path),
        "NO at J = 4.70 on 128 wavelengths: each run's final wave number (2 pi N / length) against its initial "
        "one; shaded: the exact band of Bloch-stable ripples.",
    )
    studies = selection_studies(store)
    if studies:
        no = studies[0]
        frozen = sum(r.status.name == "FROZEN" for r in no.runs)
        last = max(r.t_last_change for r in no.runs)
        t, lam = no.mean_wavelength()
        doc.p(
            f"From noise ({no.label}, J = {no.J:.4g}, {SELECTION_WAVELENGTHS} wavelengths of the fastest mode "
            f"k = {no.k_fastest:.4f}, {len(no.runs)} seeds): final k = {no.k_mean:.4f} ± {no.k_spread:.4f}, "
            f"{100 * no.in_band:.0f} % inside the band; {frozen} of {len(no.runs)} beds froze (no crest created "
            f"or lost after t = {last:.0f})."
        )
        path = out.figure(
            "dynamics_selection",
            lambda: selection_figure(no.k_final, no.k_fastest, no.band, t, lam),
            inputs={"k_final": no.k_final, "t": t, "lambda": lam, "band": list(no.band)},
            dpi=120,
        )
        files[path.name] = path
        doc.image(
            "Wavelength selection from noise",
            path,
            out.relative(path),
            "Left: final wave numbers of the seeds, with the fastest-growing mode (dashed) and the exact band "
            "(shaded). Right: the seed-averaged mean wavelength against time.",
        )
        doc.p(
            f"Every registered law at its defaults and at its typical values, at {SELECTION_FLUX_RATIO:g} times "
            f"its onset, and the lattice (split rule, at {LATTICE_FLUX_RATIO:g} times its onset, in the continuum's "
            "units; its band is the continuum NO band at the mapped flux), each from the same seeds. A law whose "
            "right-hand side is an earlier row's to round-off (a law at zero strength is NO) takes that row's runs. "
            "`saltation wavelength-selection` computes the same table."
        )
        doc.table(list(TABLE_HEADERS), table_rows(studies))
    mod = store.value("modulation-shadowing")
    if mod is not None:
        rows = [
            [str(r["r"]), f"{r['mu']:.4f}", f"{r['measured']:.4g}", f"{r['bloch']:.4g}", f"{r['three_mode']:.4g}"]
            for r in mod["comparison"]
        ]
        doc.p(
            f"Shadowing law at {SHADOWING_ANGLE:g}°, J = {SHADOWING_FLUX_RATIO:g} J_c, {SHADOWING_WAVELENGTHS} "
            f"ripples at k_c plus noise: early growth of the mean-height modes r (mu = r k / N) against "
            f"Floquet–Bloch and the three-mode weakly nonlinear model; the quasi-static leading-order rate is "
            f"{float(mod['quasi_static']):.4g}. State reached: {mod['message'].rsplit('then ', 1)[-1]}"
        )
        doc.table(["r", "mu", "measured", "Bloch", "three-mode"], rows)
        shown = {key: np.asarray(mod[key], dtype=float) for key in ("times", "mean_variance", "amplitude_variance")}
        shown.update(mu=np.asarray(mod["mu"], dtype=float), spectrum=np.asarray(mod["final_spectrum"], dtype=float))
        path = out.figure(
            "dynamics_modulation",
            lambda: modulation_figure(shown["times"], shown["mean_variance"], shown["amplitude_variance"],
                                      shown["mu"], shown["spectrum"]),
            inputs=shown,
            dpi=120,
        )  # fmt: skip
        files[path.name] = path
        doc.image(
            "The shadowing bed's modulation",
            path,
            out.relative(path),
            "Left: variance along the bed of the mean height and of the ripples' amplitude A against time. "
            "Right: power of the mean height's modulation modes at the last sample.",
        )
    return files


#: Long beds beyond the stable band: the Eckhaus test by simulation, wavelength selection, mean-height modulation.
#: On request only (``--sections dynamics`` or ``all``): its long-bed runs take hours of worker time.
DYNAMICS_SECTION = Section(
    "dynamics",
    "long beds: phase slips, wavelength selection and mean-height modulation",
    dynamics_tasks,
    render_dynamics,
    on_request=True,
)
