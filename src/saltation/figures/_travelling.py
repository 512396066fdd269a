"""Travelling ripples: the J–k diagram with the exact Eckhaus boundary, and profiles along a branch."""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .. import linear as lin
from ..models import SaltationModel, get_model
from ._common import axes_or_new, new_figure

__all__ = ["branch_figure", "plot_branch_profiles", "plot_eckhaus_diagram", "travelling_diagram"]


def _weakly_nonlinear_band(name: str, J: np.ndarray) -> tuple[np.ndarray, np.ndarray] | None:
    """The program's leading-order Eckhaus band, if the weakly nonlinear module is there."""
    try:
        from ..weakly_nonlinear import eckhaus_rederived
    except ImportError:  # pragma: no cover - optional part of the project
        return None
    try:
        e = eckhaus_rederived(name)
    except Exception:  # pragma: no cover - a failure there must not break this figure
        return None
    bands = np.array([e.eckhaus_band(float(j)) for j in J])
    return bands[:, 0], bands[:, 1]


def plot_eckhaus_diagram(
    model: str | SaltationModel,
    J_values: np.ndarray,
    k_low: np.ndarray,
    k_high: np.ndarray,
    *,
    weakly_nonlinear: bool = True,
    ax: Axes | None = None,
) -> Axes:
    """J–k plane: neutral curve (existence band), exact Eckhaus boundary and its WNL prediction.

    Parameters
    ----------
    model : name or SaltationModel
        Saltation relation.
    J_values, k_low, k_high : arrays
        The exact Eckhaus edges, e.g. from :func:`saltation.travelling.eckhaus_curve`.
    weakly_nonlinear : bool
        Also draw the leading-order band of :func:`saltation.weakly_nonlinear.eckhaus_rederived`.
    ax : Axes, optional
    """
    ax = axes_or_new(ax)
    m = model if isinstance(model, SaltationModel) else get_model(model, 1.0)
    J_values = np.asarray(J_values, dtype=float)
    crit = lin.critical_point(m)
    top = float(np.nanmax(J_values)) if J_values.size else 2 * crit.J_c
    half = np.sqrt(2.0 * (top / crit.J_c - 1.0)) * 1.3 + 0.05
    k = np.linspace(crit.k_c - half, crit.k_c + half, 600)
    jn = lin.neutral_flux(m, k)
    ax.plot(k, jn, color="C0", label="neutral curve (existence band above)")
    ax.fill_between(k, jn, top * 1.05, where=np.isfinite(jn) & (jn < top * 1.05), color="C0", alpha=0.08)
    ok = np.isfinite(k_low) & np.isfinite(k_high)
    ax.plot(np.asarray(k_low)[ok], J_values[ok], "-o", color="C3", ms=3, label="Eckhaus boundary (exact, Bloch)")
    ax.plot(np.asarray(k_high)[ok], J_values[ok], "-o", color="C3", ms=3)
    if weakly_nonlinear:
        jj = np.linspace(crit.J_c, top, 200)
        band = _weakly_nonlinear_band(m.name, jj)
        if band is not None:
            ax.plot(band[0], jj, "--", color="C2", label="Eckhaus boundary (weakly nonlinear)")
            ax.plot(band[1], jj, "--", color="C2")
    ax.plot([crit.k_c], [crit.J_c], "k.", ms=8)
    ax.set_xlim(k[0], k[-1])
    ax.set_ylim(0.98 * crit.J_c, top * 1.05)
    ax.set_xlabel("wave number k  [1/L0]")
    ax.set_ylabel("flux J (dimensionless)")
    ax.set_title(f"{m.label}: stable ripples between the red curves")
    ax.legend(fontsize="small", loc="upper center")
    return ax


def travelling_diagram(
    model: str | SaltationModel,
    J_values: np.ndarray | None = None,
    *,
    n_modes: int = 16,
    progress: bool = False,
) -> Figure:
    """Compute the exact Eckhaus boundary over ``J_values`` and draw the J–k diagram."""
    from ..travelling import eckhaus_curve

    m = model if isinstance(model, SaltationModel) else get_model(model, 1.0)
    crit = lin.critical_point(m)
    if J_values is None:
        J_values = crit.J_c * (1.0 + np.array([0.002, 0.01, 0.03, 0.06, 0.1, 0.15]))
    J, lo, hi = eckhaus_curve(m, J_values, n_modes=n_modes, progress=progress)
    fig, axes = new_figure()
    plot_eckhaus_diagram(m, J, lo, hi, ax=axes[0, 0])
    return fig


def plot_branch_profiles(branch, *, n_profiles: int = 6, ax: Axes | None = None) -> Axes:
    """Ripple profiles H over one wavelength (x in units of the wavelength) along a branch."""
    ax = axes_or_new(ax)
    ripples = branch.ripples
    if not ripples:
        return ax
    idx = np.unique(np.linspace(0, len(ripples) - 1, min(n_profiles, len(ripples))).round().astype(int))
    s = np.linspace(0.0, 1.0, 200)
    for j, i in enumerate(idx):
        r = ripples[i]
        label = f"k = {r.k:.3f}, J = {r.J:.3f}"
        if branch.stability is not None:
            label += " (stable)" if branch.stability[i].stable else " (unstable)"
        ax.plot(s, r.profile(s * r.length), color=f"C{j % 10}", label=label)
    ax.set_xlabel("comoving x / wavelength (dimensionless)")
    ax.set_ylabel("H  [L0/b]")
    ax.legend(fontsize="x-small")
    return ax


def branch_figure(branch) -> Figure:
    """a1 and phase velocity along a branch (stable points filled) and profiles."""
    fig, axes = new_figure(1, 3, width=4.5)
    p = branch.parameter
    x = branch.values  # k, J or the law parameter
    if p == "k":
        xlabel = "wave number k  [1/L0]"
    elif p == "J":
        xlabel = "flux J (dimensionless)"
    else:  # a law parameter, in the units its law declares
        spec = getattr(branch.ripples[0].model, "parameters", {}).get(p) if branch.ripples else None
        units = getattr(spec, "units", "1")
        xlabel = f"{p}  [{units}]" if units not in ("1", "") else f"{p} (dimensionless)"
    stable = branch.stable
    for ax, y, name in ((axes[0, 0], branch.a1, "a1  [L0/b]"), (axes[0, 1], branch.phase_velocity, "v  [D/L0]")):
        ax.plot(x, y, "-", color="C0")
        if branch.stability is not None:
            st = stable.astype(bool)
            ax.plot(x[st], y[st], "o", color="C0", ms=3, label="Bloch-stable")
            ax.plot(x[~st], y[~st], "o", mfc="none", color="C3", ms=3, label="unstable")
            ax.legend(fontsize="small")
        ax.set_xlabel(xlabel)
        ax.set_ylabel(name)
    plot_branch_profiles(branch, ax=axes[0, 2])
    fig.suptitle(f"travelling ripples, continuation in {p}: {branch.message}")
    return fig
