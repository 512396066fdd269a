"""Figures 2–6 of the paper, redrawn from a sweep dataset [KBH Sec. V, Appendix].

Data points are the steady states of a sweep (``simulate_*`` variables: time
integration; ``travelling_*``: the travelling-ripple solver, open markers). The
curves are the program's own weakly nonlinear expansions, eqs. (38)–(42) for the
Nishimori–Ouchi relation and (49)–(53) for the symmetric one, as computed by
:func:`saltation.weakly_nonlinear.series` — no coefficient is typed in.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..models import MODELS
from ._common import axes_or_new, new_figure, save_figure

__all__ = [
    "PAPER_FIGURES",
    "a11_sides",
    "figure6",
    "jk_curves",
    "jk_diagram",
    "paper_figures",
    "plot_a11_sides",
    "plot_jk_diagram",
    "plot_sweep_quantity",
    "save_paper_figures",
    "theory_series",
]

#: Points on each weakly nonlinear curve.
CURVE_POINTS = 200
#: Sources of data points: variable prefix, marker style, legend word.
SOURCES: tuple[tuple[str, dict[str, Any], str], ...] = (
    ("simulate", {"marker": "o", "linestyle": "none", "markersize": 4}, "simulation"),
    ("travelling", {"marker": "s", "linestyle": "none", "markersize": 6, "markerfacecolor": "none"}, "travelling"),
)


def _wrap_near(values: np.ndarray, reference: np.ndarray) -> np.ndarray:
    # Phases (in units of pi) are defined modulo 2: show each one nearest its curve.
    return values - 2.0 * np.round((values - reference) / 2.0)


def _amplitude(s: Any, eps: float, q: np.ndarray) -> np.ndarray:
    # At a band edge M² is zero to round-off, of either sign: the amplitude there is zero.
    m2 = np.array([s.amplitude_squared(eps, qq) for qq in q])
    return eps * np.sqrt(np.clip(m2, 0.0, None))


def _series_of(name: str) -> Callable[[Any, float, np.ndarray], np.ndarray]:
    def f(s: Any, eps: float, q: np.ndarray) -> np.ndarray:
        return np.array([getattr(s, name)(eps, qq) for qq in q])

    return f


#: quantity -> (dataset key, curve from the series, scale of data, y label, title); the equation
#: numbers of the curves come from the law (``SaltationModel.series_equations``).
QUANTITIES: dict[str, tuple[str, Callable, float, str, str]] = {
    "amplitude": ("a1", _amplitude, 1.0, "εM = a₁  [L0/b]", "steady amplitude"),
    "phase_velocity": (
        "phase_velocity",
        _series_of("phase_velocity"),
        1.0,
        "phase velocity v_ph  [D/L0]",
        "propagation speed",
    ),
    "r2": ("r2", _series_of("r2"), 1.0, "R₂ = M₂/M²  [b/L0]", "second harmonic"),
    "r3": ("r3", _series_of("r3"), 1.0, "R₃ = M₃/M³  [(b/L0)²]", "third harmonic"),
    "theta2": (
        "theta2",
        _series_of("theta2_over_pi"),
        1.0 / np.pi,
        "θ₂/π (dimensionless)",
        "phase of the second harmonic",
    ),
    "theta3": (
        "theta3",
        _series_of("theta3_over_pi"),
        1.0 / np.pi,
        "θ₃/π (dimensionless)",
        "phase of the third harmonic",
    ),
}

#: File stem -> quantity, in the paper's numbering.
PAPER_FIGURES = {
    "fig2_amplitude": "amplitude",
    "fig3_phase_velocity": "phase_velocity",
    "fig4a_r2": "r2",
    "fig4b_r3": "r3",
    "fig5a_theta2": "theta2",
    "fig5b_theta3": "theta3",
}


def theory_series(models: tuple[str, ...]) -> dict[str, Any]:
    """The weakly nonlinear expansions of each model (:func:`saltation.weakly_nonlinear.series`)."""
    from ..weakly_nonlinear import series

    return {m: series(m) for m in models}


def plot_sweep_quantity(
    ds: xr.Dataset,
    model: str,
    quantity: str,
    *,
    series: Any = None,
    ax: Axes | None = None,
) -> Axes:
    """One panel of Figures 2–5: a quantity vs k, one colour per J.

    Parameters
    ----------
    ds : xarray.Dataset
        A sweep dataset with ``simulate_*`` and/or ``travelling_*`` variables.
    model : str
        Which relation (a value of ``ds.model``).
    quantity : str
        One of :data:`QUANTITIES` (``amplitude``, ``phase_velocity``, ``r2``, ``r3``, ``theta2``, ``theta3``).
    series : WeaklyNonlinearSeries, optional
        The model's expansions; without it no curves are drawn.
    ax : Axes, optional
    """
    if quantity not in QUANTITIES:
        raise ValueError(f"quantity must be one of {', '.join(map(repr, QUANTITIES))}; got {quantity!r}")
    key, curve, scale, ylabel, title = QUANTITIES[quantity]
    ax = axes_or_new(ax)
    sub = ds.sel(model=model)
    phase = quantity.startswith("theta")
    fluxes = np.asarray(sub.J)
    curves = _theory_curves(sub, model, series, curve) if series is not None else {}
    # A curve that is the same at every J (eqs. 41-42 in k - k_c = eps q) is drawn once, in black.
    shared = len(curves) > 1 and _all_equal([c[1] for c in curves.values()])
    if shared:
        ax.plot(*_union(list(curves.values())), "-", color="k", lw=1.2, label="theory (every J)")
    for j, J in enumerate(fluxes):
        colour = f"C{j % 10}"
        k_pts = np.asarray(sub.wavenumber.sel(J=J))
        ref_line = curves.get(float(J))
        if ref_line is not None and not shared:
            ax.plot(*ref_line, "-", color=colour, lw=1.2, label=f"J = {J:g}  theory")
        for prefix, style, word in SOURCES:
            var = f"{prefix}_{key}"
            if var not in sub:
                continue
            y = np.asarray(sub[var].sel(J=J), dtype=float) * scale
            if phase and ref_line is not None and np.isfinite(ref_line[1]).sum() >= 2:
                ok = np.isfinite(ref_line[1])
                y = _wrap_near(y, np.interp(k_pts, ref_line[0][ok], ref_line[1][ok]))
            ax.plot(k_pts, y, color=colour, label=f"J = {J:g}  {word}", **style)
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel(ylabel)
    eq = MODELS[model].series_equations.get(key) if model in MODELS else None
    where = f" (curves: eq. {eq})" if eq else ""
    ax.set_title(f"{_full_name(model)}: {title}{where}", fontsize="medium")
    _legend(ax, fluxes, bool(curves), shared)
    return ax


def _full_name(model: str) -> str:
    """The relation's full name for titles ("Nishimori–Ouchi relation", "symmetric relation")."""
    label = MODELS[model].label if model in MODELS else model
    return f"{label} relation"


