"""The lattice section of the reproduction report: does the lattice drift upwind as KBH predict?

Its tasks (:func:`lattice_tasks`) are the lattice runs of
:func:`saltation.lattice.compare_with_continuum` (a grid: every run with the
continuum predictions beside it, in the store ``lattice_comparison.zarr``) and one
job per flight length of ``travelling_convergence``.
:func:`render_lattice` writes the statement, the table, the convergence table and
the figure into the report and the datasets beside it (``lattice_comparison.nc``,
``lattice_convergence.nc``), from the store; :data:`LATTICE_SECTION` is the
section. A ``--quick`` report names the command that computes the section
instead. :func:`lattice_report_data` computes the same in this process.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from ...report import ReportOutput, Section
from ...sweeps import GridJob, Job

__all__ = [
    "LATTICE_SECTION",
    "lattice_report_data",
    "lattice_tasks",
    "render_lattice",
    "write_lattice_section",
]

#: Flight lengths of the report's convergence table (full / quick).
CONVERGENCE_L0 = {False: (10.5, 20.5, 40.5), True: (10.5, 20.5)}
#: Estimated seconds on one core (the longest start first): a lattice run, a convergence run per cell of L0.
COST = {"run": 4.0, "convergence_per_L0": 1.0}


def lattice_report_data(*, quick: bool = False, workers: int | None = None) -> dict[str, Any]:
    """The comparison dataset and the single-k convergence dataset of the report, computed here."""
    from ...lattice._compare import DEFAULT_COMPARISON, QUICK_COMPARISON, travelling_convergence
    from ...sweeps._lattice import compare_with_continuum

    comparison = compare_with_continuum(QUICK_COMPARISON if quick else DEFAULT_COMPARISON, workers=workers)
    convergence = travelling_convergence(L0=CONVERGENCE_L0[quick])
    return {"comparison": comparison, "convergence": convergence}


def convergence_job(L0: float) -> Any:
    """One flight length of ``travelling_convergence`` (a dataset of dim ``L0``)."""
    from ...lattice._compare import travelling_convergence

    return travelling_convergence(L0=(float(L0),))


def lattice_tasks(quick: bool) -> tuple[Job | GridJob, ...]:
    """The comparison's lattice runs (a grid) and one convergence run per flight length; none with ``--quick``."""
    if quick:
        return ()
    from ...lattice._compare import comparison_options
    from ...sweeps._lattice import lattice_grid

    grid = GridJob("lattice_comparison", lattice_grid(comparison_options()), cost=COST["run"])
    runs = [
        Job(f"convergence-L0={L:g}", convergence_job, {"L0": float(L)}, COST["convergence_per_L0"] * L)
        for L in CONVERGENCE_L0[False]
    ]
    return (grid, *runs)


def _fmt(x: float, spec: str) -> str:
    return format(float(x), spec)


def render_lattice(store: Any, doc: Any, out: ReportOutput) -> dict[str, Path]:
    """The lattice section, from the store (see :data:`LATTICE_SECTION`)."""
    import xarray as xr

    from ...lattice._compare import comparison_statement
    from ...sweeps._lattice import lattice_dataset

    if not store.tasks:
        doc.h(2, "Lattice model")
        doc.p(
            "The quick report leaves out the lattice model's comparison with the continuum (about half a "
            "minute on 2 cores): `saltation reproduce` without `--quick`, or "
            "`saltation.lattice.compare_with_continuum()`, computes it."
        )
        return {}
    cmp_ds = lattice_dataset(store.grid("lattice_comparison"))
    cmp_ds.attrs["title"] = "saltation: the lattice model beside the continuum model"
    cmp_ds.attrs["statement"] = comparison_statement(cmp_ds)
    parts = [store.value(key) for key in store.keys]
    conv = xr.concat([p for p in parts if p is not None], dim="L0") if all(p is not None for p in parts) else None
    if conv is not None:
        for key in ("J", "b", "D", "ripples"):
            conv.attrs[key] = parts[0].attrs[key]
    return write_lattice_section({"comparison": cmp_ds, "convergence": conv}, doc, out)


