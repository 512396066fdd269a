"""The lattice section of the reproduction report: does the lattice drift upwind as KBH predict?

:func:`lattice_report_data` runs :func:`saltation.lattice.compare_with_continuum`
and :func:`saltation.lattice.travelling_convergence`;
:func:`lattice_section` writes the statement, the table, the convergence table
and the figure into the report, and the datasets beside it
(``lattice_comparison.nc``, ``lattice_convergence.nc``);
:func:`register_report_section` adds the section to
:data:`saltation.reproduce.SECTIONS`, before the errata. A ``--quick`` report
names the command that computes the section instead (it takes about half a minute).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

__all__ = ["lattice_report_data", "lattice_section", "register_report_section"]

#: Flight lengths of the report's convergence table (full / quick).
CONVERGENCE_L0 = {False: (10.5, 20.5, 40.5), True: (10.5, 20.5)}


def lattice_report_data(*, quick: bool = False, workers: int | None = None) -> dict[str, Any]:
    """The comparison dataset and the single-k convergence dataset of the report (~30 s, ~10 s quick)."""
    from ._compare import DEFAULT_COMPARISON, QUICK_COMPARISON, compare_with_continuum, travelling_convergence

    comparison = compare_with_continuum(QUICK_COMPARISON if quick else DEFAULT_COMPARISON, workers=workers)
    convergence = travelling_convergence(L0=CONVERGENCE_L0[quick])
    return {"comparison": comparison, "convergence": convergence}


def _fmt(x: float, spec: str) -> str:
    return format(float(x), spec)


def lattice_section(ctx: Any, doc: Any) -> None:
    """Write the lattice section into the report ``doc`` (see :mod:`saltation.reproduce`)."""
    from .._output import provenance_attributes, save_figure_atomic, write_dataset
    from ._compare import comparison_figure, comparison_table
    from ._io import FILE_KIND

    quick = bool(ctx.ds.attrs.get("quick", 0))
    data = ctx.extra.get("lattice")
    if data is None and quick:
        doc.h(2, "Lattice model")
        doc.p(
            "The quick report leaves out the lattice model's comparison with the continuum (about half a "
            "minute on 2 cores): `saltation reproduce` without `--quick`, or "
            "`saltation.lattice.compare_with_continuum()`, computes it."
        )
        return
    if data is None:
        data = lattice_report_data(workers=ctx.extra.get("workers"))
    cmp_ds, conv = data["comparison"], data["convergence"]
    out = Path(ctx.out)
    for name, ds in (("lattice_comparison.nc", cmp_ds), ("lattice_convergence.nc", conv)):
        ds = ds.copy()
        ds.attrs.update(provenance_attributes("saltation reproduce (lattice section)", kind=FILE_KIND))
        write_dataset(ds, out / name)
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
    figdir = out / "figures"
    figdir.mkdir(parents=True, exist_ok=True)
    path = save_figure_atomic(comparison_figure(cmp_ds), figdir / "lattice_comparison.png", dpi=120)
    doc.image(
        "Lattice against continuum",
        path,
        path.relative_to(out).as_posix(),
        "Left: drift velocity of the lattice runs (markers: jump rule by colour, L0 by shape; open: small "
        "initial rms) and of the continuum travelling ripple at each run's wave number (black bars); dotted: "
        "the continuum's fastest linear mode. Right: wavelengths.",
    )


def register_report_section() -> None:
    """Add :func:`lattice_section` to the report, before the errata."""
    from ..reproduce import ReportSection, register_section

    register_section(ReportSection("lattice", lattice_section), before="errata")
