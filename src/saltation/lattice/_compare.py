"""The lattice beside the continuum: onset, wavelength and drift, and the answer to KBH's open question.

KBH predict that Nishimori–Ouchi ripples drift *upwind* and remark that no
earlier Monte Carlo study of the lattice model had looked for this drift
[KBH Sec. VI]. :func:`saltation.sweeps.compare_with_continuum` runs the lattice
over a grid of (L0, J, jump rule, initial amplitude) through the sweep engine
and sets beside every run the continuum predictions at its mapped J: linear
theory [KBH eqs. 13–17] and the travelling ripple at the measured wave number
(also at the onset-matched flux). :func:`comparison_statement` answers the
question from those numbers; :func:`comparison_table` and
:func:`comparison_figure` show them.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "DEFAULT_COMPARISON",
    "QUICK_COMPARISON",
    "comparison_options",
    "comparison_statement",
    "comparison_table",
    "comparison_figure",
    "travelling_convergence",
]

#: The default grid: two flight lengths at L0 = n + 1/2 (where the split rule converges at
#: second order) and one at n + 1/4 (where floor and round sit mid-cell), two fluxes above
#: onset, all three jump rules, a small and a large random initial bed.
DEFAULT_COMPARISON: dict[str, Any] = {
    "L0": (10.25, 10.5, 20.5),
    "flux": (5.5, 6.5),
    "jump": ("split", "round", "floor"),
    "amplitude": (0.1, 1.0),
}
#: A small grid for quick reports and tests.
QUICK_COMPARISON: dict[str, Any] = {"L0": (10.5,), "flux": (6.5,), "jump": ("split", "round", "floor"),
                                    "amplitude": (1.0,)}  # fmt: skip


def comparison_options(
    grid: dict[str, Any] | None = None, *, b: float = 2.0, D: float = 0.8, seed: int = 1
) -> dict[str, Any]:
    """The lattice options of :func:`saltation.sweeps.compare_with_continuum` (its sweep grid is
    ``lattice_grid`` of these)."""
    return {**(DEFAULT_COMPARISON if grid is None else grid), "b": b, "D": D, "seed": seed, "continuum": True}


def _points(ds) -> list[dict[str, Any]]:
    # Every grid point as a flat dict of its coordinates and values (C order of the first
    # variable's dims), read from plain arrays: an xarray selection per point costs 100x more.
    dims = list(ds[next(iter(ds.data_vars))].dims)
    coords = {name: np.asarray(ds[name].values) for name in dims}
    values = {
        name: np.asarray(ds[name].transpose(*dims).values) for name in ds.data_vars if set(ds[name].dims) == set(dims)
    }
    rows = []
    for index in np.ndindex(*(ds.sizes[d] for d in dims)):
        row = {name: coords[name][i].item() for name, i in zip(dims, index, strict=True)}
        row.update({name: v[index].item() for name, v in values.items()})
        rows.append(row)
    return rows


def _fmt(x: Any, spec: str = ".3g") -> str:
    return "—" if x is None or (isinstance(x, float) and not math.isfinite(x)) else format(x, spec)


def _on_jump(jump: str, L0: Any) -> bool:
    # Whether the flat-bed flight length sits exactly where the rule changes landing cell.
    if L0 is None or jump == "split":
        return False
    frac = float(L0) - math.floor(float(L0))
    return frac == (0.0 if jump == "floor" else 0.5)


def comparison_statement(ds) -> str:
    """Whether lattice ripples drift upwind as KBH predict, and how the jump rule changes that, from ``ds``."""
    rows = [r for r in _points(ds) if r.get("status", 1) == 1]
    jumps = list(dict.fromkeys(r.get("jump", "split") for r in rows))
    parts = []
    all_rippled = [r for r in rows if r["rippled"] == 1]
    up = sum(r["direction"] < 0 for r in all_rippled)
    for jump in jumps:
        mine = [r for r in rows if r.get("jump", "split") == jump]
        rip = [r for r in mine if r["rippled"] == 1]
        n_up = sum(r["direction"] < 0 for r in rip)
        n_down = sum(r["direction"] > 0 for r in rip)
        text = f"{jump}: {len(rip)} of {len(mine)} runs rippled, {n_up} drift upwind, {n_down} downwind"
        down = [r for r in rip if r["direction"] > 0]
        if down:
            where = sorted({(r.get("L0"), r.get("amplitude")) for r in down})
            on_jump = all(_on_jump(jump, L) for L, _ in where)
            text += (
                " (at "
                + ", ".join(f"L0 = {_fmt(L, 'g')} from rms {_fmt(a, 'g')}" for L, a in where)
                + (", where L0 sits on a jump of the rule" if on_jump else "")
                + ")"
            )
        ratios = [
            r["drift_velocity_continuum"] / r["travelling_phase_velocity"]
            for r in rip
            if math.isfinite(r.get("travelling_phase_velocity", math.nan)) and r["travelling_phase_velocity"] < 0
        ]
        if ratios:
            text += (
                f", lattice / continuum travelling-ripple speed {np.median(ratios):.2f} "
                f"(median, range {min(ratios):.2f}–{max(ratios):.2f})"
            )
        eff = [
            r["drift_velocity_continuum"] / r["travelling_phase_velocity_effective"]
            for r in rip
            if math.isfinite(r.get("travelling_phase_velocity_effective", math.nan))
            and r["travelling_phase_velocity_effective"] < 0
            and r.get("travelling_phase_velocity_effective") != r.get("travelling_phase_velocity")
        ]
        if eff:
            text += (
                f", {np.median(eff):.2f} (median, range {min(eff):.2f}–{max(eff):.2f}) against the ripple for "
                "its mean flight length L0 - 1/2"
            )
        flat_small = [r for r in mine if r["rippled"] == 0]
        if flat_small and jump != "split":
            amps = sorted({r.get("amplitude", math.nan) for r in flat_small})
            text += f"; stayed flat from initial rms {', '.join(_fmt(a, 'g') for a in amps)} in {len(flat_small)} runs"
        parts.append(text)
    verdict = (
        "Lattice ripples drift upwind, as KBH predict"
        if all_rippled and up == len(all_rippled)
        else f"{up} of {len(all_rippled)} rippled lattice runs drift upwind"
    )
    onset = [r for r in rows if math.isfinite(r.get("lattice_J_c", math.nan))]
    if onset:
        pairs = sorted({(r.get("L0"), r["lattice_J_c"]) for r in onset})
        onset_text = ", ".join(f"{_fmt(J, '.4g')} at L0 = {_fmt(L, 'g')}" for L, J in pairs)
        verdict += (
            f". The split rule's exact onset is J_c = {onset_text} "
            f"(continuum {_fmt(onset[0]['continuum_J_c'], '.4g')});"
            " the floor and round rules have no linear instability at all (a small perturbation never changes a"
            " landing cell), so they ripple only from a finite perturbation, or where L0 sits on a jump of the rule"
        )
    return verdict + ". " + "; ".join(parts) + "."


def comparison_table(ds) -> list[dict[str, str]]:
    """One row per grid point: parameters, lattice measurements and continuum predictions (strings)."""
    out = []
    for r in _points(ds):
        out.append(
            {
                "jump": str(r.get("jump", "split")),
                "L0": _fmt(r.get("L0"), "g"),
                "J": _fmt(r["J"], ".3g"),
                "amplitude": _fmt(r.get("amplitude"), "g"),
                "lattice J_c": _fmt(r.get("lattice_J_c"), ".4g"),
                "rippled": "yes" if r["rippled"] == 1 else "no",
                "λ/L0 lattice": _fmt(r["wavelength_L0"], ".4g"),
                "λ/L0 linear max": _fmt(r.get("linear_wavelength_max"), ".4g"),
                "v lattice": (
                    f"{_fmt(r['drift_velocity_continuum'], '+.3f')} "
                    f"± {_fmt(r['drift_velocity_continuum_error'], '.1g')}"
                    if r["rippled"] == 1
                    else "—"
                ),
                "v travelling": _fmt(r.get("travelling_phase_velocity"), "+.3f"),
                "v travelling (matched J)": _fmt(r.get("travelling_phase_velocity_matched"), "+.3f"),
                "v travelling (mean flight)": _fmt(r.get("travelling_phase_velocity_effective"), "+.3f"),
                "v linear": _fmt(r.get("linear_phase_velocity"), "+.3f"),
                "direction": {-1: "upwind", 1: "downwind"}.get(int(r["direction"]), "—"),
            }
        )
    return out


def comparison_figure(ds):
    """Lattice drift against the continuum travelling ripple's, and lattice wavelengths against J."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11.0, 4.4), layout="constrained")
    ax_v, ax_l = fig.subplots(1, 2)
    points = _points(ds)
    rows = [r for r in points if r["rippled"] == 1]
    jumps = list(dict.fromkeys(str(r.get("jump", "split")) for r in points))
    L0s = sorted({r.get("L0") for r in points})
    markers = dict(zip(L0s, "osD^v<>", strict=False))
    colours = {j: f"C{i}" for i, j in enumerate(jumps)}
    big = max((r.get("amplitude", 1.0) for r in rows), default=1.0)
    offsets = {j: (i - (len(jumps) - 1) / 2) * 0.03 for i, j in enumerate(jumps)}
    for r in rows:
        j = str(r.get("jump", "split"))
        style = {"marker": markers[r.get("L0")], "color": colours[j]}
        style["mfc"] = colours[j] if r.get("amplitude", 1.0) == big else "none"
        v, err = r["drift_velocity_continuum"], r["drift_velocity_continuum_error"]
        ax_v.errorbar(r.get("travelling_phase_velocity", math.nan), v, yerr=err, ls="", **style)
        eff = r.get("travelling_phase_velocity_effective", math.nan)
        if eff != r.get("travelling_phase_velocity"):
            ax_v.plot([r.get("travelling_phase_velocity", math.nan), eff], [v, v], color=colours[j], lw=0.6, ls=":")
            ax_v.plot(eff, v, marker="x", color=colours[j], ls="")
        ax_l.plot(r["J"] + offsets[j], r["wavelength_L0"], ls="", **style)
    lim = [min([-2.0] + [r["drift_velocity_continuum"] for r in rows]), 1.0]
    ax_v.plot(lim, lim, color="0.5", lw=0.8, label="lattice = continuum")
    ax_v.axhline(0.0, color="0.8", lw=0.8)
    ax_v.axvline(0.0, color="0.8", lw=0.8)
    for j in jumps:
        ax_v.plot([], [], "o", color=colours[j], label=f"lattice, {j}")
    ax_v.plot([], [], "x", color="0.3", ls="", label="floor: ripple for the mean flight L0 - 1/2")
    ax_v.set_xlabel("continuum travelling ripple at the run's J and k  [D_c/L0]")
    ax_v.set_ylabel("lattice drift velocity, < 0 upwind  [D_c/L0]")
    ax_v.set_title("drift (open markers: small initial rms)", fontsize=9)
    ax_v.legend(fontsize=7)
    for J in sorted({r["J"] for r in points}):
        lam = next(r.get("linear_wavelength_max", math.nan) for r in points if r["J"] == J)
        ax_l.plot([J - 0.06, J + 0.06], [lam, lam], color="k", lw=1.5)
    ax_l.plot([], [], color="k", lw=1.5, label="continuum, fastest linear mode")
    for L0 in L0s:
        ax_l.plot([], [], markers[L0], color="0.4", mfc="none", label=f"L0 = {L0:g}")
    ax_l.set_xlabel("J, mapped from q b L0 / D_c  [dimensionless]")
    ax_l.set_ylabel("wavelength  [L0]")
    ax_l.set_title("wavelength", fontsize=9)
    ax_l.legend(fontsize=7)
    return fig


