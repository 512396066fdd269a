"""A family of travelling ripples as a problem of the continuation engine.

The comoving problem of a travelling ripple (``saltation._ripple``) is handed to
:func:`saltation.continuation.continue_curve` as a problem at every number of
modes (:class:`BranchFamily`, the engine's Discretisation) and, at one number of
modes, as F(y, p) with its Jacobian (:class:`BranchResolution`, the engine's
ContinuationProblem): unknowns y = (Re C_1..C_M, Im C_2..C_M, v) (the phase
fixed by Im C_1 = 0), parameter p = k (J fixed), J (k fixed) or a law
parameter (k and J fixed).
"""

from __future__ import annotations

import math

import numpy as np

from .._ripple import (
    NEWTON_TOL,
    ComovingProblem,
    LandingState,
    NewtonOutcome,
    TravellingRipple,
    pack_unknowns,
    real_rows,
    resolution_error,
    standard_free,
    unpack_unknowns,
)
from .._status import Outcome
from .._validation import check_integer
from ..continuation import CurvePoint, EvaluationError
from ..models import SaltationModel
from ._branch import PARAMETERS

__all__ = ["BranchFamily", "BranchResolution", "LAW_STEP", "pack_point", "unpack_point"]

#: Relative step of the central difference of the residual in a law parameter (its derivative
#: is O(1) per unit: truncation ~1e-12, round-off ~1e-16/1e-6 relative).
LAW_STEP = 1e-6


