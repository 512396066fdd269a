"""Where does the drift turn downwind? Continuation of a ripple in a law parameter.

KBH's ripples drift upwind (v < 0); real ripples drift downwind. For a law
with a parameter (the impact angle, the ejection slope, the hop spread, the
creep bias), :func:`drift_reversal` follows the travelling ripple of fixed
wave number k and flux J through the parameter range (natural-parameter
continuation, each Newton solve started from the previous ripple) and
locates where its phase velocity changes sign by Brent's method on the
continued branch; the same reversal is located independently by bisection on
the phase velocity of time integrations (:func:`saltation.simulation.simulate`)
from a small sine (bracketed, bisection-safeguarded root finding), and the
linear reversal (the phase velocity of the fastest growing mode, [KBH eq. 14]) by Brent's method on the linear
symbol. ``tests/test_drift.py`` checks that the two nonlinear methods agree to
1e-6.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from scipy import optimize

from .. import linear as lin
from .._errors import SaltationError
from .._results import NetCDFResult, build_dataset, default_message, plain, scalar_dataset, status_fields
from .._status import Outcome, Status
from .._validation import check_finite, check_integer, check_positive
from ..models import SaltationLaw, SaltationModel, get_law
from ._eckhaus import eckhaus_boundary
from ._newton import TravellingRippleError, travelling_ripple
from ._result import TravellingRipple

__all__ = ["DriftPoint", "DriftResult", "DriftStatus", "drift_reversal"]

#: Relative tolerance of the reversal located on the branch and by bisection.
REVERSAL_XTOL = 1e-9
#: A continued ripple below this amplitude (L0/b) is the flat bed: the branch has ended.
MIN_AMPLITUDE = 1e-6
#: Modes of the continued ripples (fixed along the branch). At J = 6 (30 % above onset) 32 modes
#: leave the simulated and Newton phase velocities 3e-7 apart (both under-resolved, estimated
#: error 1e-4); 64 modes bring them within 1e-9.
DRIFT_MODES = 64


#: CF metadata of the drift columns (the model's units, dimensionless: the long name states the scale).
DRIFT_METADATA: dict[str, tuple[str, str, str | None]] = {
    "value": ("value of the law parameter", "1", None),
    "a1": ("amplitude a1 of the fundamental harmonic", "1", "L0/b"),
    "phase_velocity": ("phase velocity of the travelling ripple, positive downwind", "1", "D/L0"),
    "linear_phase_velocity": ("linear phase velocity at the fastest-growing mode", "1", "D/L0"),
    "k_fastest": ("wave number of the fastest-growing mode", "1", "1/L0"),
    "eckhaus_low": ("lower edge of the Eckhaus-stable band", "1", "1/L0"),
    "eckhaus_high": ("upper edge of the Eckhaus-stable band", "1", "1/L0"),
}


class DriftStatus(Status):
    """Outcome of :func:`drift_reversal`."""

    #: the phase velocity changes sign in the range
    REVERSAL = 0, "the phase velocity changes sign in the range", True
    #: the ripple exists through the range and keeps its direction
    NO_REVERSAL = 1, "the ripple keeps its direction through the range (widen --range to look further)", True
    #: the ripple ceased to exist (Newton failed) before the end of the range
    BRANCH_ENDED = (
        2,
        "the ripple ceased to exist before the end of the range: narrow --range or choose another --k",
        False,
    )


@dataclass(frozen=True)
class DriftPoint(NetCDFResult):
    """One point of the branch: parameter value, ripple amplitude and phase velocities, Eckhaus band."""

    value: float
    a1: float
    phase_velocity: float
    linear_phase_velocity: float
    k_fastest: float
    eckhaus_low: float = float("nan")
    eckhaus_high: float = float("nan")

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        direction = "downwind" if self.phase_velocity > 0 else "upwind" if self.phase_velocity < 0 else "standing"
        return f"the ripple drifts {direction} (v = {self.phase_velocity:.6g})"

    def to_dict(self) -> dict[str, Any]:
        return plain({**dataclasses.asdict(self), **status_fields(self.status, self.message)})

    def to_dataset(self):
        """The point as a CF :class:`xarray.Dataset` of scalars."""
        return scalar_dataset(
            self.to_dict(),
            DRIFT_METADATA,
            command="saltation.travelling.drift_reversal",
            kind="drift",
            status=self.status,
            message=self.message,
        )


@dataclass(frozen=True)
class DriftResult(NetCDFResult):
    """Result of :func:`drift_reversal`; ``to_dict`` gives the CLI's ``--json`` object."""

    law: str
    parameter: str
    J: float
    k: float
    reversal: float | None
    reversal_simulation: float | None
    linear_reversal: float | None
    points: tuple[DriftPoint, ...]
    status: DriftStatus
    message: str
    extra: dict[str, Any] = field(default_factory=dict)
    #: The law's parameters (the varied one at the start of the range).
    law_parameters: dict[str, float] = field(default_factory=dict)

    def __post_init__(self) -> None:
        default_message(self)

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "law": self.law,
            "model": self.law,
            "law_parameters": dict(self.law_parameters),
            "parameter": self.parameter,
            "J": self.J,
            "k": self.k,
            "reversal": self.reversal,
            "reversal_simulation": self.reversal_simulation,
            "linear_reversal": self.linear_reversal,
            **status_fields(self.status, self.message),
            "points": [p.to_dict() for p in self.points],
        }
        return plain(d)

    def to_dataset(self):
        """The branch in the law parameter as a CF :class:`xarray.Dataset` (dimension ``point``)."""
        columns = ("value", "a1", "phase_velocity", "linear_phase_velocity", "k_fastest", "eckhaus_low", "eckhaus_high")
        data: dict[str, Any] = {}
        for name in columns:
            long_name, units, scale = DRIFT_METADATA[name]
            values = np.array([getattr(p, name) for p in self.points], dtype=float)
            attrs = {"long_name": long_name, "units": units}
            if scale is not None:
                attrs["scale"] = scale
            data[name] = ("point", values, attrs)
        data["value"][2]["long_name"] = f"law parameter {self.parameter}"
        parameters = {k: v for k, v in self.to_dict().items() if k not in ("points", "status", "message")}
        return build_dataset(
            data,
            {"point": np.arange(len(self.points))},
            command="saltation.travelling.drift_reversal",
            kind="drift",
            status=self.status,
            message=self.message,
            parameters=parameters,
        )