def _all_equal(arrays: list[np.ndarray]) -> bool:
    """Whether the curves agree wherever both are drawn (each is clipped to its own existence band)."""
    first = arrays[0]
    for a in arrays[1:]:
        both = np.isfinite(a) & np.isfinite(first)
        if a.shape != first.shape or not both.any() or not np.allclose(a[both], first[both], rtol=1e-9, atol=1e-12):
            return False
    return True


def _union(curves: list[tuple[np.ndarray, np.ndarray]]) -> tuple[np.ndarray, np.ndarray]:
    """One curve from equal ones: wherever any of them is drawn."""
    y = curves[0][1].copy()
    for _, other in curves[1:]:
        y = np.where(np.isfinite(y), y, other)
    return curves[0][0], y


def _theory_curves(
    sub: xr.Dataset, model: str, series: Any, curve: Callable
) -> dict[float, tuple[np.ndarray, np.ndarray]]:
    """The weakly nonlinear curve at each J, drawn only on its existence band.

    The band is :func:`saltation.weakly_nonlinear._series_band.series_existence_band`'s.

    Every curve is sampled on the same wave numbers (the study's points plus a
    margin, with every band edge added), so that curves that agree at every J can
    be recognised and drawn once.
    """
    from ..weakly_nonlinear._series_band import series_existence_band

    k_all = np.asarray(sub.wavenumber)
    k_lo, k_hi = float(np.nanmin(k_all)), float(np.nanmax(k_all))
    pad = 0.1 * (k_hi - k_lo) if k_hi > k_lo else 0.01
    bands = {float(J): series_existence_band(series, model, float(J)) for J in np.asarray(sub.J)}
    edges = [e for band in bands.values() if band is not None for e in band if k_lo - pad <= e <= k_hi + pad]
    kk = np.unique(np.concatenate([np.linspace(k_lo - pad, k_hi + pad, CURVE_POINTS), edges]))
    out = {}
    for J, band in bands.items():
        if band is None:
            continue
        eps = float(np.sqrt(J - series.J_c))
        inside = (kk >= band[0]) & (kk <= band[1])
        yy = np.full(kk.shape, np.nan)
        yy[inside] = np.asarray(curve(series, eps, (kk[inside] - series.k_c) / eps), dtype=float)
        out[J] = (kk, yy)
    return out


