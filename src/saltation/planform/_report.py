"""The 2D section of the reproduction report: patterns from noise and the stability region.

:func:`planform_report_data` runs the 2D model from noise at J = 4.70 and 5.0
for both relations, compares the dominant wavelength and drift with the 1D
travelling ripple of the same k, checks the wave number against the exact
Eckhaus band, and computes the stability region of straight ripples (existence
band, Eckhaus, transverse). :func:`planform_section` writes it into the report;
:func:`register_report_section` adds it to :data:`saltation.reproduce.SECTIONS`.
With ``--quick`` the report names the command that computes the section instead.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np

__all__ = ["REPORT_FLUXES", "planform_report_data", "planform_section", "register_report_section"]

#: Fluxes of the 2D runs of the report.
REPORT_FLUXES = (4.70, 5.0)
#: Critical wavelengths per side of the report's domains, by relation (the symmetric
#: relation's landing points are an implicit solve per row, hence the smaller domain).
REPORT_WAVELENGTHS = {"no": 12, "symmetric": 6}
#: x modes (and rows) per critical wavelength.
REPORT_MODES_PER_WAVELENGTH = 8
#: End time of the report's runs (L0^2/D).
REPORT_T_END = 60.0
#: Fluxes of the stability region figure.
REGION_FLUXES = (4.62, 4.70, 4.80, 5.0)


def planform_report_data(
    models=("no", "symmetric"),
    fluxes=REPORT_FLUXES,
    *,
    t_end: float = REPORT_T_END,
    wavelengths: dict[str, int] | None = None,
    region_fluxes=REGION_FLUXES,
    seed: int = 1,
    progress: bool = False,
) -> dict[str, Any]:
    """Runs and measurements of the report's 2D section.

    With the defaults this takes a few minutes on two cores: four 2D integrations to
    t = 60 and the transverse stability at four fluxes.
    """
    from ..linear import critical_point, unstable_bands
    from ..models import get_model
    from ..travelling import eckhaus_boundary, travelling_ripple
    from ._run import simulate_planform
    from ._transverse import stability_region

    wavelengths = dict(REPORT_WAVELENGTHS, **(wavelengths or {}))
    runs = []
    for name in models:
        k_c = critical_point(get_model(name, fluxes[0])).k_c
        n = wavelengths[name]
        L = n * 2 * math.pi / k_c
        modes = n * REPORT_MODES_PER_WAVELENGTH
        for J in fluxes:
            model = get_model(name, J)
            r = simulate_planform(
                model, (L, L), (modes, modes), init="noise", seed=seed, t_end=t_end, sample_interval=2.0,
                snapshot_times=(), progress=progress,
            )  # fmt: skip
            d = r.to_dict()
            k = 2 * math.pi / d["wavelength"]
            lo, hi = eckhaus_boundary(model)
            band = unstable_bands(model)[0]
            try:
                ripple = travelling_ripple(model, k, n_modes=32)
                v1 = ripple.phase_velocity
                a1 = ripple.a1
                # The same resolution as the 2D run (modes per wavelength): separates the
                # truncation error of the 2D grid from the 2D dynamics.
                v1_same = travelling_ripple(model, k, n_modes=REPORT_MODES_PER_WAVELENGTH).phase_velocity
            except ArithmeticError:
                v1 = a1 = v1_same = math.nan
            allowed = 2 * math.pi * np.arange(1, modes) / L
            in_band = allowed[(allowed >= lo) & (allowed <= hi)]
            runs.append(
                {
                    "model": name,
                    "label": model.label,
                    "J": J,
                    "size": L,
                    "modes": modes,
                    "result": r,
                    "k": k,
                    "k_max": band.k_max,
                    "eckhaus": (lo, hi),
                    "inside": bool(lo <= k <= hi),
                    "allowed_in_band": in_band,
                    "v_1d": v1,
                    "v_1d_same_resolution": v1_same,
                    "a1_1d": a1,
                }
            )
    regions = [stability_region(name, region_fluxes, progress=progress) for name in models] if region_fluxes else []
    return {"runs": runs, "regions": regions, "t_end": t_end}


def _span(values: Any) -> str:
    """``values`` as "a … b" (smallest to largest, as printed in the report), or one value when they all print alike."""
    from ..reproduce import fmt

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


def planform_section(ctx, doc) -> None:
    """Report section "Ripples in two dimensions" (see :mod:`saltation.reproduce`)."""
    from ..figures import save_figure
    from ..reproduce import fmt
    from ._figures import defects_figure, fields_figure, stability_region_figure, wavelength_figure

    data = ctx.extra.get("planform")
    doc.h(2, "Ripples in two dimensions")
    if data is None and ctx.ds.attrs.get("quick"):
        doc.p(
            "Not computed in a --quick run (minutes of 2D integration): the full `saltation reproduce` adds "
            "it, or `saltation simulate --size LX LY --J 4.7 --init noise --eckhaus` runs one field."
        )
        return
    if data is None:
        data = planform_report_data()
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
                run["label"], fmt(run["J"]), f"{fmt(run['size'], 4)}² ({run['modes']}²)", fmt(d["wavelength"]),
                fmt(run["k"]), fmt(d["orientation"], 3), fmt(d["phase_velocity"]),
                fmt(run.get("v_1d_same_resolution", math.nan)), fmt(run["v_1d"]),
                str(d["defects"]), fmt(d["straightness"], 4), "yes" if d["coarsening"] else "no",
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
    figdir = Path(ctx.out) / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    path = save_figure(fields_figure(runs), figdir / "planform_fields.png")
    doc.image("2D fields from noise", path, path.relative_to(ctx.out).as_posix(),
              "Top views at t_end (wind from the left), crest skeleton in white.")  # fmt: skip
    path = save_figure(defects_figure(runs), figdir / "planform_defects.png")
    doc.image("Defects against time", path, path.relative_to(ctx.out).as_posix(), "")
    path = save_figure(wavelength_figure(runs), figdir / "planform_wavelength.png")
    doc.image("Mean wavelength against time", path, path.relative_to(ctx.out).as_posix(),
              "Coarsening would show as a mean wavelength that keeps growing.")  # fmt: skip
    if data["regions"]:
        path = save_figure(stability_region_figure(data["regions"]), figdir / "planform_stability.png")
        d_perp = np.concatenate([np.asarray(r["d_perp"]) for r in data["regions"]])
        dev = [
            float(np.nanmax(np.abs(np.concatenate([r["transverse_low"] - r["eckhaus_low"],
                                                   r["transverse_high"] - r["eckhaus_high"]]))))
            for r in data["regions"]
        ]  # fmt: skip
        doc.p(
            "Transverse Floquet–Bloch stability of the straight ripple (perturbations e^{iμx+iℓy}p(x)): within a "
            "row the perturbation is the 1D one, so the operator is the 1D Bloch operator plus the model's "
            "y-creep, −ℓ² on the diagonal. The bending (zigzag) mode relaxes with transverse phase diffusion "
            f"D⊥ = {_span(d_perp)} (finite difference in ℓ), "
            "so straight ripples are never zigzag-unstable in this model; the transverse boundary (sign of the "
            "largest growth/(μ²+ℓ²) over ℓ > 0) coincides with the Eckhaus boundary to "
            f"{', '.join(fmt(x, 2) for x in dev)} in k (the ℓ grid's resolution)."
        )
        doc.image("Stability region of straight ripples", path, path.relative_to(ctx.out).as_posix(),
                  "Grey: ripples exist (σ > 0); blue: Eckhaus-stable (exact Bloch); red: the transverse "
                  "boundary over all μ and ℓ > 0.")  # fmt: skip


def register_report_section() -> None:
    """Add :func:`planform_section` to the report, before the errata."""
    from ..reproduce import ReportSection, register_section

    register_section(ReportSection("planform", planform_section), before="errata")
