"""CF metadata of every quantity saltation writes: long names, units, scales, flags.

The model is dimensionless [KBH eqs. 7–9]: lengths in units of the saltation
length L0, heights in L0/b, times in L0²/D, velocities in D/L0. None of these
is a UDUNITS unit, so every such variable has ``units = "1"`` and an attribute
``scale`` naming the unit it is measured in (``"L0/b"``); radians and seconds
are real units. Yes/no quantities are stored as integer flags with
``flag_values`` / ``flag_meanings`` (-1: not computed).

:func:`annotate` gives every variable and coordinate of a dataset its
attributes, from its name: ``<task>_<quantity>`` (sweeps) or ``<quantity>``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["QUANTITIES", "FLAGS", "TASK_NAMES", "annotate", "describe"]

#: quantity -> (long name, units, scale or None). Scales are the model's units [KBH Sec. II].
QUANTITIES: dict[str, tuple[str, str, str | None]] = {
    "a1": ("amplitude a1 of the fundamental harmonic", "1", "L0/b"),
    "r2": ("second-harmonic ratio M2/M^2 = a2/a1^2", "1", "b/L0"),
    "r3": ("third-harmonic ratio M3/M^3 = a3/a1^3", "1", "(b/L0)^2"),
    "theta2": ("phase theta2 of the second harmonic", "radian", None),
    "theta3": ("phase theta3 of the third harmonic", "radian", None),
    "phase": ("unwrapped phase phi of the fundamental", "radian", None),
    "phase_velocity": ("phase velocity v of the ripple (positive downwind)", "1", "D/L0"),
    "group_velocity": ("group velocity", "1", "D/L0"),
    "mean_height": ("mean height h0", "1", "L0/b"),
    "sigma": ("linear growth rate sigma of the flat bed", "1", "D/L0^2"),
    "omega": ("linear frequency omega of the flat bed", "1", "D/L0^2"),
    "landau": ("Landau coefficient of the amplitude equation", "1", "D/L0^2 (b/L0)^2"),
    "t_end": ("time reached", "1", "L0^2/D"),
    "steps": ("time steps taken", "1", None),
    "iterations": ("Newton iterations", "1", None),
    "residual": ("max-norm residual of the travelling-wave equation", "1", "L0/b D/L0^2"),
    "max_growth": ("largest Floquet-Bloch growth rate", "1", "D/L0^2"),
    "mu_max": ("Bloch wave number of the largest growth rate", "1", "1/L0"),
    "min_landing_slope": ("smallest slope dT/dxi of the landing map (< 0: folded)", "1", None),
    "k_low": ("lower edge of the band of Bloch-stable ripples (exact Eckhaus boundary)", "1", "1/L0"),
    "k_high": ("upper edge of the band of Bloch-stable ripples (exact Eckhaus boundary)", "1", "1/L0"),
    "elapsed": ("wall-clock time of the point (all tasks)", "s", None),
    "wall_time": ("wall-clock time", "s", None),
    "J": ("dimensionless saltation flux J = A b L0 N / D", "1", None),
    "k": ("wave number k", "1", "1/L0"),
    "wavenumber": ("wave number k", "1", "1/L0"),
    "band_fraction": ("position across the unstable band (fraction of its width from k_low)", "1", None),
    "eps": ("expansion parameter epsilon = sqrt(J - J_c)", "1", None),
    "q": ("scaled wave-number offset q = (k - k_c)/epsilon", "1", "1/L0"),
    "x": ("position along the wind", "1", "L0"),
    "time": ("time", "1", "L0^2/D"),
    "snapshot_time": ("time of the stored profile", "1", "L0^2/D"),
    "h": ("bed height h(x, t)", "1", "L0/b"),
    "mode": ("Fourier mode index m (wave number 2 pi m / length)", "1", None),
    "point": ("index of the point along the branch", "1", None),
    "mu": ("Bloch wave number mu", "1", "1/L0"),
    "growth": ("largest Floquet-Bloch growth rate at mu", "1", "D/L0^2"),
    "final_real": ("real part of the final Fourier coefficients c_m (normalised rfft)", "1", "L0/b"),
    "final_imag": ("imaginary part of the final Fourier coefficients c_m (normalised rfft)", "1", "L0/b"),
    "coefficients_real": ("real part of the Fourier coefficients c_m of the ripple", "1", "L0/b"),
    "coefficients_imag": ("imaginary part of the Fourier coefficients c_m of the ripple", "1", "L0/b"),
    "spectrum_real": ("real part of the Floquet-Bloch eigenvalues", "1", "D/L0^2"),
    "spectrum_imag": ("imaginary part of the Floquet-Bloch eigenvalues", "1", "D/L0^2"),
    "eigenvalue": ("index of the eigenvalue, by decreasing real part", "1", None),
}

#: Yes/no quantities: stored as int8 with -1 where not computed.
FLAGS: dict[str, tuple[str, str]] = {
    "folded": ("the landing map folded during the run", "not_computed not_folded folded"),
    "converged": ("the run reached a steady state or the flat bed", "not_computed not_converged converged"),
    "stable": ("the ripple is Floquet-Bloch stable", "not_computed unstable stable"),
    "exists": ("the weakly nonlinear ripple exists (M^2 > 0)", "not_computed absent exists"),
}

#: Where the values of a sweep variable ``<task>_<quantity>`` come from.
TASK_NAMES = {
    "linear": "linear stability of the flat bed [KBH Sec. III]",
    "theory": "weakly nonlinear prediction [KBH eqs. 38-42, 49-53]",
    "series": "the program's weakly nonlinear expansion [KBH eqs. 38-42, 49-53]",
    "travelling": "travelling ripple of the full model (Newton)",
    "simulate": "time integration to steady state",
    "eckhaus": "Bloch stability of travelling ripples",
}

#: Names that are CF axes.
_AXES = {"x": "X", "time": "T", "snapshot_time": "T"}


def describe(name: str) -> dict[str, Any] | None:
    """The CF attributes of a quantity called ``name`` (``<task>_<quantity>`` or ``<quantity>``), or None."""
    task, _, rest = name.partition("_")
    for key, source in ((name, None), (rest, TASK_NAMES.get(task))):
        if key in QUANTITIES:
            long_name, units, scale = QUANTITIES[key]
            attrs: dict[str, Any] = {"long_name": long_name if source is None else f"{long_name}: {source}"}
            attrs["units"] = units
            if scale is not None:
                attrs["scale"] = scale
            if name in _AXES:
                attrs["axis"] = _AXES[name]
            return attrs
        if key in FLAGS:
            long_name, meanings = FLAGS[key]
            return {
                "long_name": long_name if source is None else f"{long_name}: {source}",
                "units": "1",
                "flag_values": np.array([-1, 0, 1], dtype=np.int8),
                "flag_meanings": meanings,
            }
    return None


def _flag_array(values: Any) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    out = np.full(arr.shape, -1, dtype=np.int8)
    ok = np.isfinite(arr)
    out[ok] = (arr[ok] != 0).astype(np.int8)
    return out


def annotate(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with CF attributes on every known variable and coordinate; flags become int8.

    Attributes already set are kept (a caller's ``long_name`` wins).
    """
    for name in list(ds.variables):
        attrs = describe(str(name))
        if attrs is None:
            continue
        var = ds[name]
        if "flag_meanings" in attrs and var.dtype.kind == "f":
            ds[name] = (var.dims, _flag_array(var.values), dict(var.attrs))
            var = ds[name]
        for key, value in attrs.items():
            var.attrs.setdefault(key, value)
    return ds
