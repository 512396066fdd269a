"""Where does the drift turn downwind? Continuation of a ripple in a law parameter.

KBH's ripples drift upwind (v < 0); real ripples drift downwind. For a law
with a parameter (the impact angle, the ejection slope, the hop spread, the
creep bias), :func:`drift_reversal` follows the travelling ripple of fixed
wave number k and flux J through the parameter range with the continuation
engine (:func:`saltation.travelling.continue_branch` in the law parameter:
pseudo-arclength, adaptive modes, an error estimate at every point). The
reversal, where the phase velocity changes sign, is located on the branch and
extrapolated in the modes (Richardson, the order fitted from N, 2N, 4N), with
its own error estimate. The same reversal is located a second time by
bisection on the phase velocity of time integrations
(:func:`saltation.simulation.simulate`) from a small sine at the first of
those resolutions: the two methods share that resolution's truncation error,
so their agreement checks the solvers, not the accuracy. The linear reversal
(the phase velocity of the fastest growing mode, [KBH eq. 14]) is
:func:`saltation.linear.fastest_mode_reversal`.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import linear as lin
from .._errors import SaltationError
from .._numbers import format_number
from .._results import NetCDFResult, build_dataset, default_message, plain, scalar_dataset, status_fields
from .._ripple import ADAPTIVE_MAX_MODES, TravellingRippleError
from .._status import Outcome
from .._validation import check_finite, check_positive
from ..continuation._crossing import crossing
from ..diagnostics import DEFAULT_ACCURACY
from ..limits import check_count
from ..models import SaltationModel, get_law
from ._branch import BranchEvent
from ._continuation import continue_branch
from ._eckhaus import eckhaus_boundary

__all__ = ["DriftPoint", "DriftResult", "drift_reversal"]

#: Relative tolerance of the reversal located by bisection on time integrations.
REVERSAL_XTOL = 1e-9
#: A first ripple below this amplitude (L0/b) is the flat bed: there is no ripple to continue.
MIN_AMPLITUDE = 1e-6
#: Modes of the Eckhaus band at each point (the exact band, about 1 s each).
ECKHAUS_MODES = 16
#: The time integrations of the check run at the reversal's resolution nearest to this: the simulator's
#: discretisation differs from Newton's beyond the truncation (at J = 6: 1.6e-6 apart at 32 modes,
#: 1e-9 at 64), and 8 integrations at 64 modes take 17 s (128: 60 s) on one of 2 shared cores.
SIMULATION_MODES = 64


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
    status: Outcome
    message: str
    extra: dict[str, Any] = field(default_factory=dict)
    #: The law's parameters (the varied one at the start of the range).
    law_parameters: dict[str, float] = field(default_factory=dict)
    #: Error estimate of ``reversal`` (absolute, from the modes), None without a reversal.
    reversal_error: float | None = None
    #: The resolutions the reversal was located at, and its value at each (the first is the simulation's).
    reversal_modes: tuple[int, ...] = ()
    reversal_values: tuple[float, ...] = ()
    #: Every located event of the branch (folds, other reversals), as :class:`BranchEvent`.
    events: tuple[BranchEvent, ...] = ()
    #: The modes of the time integrations of ``reversal_simulation`` (one of ``reversal_modes``).
    simulation_modes: int | None = None
    #: The last parameter value the branch reached (the end of the range unless it ended first).
    end_value: float | None = None
    #: The continuation's outcome and message: why the branch ended where it did.
    branch_status: Outcome | None = None
    branch_message: str = ""
    #: The largest estimated relative error of a1 and v among the branch's ripples.
    error_estimate: float = math.nan

    @property
    def reached_end(self) -> bool:
        """Whether the branch reached the end of the requested range (``extra["range_end"]``)."""
        b = self.extra.get("range_end")
        if self.end_value is None or b is None:
            return True
        return abs(self.end_value - b) <= 1e-9 * max(1.0, abs(b))

    @property
    def reversal_text(self) -> str:
        """The reversal with the digits its error estimate supports, and the estimate ("" without one)."""
        if self.reversal is None:
            return ""
        return with_error(self.reversal, self.reversal_error)

    @property
    def end_text(self) -> str:
        """Where the branch ended and why (the continuation's outcome and message)."""
        if self.end_value is None:
            return ""
        if self.reached_end:
            return f"reached {self.parameter} = {self.end_value:.6g} (end of the range)"
        status = self.branch_status or Outcome.BRANCH_ENDED
        return f"ended at {self.parameter} = {self.end_value:.6g} ({status.name}: {status.message})"

    @property
    def reversal_at_simulation_modes(self) -> float | None:
        """The branch's reversal at the simulation's modes: what ``reversal_simulation`` checks."""
        if self.simulation_modes is None or self.simulation_modes not in self.reversal_modes:
            return None
        return self.reversal_values[self.reversal_modes.index(self.simulation_modes)]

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
            "reversal_error": self.reversal_error,
            "reversal_text": self.reversal_text,
            "reversal_modes": list(self.reversal_modes),
            "reversal_values": list(self.reversal_values),
            "reversal_simulation": self.reversal_simulation,
            "simulation_modes": self.simulation_modes,
            "linear_reversal": self.linear_reversal,
            "error_estimate": self.error_estimate,
            "end_value": self.end_value,
            "branch_status": None if self.branch_status is None else self.branch_status.name,
            "branch_message": self.branch_message,
            "folds": [e.to_dict() for e in self.events if e.kind == "fold"],
            "reversals": [e.to_dict() for e in self.events if e.kind == "v"],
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
        skip = ("points", "status", "message", "folds", "reversals")
        parameters = {k: v for k, v in self.to_dict().items() if k not in skip}
        return build_dataset(
            data,
            {"point": np.arange(len(self.points))},
            command="saltation.travelling.drift_reversal",
            kind="drift",
            status=self.status,
            message=self.message,
            parameters=parameters,
        )


def drift_reversal(
    law: str | SaltationModel,
    vary: str,
    value_range: tuple[float, float],
    J: float,
    *,
    k: float | None = None,
    n_points: int = 11,
    samples: Sequence[float] | None = None,
    n_modes: int | None = None,
    tol: float = DEFAULT_ACCURACY,
    max_modes: int = ADAPTIVE_MAX_MODES,
    eckhaus: bool = True,
    simulation_check: bool = True,
    progress: bool = False,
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
        Points of the table (``points``), equispaced in [a, b], solved on the branch.
    samples : sequence of float, optional
        The table's parameter values instead (each in [a, b]; ``n_points`` is then unused).
        Where the branch ends before ``b``, its last ripple closes the table.
    n_modes : int, optional
        Force the Fourier modes of the branch (default: adaptive to ``tol``); the reversal is then
        located at n_modes, 2 n_modes and 4 n_modes.
    tol, max_modes :
        Accuracy and most modes of the adaptive resolution, as :func:`continue_branch`
        (the same defaults, so that ``saltation branch`` in the parameter finds the same reversal).
    eckhaus : bool
        Compute the exact Eckhaus band at every point of the table (about 1 s each).
    simulation_check : bool
        Locate the reversal a second time by bisection on time integration (at the first
        resolution of the reversal's ladder).
    progress : bool
        A progress bar of the branch.
    """
    base = get_law(law, check_positive("J", J)) if isinstance(law, str) else law.with_flux(J)
    if vary not in base.parameters:
        allowed = ", ".join(base.parameters) or "none"
        raise ValueError(f"vary must be a parameter of the {base.name!r} law ({allowed}), got {vary!r}")
    a, b = (check_finite("range", v) for v in value_range)
    if a == b:
        raise ValueError(f"range must have two different ends, got {a!r} {b!r}")
    n_points = check_count("n_points", n_points)
    if samples is None:
        table = tuple(float(x) for x in np.linspace(a, b, n_points))
    else:
        table = tuple(check_finite("samples", x) for x in samples)
        if not table or any(not min(a, b) <= x <= max(a, b) for x in table):
            raise ValueError(f"samples must lie in the range [{min(a, b):g}, {max(a, b):g}], got {samples!r}")

    def at(value: float) -> SaltationModel:
        return base.with_parameter(vary, float(value))

    at(a), at(b)  # both ends validated before any work
    if k is None:
        fastest = lin.fastest_mode(at(a))
        if fastest.k is None:
            raise ValueError(
                f"drift_reversal: no fastest-growing mode at {vary} = {a:g}, J = {J:g} ({fastest.message}); "
                "raise --J or give --k"
            )
        kk = fastest.k
    else:
        kk = check_positive("k", k)
    branch = continue_branch(
        at(a), parameter=vary, J=J, k=kk, start=a, stop=b, n_modes=n_modes, tol=tol, max_modes=max_modes,
        stability=False, events=("fold", "v"), samples=table, progress=progress,
    )  # fmt: skip
    if branch.ripples[0].a1 < MIN_AMPLITUDE:
        # Newton fell onto the flat bed: below onset at this parameter, there is no ripple.
        raise TravellingRippleError(
            f"drift_reversal: no ripple at {vary} = {a:.6g}, J = {J:g}, k = {kk:.6g} "
            f"(a1 = {branch.ripples[0].a1:.2g}); raise `J` or choose `value_range` where the flat bed is unstable"
        )
    end_value = float(branch.values[-1])
    reached = abs(end_value - b) <= 1e-9 * max(1.0, abs(b))
    shown = list(branch.samples)
    if not reached and (not shown or float(getattr(shown[-1].model, vary)) != end_value):
        shown.append(branch.ripples[-1])  # where the branch ended: the table shows it
    points: list[DriftPoint] = []
    for ripple in shown:
        value = float(getattr(ripple.model, vary))
        model = at(value)
        fast = lin.fastest_mode(model)
        lo = hi = float("nan")
        if eckhaus:
            try:
                edges = eckhaus_boundary(model, n_modes=min(n_modes or ECKHAUS_MODES, ECKHAUS_MODES))
                lo, hi = edges.k_low, edges.k_high
            except SaltationError:
                pass
        v_lin = math.nan if fast.phase_velocity is None else fast.phase_velocity
        k_fast = math.nan if fast.k is None else fast.k
        points.append(DriftPoint(value, ripple.a1, ripple.phase_velocity, v_lin, k_fast, lo, hi))
    reversals = branch.reversals
    reversal = reversal_error = reversal_sim = None
    modes: tuple[int, ...] = ()
    located: tuple[float, ...] = ()
    sim_modes: int | None = None
    sim_branch = math.nan
    status = Outcome.NO_REVERSAL
    if reversals:
        first = reversals[0]
        status = Outcome.REVERSAL
        if math.isfinite(first.value):
            reversal, reversal_error = first.value, first.error_estimate
            modes, located = first.n_modes, first.values
        if simulation_check and modes:
            i = min(range(len(modes)), key=lambda j: (abs(math.log2(modes[j] / SIMULATION_MODES)), modes[j]))
            sim_modes, sim_branch = modes[i], located[i]
            lo_v, hi_v = _bracket(branch.values, sim_branch)
            reversal_sim = _bisect_simulation(at, kk, lo_v, hi_v, sim_modes)
    elif not reached:
        # the branch ended before b: the ripple vanished, or the corrector gave up
        status = Outcome.BRANCH_ENDED
    linear = lin.fastest_mode_reversal(
        at, [p.value for p in points], velocities=[p.linear_phase_velocity for p in points], xtol=1e-12
    )
    linear_reversal = None if linear is None else linear[0]
    if status == Outcome.REVERSAL:
        if reversal is None:
            near = format_number(first.values[0] if first.values else math.nan, digits=6)  # no error: 6 digits
            message = f"the drift reverses near {vary} = {near}: "
            message += first.message
        else:
            message = (
                f"the drift reverses at {vary} = {with_error(reversal, reversal_error)} "
                f"(branch, extrapolated in the modes from {', '.join(map(str, modes))})"
            )
        if reversal_sim is not None:
            # both share the truncation at sim_modes: each is printed with that error (its distance from the
            # extrapolated reversal), and their agreement, which checks the solvers, as a difference of its own
            trunc = abs(sim_branch - reversal) if reversal is not None else math.nan
            trunc = max(trunc, reversal_error or 0.0, REVERSAL_XTOL * max(1.0, abs(reversal_sim)))
            message += (
                f"; bisection on time integration at {sim_modes} modes: {format_number(reversal_sim, trunc)} "
                f"(the truncation at {sim_modes} modes; the branch at {sim_modes} modes differs from it by "
                f"{format_number(abs(reversal_sim - sim_branch))})"
            )
        if not reached:
            message += f"; the branch ended at {vary} = {end_value:.6g} ({branch.status.name}: {branch.status.message})"
    elif status == Outcome.BRANCH_ENDED:
        message = f"the ripple ceased to exist before {vary} = {b:g}: {branch.message}"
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
        reversal_error=reversal_error,
        reversal_modes=modes,
        reversal_values=located,
        events=tuple(branch.events),
        simulation_modes=sim_modes if reversal_sim is not None else None,
        end_value=end_value,
        branch_status=branch.status,
        branch_message=branch.message,
        error_estimate=max((float(r.error_estimate) for r in branch.ripples), default=math.nan),
        extra={"range_end": b},
    )


def with_error(value: float, error: float | None) -> str:
    """``value`` with the digits its error supports, then ``± error`` (:func:`saltation._numbers.format_number`).

    Without a finite error the value is printed to 6 significant digits and says so.
    """
    if error is None or not math.isfinite(error):
        return f"{format_number(value, digits=6)} (no error estimate)"
    return format_number(value, error)


def _bracket(values: np.ndarray, x: float) -> tuple[float, float]:
    """The two consecutive branch values around x."""
    for lo, hi in itertools.pairwise(values):
        if min(lo, hi) <= x <= max(lo, hi):
            return float(lo), float(hi)
    raise ValueError(f"{x!r} lies outside the branch")


def _bisect_simulation(at, k: float, lo: float, hi: float, n_modes: int) -> float:
    """The reversal from the phase velocity of time integrations from a small sine.

    The sign change of the simulated phase velocity on the bracket
    (:func:`saltation.continuation._crossing.crossing`: Brent's method, which
    falls back to bisection whenever interpolation would leave the bracket, so
    it converges like bisection at worst and in ~8 integrations instead of ~30
    here).
    """
    # loaded on first use: only this second location of the reversal runs the simulator
    from ..simulation import Resolution, simulate

    def v_sim(x: float) -> float:
        run = simulate(at(x), k, resolution=Resolution(n_modes=n_modes))
        return float(run.diagnostics["phase_velocity"])

    return crossing(v_sim, lo, hi, xtol=REVERSAL_XTOL * max(1.0, abs(lo))).value