def write_lattice_section(data: dict[str, Any], doc: Any, out: ReportOutput) -> dict[str, Path]:
    """Write the section from ``data`` (as :func:`lattice_report_data` returns it) into ``doc`` and ``out``."""
    from ..._output import provenance_attributes
    from ...lattice._compare import comparison_figure, comparison_table
    from ...lattice._io import FILE_KIND

    cmp_ds, conv = data["comparison"], data["convergence"]
    files: dict[str, Path] = {}
    for name, ds in (("lattice_comparison.nc", cmp_ds), ("lattice_convergence.nc", conv)):
        if ds is None:
            continue
        ds = ds.copy()
        for key in [k for k in ds.attrs if str(k).startswith("task_")]:
            del ds.attrs[key]
        ds.attrs.update(provenance_attributes("saltation reproduce (lattice section)", kind=FILE_KIND))
        files[name] = out.dataset(name, ds)
    doc.h(2, "Lattice model")
    doc.p(
        "The Nishimori–Ouchi lattice (saltation then creep per step; q leaves every site and lands "
        "L = L0 + b h cells downwind by the floor, round or split rule) mapped onto the continuum model: "
        "J = q b L0 / D_c with D_c = D/2 (1D), lengths in L0 cells, velocities in D_c/L0 cells per step, "
        "negative upwind. Every lattice run starts from a random bed (rms given as 'amplitude'); beside it the "
        "continuum linear theory and the travelling ripple at the mapped J and the run's measured wave number "
        "(also at the flux as far above J_c as the lattice is above its own onset, and, for the floor rule, "
        "in units of its mean flight length L0 − 1/2)."
    )
    doc.p(cmp_ds.attrs.get("statement", ""))
    rows = comparison_table(cmp_ds)
    if rows:
        doc.table(list(rows[0]), [list(r.values()) for r in rows])
    if conv is not None:
        doc.p(
            "Single-wave-number check: a bed of 70 whole ripples started as a sinusoid settles into a travelling "
            "ripple of exactly that k; its drift and rms against KBH's travelling ripple at the same J and k, as "
            "the flight length grows (the relative differences fall at second order in 1/L0, as the exact "
            "lattice dispersion relation does):"
        )
        doc.table(
            ["L0 (cells)", "K", "v lattice", "v travelling", "v rel. diff.", "rms rel. diff."],
            [
                [
                    _fmt(conv.L0[i], "g"),
                    _fmt(conv.K[i], ".4f"),
                    _fmt(conv.v_lattice[i], "+.4f"),
                    _fmt(conv.v_travelling[i], "+.4f"),
                    _fmt(conv.v_relative_difference[i], "+.3g"),
                    _fmt(conv.rms_relative_difference[i], "+.3g"),
                ]
                for i in range(conv.sizes["L0"])
            ],
        )
    else:
        doc.p("Single-wave-number check: not computed (a convergence task failed; see its stored error).")
    shown = cmp_ds.drop_vars([v for v in ("elapsed", "error") if v in cmp_ds])
    path = out.figure("lattice_comparison", lambda: comparison_figure(cmp_ds), inputs=shown, dpi=120)
    files[path.name] = path
    doc.image(
        "Lattice against continuum",
        path,
        out.relative(path),
        "Left: drift velocity of the lattice runs (markers: jump rule by colour, L0 by shape; open: small "
        "initial rms) and of the continuum travelling ripple at each run's wave number (black bars); dotted: "
        "the continuum's fastest linear mode. Right: wavelengths.",
    )
    return files


#: The lattice model's section: its drift and wavelength beside the continuum's.
LATTICE_SECTION = Section(
    "lattice", "the Nishimori–Ouchi lattice beside the continuum model", lattice_tasks, render_lattice
)
