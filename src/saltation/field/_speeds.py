"""Ripple speeds of every registered law in physical units, beside the field speeds.

:func:`field_comparison` takes every law of :data:`saltation.models.LAWS` (the
paper's relations and every general law, asked only through the registry and
the law objects) and computes

* at each flux of :data:`FIELD_FLUXES` (and the flux a sand preset implies), at
  the law's default parameters (and at each parameter's ``typical`` value where
  the law declares one, as the law spec ``"name:key=value"``) and the
  fastest-growing mode: the travelling
  ripple's phase velocity and its error estimate, the linear phase velocity
  [KBH eq. 14], the weakly nonlinear prediction (near onset only), the growth
  time, all in physical units (:class:`~saltation.field.SandPreset`);
* where the drift changes sign with J at those parameters (the sign change
  of v(J) of the fastest mode's ripple, located on the bracket of two table fluxes);
* for each law parameter and each flux of :data:`SWEEP_FLUXES`: the ripple of
  the fastest mode at the default continued in the parameter towards each end
  of its range by :func:`saltation.travelling.drift_reversal` (the one function
  of a drift reversal: pseudo-arclength continuation, adaptive modes, the
  reversal of v located on the branch and extrapolated in the modes with its
  own error estimate, the linear reversal), reported at a geometric grid of
  values (from 0.2 % of the range), up to where the branch ends (the
  continuation's outcome says why).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._metadata import scaled_name
from .._results import NetCDFResult, plain, status_fields
from .._ripple import ADAPTIVE_START_MODES
from .._sand import FIELD_SPEEDS, FINE_SAND, FieldObservation, SandPreset
from .._status import Outcome
from .._validation import check_integer
from ..continuation._crossing import crossing
from ..models import LAWS, SaltationModel, get_law, law_parameters

__all__ = [
    "FIELD_FLUXES",
    "ORDER_FACTOR",
    "SWEEP_FLUXES",
    "STEP_FRACTIONS",
    "WEAKLY_NONLINEAR_MAX_EPS",
    "FieldComparison",
    "LawSpeed",
    "ParameterSweep",
    "field_comparison",
    "physical_drift",
    "same_speeds",
]

#: Fluxes of the speed table (the flux the sand preset implies is added).
FIELD_FLUXES = (4.7, 4.8, 5.0, 6.0, 7.0)
#: Fluxes of the parameter sweeps: near onset, and 30 % above it where the NO ripple drifts downwind.
SWEEP_FLUXES = (4.8, 6.0)
#: Steps from the default value, as fractions of the parameter's allowed range.
STEP_FRACTIONS = (0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0)
#: The weakly nonlinear prediction is shown only this close to onset, (J - J_c)/J_c.
WEAKLY_NONLINEAR_MAX_EPS = 0.1
#: Accuracy requested of the speed table's ripples (adaptive resolution).
SPEED_TOL = 1e-6
#: Most modes of the swept branches (adaptive resolution from 32 modes; the reversal is located at
#: 32, 64 and 128 modes and extrapolated, with its error estimate, as `saltation drift --max-modes 128`).
SWEEP_MODES = 128
#: Modes of the ripples of the root finding in J (NO at J = 6: error estimate 6e-7).
FLUX_REVERSAL_MODES = 64
#: A ripple below this amplitude (L0/b) is the flat bed.
MIN_AMPLITUDE = 1e-6
#: Field speeds within this factor count as "of the field's order".
ORDER_FACTOR = 3.0

_FAILURES = (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError)


@dataclass(frozen=True)
class LawSpeed:
    """One law at one flux, default parameters, fastest-growing mode: dimensionless and physical values.

    ``v``, ``v_linear``, ``v_weakly_nonlinear`` in D/L0 (> 0 downwind); ``speed``,
    ``speed_linear`` the same in cm/min; ``height`` 2 a1 L0/b in cm (first
    harmonic); ``growth_time`` 1/σ_max in minutes. NaN where not computed
    (``message`` says why).
    """

    law: str  #: the law's name, or a law spec "name:key=value" at a parameter's typical value
    label: str
    J: float
    k: float
    wavelength: float
    a1: float
    height: float
    v: float
    error_estimate: float
    n_modes: int
    v_linear: float
    v_weakly_nonlinear: float
    sigma_max: float
    speed: float
    speed_linear: float
    growth_time: float
    message: str = ""

    @property
    def direction(self) -> str:
        """ "downwind", "upwind" or "unknown" (from the finite-amplitude ripple)."""
        if not math.isfinite(self.v):
            return "unknown"
        return "downwind" if self.v > 0 else "upwind"

    def to_dict(self) -> dict[str, Any]:
        return {**dataclasses.asdict(self), "direction": self.direction}


@dataclass(frozen=True)
class ParameterSweep:
    """A law parameter swept from its default towards one end of its range at flux J.

    Every value is :func:`~saltation.travelling.drift_reversal`'s: ``points`` are its
    :class:`saltation.travelling.DriftPoint` (value, a1, v, linear v of the fastest
    mode, its k); ``reversal`` the value where the finite-amplitude v changes sign
    (None if it does not) and ``reversal_error`` its absolute error estimate (from
    the modes), ``reversal_text`` the two printed with the digits the estimate
    supports; ``linear_reversal`` the same for the linear phase velocity;
    ``turns`` the direction the drift turns to ("downwind", "upwind") at the
    reversal; ``end_value`` the last value the branch reached and ``end`` where
    and why it stopped (the continuation's outcome and message).
    ``error_estimate`` is the largest estimated relative error of v on the branch.
    """

    law: str
    parameter: str
    J: float
    k: float
    default: float
    target: float
    points: tuple[Any, ...]
    error_estimate: float
    reversal: float | None
    linear_reversal: float | None
    turns: str | None
    end: str
    reversal_error: float | None = None
    reversal_text: str = ""
    end_value: float | None = None

    def to_dict(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "points"}
        d["points"] = [p.to_dict() for p in self.points]
        return d


@dataclass(frozen=True)
class FieldComparison(NetCDFResult):
    """Result of :func:`field_comparison`: speed table, J reversals, parameter sweeps, sand preset."""

    sand: SandPreset
    observations: tuple[FieldObservation, ...]
    speeds: tuple[LawSpeed, ...]
    flux_reversals: dict[str, float | None]
    sweeps: tuple[ParameterSweep, ...]
    status: Outcome
    message: str
    extra: dict[str, Any] = field(default_factory=dict)

    def order_of_field(self, observation: FieldObservation | None = None) -> list[LawSpeed]:
        """The rows whose absolute speed is within :data:`ORDER_FACTOR` of the observation (default: 10 cm ripples)."""
        obs = observation or self.observations[0]
        return [
            s
            for s in self.speeds
            if math.isfinite(s.speed) and obs.speed / ORDER_FACTOR <= abs(s.speed) <= obs.speed * ORDER_FACTOR
        ]

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                "sand": self.sand.to_dict(),
                "observations": [o.to_dict() for o in self.observations],
                "speeds": [s.to_dict() for s in self.speeds],
                "flux_reversals": dict(self.flux_reversals),
                "sweeps": [s.to_dict() for s in self.sweeps],
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self):
        """The speed table as an xarray Dataset (dims law × J), CF attributes."""
        import xarray as xr

        laws = list(dict.fromkeys(s.law for s in self.speeds))
        fluxes = sorted({s.J for s in self.speeds})
        index = {(s.law, s.J): s for s in self.speeds}
        spec = {
            "k": ("wave number of the fastest-growing mode", "1", "1/L0"),
            "a1": ("first-harmonic amplitude", "1", "L0/b"),
            "v": ("phase velocity of the travelling ripple, positive downwind", "1", "D/L0"),
            "error_estimate": ("estimated relative error of a1 and v", "1", ""),
            "v_linear": ("linear phase velocity of the fastest-growing mode", "1", "D/L0"),
            "v_weakly_nonlinear": ("weakly nonlinear phase velocity", "1", "D/L0"),
            "sigma_max": ("largest linear growth rate", "1", "D/L0^2"),
            "wavelength": ("ripple wavelength", "cm", ""),
            "height": ("crest-to-trough height of the first harmonic", "cm", ""),
            "speed": ("ripple migration speed, positive downwind", "cm min-1", ""),
            "speed_linear": ("linear migration speed, positive downwind", "cm min-1", ""),
            "growth_time": ("e-folding time of the fastest mode", "min", ""),
        }
        data = {}
        for key, (long_name, units, scale) in spec.items():
            arr = np.array([[getattr(index[(m, J)], key) if (m, J) in index else np.nan for J in fluxes] for m in laws])
            attrs = {"long_name": scaled_name(long_name, scale), "units": units}  # the scale in the name (CF)
            if scale:
                attrs["scale"] = scale
            data[key] = (("law", "J"), arr, attrs)
        data["status"] = self.status.variable("status of the comparison")
        coords = {
            "law": ("law", laws, {"long_name": "saltation law", "units": "1"}),
            "J": ("J", fluxes, {"long_name": "flux", "units": "1"}),
        }
        ds = xr.Dataset(data, coords=coords)
        ds.attrs["message"] = self.message
        ds.attrs.update({"Conventions": "CF-1.10", "title": "Ripple speeds of every law in physical units"})
        for key, value in self.sand.to_dict().items():
            if isinstance(value, float | int | str):
                ds.attrs[f"sand_{key}"] = value
        return ds


def same_speeds(a: Sequence[LawSpeed], b: Sequence[LawSpeed]) -> bool:
    """Whether two laws' speed rows agree at every flux within the ripples' own error estimates.

    Two implementations of one relation (a law at zero strength and the relation it
    reduces to) differ by their truncation errors (about 1e-7 relative at J = 6), not by round-off.
    """

    def close(x: LawSpeed, y: LawSpeed) -> bool:
        if not (math.isfinite(x.v) and math.isfinite(y.v)):
            return math.isfinite(x.v) == math.isfinite(y.v)
        tol = 10.0 * max(x.error_estimate, y.error_estimate, 1e-12) * max(1.0, abs(y.v))
        return abs(x.v - y.v) <= tol

    return len(a) == len(b) and all(x.J == y.J and close(x, y) for x, y in zip(a, b, strict=True))


def _fastest(model: SaltationModel) -> tuple[float, float, float] | None:
    """(k_max, sigma_max, linear v at k_max) of :func:`saltation.linear.fastest_mode`, None when the bed is stable."""
    from .. import linear as lin

    fast = lin.fastest_mode(model)
    if fast.k is None or fast.sigma is None or fast.phase_velocity is None:
        return None
    return fast.k, fast.sigma, fast.phase_velocity


def _ripple_v(model: SaltationModel, k: float, **kw: Any) -> tuple[float, float, float, int]:
    from ..travelling import travelling_ripple

    r = travelling_ripple(model, k, **kw)
    if r.a1 < MIN_AMPLITUDE:
        raise ArithmeticError(f"the Newton solve fell onto the flat bed (a1 = {r.a1:.2g})")
    return float(r.phase_velocity), float(r.a1), float(r.error_estimate), int(r.n_modes)


def _speed_row(model: SaltationModel, sand: SandPreset, J_c: float) -> LawSpeed:
    nan = float("nan")
    fast = _fastest(model)
    base: dict[str, Any] = {"law": model.name, "label": model.label, "J": float(model.J)}
    if fast is None:
        return LawSpeed(**base, k=nan, wavelength=nan, a1=nan, height=nan, v=nan, error_estimate=nan, n_modes=0,
                        v_linear=nan, v_weakly_nonlinear=nan, sigma_max=nan, speed=nan, speed_linear=nan,
                        growth_time=nan, message="the flat bed is stable at this J")  # fmt: skip
    k, sigma, v_lin = fast
    message = ""
    try:
        v, a1, err, n = _ripple_v(model, k, tol=SPEED_TOL)
    except _FAILURES as exc:
        v, a1, err, n, message = nan, nan, nan, 0, f"no travelling ripple: {exc}"
    v_wnl = nan
    if (model.J - J_c) / J_c <= WEAKLY_NONLINEAR_MAX_EPS:
        from ..weakly_nonlinear import ripple_prediction

        try:
            pred = ripple_prediction(model, k)
            v_wnl = float(pred.phase_velocity) if pred.exists else nan
        except _FAILURES as exc:
            message = (message + "; " if message else "") + f"weakly nonlinear: {exc}"
    params = sand.parameters(model.J)
    return LawSpeed(
        **base, k=k, wavelength=params.wavelength(k), a1=a1, height=2.0 * params.height(a1), v=v,
        error_estimate=err, n_modes=n, v_linear=v_lin, v_weakly_nonlinear=v_wnl, sigma_max=sigma,
        speed=params.velocity(v), speed_linear=params.velocity(v_lin), growth_time=params.growth_time(sigma),
        message=message,
    )  # fmt: skip


def _law_at(name: str, params: dict[str, float], J: float) -> SaltationModel:
    return get_law(name, J, **params)


def _flux_reversal(make_model: Callable[[float], SaltationModel], rows: Sequence[LawSpeed]) -> float | None:
    """The J where v of the fastest mode's ripple changes sign between two table fluxes, or None.

    The ripple is solved at :data:`FLUX_REVERSAL_MODES` modes at each J; the sign change is located by
    :func:`saltation.continuation._crossing.crossing` (Brent's method on the bracket, to 1e-9 in J).
    """
    pts = [(r.J, r.v) for r in rows if math.isfinite(r.v)]
    for (j0, v0), (j1, v1) in itertools.pairwise(pts):
        if np.sign(v0) != np.sign(v1):

            def v_of_J(J: float) -> float:
                model = make_model(J)
                fast = _fastest(model)
                if fast is None:
                    raise ArithmeticError(f"{model.name}: flat bed stable at J = {J}")
                return _ripple_v(model, fast[0], n_modes=FLUX_REVERSAL_MODES)[0]

            try:
                return crossing(v_of_J, j0, j1, xtol=1e-9).value
            except _FAILURES:
                return None
    return None


def _grid(default: float, target: float, fractions: Sequence[float], span: float) -> list[float]:
    sign = 1.0 if target > default else -1.0
    values = [default + sign * f * span for f in fractions]
    return [v for v in values if (v - target) * sign < 0] + [target]


def _sweep(
    base: SaltationModel, key: str, target: float, fractions: Sequence[float], max_modes: int
) -> ParameterSweep | None:
    """``key`` continued from its default towards ``target``: one :func:`~saltation.travelling.drift_reversal`."""
    from ..travelling import drift_reversal

    spec = base.parameters[key]
    default = float(getattr(base, key))
    fast = _fastest(base)
    if fast is None or target == default:
        return None
    k = fast[0]
    values = _grid(default, target, fractions, spec.max - spec.min)
    # Where the flat bed turns linearly stable (linear theory, cheap) the ripples end soon after: the grid
    # step there is filled with a few values, so that a short branch is not one point.
    previous = default
    for i, value in enumerate(values):
        if _fastest(base.with_parameter(key, value)) is None:
            values = values[:i] + [previous + q * (value - previous) for q in (0.3, 0.6, 0.85, 0.97)] + values[i:]
            break
        previous = value
    # Below the adaptive resolution's smallest ladder the branch runs at max_modes fixed (one resolution:
    # the reversal then has no error estimate, and says so).
    fixed = max_modes if max_modes < 2 * ADAPTIVE_START_MODES else None
    result = drift_reversal(
        base, key, (default, float(target)), float(base.J), k=k, samples=(default, *values),
        n_modes=fixed, max_modes=max(max_modes, 2 * ADAPTIVE_START_MODES), eckhaus=False, simulation_check=False,
    )  # fmt: skip
    points = result.points
    reversal = result.reversal
    turns = None
    if result.events and any(e.kind == "v" for e in result.events):
        event = next(e for e in result.events if e.kind == "v")
        turns = "downwind" if event.direction > 0 else "upwind"
    return ParameterSweep(
        law=base.name, parameter=key, J=float(base.J), k=k, default=default, target=float(target),
        points=points, error_estimate=result.error_estimate, reversal=reversal,
        linear_reversal=result.linear_reversal, turns=turns, end=result.end_text,
        reversal_error=result.reversal_error, reversal_text=result.reversal_text, end_value=result.end_value,
    )  # fmt: skip


def field_comparison(
    laws: Iterable[str] | None = None,
    *,
    fluxes: Sequence[float] = FIELD_FLUXES,
    sweep_fluxes: Sequence[float] = SWEEP_FLUXES,
    sand: SandPreset = FINE_SAND,
    fractions: Sequence[float] = STEP_FRACTIONS,
    n_modes: int = SWEEP_MODES,
    implied_flux: bool = True,
) -> FieldComparison:
    """Speeds of every registered law in cm/min beside the field speeds, and where each drift reverses.

    Parameters
    ----------
    laws : names, optional
        Laws of :data:`saltation.models.LAWS` (default: every registered law).
    fluxes : sequence of float
        Fluxes of the speed table; ``sand.implied_J`` is added.
    sweep_fluxes : sequence of float
        Fluxes of the parameter sweeps (empty: none).
    sand : SandPreset
        The physical units (default :data:`FINE_SAND`).
    fractions : sequence of float
        Steps from the default as fractions of each parameter's range, increasing, in (0, 1].
    n_modes : int
        Most Fourier modes of the swept branches (``max_modes`` of
        :func:`~saltation.travelling.drift_reversal`; the resolution is adaptive).
    implied_flux : bool
        Add the flux the sand implies (:attr:`SandPreset.implied_J`) to the speed table.
    """
    from .. import linear as lin
    from ..models import NishimoriOuchi

    names = list(LAWS) if laws is None else [str(n) for n in laws]
    for n in names:
        if n not in LAWS:
            raise ValueError(f"laws: {n!r} is not a registered law; choose from {', '.join(LAWS)}")
    n_modes = check_integer("n_modes", n_modes, minimum=8)
    fr = [float(f) for f in fractions]
    if not fr or any(not 0 < f <= 1 for f in fr) or fr != sorted(fr):
        raise ValueError(f"fractions must increase within (0, 1], got {tuple(fractions)!r}")
    table_fluxes = sorted({*(float(J) for J in fluxes), *([float(sand.implied_J)] if implied_flux else [])})
    speeds: list[LawSpeed] = []
    flux_reversals: dict[str, float | None] = {}
    sweeps: list[ParameterSweep] = []
    failures: list[str] = []
    J_c = float(lin.critical_point(NishimoriOuchi(J=1.0)).J_c)
    for name in names:
        # The law at its defaults, and at each parameter's physically typical value where the law gives one.
        entries: list[tuple[str, dict[str, float]]] = [(name, {})]
        for key, spec in law_parameters(name).items():
            typical = getattr(spec, "typical", None)
            if typical is not None and typical != spec.default:
                entries.append((f"{name}:{key}={typical:.6g}", {key: float(typical)}))
        for label, params in entries:
            rows = []
            for J in table_fluxes:
                model = get_law(name, J, **params)
                row = dataclasses.replace(_speed_row(model, sand, _onset(model, J_c)), law=label)
                if row.message.startswith("no travelling"):
                    failures.append(f"{label}, J = {J:g}: {row.message}")
                rows.append(row)
            speeds.extend(rows)
            # A law equal to one already done (at zero strength) shares its reversal in J.
            twin = next((n for n in flux_reversals if same_speeds(rows, [s for s in speeds if s.law == n])), None)
            flux_reversals[label] = (
                flux_reversals[twin] if twin else _flux_reversal(functools.partial(_law_at, name, params), rows)
            )
        for J in sweep_fluxes:
            base = get_law(name, J)
            for key, spec in law_parameters(name).items():
                for target in (spec.min, spec.max):
                    try:
                        sweep = _sweep(base, key, float(target), fr, n_modes)
                    except _FAILURES as exc:
                        failures.append(f"{name} {key} at J = {J:g}: {exc}")
                        continue
                    if sweep is not None:
                        sweeps.append(sweep)
    status = Outcome.PARTIAL if failures else Outcome.COMPLETE
    extra = {"n_modes": n_modes, "fractions": tuple(fr), "flux_reversal_modes": FLUX_REVERSAL_MODES}
    message = "; ".join(failures) if failures else f"{len(speeds)} speeds, {len(sweeps)} parameter sweeps"
    return FieldComparison(
        sand=sand, observations=FIELD_SPEEDS, speeds=tuple(speeds), flux_reversals=flux_reversals,
        sweeps=tuple(sweeps), status=status, message=message, extra=extra,
    )  # fmt: skip


def physical_drift(result: Any, sand: SandPreset = FINE_SAND) -> dict[str, Any]:
    """A :class:`saltation.travelling.DriftResult` in physical units: speeds in cm/min at each point.

    Returns ``{"sand", "velocity_unit", "wavelength", "points": [{"value", "speed",
    "linear_speed"}], "field_speeds"}`` (cm/min, > 0 downwind; the wavelength of the
    continued k in cm).
    """
    vu = sand.velocity_unit
    return {
        "sand": sand.name,
        "velocity_unit": vu,
        "units": "cm/min",
        "wavelength": 2.0 * math.pi / float(result.k) * sand.L0,
        "points": [
            {"value": p.value, "speed": p.phase_velocity * vu, "linear_speed": p.linear_phase_velocity * vu}
            for p in result.points
        ],
        "field_speeds": [o.to_dict() for o in FIELD_SPEEDS],
    }


def _onset(model: SaltationModel, fallback: float) -> float:
    """The law's own J_c (a hop spread raises it), else the paper's."""
    from .. import linear as lin

    try:
        return float(lin.critical_point(model).J_c)
    except _FAILURES:
        return fallback
