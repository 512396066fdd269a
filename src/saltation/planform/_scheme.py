"""Exponential time stepping of the 2D state on the integrator core of :mod:`saltation.integrate`.

The same integrator as the 1D simulator (:class:`saltation.integrate.ETDIntegrator`:
the schemes of :data:`saltation.integrate.METHODS`, Hochbruck–Ostermann ETDRK4 by
default, the same :class:`~saltation.integrate.SpectralOptions`, controller,
co-moving frame, stiff-creep shift and rejected steps), applied to the flattened
2D coefficients ``c[q, m]`` with the full linear symbol
:math:`L_{qm} = \\sigma(\\kappa_m, \\ell_q) - i\\omega(\\kappa_m, \\ell_q)` [KBH eq. 20]
treated exactly. A nonlinear creep flux acts along the wind within each row, so
its excess diffusivity is the largest of the rows' and moves into the exact part
as ``-excess kappa_m^2``. For a y-independent bed the numbers are the 1D ones
operation by operation (tests/test_planform.py and tests/test_integrate.py check
the reduction, and the same steps, for every registered law).

A step whose landing points fail (:class:`~saltation.models.LandingPointError`),
whose stages become non-finite, or that ends on a bed the law cannot evaluate is
rejected and retried with ``dt * min_factor``; the run fails only below ``dt_min``.
"""

from __future__ import annotations

import numpy as np

from ..integrate import ETDIntegrator, SemilinearProblem, SpectralOptions, StepSizeError
from ..models import SaltationModel
from ._gain import PlanformGain
from ._layout import nyquist_row, rows_from_coefficients, x_wavenumbers, y_wavenumbers

__all__ = ["PlanformETDRK4", "PlanformStepError"]

#: Integrator options when none are given: the 1D defaults, co-moving frame included.
#: The frame matters: ``change_tol`` bounds the error against the change of the state
#: per step, and in the lab frame that change is the ripple's drift, so a lab-frame
#: run at the same tolerance is far less accurate (64 x 64 from noise, t = 100: the
#: amplitude differed by 40 % between the frames; the co-moving one agrees with a
#: run at 100 times tighter tolerance, benchmarks/bench_planform.py).
DEFAULT_OPTIONS = SpectralOptions()

#: The 2D step-size controller could not meet the tolerance above ``dt_min``: the
#: integrator's :class:`~saltation.integrate.StepSizeError` (one class for 1D and 2D).
PlanformStepError = StepSizeError


