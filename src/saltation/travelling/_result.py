"""Result objects of the travelling-ripple solver: data + ``status`` + ``message``."""

from __future__ import annotations

import enum
import functools
from dataclasses import dataclass, field

import numpy as np

from ..diagnostics import RippleShape, ripple_shape
from ..models import SaltationModel

__all__ = ["BlochStability", "NewtonStatus", "TravellingRipple"]


class NewtonStatus(enum.IntEnum):
    """Outcome of a Newton solve."""

    CONVERGED = 0
    MAX_ITERATIONS = 1
    DIVERGED = 2


@dataclass(frozen=True)
class TravellingRipple:
    """A ripple :math:`h(x, t) = H(x - vt)` of the full model [KBH eq. 8].

    Attributes
    ----------
    model : SaltationModel
        Model (with its flux J) the ripple solves.
    k : float
        Wave number of the ripple (1/L0); the period is ``length = 2 pi / k``.
    coefficients : complex array, shape (n_modes,)
        Normalised rfft coefficients of H (see :mod:`saltation._fourier`); ``Im c_1 = 0``.
    phase_velocity : float
        v in units of D/L0 (positive downwind).
    residual : float
        Max-norm of ``rhs(C) + i kappa v C`` at the solution.
    iterations : int
        Newton iterations used by the final solve.
    status : NewtonStatus
    message : str
    residual_history : tuple of float
        Residual before each Newton step and at the end.
    min_landing_slope : float
        Minimum of dT/dxi at the solution; < 0 means the landing map folds.
    n_quad : int
        Quadrature points in xi.
    """

    model: SaltationModel
    k: float
    coefficients: np.ndarray
    phase_velocity: float
    residual: float
    iterations: int
    status: NewtonStatus
    message: str
    residual_history: tuple[float, ...] = ()
    min_landing_slope: float = float("nan")
    n_quad: int = 0

    @property
    def J(self) -> float:
        return float(self.model.J)

    @property
    def length(self) -> float:
        return float(2.0 * np.pi / self.k)

    @property
    def n_modes(self) -> int:
        return int(self.coefficients.shape[-1])

    @property
    def converged(self) -> bool:
        return self.status == NewtonStatus.CONVERGED

    @property
    def mean_height(self) -> float:
        return float(self.coefficients[0].real)

    @functools.cached_property
    def shape(self) -> RippleShape:
        """Harmonic amplitudes and phases [KBH eq. 31] via :func:`saltation.diagnostics.ripple_shape`.

        Computed once (a continuation asks for a1 at every point); the ripple is frozen.
        """
        return ripple_shape(self.coefficients)

    @property
    def a1(self) -> float:
        return self.shape.a1

    @property
    def diagnostics(self) -> dict[str, float]:
        """The shared diagnostic keys plus ``residual`` and ``iterations``."""
        d: dict[str, float] = dict(self.shape.to_dict())
        d.update(
            phase_velocity=float(self.phase_velocity),
            residual=float(self.residual),
            iterations=int(self.iterations),
        )
        return d

    def profile(self, x: np.ndarray) -> np.ndarray:
        """H at the points ``x`` (comoving coordinate, units of L0)."""
        from .._fourier import PeriodicProfile

        return PeriodicProfile(np.asarray(self.coefficients, dtype=complex), self.length)(np.asarray(x))


@dataclass(frozen=True)
class BlochStability:
    """Floquet–Bloch spectrum of a travelling ripple in the comoving frame.

    Perturbations :math:`e^{\\lambda t} e^{i\\mu x} p(x)` with p of the ripple's
    period; ``mu`` covers the half Brillouin zone [0, k/2] (the spectrum at -mu is
    the complex conjugate of that at mu).

    Attributes
    ----------
    mu : array
        Bloch wave numbers (1/L0), sorted.
    growth : array
        Largest Re(lambda) at each mu, excluding at mu = 0 the two neutral modes
        (translation and mean height).
    spectrum : complex array, shape (len(mu), N)
        All eigenvalues at each mu (neutral ones included), by decreasing real part.
    max_growth : float
        Largest growth rate over mu (units of D/L0^2).
    mu_max : float
        Bloch wave number where it is attained.
    stable : bool
        ``max_growth <= growth_tol``.
    growth_tol : float
        Growth rates below this count as zero (round-off and discretisation error).
    n_bloch_modes : int
        Fourier modes per sign kept in the Bloch problem (N = 2 n_bloch_modes + 1).
    neutral_defect : float
        Distance from 0 of the two neutral eigenvalues at mu = 0: the numerical error.
    max_scaled_growth : float
        Largest growth(mu) / mu^2 over mu > 0. It stays finite as mu -> 0 (the phase
        and mean branches grow like -D mu^2), so its sign changes at the Eckhaus
        boundary whether the instability sets in at long waves or at finite mu.
    mu_scaled : float
        Where the scaled growth is largest.
    """

    mu: np.ndarray
    growth: np.ndarray
    spectrum: np.ndarray
    max_growth: float
    mu_max: float
    stable: bool
    growth_tol: float
    n_bloch_modes: int
    neutral_defect: float = 0.0
    max_scaled_growth: float = float("nan")
    mu_scaled: float = float("nan")
    message: str = field(default="")

    @property
    def status(self) -> str:
        return "stable" if self.stable else "unstable"