def _fastest(model: SaltationModel) -> tuple[float, float]:
    """Wave number and linear phase velocity of the fastest-growing mode (or of k_c below onset)."""
    bands = lin.unstable_bands(model)
    if bands:
        k = max(bands, key=lambda b: b.sigma_max).k_max
    else:
        k = lin.critical_point(model).k_c
    return float(k), float(lin.phase_velocity(model, k))


def drift_reversal(
    law: str | SaltationModel,
    vary: str,
    value_range: tuple[float, float],
    J: float,
    *,
    k: float | None = None,
    n_points: int = 11,
    n_modes: int = DRIFT_MODES,
    eckhaus: bool = True,
    simulation_check: bool = True,
) -> DriftResult:
    """Continue the ripple of wave number ``k`` in the law parameter ``vary`` and find where its drift reverses.

    Parameters
    ----------
    law : name or SaltationLaw
        The law (its other parameters as given).
    vary : str
        The parameter to vary (one of the law's :attr:`~SaltationLaw.parameters`).
    value_range : (a, b)
        Range of the parameter (inside its allowed range).
    J : float
        Flux, > 0.
    k : float, optional
        Wave number (1/L0); default the fastest-growing mode at ``a``.
    n_points : int
        Points of the continuation, equispaced in [a, b].
    n_modes : int
        Fourier modes of every ripple.
    eckhaus : bool
        Compute the exact Eckhaus band at every point (about 1 s each).
    simulation_check : bool
        Locate the reversal a second time by bisection on time integration.
    """
    base = get_law(law, check_positive("J", J)) if isinstance(law, str) else law.with_flux(J)
    if not isinstance(base, SaltationLaw) or vary not in base.parameters:
        allowed = ", ".join(base.parameters) if isinstance(base, SaltationLaw) else "none"
        raise ValueError(f"vary must be a parameter of the {base.name!r} law ({allowed}), got {vary!r}")
    a, b = (check_finite("range", v) for v in value_range)
    if a == b:
        raise ValueError(f"range must have two different ends, got {a!r} {b!r}")
    n_points = check_integer("n_points", n_points, minimum=2)

    def at(value: float) -> SaltationLaw:
        return base.with_parameter(vary, float(value))

    at(a), at(b)  # both ends validated before any work
    kk = _fastest(at(a))[0] if k is None else check_positive("k", k)
    values = np.linspace(a, b, n_points)
    points: list[DriftPoint] = []
    ripples: list[TravellingRipple] = []
    guess: TravellingRipple | None = None
    status = DriftStatus.NO_REVERSAL
    ended = ""
    for value in values:
        model = at(value)
        try:
            ripple = travelling_ripple(model, kk, n_modes=n_modes, guess=guess)
        except TravellingRippleError as exc:
            if guess is None:
                raise
            status, ended = DriftStatus.BRANCH_ENDED, f"the ripple ceased to exist near {vary} = {value:.6g}: {exc}"
            break
        if ripple.a1 < MIN_AMPLITUDE:
            # Newton fell onto the flat bed: below onset at this parameter, the ripple is gone.
            if guess is None:
                raise TravellingRippleError(
                    f"drift_reversal: no ripple at {vary} = {value:.6g}, J = {J:g}, k = {kk:.6g} "
                    f"(a1 = {ripple.a1:.2g}); "
                    "raise --J or choose --range where the flat bed is unstable"
                )
            status = DriftStatus.BRANCH_ENDED
            ended = f"the ripple ceased to exist (a1 -> 0) between {vary} = {points[-1].value:.6g} and {value:.6g}"
            break
        guess = ripple
        k_fast, v_lin = _fastest(model)
        lo = hi = float("nan")
        if eckhaus:
            try:
                edges = eckhaus_boundary(model, n_modes=min(n_modes, 16))
                lo, hi = edges.k_low, edges.k_high
            except SaltationError:
                pass
        points.append(DriftPoint(float(value), ripple.a1, ripple.phase_velocity, v_lin, k_fast, lo, hi))
        ripples.append(ripple)
    reversal = None
    reversal_sim = None
    for i in range(len(points) - 1):
        if np.sign(points[i].phase_velocity) != np.sign(points[i + 1].phase_velocity):
            lo_v, hi_v, start = points[i].value, points[i + 1].value, ripples[i]

            def v_branch(x: float, start: TravellingRipple = start) -> float:
                return travelling_ripple(at(x), kk, n_modes=n_modes, guess=start).phase_velocity

            reversal = float(optimize.brentq(v_branch, lo_v, hi_v, xtol=REVERSAL_XTOL * max(1.0, abs(lo_v))))
            if simulation_check:
                reversal_sim = _bisect_simulation(at, kk, lo_v, hi_v, n_modes)
            status = DriftStatus.REVERSAL
            break
    linear_reversal = None
    for i in range(len(points) - 1):
        if np.sign(points[i].linear_phase_velocity) != np.sign(points[i + 1].linear_phase_velocity):
            linear_reversal = float(
                optimize.brentq(lambda x: _fastest(at(x))[1], points[i].value, points[i + 1].value, xtol=1e-12)
            )
            break
    if status == DriftStatus.REVERSAL:
        message = f"the drift reverses at {vary} = {reversal:.10g} (branch)"
        if reversal_sim is not None:
            message += f", {reversal_sim:.10g} (bisection on time integration)"
    elif status == DriftStatus.BRANCH_ENDED:
        message = ended
    else:
        direction = "downwind" if points[0].phase_velocity > 0 else "upwind"
        message = f"the ripple drifts {direction} throughout {vary} in [{a:g}, {b:g}]"
    return DriftResult(
        law=base.name,
        parameter=vary,
        J=float(J),
        k=kk,
        reversal=reversal,
        reversal_simulation=reversal_sim,
        linear_reversal=linear_reversal,
        points=tuple(points),
        status=status,
        message=message,
        law_parameters=at(a).parameter_values,
    )


def _bisect_simulation(at, k: float, lo: float, hi: float, n_modes: int) -> float:
    """The reversal from the phase velocity of time integrations from a small sine.

    Bracketed root finding on the simulated phase velocity: Brent's method,
    which falls back to bisection whenever interpolation would leave the
    bracket, so it converges like bisection at worst and in ~8 integrations
    instead of ~30 here.
    """
    from ..simulation import simulate  # the simulator does not import this module: no cycle

    def v_sim(x: float) -> float:
        run = simulate(at(x), k, n_modes=n_modes)
        return float(run.diagnostics["phase_velocity"])

    return float(optimize.brentq(v_sim, lo, hi, xtol=REVERSAL_XTOL * max(1.0, abs(lo))))
