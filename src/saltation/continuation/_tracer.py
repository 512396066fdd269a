"""The problem at its resolutions: a corrector for each, transfers between them, points and their error estimates.

A point's error estimate is its difference to the same point solved at twice
its modes (:meth:`Discretisation.point_error`); with an adaptive resolution a
point that misses ``tol`` is replaced by that finer point (the resolution only
grows), up to ``max_modes``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np

from .._errors import SaltationError
from ._corrector import Corrected, Solver
from ._types import FOLD, ContinuationProblem, CurvePoint, Discretisation, Observable

__all__ = ["Tracer"]


class Tracer:
    """The continuation's problem at every resolution, with its accuracy settings.

    ``tol`` None: no error estimates; ``estimate_points`` False: none of the
    points' (the events' only); ``adaptive``: refine a point that misses ``tol``.
    """

    def __init__(
        self,
        disc: Discretisation,
        *,
        residual_tol: float,
        observables: Mapping[str, Observable],
        tol: float | None,
        estimate_points: bool,
        adaptive: bool,
        max_modes: int,
    ) -> None:
        self.disc = disc
        self.residual_tol = residual_tol
        self.observables = dict(observables)
        self.tol = tol
        self.estimate_points = estimate_points
        self.adaptive = adaptive
        self.max_modes = max_modes
        self._solvers: dict[int, Solver] = {}

    def solver(self, n_modes: int) -> Solver:
        s = self._solvers.get(n_modes)
        if s is None:
            if len(self._solvers) > 4:
                self._solvers.clear()
            s = self._solvers[n_modes] = Solver(self.disc.problem(n_modes), self.residual_tol)
        return s

    def transfer_u(self, u: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        if n_from == n_to:
            return u.copy()
        return np.append(self.disc.transfer(u[:-1], n_from, n_to), u[-1])

    def transfer_t(self, t: np.ndarray, n_from: int, n_to: int) -> np.ndarray:
        out = self.transfer_u(t, n_from, n_to)
        return out / np.linalg.norm(out)

    def make_point(self, solver: Solver, c: Corrected, only: str | None = None) -> CurvePoint:
        """The point of a converged corrector, with its observables (``only`` that one; FOLD: none)."""
        point = CurvePoint(
            y=c.u[:-1].copy(),
            p=float(c.u[-1]),
            n_modes=solver.problem.n_modes,
            iterations=c.iterations,
            residual=c.residual,
        )
        self.observe(solver.problem, point, only)
        return point

    def observe(self, problem: ContinuationProblem, point: CurvePoint, only: str | None = None) -> None:
        """Evaluate the observables at ``point`` (``only`` that one; FOLD: none); NaN where one fails."""
        chosen = self.observables if only is None else {k: g for k, g in self.observables.items() if k == only}
        for name, g in chosen.items():
            try:
                point.observables[name] = float(g(problem, point))
            except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
                point.observables[name] = math.nan

    def at_fixed_p(self, solver: Solver, u_start: np.ndarray, p: float, *, fresh: bool = True) -> Corrected | None:
        """The point at parameter ``p`` from ``u_start`` (its p replaced by ``p``)."""
        normal = np.zeros(u_start.size)
        normal[-1] = 1.0
        u0 = u_start.copy()
        u0[-1] = p
        return solver.correct(u0, normal, fresh=fresh)

    def estimate(self, point: CurvePoint) -> tuple[float, CurvePoint | None]:
        """The point's error estimate from the point at twice its modes (and that point)."""
        n2 = 2 * point.n_modes
        fine_solver = self.solver(n2)
        u0 = self.transfer_u(point.u, point.n_modes, n2)
        c = self.at_fixed_p(fine_solver, u0, point.p)
        if c is None and point.tangent is not None:
            # near a fold the point at fixed p may not exist at 2N: the tangent's hyperplane does
            t = self.transfer_t(point.tangent, point.n_modes, n2)
            c = fine_solver.correct(u0, t)
        if c is None:
            return math.inf, None
        fine = self.make_point(fine_solver, c, only=FOLD)
        return float(self.disc.point_error(point, fine)), fine

    def settle(self, pt: CurvePoint, solver: Solver) -> tuple[CurvePoint, Solver]:
        """The point's error estimate, refining the resolution while it misses tol (adaptive)."""
        tol = self.tol
        if tol is None or not self.estimate_points:
            return pt, solver
        while True:
            if pt.error_estimate is None:
                err, fine = self.estimate(pt)
                pt.error_estimate = err
            else:
                err, fine = pt.error_estimate, None
            if err <= tol or not self.adaptive or 4 * pt.n_modes > self.max_modes:
                if pt.observables.keys() != self.observables.keys():
                    self.observe(solver.problem, pt)  # a refined point: its observables at its modes
                return pt, solver
            if fine is None:
                _, fine = self.estimate(pt)
                if fine is None:
                    return pt, solver
            fine.tangent = None if pt.tangent is None else self.transfer_t(pt.tangent, pt.n_modes, fine.n_modes)
            solver = self.solver(fine.n_modes)
            pt = fine

    def take_samples(self, solver: Solver, a: CurvePoint, b: CurvePoint, pending: list[float],
                     out: list[CurvePoint]) -> None:  # fmt: skip
        """Solve the points at the sample values between a and b (at b's resolution), in the order met."""
        lo, hi = sorted((a.p, b.p))
        hit = [s for s in pending if lo < s <= hi or (s == lo and s == b.p)]
        if not hit:
            return
        hit.sort(key=lambda s: (s - a.p) * (1.0 if b.p >= a.p else -1.0))
        ua = self.transfer_u(a.u, a.n_modes, b.n_modes)
        ub = b.u
        for s in hit:
            pending.remove(s)
            if s == b.p:
                out.append(b)
                continue
            w = (s - a.p) / (b.p - a.p)
            c = self.at_fixed_p(solver, (1 - w) * ua + w * ub, s, fresh=True)
            if c is not None:
                out.append(self.make_point(solver, c))
