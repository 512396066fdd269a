"""CF metadata of every quantity saltation writes: long names, units, scales, axes, flags.

The model is dimensionless [KBH eqs. 7–9]: lengths in units of the saltation
length L0, heights in L0/b, times in L0²/D, velocities in D/L0. None of these
is a UDUNITS unit, so every such variable has ``units = "1"``, a long name that
states the unit it is measured in (``"bed height h / (L0/b)"``, which is what
``ds.h.plot()`` puts on its axis) and an attribute ``scale`` with that unit
alone (``"L0/b"``), from which :func:`saltation.io.to_physical` converts the
file to metres and seconds. Radians and seconds are real units. Yes/no
quantities are stored as integer flags with ``flag_values`` / ``flag_meanings``
(-1: not computed). Coordinates along the wind, across it and in time carry
``axis`` (X, Y, T), so that cf-xarray finds them (``ds.cf["X"]``); a time in
seconds also carries the CF standard name ``time``. No other CF standard name
applies to the model's quantities (a bed height about the mean bed, a position
in a local frame without map projection), so none is set.

:func:`annotate` gives every variable and coordinate of a dataset its
attributes, from its name: ``<task>_<quantity>`` (sweeps) or ``<quantity>``;
every file saltation writes passes through it.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import xarray as xr

__all__ = ["QUANTITIES", "FLAGS", "TASK_NAMES", "AXES", "annotate", "describe", "scaled_name", "physical_scale"]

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
    "x": ("position x along the wind", "1", "L0"),
    "y": ("position y across the wind", "1", "L0"),
    "time": ("time", "1", "L0^2/D"),
    "snapshot_time": ("time of the stored profile", "1", "L0^2/D"),
    "h": ("bed height h", "1", "L0/b"),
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
    "first_slip_time": ("time of the first phase slip", "1", "L0^2/D"),
    "n_slips": ("number of phase slips", "1", None),
    "crests_final": ("number of crests at the end", "1", None),
    "k_final": ("final wave number 2 pi N / length", "1", "1/L0"),
    "measured_growth": ("growth rate of the dominant sideband before the first slip", "1", "D/L0^2"),
    "measured_mu": ("Bloch wave number of the dominant sideband", "1", "1/L0"),
    "bloch_growth": ("leading Floquet-Bloch growth rate over the domain's Bloch wave numbers", "1", "D/L0^2"),
    "bloch_mu": ("domain Bloch wave number of the leading growth rate", "1", "1/L0"),
    "bloch_growth_continuum": ("leading Floquet-Bloch growth rate over the Brillouin zone", "1", "D/L0^2"),
    "growth_error": ("relative difference of measured and Bloch sideband growth", "1", None),
}

#: Yes/no quantities: stored as int8 with -1 where not computed.
FLAGS: dict[str, tuple[str, str]] = {
    "folded": ("the landing map folded during the run", "not_computed not_folded folded"),
    "converged": ("the run reached a steady state or the flat bed", "not_computed not_converged converged"),
    "stable": ("the ripple is Floquet-Bloch stable", "not_computed unstable stable"),
    "exists": ("the weakly nonlinear ripple exists (M^2 > 0)", "not_computed absent exists"),
    "slipped": ("a phase slip happened", "not_computed no_slip slipped"),
    "inside_band": ("the initial wave number lies inside the exact Eckhaus band", "not_computed outside inside"),
    "k_final_in_band": ("the final wave number lies inside the exact Eckhaus band", "not_computed outside inside"),
    "agrees": (
        "slipped exactly when outside the band, and ended inside it",
        "not_computed disagrees agrees",
    ),
}

#: Where the values of a sweep variable ``<task>_<quantity>`` come from.
TASK_NAMES = {
    "linear": "linear stability of the flat bed [KBH Sec. III]",
    "theory": "weakly nonlinear prediction [KBH eqs. 38-42, 49-53]",
    "series": "the program's weakly nonlinear expansion [KBH eqs. 38-42, 49-53]",
    "travelling": "travelling ripple of the full model (Newton)",
    "simulate": "time integration to steady state",
    "eckhaus": "Bloch stability of travelling ripples",
    "dynamics": "Eckhaus test by simulation of a uniform train (saltation.dynamics)",
}

#: Coordinates that are CF axes, by name.
AXES = {"x": "X", "y": "Y", "time": "T", "snapshot_time": "T"}
#: Units of time (UDUNITS) under which a T axis carries the CF standard name ``time``.
_TIME_UNITS = {"s", "second", "seconds", "min", "minute", "minutes", "h", "hour", "hours"}
#: ``scale`` values that say what kind of pure number a variable is, not a unit: not put in the long name.
_COUNT_SCALES = {"count", "fraction"}


def scaled_name(long_name: str, scale: str | None) -> str:
    """``long_name`` with the unit it is measured in: ``"bed height h / (L0/b)"``, ``"x / L0"``.

    A single-word scale stands alone, others in parentheses; a name that already
    states the scale, or a scale in :data:`_COUNT_SCALES`, is returned as it is.
    """
    if not scale or scale in _COUNT_SCALES:
        return long_name
    suffix = f" / {scale}" if scale.isalnum() else f" / ({scale})"
    if suffix in long_name:
        return long_name
    return long_name + suffix


def describe(name: str) -> dict[str, Any] | None:
    """The CF attributes of a quantity called ``name`` (``<task>_<quantity>`` or ``<quantity>``), or None."""
    task, _, rest = name.partition("_")
    for key, source in ((name, None), (rest, TASK_NAMES.get(task))):
        if key in QUANTITIES:
            long_name, units, scale = QUANTITIES[key]
            long_name = scaled_name(long_name, scale)
            attrs: dict[str, Any] = {"long_name": long_name if source is None else f"{long_name}: {source}"}
            attrs["units"] = units
            if scale is not None:
                attrs["scale"] = scale
            if name in AXES:
                attrs["axis"] = AXES[name]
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
    """``ds`` with CF attributes on every variable and coordinate; flags become int8. Returns ``ds`` (changed in place).

    Known quantities get their attributes from :func:`describe` (not those
    converted to SI units, which carry ``model_scale``); attributes already set
    are kept (a caller's ``long_name`` wins). Then every variable,
    whoever described it, is finished the same way: a ``scale`` is stated in the
    long name (:func:`scaled_name`), text variables get ``units = "1"``, the
    coordinates ``x``, ``y``, ``time``, ``snapshot_time`` get their CF ``axis``
    and a T axis in a unit of time the standard name ``time``. Annotating twice
    changes nothing.
    """
    for name in list(ds.variables):
        attrs = describe(str(name))
        if attrs is not None and "model_scale" not in ds.variables[name].attrs:  # not one converted to SI
            var = ds.variables[name]
            if "flag_meanings" in attrs and var.dtype.kind == "f":
                ds[name] = (var.dims, _flag_array(var.values), dict(var.attrs))
            for key, value in attrs.items():
                ds.variables[name].attrs.setdefault(key, value)
        var = ds.variables[name]
        a = var.attrs
        if "long_name" in a and isinstance(a.get("scale"), str):
            a["long_name"] = scaled_name(str(a["long_name"]), a["scale"])
        if var.dtype.kind in "OUS":
            a.setdefault("units", "1")  # text (a name, a message): a pure label, no unit
        if name in AXES and var.dims == (name,):
            a.setdefault("axis", AXES[str(name)])
        if a.get("axis") == "T" and a.get("units") in _TIME_UNITS:
            a.setdefault("standard_name", "time")
    return ds


#: UDUNITS names of the base units of :func:`physical_scale`: metre, second.
_SI_UNITS = ("m", "s")
_SCALE_FACTOR = re.compile(r"^\((?P<inner>[^()]+)\)(?:\^(?P<power>-?\d+))?$|^(?P<plain>[^()]+)$")
_SCALE_TERM = re.compile(r"^(?P<base>L0|b|D|1)(?:\^(?P<power>-?\d+))?$")


def _scale_exponents(scale: str) -> tuple[int, int, int]:
    """Exponents of (L0, b, D) in a scale such as ``"D/L0^2 (b/L0)^2"``; ValueError if it is not one."""
    exps = {"L0": 0, "b": 0, "D": 0}
    for factor in scale.split():
        m = _SCALE_FACTOR.match(factor)
        if m is None:
            raise ValueError(f"scale {scale!r} is not a product of powers of L0, b and D")
        inner = m["inner"] if m["inner"] is not None else m["plain"]
        outer = int(m["power"]) if m["power"] else 1
        for i, term in enumerate(inner.split("/")):
            t = _SCALE_TERM.match(term)
            if t is None:
                raise ValueError(f"scale {scale!r} is not a product of powers of L0, b and D")
            if t["base"] != "1":
                sign = 1 if i == 0 else -1
                exps[t["base"]] += sign * outer * (int(t["power"]) if t["power"] else 1)
    return exps["L0"], exps["b"], exps["D"]


def physical_scale(scale: str, L0: float, b: float, D: float) -> tuple[float, str]:
    """The value in SI units of one unit ``scale`` of the model, and the UDUNITS string of that unit.

    Parameters
    ----------
    scale : str
        A ``scale`` attribute: a product of powers of L0, b and D (``"L0/b"``,
        ``"L0^2/D"``, ``"D/L0^2 (b/L0)^2"``).
    L0 : float
        Flight length [m].
    b : float
        Height sensitivity of the flight length (a pure number).
    D : float
        Creep coefficient [m² s⁻¹].

    Returns
    -------
    factor, units : float, str
        ``L0^p b^q D^r`` and its unit, ``m^(p + 2r) s^(-r)`` (``"1"`` if none).

    Raises
    ------
    ValueError
        If ``scale`` is not such a product (lattice cells, counts).
    """
    p, q, r = _scale_exponents(scale)
    factor = float(L0) ** p * float(b) ** q * float(D) ** r
    powers = [(unit, n) for unit, n in zip(_SI_UNITS, (p + 2 * r, -r), strict=True) if n]
    units = " ".join(unit if n == 1 else f"{unit}{n}" for unit, n in powers) or "1"
    return factor, units
