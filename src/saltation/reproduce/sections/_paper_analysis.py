"""The paper section's analysis: the quantities compared, the numerics against the expansions.

:data:`ROWS` names the quantities the section compares (:data:`COMPARED`); :func:`numerics` picks the
numerical steady state at each point, :func:`deviation_orders` fits how its distance from the weakly
nonlinear theory grows with ``J - J_c``, and :func:`theory_at_points` / :func:`with_series` set the
expansions (:func:`series_values`, read back by :func:`series_from`) beside the points.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr

__all__ = [
    "COMPARED",
    "PHASES",
    "ROWS",
    "deviation_orders",
    "difference",
    "k_dimension",
    "numerics",
    "series_from",
    "series_values",
    "theory_at_points",
    "with_series",
]

#: Quantities compared between numerics and theory.
COMPARED = ("a1", "phase_velocity", "r2", "theta2", "r3", "theta3")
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


def k_dimension(ds: xr.Dataset) -> str:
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


def difference(a: xr.DataArray, b: xr.DataArray, key: str) -> xr.DataArray:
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
            d = difference(numerics(ds, key), ds[tvar], key).sel(model=m)
            rms = np.sqrt((d**2).mean(k_dimension(ds), skipna=True))
            dev = np.asarray(rms, dtype=float)
            ok = np.isfinite(dev) & (dev > 0) & np.isfinite(x)
            slope = float(np.polyfit(x[ok], np.log(dev[ok]), 1)[0]) if ok.sum() >= 2 else float("nan")
            out[m][key] = {"deviation": dev.tolist(), "slope": slope, "eps_order": 2.0 * slope}
    return out


def theory_at_points(ds: xr.Dataset, series: Mapping[str, Any]) -> xr.Dataset:
    """Add the weakly nonlinear expansions at every point: ``series_<quantity>`` [KBH eqs. 38–42, 49–53].

    ``series`` maps each model of ``ds`` to its :class:`~saltation.weakly_nonlinear.WeaklyNonlinearSeries`.
    Also adds the coordinates ``eps = sqrt(J - J_c)`` and ``q = (k - k_c)/eps`` per relation.
    """
    held = set(np.asarray(ds.model).astype(str))
    fluxes = [float(J) for J in np.asarray(ds.J)]
    out = {
        str(m): series_values(s, fluxes, np.asarray(ds.wavenumber.sel(model=m)).tolist())
        for m, s in series.items()
        if str(m) in held
    }
    return with_series(ds, out)


def series_values(s: Any, fluxes: list[float], wavenumbers: list[list[float]]) -> dict[str, Any]:
    """``eps``, ``q`` and the expansions of ``s`` at the points ``(fluxes[j], wavenumbers[j][n])``."""
    shape = (len(fluxes), len(wavenumbers[0]) if wavenumbers else 0)
    eps, q = np.full(shape, np.nan), np.full(shape, np.nan)
    values = {name: np.full(shape, np.nan) for name in COMPARED}
    for j, J in enumerate(fluxes):
        e = float(np.sqrt(J - s.J_c)) if J > s.J_c else np.nan
        for n, k in enumerate(wavenumbers[j]):
            qq = (k - s.k_c) / e
            eps[j, n], q[j, n] = e, qq
            m2 = s.amplitude_squared(e, qq)
            values["a1"][j, n] = e * np.sqrt(m2) if m2 > 0 else np.nan
            values["phase_velocity"][j, n] = s.phase_velocity(e, qq)
            values["r2"][j, n] = s.r2(e, qq)
            values["r3"][j, n] = s.r3(e, qq)
            values["theta2"][j, n] = np.pi * s.theta2_over_pi(e, qq)
            values["theta3"][j, n] = np.pi * s.theta3_over_pi(e, qq)
    return {"eps": eps, "q": q, "values": values}


def with_series(ds: xr.Dataset, stored: Mapping[str, Mapping[str, Any]]) -> xr.Dataset:
    """``ds`` with the stored expansions at its points: ``series_*`` variables, ``eps`` and ``q`` coordinates."""
    from ..._metadata import annotate

    shape = ds.wavenumber.shape
    eps = np.full(shape, np.nan)
    q = np.full(shape, np.nan)
    out = {name: np.full(shape, np.nan) for name in COMPARED}
    for i, m in enumerate(np.asarray(ds.model).astype(str)):
        if m not in stored:
            continue
        eps[i] = np.asarray(stored[m]["eps"], dtype=float)
        q[i] = np.asarray(stored[m]["q"], dtype=float)
        for name in COMPARED:
            out[name][i] = np.asarray(stored[m]["values"][name], dtype=float)
    dims = tuple(str(d) for d in ds.wavenumber.dims)
    ds = ds.assign_coords(eps=(dims, eps), q=(dims, q))
    for name, values in out.items():
        ds[f"series_{name}"] = (
            dims,
            values,
            {"source": "weakly nonlinear expansion, saltation.weakly_nonlinear.series"},
        )
    annotate(ds)
    return ds


def series_from(value: Mapping[str, Any]) -> Any:
    """The :class:`~saltation.weakly_nonlinear.WeaklyNonlinearSeries` of a stored ``series-<m>`` job."""
    from ...weakly_nonlinear import WeaklyNonlinearSeries
    from ...weakly_nonlinear._series import Series

    s = value["series"]
    terms = {
        name: Series({int(n): np.asarray(c, dtype=float) for n, c in s[name].items()})
        for name in WeaklyNonlinearSeries.names
    }
    return WeaklyNonlinearSeries(model=s["model"], k_c=s["k_c"], J_c=s["J_c"], q0=s["q0"], **terms)
