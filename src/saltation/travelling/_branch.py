"""The result of a continuation: a family of travelling ripples (:class:`Branch`), its events and its dataset.

:func:`saltation.travelling.continue_branch` returns a :class:`Branch`: the
converged ripples in continuation order, their Floquet–Bloch stability, the
folds and sign changes located on it (:class:`BranchEvent`), and why the
continuation stopped (:class:`Outcome`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._results import NetCDFResult, build_dataset, default_message, law_fields, plain, status_fields
from .._ripple import TravellingRipple
from .._status import Outcome
from ..continuation import FOLD
from ._result import FILE_KIND, BlochStability

__all__ = ["Branch", "BranchEvent", "branch_to_dataset", "parameter_value", "PARAMETERS", "EVENTS"]

#: Continuation parameters of every law (a law's own parameters may be continued too).
PARAMETERS = ("k", "J")
#: Events a branch can locate: folds, and sign changes of the phase velocity (drift reversals), of the
#: leading Bloch growth rate (stability changes; over mu^2, BlochStability.max_scaled_growth) and of
#: min dT/dxi (where the landing map starts to fold).
EVENTS = (FOLD, "v", "growth", "landing_slope")


@dataclass(frozen=True)
class BranchEvent:
    """A fold or a sign change on a branch, located and extrapolated in the modes.

    Attributes
    ----------
    kind : str
        ``"fold"``, ``"v"`` (the drift reverses), ``"growth"`` (the leading
        Bloch growth rate changes sign) or ``"landing_slope"`` (min dT/dxi
        through 0: the landing map starts or stops folding).
    value : float
        The parameter value (Richardson-extrapolated in the modes where they converge algebraically).
    error_estimate : float
        Absolute error estimate of ``value``.
    n_modes, values : tuple
        The resolutions it was located at and the value at each.
    order : float or None
        The fitted convergence order in the modes.
    direction : int
        +1 if the quantity goes from negative to positive along the branch.
    resolved : bool
        Whether ``error_estimate`` meets ``tol`` (times ``max(1, abs(value))``).
    ripple : TravellingRipple or None
        The ripple at the event (at the first resolution).
    message : str
    """

    kind: str
    value: float
    error_estimate: float
    n_modes: tuple[int, ...]
    values: tuple[float, ...]
    order: float | None
    direction: int
    resolved: bool
    ripple: TravellingRipple | None
    message: str

    def to_dict(self) -> dict[str, Any]:
        d: dict[str, Any] = {
            "kind": self.kind,
            "value": self.value,
            "error_estimate": self.error_estimate,
            "n_modes": list(self.n_modes),
            "values": list(self.values),
            "order": self.order,
            "direction": self.direction,
            "resolved": self.resolved,
            "message": self.message,
        }
        if self.ripple is not None:
            d.update(a1=self.ripple.a1, phase_velocity=self.ripple.phase_velocity)
        return plain(d)


@dataclass(frozen=True)
class Branch(NetCDFResult):
    """A family of travelling ripples.

    Attributes
    ----------
    parameter : str
        ``"k"`` (J fixed), ``"J"`` (k fixed) or a law parameter (k and J fixed).
    ripples : list of TravellingRipple
        The converged ripples, in continuation order; each with ``n_modes`` and ``error_estimate``.
    stability : list of BlochStability or None
        Their Floquet–Bloch stability (if computed).
    status : Outcome
    message : str
    corrector_iterations : list of int
        Residual evaluations of each point's corrector.
    events : list of BranchEvent
        Folds and sign changes, located (see :attr:`folds`, :attr:`reversals`).
    samples : list of TravellingRipple
        The ripples at the sample values asked for (``samples`` of :func:`continue_branch`).
    """

    parameter: str
    ripples: list[TravellingRipple]
    stability: list[BlochStability] | None
    status: Outcome
    message: str
    corrector_iterations: list[int] = field(default_factory=list)
    events: list[BranchEvent] = field(default_factory=list)
    samples: list[TravellingRipple] = field(default_factory=list)

    def __post_init__(self) -> None:
        default_message(self)

    def __repr__(self) -> str:
        p = self.values
        span = f"{self.parameter} = {p.min():.5g} .. {p.max():.5g}" if p.size else "no points"
        return f"Branch(in {self.parameter}: {len(self)} ripples, {span}, {self.status.name}: {self.message})"

    def __len__(self) -> int:
        return len(self.ripples)

    @property
    def k(self) -> np.ndarray:
        return np.array([r.k for r in self.ripples])

    @property
    def J(self) -> np.ndarray:
        return np.array([r.J for r in self.ripples])

    @property
    def values(self) -> np.ndarray:
        """The continuation parameter at each point (k, J or the law parameter)."""
        return np.array([parameter_value(r, self.parameter) for r in self.ripples], dtype=float)

    @property
    def a1(self) -> np.ndarray:
        return np.array([r.a1 for r in self.ripples])

    @property
    def phase_velocity(self) -> np.ndarray:
        return np.array([r.phase_velocity for r in self.ripples])

    @property
    def error_estimates(self) -> np.ndarray:
        """Each point's error estimate (computed on access for a forced resolution)."""
        return np.array([r.error_estimate for r in self.ripples])

    @property
    def stable(self) -> np.ndarray:
        if self.stability is None:
            return np.full(len(self.ripples), np.nan)
        return np.array([s.stable for s in self.stability])

    @property
    def max_growth(self) -> np.ndarray:
        if self.stability is None:
            return np.full(len(self.ripples), np.nan)
        return np.array([s.max_growth for s in self.stability])

    @property
    def folds(self) -> list[BranchEvent]:
        """The folds in the parameter."""
        return [e for e in self.events if e.kind == FOLD]

    @property
    def reversals(self) -> list[BranchEvent]:
        """Where the phase velocity changes sign (the drift reverses)."""
        return [e for e in self.events if e.kind == "v"]

    @property
    def stability_changes(self) -> list[BranchEvent]:
        """Where the leading Bloch growth rate changes sign."""
        return [e for e in self.events if e.kind == "growth"]

    def diagnostics(self) -> dict[str, np.ndarray]:
        """Per point: k, J and the shared diagnostic keys (plus stability, and a law parameter's value)."""
        keys = ("a1", "r2", "theta2", "r3", "theta3", "phase_velocity", "mean_height", "residual")
        # the shape and the solve, not r.diagnostics: that would compute every forced point's error estimate
        rows = [{**r.shape.to_dict(), "phase_velocity": r.phase_velocity, "residual": r.residual} for r in self.ripples]
        out = {key: np.array([row.get(key, np.nan) for row in rows], dtype=float) for key in keys}
        out["k"] = self.k
        out["J"] = self.J
        if self.parameter not in PARAMETERS:
            out[self.parameter] = self.values
        out["min_landing_slope"] = np.array([r.min_landing_slope for r in self.ripples])
        if self.stability is not None:
            out["max_growth"] = self.max_growth
            out["mu_max"] = np.array([s.mu_max for s in self.stability])
            out["stable"] = self.stable.astype(float)
        return out

    def point_records(self) -> list[dict[str, Any]]:
        """One record per point: parameter value, a1, v, error estimate, modes, min dT/dxi, Bloch growth."""
        out = []
        for i, r in enumerate(self.ripples):
            rec: dict[str, Any] = {
                "parameter": parameter_value(r, self.parameter),
                "k": float(r.k),
                "J": float(r.J),
                "a1": float(r.a1),
                "phase_velocity": float(r.phase_velocity),
                "error_estimate": float(r.error_estimate),
                "n_modes": int(r.n_modes),
                "min_landing_slope": float(r.min_landing_slope),
            }
            if self.stability is not None:
                s = self.stability[i]
                rec.update(max_growth=float(s.max_growth), stable=bool(s.stable))
            out.append(rec)
        return out

    def to_dict(self) -> dict[str, Any]:
        """Law and parameters, the continuation parameter, status, message, the points, folds and reversals.

        ``points`` has one record per point (:meth:`point_records`), ``n_points``
        their number; the diagnostics also come per key as lists, and every
        located event under ``folds``, ``reversals`` and ``stability_changes``.
        """
        model = self.ripples[0].model if self.ripples else None
        d: dict[str, Any] = law_fields(model) if model is not None else {"model": "", "law_parameters": {}}
        d.update(parameter=self.parameter, n_points=len(self))
        d.update(status_fields(self.status, self.message))
        d.update(self.diagnostics())
        d["points"] = self.point_records()
        d["folds"] = [e.to_dict() for e in self.folds]
        d["reversals"] = [e.to_dict() for e in self.reversals]
        d["stability_changes"] = [e.to_dict() for e in self.stability_changes]
        d["events"] = [e.to_dict() for e in self.events if e.kind not in (FOLD, "v", "growth")]
        d["corrector_iterations"] = list(self.corrector_iterations)
        return plain(d)

    def to_dataset(self):
        """The branch as a CF-style :class:`xarray.Dataset` (dims ``point`` and ``mode``).

        See ``branch_to_dataset``.
        """
        return branch_to_dataset(self)


