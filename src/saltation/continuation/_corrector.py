"""The corrector: Newton's method with the chord on F(y, p) = 0 and a hyperplane, and the curve's unit tangent.

A Jacobian is taken at the corrector's start and kept while the residual
contracts (the chord); it also gives the tangent of the point it converges to.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.linalg.lapack import dgetrf as _DGETRF
from scipy.linalg.lapack import dgetrs as _DGETRS

from .._errors import SaltationError
from ._types import ContinuationProblem

__all__ = ["Corrected", "Solver"]

#: Residual evaluations of one corrector before it gives up.
CORRECTOR_MAX_ITERATIONS = 12
#: Fresh Jacobians one corrector may take when the chord iteration stops contracting.
CORRECTOR_REFRESHES = 2
#: A chord step that does not shrink the residual by this factor takes a fresh Jacobian.
CONTRACTION = 0.5
#: The arclength condition holds when |t.(u - u_pred)| is below this times max(1, |u|).
ARC_TOL = 1e-10


@dataclass
class Corrected:
    """A converged corrector: the point u = (y, p), its residual evaluations and what step control reads."""

    u: np.ndarray
    iterations: int
    residual: float
    refreshed: bool
    contraction: float = 0.0
    #: The first correction and the residual it was taken from (max-norm), for step control.
    first_step: np.ndarray | None = None
    first_residual: float = 0.0


def _lu_factor(a: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """LU factors of a square matrix by LAPACK's dgetrf, called directly.

    Why not scipy.linalg.lu_factor: its argument handling costs as much as the
    factorisation of the small (2N + 1)-square systems of a branch (tens of
    microseconds a point). Raises ValueError for a non-finite matrix and
    LinAlgError for a singular one, as lu_factor with check_finite does.
    """
    if not np.all(np.isfinite(a)):
        raise ValueError("the corrector's matrix has non-finite entries")
    lu, piv, info = _DGETRF(a)
    if info < 0:
        raise np.linalg.LinAlgError(f"dgetrf: argument {-info} is illegal")
    if info > 0:
        raise np.linalg.LinAlgError(f"the corrector's matrix is singular (dgetrf: U[{info - 1}, {info - 1}] = 0)")
    return lu, piv


def _lu_solve(factors: tuple[np.ndarray, np.ndarray], b: np.ndarray) -> np.ndarray:
    """Solve with the factors of :func:`_lu_factor` (dgetrs)."""
    x, info = _DGETRS(factors[0], factors[1], b)
    if info != 0:
        raise np.linalg.LinAlgError(f"dgetrs: argument {-info} is illegal")
    return x


class Solver:
    """Chord-Newton corrector and tangents of one resolution; keeps its last Jacobian."""

    def __init__(self, problem: ContinuationProblem, residual_tol: float) -> None:
        self.problem = problem
        self.tol = residual_tol
        self.jac: np.ndarray | None = None
        self._lu: tuple[Any, np.ndarray] | None = None  # LU of [jac; normal] for self._normal
        self._normal: np.ndarray | None = None
        self._at: np.ndarray | None = None  # where self.jac was taken

    def refresh(self, u: np.ndarray) -> None:
        """A fresh Jacobian at u (kept if it is already there)."""
        if self._at is not None and self._at.shape == u.shape and np.array_equal(self._at, u):
            return
        self.jac = np.asarray(self.problem.jacobian(u[:-1], float(u[-1])), dtype=float)
        self._at = u.copy()
        self._lu = None

    def _factor(self, normal: np.ndarray) -> tuple[Any, np.ndarray]:
        if self._lu is None or self._normal is None or not np.array_equal(normal, self._normal):
            assert self.jac is not None
            self._lu = _lu_factor(np.vstack([self.jac, normal]))
            self._normal = normal.copy()
        return self._lu

    def correct(
        self, u_pred: np.ndarray, normal: np.ndarray, start: np.ndarray | None = None, *, fresh: bool = True
    ) -> Corrected | None:
        """Solve F(u) = 0, normal.(u - u_pred) = 0 from ``start`` (default ``u_pred``), or None.

        ``fresh``: take a Jacobian at the start (else the kept one, refreshed when the chord stalls).
        """
        u = (u_pred if start is None else start).astype(float, copy=True)
        refreshes = 0
        refreshed = False
        res_prev = math.inf
        contraction = 0.0
        first_step: np.ndarray | None = None
        first_residual = 0.0
        try:
            if fresh or self.jac is None or self.jac.shape[0] + 1 != u.size:
                # a Jacobian asked for at the start: not a sign that the chord stalled
                self.refresh(u)
            for it in range(CORRECTOR_MAX_ITERATIONS):
                r = np.asarray(self.problem.residual(u[:-1], float(u[-1])), dtype=float)
                res = float(np.max(np.abs(r)))
                arc = float(normal @ (u - u_pred))
                if not math.isfinite(res):
                    return None
                if math.isfinite(res_prev) and res_prev > 0:
                    contraction = max(contraction, res / res_prev)
                if res <= self.tol and abs(arc) <= ARC_TOL * max(1.0, float(np.linalg.norm(u))):
                    return Corrected(u, it + 1, res, refreshed, contraction, first_step, first_residual)
                if res > CONTRACTION * res_prev:
                    if refreshes == CORRECTOR_REFRESHES:
                        return None
                    refreshes += 1
                    refreshed = True
                    self.refresh(u)
                res_prev = res
                # r is finite (checked above), the factors were checked when made; the step is checked below
                step = _lu_solve(self._factor(normal), -np.append(r, arc))
                if not np.all(np.isfinite(step)):
                    return None
                if first_step is None:
                    first_step, first_residual = step, res
                u = u + step
        except (SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError):
            # ValueError: a non-finite matrix (check_finite) or a parameter the problem refused
            return None
        return None

    def tangent(self, u: np.ndarray, orientation: np.ndarray | None, direction: float) -> np.ndarray:
        """Unit tangent at u from the kept Jacobian, oriented like ``orientation`` (or ``direction`` in p)."""
        if self.jac is None or self.jac.shape[0] + 1 != u.size:
            self.refresh(u)
        assert self.jac is not None
        if orientation is None:
            dz = np.linalg.solve(self.jac[:, :-1], -self.jac[:, -1])
            t = np.append(dz, 1.0) * direction
        else:
            rhs = np.zeros(u.size)
            rhs[-1] = 1.0
            t = _lu_solve(self._factor(orientation), rhs)
        return t / np.linalg.norm(t)