def travelling_convergence(
    J: float = 5.5,
    wavelength: float = 1.43,
    L0: tuple[float, ...] = (10.5, 20.5, 40.5),
    *,
    b: float = 2.0,
    D: float = 0.8,
    ripples: int = 70,
    time_units: float = 30.0,
    amplitude: float = 0.2,
):
    """Single-wave-number lattice ripples against KBH's travelling ripple at exactly that k, as L0 grows.

    A 1D bed of ``ripples`` wavelengths of about ``wavelength`` L0 (rounded so
    that the period holds whole ripples) starts as a sinusoid of rms
    ``amplitude`` (lattice units) and runs ``time_units`` L0²/D_c at the mapped
    flux ``J``; its drift and rms are set beside the continuum travelling
    ripple at the same J and k (``saltation.travelling.travelling_ripple``).
    Here the wave number is fixed by the period, so the comparison has no
    wavelength-selection scatter: it isolates the lattice's own error.

    Returns
    -------
    xarray.Dataset
        Dim ``L0``: ``K`` (1/L0), lattice and travelling ``velocity`` (D_c/L0)
        and ``rms`` (L0/b), and their relative differences.
    """
    import xarray as xr

    import saltation as st

    from ..travelling import travelling_ripple
    from ._linear import creep_diffusivity
    from ._run import run_lattice

    Dc = creep_diffusivity(D, 1)
    rows: dict[str, list[float]] = {k: [] for k in ("K", "size", "v_lattice", "v_error", "v_travelling",
                                                    "rms_lattice", "rms_travelling")}  # fmt: skip
    for L in L0:
        size = round(ripples * wavelength * L)
        K = 2 * np.pi * ripples * L / size
        q = J * Dc / (b * L)
        x = np.arange(size)
        bed = amplitude * np.sqrt(2.0) * np.cos(2 * np.pi * ripples * x / size)
        r = run_lattice(bed=bed, L0=L, b=b, q=q, D=D, steps=int(np.ceil(time_units * L**2 / Dc)), samples=200)
        v, err = r.mean_drift_velocity
        ripple = travelling_ripple(st.NishimoriOuchi(J), K, tol=1e-8)
        c = np.asarray(ripple.coefficients)
        rows["K"].append(K)
        rows["size"].append(size)
        rows["v_lattice"].append(v * L / Dc)
        rows["v_error"].append(err * L / Dc)
        rows["v_travelling"].append(float(ripple.diagnostics["phase_velocity"]))
        rows["rms_lattice"].append(r.rms[-1] * b / L)
        rows["rms_travelling"].append(float(np.sqrt(2.0 * np.sum(np.abs(c[1:]) ** 2))))
    a = {k: np.asarray(v) for k, v in rows.items()}
    unit = {"units": "1"}
    ds = xr.Dataset(
        {
            "K": ("L0", a["K"], {"long_name": "wave number of the ripples", **unit, "scale": "1/L0"}),
            "size": ("L0", a["size"], {"long_name": "sites of the bed", **unit, "scale": "cells"}),
            "v_lattice": ("L0", a["v_lattice"], {"long_name": "lattice drift velocity", **unit, "scale": "D_c/L0"}),
            "v_lattice_error": ("L0", a["v_error"], {"long_name": "its standard error", **unit, "scale": "D_c/L0"}),
            "v_travelling": (
                "L0",
                a["v_travelling"],
                {"long_name": "KBH travelling-ripple velocity", **unit, "scale": "D_c/L0"},
            ),
            "rms_lattice": ("L0", a["rms_lattice"], {"long_name": "lattice rms height", **unit, "scale": "L0/b"}),
            "rms_travelling": (
                "L0",
                a["rms_travelling"],
                {"long_name": "travelling-ripple rms height", **unit, "scale": "L0/b"},
            ),
            "v_relative_difference": (
                "L0",
                a["v_lattice"] / a["v_travelling"] - 1,
                {"long_name": "lattice / travelling velocity - 1", **unit},
            ),
            "rms_relative_difference": (
                "L0",
                a["rms_lattice"] / a["rms_travelling"] - 1,
                {"long_name": "lattice / travelling rms - 1", **unit},
            ),
        },
        coords={"L0": ("L0", np.asarray(L0, dtype=float), {"long_name": "flight length", **unit, "scale": "cells"})},
    )
    ds.attrs.update(J=J, b=b, D=D, ripples=ripples)
    return ds