class BranchFamily:
    """The comoving problem at every resolution (the engine's Discretisation), in one parameter."""

    def __init__(self, model: SaltationModel, parameter: str, k: float, J: float, mean_height: float):
        self.base = model.with_flux(J)
        self.parameter = parameter
        self.k = k
        self.J = J
        self.mean_height = mean_height
        self._models: dict[float, SaltationModel] = {}
        spec = getattr(model, "parameters", {}).get(parameter) if parameter not in PARAMETERS else None
        self.bounds = (spec.min, spec.max) if spec is not None else (-math.inf, math.inf)

    def model_at(self, p: float) -> SaltationModel:
        """The law at the parameter value p (k: the fixed law; J: at flux p)."""
        if self.parameter == "k":
            return self.base
        got = self._models.get(p)
        if got is None:
            try:
                if self.parameter == "J":
                    got = self.base.with_flux(p)
                else:
                    got = self.base.with_parameter(self.parameter, p)
            except ValueError as exc:
                raise EvaluationError(str(exc)) from exc
            if len(self._models) > 16:
                self._models.clear()
            self._models[p] = got
        return got

    def kJ(self, p: float) -> tuple[float, float]:
        if self.parameter == "k":
            if not p > 0:
                raise EvaluationError(f"k must be > 0, got {p!r}")
            return p, self.J
        if self.parameter == "J":
            return self.k, p
        return self.k, self.J

    def problem(self, n_modes: int) -> BranchResolution:
        return BranchResolution(self, n_modes)

    def transfer(self, y: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        c, v = unpack_point(y, n_from, 0.0)
        out = np.zeros(n_to, complex)
        n = min(n_from, n_to)
        out[:n] = c[:n]
        return pack_point(out, v)

    def ripple(self, point: CurvePoint, problem: BranchResolution | None = None) -> TravellingRipple:
        """The point as a TravellingRipple (cached in the point)."""
        got = point.data.get("ripple")
        if got is not None and got.n_modes == point.n_modes:
            return got
        res = (
            problem
            if problem is not None and problem.n_modes == point.n_modes
            else BranchResolution(self, point.n_modes)
        )
        ripple = res.ripple(point)
        point.data["ripple"] = ripple
        return ripple

    def point_error(self, coarse: CurvePoint, fine: CurvePoint) -> float:
        err = resolution_error(self.ripple(coarse), self.ripple(fine))
        # at a fold the finer point is the one on the tangent's hyperplane: it differs in p too
        return max(err, 4.0 * abs(coarse.p - fine.p) / max(1.0, abs(coarse.p)))


def unpack_point(y: np.ndarray, n_modes: int, mean_height: float) -> tuple[np.ndarray, float]:
    m = n_modes - 1
    z = np.zeros(2 * m + 2)
    z[standard_free(m)] = y
    c, v, _ = unpack_unknowns(z, mean_height)
    return c, v


def pack_point(c: np.ndarray, v: float) -> np.ndarray:
    return pack_unknowns(c, v, 0.0)[standard_free(c.size - 1)]


class BranchResolution:
    """The comoving problem at one resolution as F(y, p) (the engine's ContinuationProblem)."""

    def __init__(self, family: BranchFamily, n_modes: int) -> None:
        self.family = family
        self.n_modes = check_integer("n_modes", n_modes, minimum=3)
        self.m = n_modes - 1
        self._columns = np.concatenate([standard_free(self.m), [2 * self.m + 1]])
        self._problems: dict[tuple[float, float], ComovingProblem] = {}
        self._last: LandingState | None = None
        self._key: tuple[bytes, float] | None = None
        self._state: LandingState | None = None
        self._v = 0.0

    def comoving(self, p: float) -> ComovingProblem:
        k, _ = self.family.kJ(p)
        key = (k, p if self.family.parameter not in PARAMETERS else 0.0)
        got = self._problems.get(key)
        if got is None:
            if len(self._problems) > 8:
                self._problems.clear()
            got = self._problems[key] = ComovingProblem(self.family.model_at(p), k, self.n_modes)
        return got

    def state(self, y: np.ndarray, p: float) -> LandingState:
        return self._state_v(y, p)[0]

    def _state_v(self, y: np.ndarray, p: float) -> tuple[LandingState, float]:
        """The landing state at (y, p) and the phase velocity in y; the last one is kept (the corrector
        asks for the residual and the Jacobian at the same point)."""
        key = (y.tobytes(), float(p))
        if self._key == key and self._state is not None:
            return self._state, self._v
        c, v = unpack_point(y, self.n_modes, self.family.mean_height)
        s = self.comoving(p).state(c, self._last)
        self._last = self._state = s
        self._key, self._v = key, v
        return s, v

    def residual(self, y: np.ndarray, p: float) -> np.ndarray:
        s, v = self._state_v(y, p)
        _, J = self.family.kJ(p)
        return real_rows(self.comoving(p).residual(s, v, J))

    def jacobian(self, y: np.ndarray, p: float) -> np.ndarray:
        s, v = self._state_v(y, p)
        _, J = self.family.kJ(p)
        problem = self.comoving(p)
        d_c, d_v, d_J = problem.jacobian(s, v, J)
        parameter = self.family.parameter
        if parameter == "J":
            d_p = d_J
        elif parameter == "k":
            d_p = problem.k_derivative(s, v, J)
        else:
            d_p = self._law_derivative(s, v, J, p)
        jac = real_rows(np.concatenate([d_c, d_v[:, None], d_p[:, None]], axis=1))
        return jac[:, self._columns]

    def _law_derivative(self, s: LandingState, v: float, J: float, p: float) -> np.ndarray:
        """d residual / d p of a law parameter: a central difference (one-sided at an end of its range)."""
        lo, hi = self.family.bounds
        h = LAW_STEP * max(1.0, abs(p))

        def residual_at(q: float) -> np.ndarray:
            other = ComovingProblem(self.family.model_at(q), self.family.k, self.n_modes)
            return other.residual(other.state(s.c, s), v, J)

        if p + h <= hi and p - h >= lo:
            return (residual_at(p + h) - residual_at(p - h)) / (2.0 * h)
        sign = -1.0 if p + h > hi else 1.0
        # second-order one-sided: (-3 f(p) + 4 f(p + s h) - f(p + 2 s h)) / (2 s h)
        f0 = self.comoving(p).residual(s, v, J)
        return (-3.0 * f0 + 4.0 * residual_at(p + sign * h) - residual_at(p + 2 * sign * h)) / (2.0 * sign * h)

    def ripple(self, point: CurvePoint) -> TravellingRipple:
        s = self.state(point.y, point.p)
        _k, J = self.family.kJ(point.p)
        problem = self.comoving(point.p)
        z = np.zeros(2 * self.m + 2)
        z[standard_free(self.m)] = point.y
        z[2 * self.m + 1] = J
        out = NewtonOutcome(z, [point.residual], Outcome.CONVERGED, s, point.iterations)
        return out.to_ripple(problem, self.family.model_at(point.p), self.family.mean_height, NEWTON_TOL)


# --------------------------------------------------------------- the branch