def _legend(ax: Axes, fluxes: np.ndarray, curves: bool, shared: bool = False) -> None:
    """One entry per J (its colour), one per kind of point and one for the theory, outside the data."""
    from matplotlib.lines import Line2D

    line = curves and not shared
    handles = [Line2D([], [], color=f"C{j % 10}", lw=1.2 if line else 0, marker="" if line else "o")
               for j in range(fluxes.size)]  # fmt: skip
    labels = [f"J = {J:g}" for J in fluxes]
    for _prefix, style, word in SOURCES:
        handles.append(Line2D([], [], color="0.3", **style))
        labels.append(word)
    if curves:
        handles.append(Line2D([], [], color="k" if shared else "0.3", lw=1.2))
        labels.append("weakly nonlinear (same at every J)" if shared else "weakly nonlinear")
    # Below the axes, so that no entry hides a point.
    ax.legend(
        handles, labels, fontsize="x-small", ncol=3, loc="upper center", bbox_to_anchor=(0.5, -0.16), frameon=False
    )


def paper_figures(ds: xr.Dataset, *, series: Mapping[str, Any] | None = None) -> dict[str, Figure]:
    """Figures 2, 3, 4a, 4b, 5a, 5b: one panel per model of ``ds``.

    Parameters
    ----------
    ds : xarray.Dataset
        Sweep dataset (see :func:`saltation.reproduce.reproduce`).
    series : mapping model -> WeaklyNonlinearSeries, optional
        Expansions for the curves; computed if not given.
    """
    models = tuple(str(m) for m in np.asarray(ds.model))
    series = theory_series(models) if series is None else series
    out = {}
    for stem, quantity in PAPER_FIGURES.items():
        fig, axes = new_figure(1, len(models), height=4.8)
        for ax, m in zip(axes[0], models, strict=True):
            plot_sweep_quantity(ds, m, quantity, series=series.get(m), ax=ax)
        fig.suptitle(f"Figure {stem[3:].split('_')[0]}: {QUANTITIES[quantity][4]} vs k")
        out[stem] = fig
    return out