class PlanformETDRK4:
    """Exponential integration of :math:`\\partial_t c = L c + N(c)` on the 2D coefficients.

    Parameters
    ----------
    model : SaltationModel
    length_x, length_y : float
        Domain (L0).
    n_modes_x, n_rows : int
        ``M`` x coefficients and ``N_y`` rows.
    options : SpectralOptions, optional
        Default :data:`DEFAULT_OPTIONS` (the 1D defaults); ``variant`` picks the scheme.
    gain_method : str
        See :class:`~saltation.planform.PlanformGain`.
    fundamental : (int, int), optional
        ``(q, m)`` of the mode whose phase velocity sets the co-moving frame, as the
        1D scheme does with its fundamental; default: the least-squares drift of all
        modes, :math:`v = -\\sum \\kappa\\,\\mathrm{Im}(\\bar c\\,\\dot c) / \\sum \\kappa^2|c|^2`.
    nthreads : int
        finufft threads.
    nufft_eps : float, optional
        Requested accuracy of the 2D NUFFT (default: ``options.nufft_eps``, else the
        accuracy finufft accepts for its size, see :class:`~saltation.planform.PlanformGain`).
    """

    def __init__(
        self,
        model: SaltationModel,
        length_x: float,
        length_y: float,
        n_modes_x: int,
        n_rows: int,
        options: SpectralOptions | None = None,
        gain_method: str = "auto",
        fundamental: tuple[int, int] | None = None,
        nthreads: int = 1,
        nufft_eps: float | None = None,
    ) -> None:
        from ..models._base import quadrature_size

        self.model = model
        self.options = DEFAULT_OPTIONS if options is None else options
        if not isinstance(self.options, SpectralOptions):
            raise TypeError(f"options must be SpectralOptions, got {type(self.options).__name__}")
        self.shape = (int(n_rows), int(n_modes_x))
        self.length_x = float(length_x)
        n_quad = self.options.n_quad or quadrature_size(n_modes_x)
        nufft_eps = self.options.nufft_eps if nufft_eps is None else nufft_eps
        self.gainer = PlanformGain(
            model, length_x, length_y, n_modes_x, n_rows, n_quad, gain_method, nthreads, nufft_eps
        )
        kx = x_wavenumbers(n_modes_x, length_x)
        ky = y_wavenumbers(n_rows, length_y)
        self.kappa = np.broadcast_to(kx[None, :], self.shape).ravel().copy()
        self.ell = np.broadcast_to(ky[:, None], self.shape).ravel().copy()
        self.creep = np.asarray(model.creep_symbol(self.kappa, self.ell), dtype=complex)
        self.L = np.asarray(model.linear_symbol(self.kappa, self.ell), dtype=complex)
        self.L[0] = 0.0
        keep = np.ones(self.shape, dtype=bool)
        ny = nyquist_row(n_rows)
        if ny is not None:
            keep[ny] = False
        self._keep = keep.ravel()
        self.fundamental = None if fundamental is None else int(fundamental[0]) * self.shape[1] + int(fundamental[1])
        stiff = model.nonlinear_creep
        problem = SemilinearProblem(
            self.L, self._remainder, kappa=self.kappa, stiffness=self._stiffness if stiff else None
        )
        self.core = ETDIntegrator(problem, self.options, fundamental=self.fundamental, name="planform scheme")

    # state: the integrator's (t, steps, frame coefficients d (flat), frame offset X, frame velocity s)
    def start(self, coefficients: np.ndarray, t0: float = 0.0) -> None:
        c = np.array(coefficients, dtype=complex).reshape(-1)
        c[~self._keep] = 0.0
        self.core.start(c, t0)

    @property
    def t(self) -> float:
        return self.core.t

    @property
    def steps(self) -> int:
        return self.core.steps

    @property
    def dt(self) -> float:
        return self.core.dt

    @property
    def velocity(self) -> float:
        """Frame (drift) velocity of the last step (D/L0)."""
        return float(self.core.velocity)

    @property
    def evaluations(self) -> int:
        return self.core.evaluations

    @property
    def rejections(self) -> int:
        return self.core.rejections

    @property
    def total_rejections(self) -> int:
        return self.core.total_rejections

    @property
    def last_failure(self) -> str:
        return self.core.last_failure

    def coefficients(self) -> np.ndarray:
        """The state in the lab frame, shape ``(N_y, M)``."""
        return self.core.coefficients().reshape(self.shape)

    def _remainder(self, d: np.ndarray) -> np.ndarray:
        out = self.gainer.remainder(d.reshape(self.shape)).reshape(-1)
        out[0] = 0.0  # the mean height never moves (its remainder is 0 for a mass-conserving law)
        return out

    def _stiffness(self, d: np.ndarray) -> float:
        # The flux acts along x within each row: the largest excess over the rows.
        rows = rows_from_coefficients(d.reshape(self.shape))
        return self.model.creep_stiffness(rows, self.length_x, self.gainer.n_quad)  # type: ignore[attr-defined]

    def remainder(self, d: np.ndarray) -> np.ndarray:
        """Nonlinear remainder :math:`N(c) = \\mathrm{rhs}(c) - L c` (flat), as the 1D model computes it per row."""
        return self.core.remainder(np.asarray(d).reshape(-1))

    def drift_velocity(self, d: np.ndarray, Nd: np.ndarray, v_old: float = 0.0) -> float:
        """Phase velocity of the pattern from the instantaneous rotation of its modes (D/L0)."""
        return float(self.core.drift_velocity(d, Nd, v_old))

    def land(self, t: float) -> np.ndarray:
        """The bed (lab frame, ``(N_y, M)``) at ``t`` inside the last step, for output only (``core.land``)."""
        with np.errstate(under="ignore"):
            return self.core.land(t).reshape(self.shape)

    def advance(self, t_limit: float) -> None:
        """One accepted step, not beyond ``t_limit`` (rejected trials are retried smaller)."""
        # Modes of a noisy bed decay to nothing: their underflow is harmless.
        with np.errstate(under="ignore"):
            self.core.advance(t_limit)