def parameter_value(ripple: TravellingRipple, parameter: str) -> float:
    """The value of the continuation parameter ``parameter`` at ``ripple`` (k, J or a law parameter)."""
    if parameter == "k":
        return float(ripple.k)
    if parameter == "J":
        return float(ripple.J)
    return float(getattr(ripple.model, parameter))


def branch_to_dataset(branch) -> object:
    """A :class:`~saltation.travelling.Branch` as a CF-style :class:`xarray.Dataset`.

    Dimension ``point`` (continuation order) with coordinates ``k`` and ``J`` along
    it, the diagnostics per point, flags as integers (``stable``: -1 not computed,
    0 unstable, 1 stable) and the Fourier coefficients over ``point`` x ``mode``.
    """
    d = branch.diagnostics()
    coords: dict[str, object] = {
        "point": np.arange(len(branch)),
        "k": ("point", d.pop("k")),
        "J": ("point", d.pop("J")),
    }
    law = branch.parameter not in ("k", "J")
    value = d.pop(branch.parameter) if law else None
    data: dict[str, object] = {key: ("point", val) for key, val in d.items()}
    model = branch.ripples[0].model if branch.ripples else None
    if law:
        # the continued law parameter, in the units its law declares
        spec = getattr(model, "parameters", {}).get(branch.parameter)
        units = getattr(spec, "units", "1") or "1"
        coords[branch.parameter] = ("point", value, {"long_name": f"law parameter {branch.parameter}", "units": units})
    data["n_modes"] = ("point", np.array([r.n_modes for r in branch.ripples], dtype=np.int32),
                       {"long_name": "Fourier modes of the point", "units": "1"})  # fmt: skip
    n = max((r.n_modes for r in branch.ripples), default=0)
    coeffs = np.zeros((len(branch), n), complex)
    for i, r in enumerate(branch.ripples):
        coeffs[i, : r.n_modes] = r.coefficients
    data["coefficients_real"] = (("point", "mode"), coeffs.real)
    data["coefficients_imag"] = (("point", "mode"), coeffs.imag)
    coords["mode"] = np.arange(n)
    parameters = {
        "parameter": branch.parameter,
        "status_name": branch.status.name,
        **(law_fields(model) if model is not None else {"model": ""}),
        "convention": "h = c0 + 2 Re sum c_m exp(i 2 pi m x / l), l = 2 pi / k",
    }
    ds = build_dataset(
        data,
        coords,
        command="saltation.travelling.continue_branch",
        kind=FILE_KIND,
        status=branch.status,
        message=branch.message,
        parameters=parameters,
        title=f"saltation: branch of travelling ripples, continuation in {branch.parameter}",
    )
    ds["status"].attrs["long_name"] = "why the continuation stopped"
    return ds