def plot_a11_sides(sides: Mapping[str, np.ndarray], *, title: str = "", ax: Axes | None = None) -> Axes:
    """Figure 6: the left and right sides of eq. (A-11) against X.

    Parameters
    ----------
    sides : mapping
        ``X``, ``left``, ``right`` arrays (from
        ``appendix_a11_sides``); optional
        ``symmetry_axis`` (the X about which both sides are symmetric) and
        ``stability_point`` (:math:`X = -\\Sigma_-/\\alpha`) are marked.
    """
    ax = axes_or_new(ax)
    x = np.asarray(sides["X"], dtype=float)
    ax.plot(x, np.asarray(sides["left"], dtype=float), "-", color="C0", label="left side of (A-11)")
    ax.plot(x, np.asarray(sides["right"], dtype=float), "-", color="C3", label="right side of (A-11)")
    for key, style, word in (("symmetry_axis", ":", "symmetry axis"), ("stability_point", "--", "X = −Σ₋/α")):
        if key in sides and np.isfinite(sides[key]):
            ax.axvline(float(sides[key]), ls=style, color="0.4", lw=0.9, label=word)
    finite = np.concatenate([np.asarray(sides[s], dtype=float) for s in ("left", "right")])
    finite = finite[np.isfinite(finite)]
    if finite.size:
        lo, hi = np.percentile(finite, [2, 98])
        ax.set_ylim(lo - 0.1 * (hi - lo), hi + 0.1 * (hi - lo))
    ax.set_xlabel("X = Re Z (dimensionless)")
    ax.set_ylabel("sides of eq. (A-11) (dimensionless)")
    if title:
        ax.set_title(title, fontsize="medium")
    # Below the axes: inside, it covered the right side where it dives to its pole.
    ax.legend(fontsize="small", ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    return ax


def save_paper_figures(figures: Mapping[str, Figure], directory: str | Path) -> list[Path]:
    """Write every figure as ``<stem>.png`` and ``<stem>.pdf`` into ``directory``."""
    directory = Path(directory)
    paths = []
    for stem, fig in figures.items():
        for suffix in ("png", "pdf"):
            paths.append(save_figure(fig, directory / f"{stem}.{suffix}"))
    return paths


#: Figure 6 is drawn for the ripple q = A11_Q q0 and the sideband q' = A11_QPRIME q0.
A11_Q, A11_QPRIME = 0.5, 0.5


def a11_sides(model: str, *, q_fraction: float = A11_Q, qprime_fraction: float = A11_QPRIME) -> dict[str, Any]:
    """Both sides of eq. (A-11) over X for one ripple and sideband, as printed [KBH eqs. A-4, A-11].

    The ripple has :math:`q = ` ``q_fraction`` :math:`q_0` and the leading-order
    amplitude :math:`M^2 = M^2(0)(1 - q^2/q_0^2)`; the sideband has
    :math:`q' = ` ``qprime_fraction`` :math:`q_0`.
    """
    from ..weakly_nonlinear import appendix_constants
    from ..weakly_nonlinear._appendix import appendix_a4, appendix_a11_sides

    c = appendix_constants(model)
    q, qp = q_fraction * c.q0, qprime_fraction * c.q0
    m2 = c.amplitude_squared_q0 * (1.0 - q_fraction**2)
    sp_, sm_, alpha_, omega_ = appendix_a4(c, q, qp, m2)
    sp, sm, alpha = float(np.ravel(sp_)[0]), float(np.ravel(sm_)[0]), float(alpha_)
    omega = float(np.ravel(omega_)[0])
    axis = (sp - sm) / (2.0 * alpha)
    stab = -sm / alpha
    # Wide enough for the stability point and both roots of the left side.
    roots = np.sqrt((sp - sm) ** 2 + 4.0 * alpha**2) / (2.0 * alpha)
    half = 1.5 * max(abs(stab - axis), float(roots))
    x = np.linspace(axis - half, axis + half, 801)
    left, right = appendix_a11_sides(x, sp, sm, alpha, omega)
    return {
        "X": x, "left": left, "right": right, "symmetry_axis": axis, "stability_point": stab,
        "sigma_plus": sp, "sigma_minus": sm, "alpha": alpha, "omega": omega, "M2": m2, "q": q, "qprime": qp,
    }  # fmt: skip


def figure6(models: tuple[str, ...], sides: Mapping[str, Mapping[str, Any]] | None = None) -> Figure:
    """Figure 6: the two sides of eq. (A-11), one panel per relation.

    ``sides``: :func:`a11_sides` of each model, computed already (default: computed here).
    """
    fig, axes = new_figure(1, len(models))
    for ax, m in zip(axes[0], models, strict=True):
        data = sides[m] if sides is not None else a11_sides(m)
        title = f"{_full_name(m)}: q = {A11_Q:g} q0, q' = {A11_QPRIME:g} q0"
        plot_a11_sides(
            {key: np.asarray(v) if isinstance(v, list) else v for key, v in data.items()}, title=title, ax=ax
        )
    fig.suptitle("Figure 6: the two sides of eq. (A-11)")
    return fig


def jk_curves(model: str, fluxes: Any, wavenumbers: Any) -> dict[str, Any]:
    """What :func:`plot_jk_diagram` draws beside the data, computed: the neutral curve and the weakly nonlinear
    Eckhaus bands (the Appendix's as printed and the rederived one) up to a quarter above the top flux.

    ``fluxes``: the sweep's J; ``wavenumbers``: its k (any shape) of this model. Returns
    ``{"J_c", "j_top", "k", "neutral", "J", "printed", "rederived"}`` (bands as (n_J, 2) arrays, NaN where none).
    """
    from .. import linear as lin

    crit = lin.critical_point(model)
    fluxes = np.asarray(fluxes, dtype=float)
    j_top = float(fluxes.max()) + 0.25 * (float(fluxes.max()) - crit.J_c)
    kw = np.asarray(wavenumbers, dtype=float)
    span = float(np.nanmax(kw) - np.nanmin(kw))
    k = np.linspace(float(np.nanmin(kw)) - 0.3 * span, float(np.nanmax(kw)) + 0.3 * span, 400)
    jj = np.linspace(crit.J_c, j_top, 120)
    out: dict[str, Any] = {
        "J_c": float(crit.J_c),
        "j_top": j_top,
        "k": k,
        "neutral": lin.neutral_flux(model, k),
        "J": jj,
    }
    try:
        from ..weakly_nonlinear import eckhaus_printed, eckhaus_rederived

        for name, eck in (("printed", eckhaus_printed(model)), ("rederived", eckhaus_rederived(model))):
            out[name] = np.array([eck.eckhaus_band(float(J)) for J in jj])
    except ImportError:  # pragma: no cover - theory module absent
        pass
    return out


def plot_jk_diagram(
    ds: xr.Dataset,
    model: str,
    eckhaus: xr.Dataset | None = None,
    *,
    ax: Axes | None = None,
    curves: Mapping[str, Any] | None = None,
) -> Axes:
    """J–k plane of one relation: neutral curve, Eckhaus boundaries and the sweep's points.

    The weakly nonlinear boundaries are the Appendix's as printed
    (:func:`saltation.weakly_nonlinear.eckhaus_printed`) and the program's own
    sideband analysis (:func:`~saltation.weakly_nonlinear.eckhaus_rederived`); the
    exact one is the band of Bloch-stable travelling ripples (``eckhaus`` dataset).
    ``curves``: :func:`jk_curves` of this model, computed already (default: computed here).
    """
    ax = axes_or_new(ax)
    fluxes = np.asarray(ds.J, dtype=float)
    kw = np.asarray(ds.wavenumber.sel(model=model))
    c = curves if curves is not None else jk_curves(model, fluxes, kw)
    J_c, j_top = float(c["J_c"]), float(c["j_top"])
    k, jn, jj = np.asarray(c["k"], dtype=float), np.asarray(c["neutral"], dtype=float), np.asarray(c["J"], dtype=float)
    ax.plot(k, np.where(jn < 1.5 * j_top, jn, np.nan), "-", color="k", lw=1.3, label="neutral curve σ = 0")
    for name, style, word in (
        ("printed", "--", "Eckhaus, Appendix as printed"),
        ("rederived", "-.", "Eckhaus, weakly nonlinear (rederived)"),
    ):
        band = np.asarray(c.get(name, np.full((jj.size, 2), np.nan)), dtype=float)
        if np.isfinite(band).any():
            ax.plot(band[:, 0], jj, style, color="C0" if style == "--" else "C2", label=word)
            ax.plot(band[:, 1], jj, style, color="C0" if style == "--" else "C2")
    if eckhaus is not None and model in np.asarray(eckhaus.model):
        e = eckhaus.sel(model=model)
        ax.plot(np.asarray(e.eckhaus_k_low), fluxes, "o-", color="C3", ms=4, label="Eckhaus, exact (Bloch)")
        ax.plot(np.asarray(e.eckhaus_k_high), fluxes, "o-", color="C3", ms=4)
    for J, row in zip(fluxes, kw, strict=True):
        ax.plot(row, np.full(row.shape, J), "|", color="0.45", ms=6)
    ax.plot([], [], "|", color="0.45", label="sweep points")
    ax.set_ylim(J_c - 0.05 * (j_top - J_c), j_top)
    ax.set_xlim(k[0], k[-1])
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("flux J (dimensionless)")
    ax.set_title(f"{_full_name(model)}: stability diagram", fontsize="medium")
    # Below the axes: inside, the legend covered the curves at the top flux.
    ax.legend(fontsize="x-small", ncol=2, loc="upper center", bbox_to_anchor=(0.5, -0.14), frameon=False)
    return ax


def jk_diagram(
    ds: xr.Dataset, eckhaus: xr.Dataset | None = None, curves: Mapping[str, Mapping[str, Any]] | None = None
) -> Figure:
    """The J–k stability diagram with the Eckhaus boundaries, one panel per relation.

    ``curves``: :func:`jk_curves` of each model, computed already (default: computed here).
    """
    models = tuple(str(m) for m in np.asarray(ds.model))
    fig, axes = new_figure(1, len(models), height=4.8)
    for ax, m in zip(axes[0], models, strict=True):
        plot_jk_diagram(ds, m, eckhaus, ax=ax, curves=None if curves is None else curves[m])
    fig.suptitle("Ripples: flat bed unstable above the neutral curve, ripples stable inside the Eckhaus band")
    return fig
