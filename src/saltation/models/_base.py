"""The saltation-model abstraction that every solver in saltation consumes.

A model is a small frozen dataclass. It supplies

* its **linear symbol** :math:`\\sigma_k - i\\omega_k` (creep plus ``J`` times the
  saltation part), used by linear theory, by the exponential integrator and as
  the linear part of the Newton and weakly nonlinear solvers, and
* its **saltation relation** as a map from takeoff points :math:`\\xi` to landing
  points :math:`T(\\xi)`, together with the derivative of that map with respect
  to the profile.

From these two pieces this base class builds, once, the right-hand side of the
evolution equation [Kurtze, Both & Hong (KBH), eq. 8]

.. math:: h_t = h_{xx} + J\\left(\\frac{d\\xi}{dx} - 1\\right)

in Fourier space. The gain term is the density of landing points: its Fourier
coefficient is :math:`(J/\\ell)\\int_0^\\ell e^{-i\\kappa T(\\xi)}\\,d\\xi`, which sums
over every takeoff point that lands at a given :math:`x` as KBH Section II asks,
and conserves the mean height exactly (the :math:`\\kappa = 0` coefficient is
``J`` for any profile). The trapezoid rule in :math:`\\xi` is spectrally accurate
for a smooth periodic profile.

A new saltation law is one new subclass: implement :meth:`saltation_symbol`,
:meth:`landing_points` and :meth:`landing_sensitivity`.
"""

from __future__ import annotations

import dataclasses
import functools
import os
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Protocol

import numpy as np

from .._errors import SaltationError
from .._fourier import (
    PROFILE_NUFFT_MIN_MODES,
    PeriodicProfile,
    fourier_powers,
    from_grid,
    nufft_tolerance,
    planned_nufft,
    to_grid,
    wavenumbers,
)
from .._validation import check_integer, check_positive
from ..limits import check_domain

__all__ = [
    "SaltationModel",
    "Profile",
    "quadrature_size",
    "LandingPointError",
    "landing_density",
    "nufft_accuracy",
    "call_with_nufft_eps",
]

#: Quadrature points per retained Fourier mode. The integrand e^{-i kappa T}
#: has a wider spectrum than h, so the trapezoid rule needs more points than
#: the state has modes; 4 keeps aliasing below round-off for the smooth ripples
#: of the paper (tests/test_models.py checks the convergence).
QUADRATURE_POINTS_PER_MODE = 4

#: From this many modes on, the landing-point sums go through finufft (type 1)
#: instead of powers by recurrence. Measured on a 2-core machine
#: (n_quad = 4 modes): 32 modes, direct exp 90 us, recurrence 33 us, finufft
#: 47 us; 128 modes, 2400 / 360 / 93 us; 512 modes, 30000 / 7100 / 160 us.
NUFFT_MIN_MODES = 64
#: finufft's ``spread_sort`` for the landing sums: 0, no bin sort of the points. The landing points
#: come in takeoff order, which a landing map (monotone, or folded only locally) keeps nearly sorted
#: but for one wrap-around, so spreading them as they come is as cache-friendly as sorting them, and
#: the sort was a sixth of the transform (8192 points: setpts 0.056 ms sorted, 0.022 ms not; execute
#: 0.31 ms either way; finufft 2.6.0, benchmarks/bench_dynamics.py's case).
LANDING_SORT = 0


class LandingPointError(SaltationError):
    """The saltation relation could not be solved for a landing point."""


class Profile(Protocol):
    """What a saltation relation needs of the profile: values off the grid."""

    @property
    def length(self) -> float: ...

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray: ...


def quadrature_size(n_modes: int, points_per_mode: int = QUADRATURE_POINTS_PER_MODE) -> int:
    """Default number of quadrature points in xi for ``n_modes`` coefficients."""
    return max(2 * n_modes, points_per_mode * n_modes)


def min_landing_slope(xi: np.ndarray, landing: np.ndarray, length: float) -> float:
    """Minimum of :math:`dT/d\\xi` of a landing map on the equispaced takeoff grid ``xi``.

    The spectral derivative of the periodic excess :math:`T - \\xi` (period
    ``length``). Negative where the landing map folds. The one implementation,
    used by :meth:`SaltationModel.min_landing_slope` and by the comoving
    states of travelling ripples.
    """
    n = np.size(xi)
    excess = np.fft.rfft(np.asarray(landing, dtype=float) - xi)
    kappa = 2.0 * np.pi * np.arange(excess.size) / length
    slope = 1.0 + np.fft.irfft(1j * kappa * excess, n)
    return float(slope.min())


def nufft_accuracy(n_modes: int) -> float:
    """Relative accuracy of the NUFFTs a solver with ``n_modes`` coefficients uses (0 where it uses none).

    The landing sums (:func:`landing_density`, ``2 n_modes - 1`` modes, from
    :data:`NUFFT_MIN_MODES`) and the off-grid profile
    (:class:`~saltation.PeriodicProfile`, ``2 n_modes``, from
    ``PROFILE_NUFFT_MIN_MODES``) are computed to this accuracy
    (:func:`saltation._fourier.nufft_tolerance`, the one finufft accepts for their
    size), so no error estimate of such a result may be below it.
    """
    accuracy = 0.0
    if n_modes >= NUFFT_MIN_MODES:
        accuracy = nufft_tolerance(2 * n_modes - 1)
    if n_modes >= PROFILE_NUFFT_MIN_MODES:
        accuracy = max(accuracy, nufft_tolerance(2 * n_modes))
    return accuracy


@functools.lru_cache(maxsize=8)
def _unit_strengths(n: int) -> np.ndarray:
    # The landing density's strengths are all one: one read-only array per size, not one per call.
    ones = np.ones(n, dtype=complex)
    ones.setflags(write=False)
    return ones


@functools.lru_cache(maxsize=1)
def _batch_pool():
    """Threads for the landing sums of a batch of beds: one per core this process may use (None if one)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        cores = os.cpu_count() or 1
    if cores < 2:
        return None
    from concurrent.futures import ThreadPoolExecutor

    return ThreadPoolExecutor(max_workers=cores, thread_name_prefix="saltation-landing")


@functools.lru_cache(maxsize=64)
def _takeoff_grid(n_quad: int, length: float) -> np.ndarray:
    # The equispaced takeoff points of a period: the same at every right-hand side (read-only).
    xi = np.arange(n_quad) * (length / n_quad)
    xi.setflags(write=False)
    return xi


@functools.lru_cache(maxsize=64)
def _cached_symbols(model: SaltationModel, n_modes: int, length: float) -> tuple[np.ndarray, np.ndarray]:
    """Creep and full linear symbols on the modes of a period (read-only), for the right-hand side."""
    kappa = wavenumbers(n_modes, length)
    creep = np.asarray(model.creep_symbol(kappa), dtype=complex)
    full = np.asarray(model.linear_symbol(kappa), dtype=complex)
    creep.setflags(write=False)
    full.setflags(write=False)
    return creep, full


def call_with_nufft_eps(method: Any, *args: Any, nufft_eps: float) -> np.ndarray:
    """``method(*args)``, with ``nufft_eps`` only when one is asked for: a model whose
    ``rhs``/``gain_coefficients`` predates the keyword still runs at the default accuracy."""
    return method(*args, nufft_eps=nufft_eps) if nufft_eps else method(*args)


def landing_density(landing: np.ndarray, n_modes: int, length: float, eps: float = 0.0) -> np.ndarray:
    """Fourier coefficients of the landing-point density, :math:`(1/N_q)\\sum_j e^{-i\\kappa_m T_j}`.

    Below :data:`NUFFT_MIN_MODES` modes by powers of :math:`e^{-i\\kappa_1 T_j}`
    (recurrence), above by a type-1 non-uniform FFT at the accuracy finufft
    accepts for the size (:func:`nufft_accuracy`, about ``2 n_modes`` ulps); both
    agree with the direct sum to that (tests/test_simulation_kernels.py). The ``m = 0`` entry is
    set to exactly 1, its value for any profile, so the mean height is conserved
    to round-off by any integrator that keeps the ``m = 0`` remainder at zero.
    ``eps`` > 0 asks finufft for that relative accuracy instead (never below the size's floor).
    """
    landing = np.asarray(landing, dtype=float)
    if landing.ndim > 1:
        # A batch of beds (leading axes): one density per bed. finufft releases the GIL, so the beds'
        # transforms run on the cores this process may use (each thread keeps its own plans); every
        # bed's numbers are those it would have alone.
        rows = landing.reshape(-1, landing.shape[-1])
        pool = _batch_pool() if rows.shape[0] > 1 and n_modes >= NUFFT_MIN_MODES else None
        if pool is None:
            out = np.array([landing_density(row, n_modes, length, eps) for row in rows])
        else:
            out = np.array(list(pool.map(lambda row: landing_density(row, n_modes, length, eps), rows)))
        return out.reshape(*landing.shape[:-1], n_modes)
    n = landing.size
    if n_modes < NUFFT_MIN_MODES:
        out = fourier_powers(landing, n_modes, length, sign=-1).sum(axis=0) / n
    else:
        angles = landing * (2.0 * np.pi / length)
        np.mod(angles, 2.0 * np.pi, out=angles)
        full = planned_nufft(
            1, (angles,), _unit_strengths(n), 2 * n_modes - 1, isign=-1, requested=eps, spread_sort=LANDING_SORT
        )
        out = full[n_modes - 1 :] / n
    out[0] = 1.0
    return out


def weighted_landing_density(
    landing: np.ndarray, weights: np.ndarray, n_modes: int, length: float, eps: float = 0.0
) -> np.ndarray:
    """:math:`(1/N_q)\\sum_j w_j e^{-i\\kappa_m T_j}` for m = 0..n_modes-1 (powers, or finufft at large sizes)."""
    landing = np.asarray(landing, dtype=float)
    w = np.asarray(weights, dtype=float)
    n = landing.size
    if n_modes < NUFFT_MIN_MODES:
        return w @ fourier_powers(landing, n_modes, length, sign=-1) / n
    angles = np.mod(landing * (2.0 * np.pi / length), 2.0 * np.pi)
    full = planned_nufft(
        1, (angles,), w.astype(complex), 2 * n_modes - 1, isign=-1, requested=eps, spread_sort=LANDING_SORT
    )
    return full[n_modes - 1 :] / n


@dataclass(frozen=True)
class SaltationModel(ABC):
    """Base class of the ripple models.

    Parameters
    ----------
    J : float
        Dimensionless saltation flux :math:`J = A b L_0 N / D` [KBH eq. 7], > 0.
    """

    J: float

    #: Short name used by the CLI and in result files.
    name: ClassVar[str] = ""
    #: Human-readable name.
    label: ClassVar[str] = ""
    #: True if adding a constant to h leaves the dynamics unchanged.
    height_shift_invariant: ClassVar[bool] = False
    #: Where the paper prints this relation's weakly nonlinear expansion of each
    #: diagnostic (``a1``, ``phase_velocity``, ``r2``, ``r3``, ``theta2``, ``theta3``), for captions.
    series_equations: ClassVar[dict[str, str]] = {}
    #: True if the landing points solve an equation (then a ``guess`` warm-starts it).
    implicit_landing: ClassVar[bool] = False
    # What the solvers ask of every model, declared here with the values of a plain landing map
    # (uniform takeoff, one landing point per grain, h_xx creep); a SaltationLaw derives them from
    # what it implements, so that no solver has to test a model's type or name.
    #: Equation reference or source of the relation.
    equation: ClassVar[str] = ""
    #: What the relation implements beyond the Nishimori–Ouchi defaults (see ``LAW_PARTS``).
    implements: ClassVar[frozenset[str]] = frozenset()
    #: Physical parameters by field name (a SaltationLaw's :class:`~saltation.models.LawParameter`).
    parameters: ClassVar[Mapping[str, Any]] = {}
    #: True if the takeoff rate is 1 for every bed (the loss term is J).
    uniform_takeoff: ClassVar[bool] = True
    #: True if every grain lands at its landing point (no distribution of hop lengths).
    deterministic: ClassVar[bool] = True
    #: True if the relation depends on slopes h' (the solvers then take the general Jacobian).
    slope_dependent: ClassVar[bool] = False
    #: True if the relation has a nonlinear creep flux (a SaltationLaw's ``creep_flux``).
    nonlinear_creep: ClassVar[bool] = False
    #: True where the paper's Appendix [KBH eqs. A-1 to A-16] derives this relation's Eckhaus
    #: boundary: its two relations only.
    printed_appendix: ClassVar[bool] = False
    #: Cost of one right-hand side relative to the Nishimori–Ouchi relation's at the same size
    #: (benchmarks/bench_laws.py), for sizing the work a law is given.
    relative_cost: ClassVar[float] = 1.0

    def __post_init__(self) -> None:
        # The flux's domain of validity is declared with the other parameters' (saltation.limits).
        object.__setattr__(self, "J", check_domain("J", self.J))

    @property
    def analytic_amplitude_scale(self) -> float:
        """Fraction of the weakly nonlinear engine's Cauchy radius within which this law is analytic.

        The interaction coefficients are Cauchy integrals over complex profiles of size
        ``CAUCHY_RADIUS / kappa`` (saltation.weakly_nonlinear); a law whose landing map
        is singular at smaller amplitudes (a steep effective slope) returns a factor
        below 1, and the test suite checks each law's coefficients at half the radius.
        """
        return 1.0

    @classmethod
    def origin(cls) -> str:
        """Where this class comes from, for messages: ``"package NAME, module.Class"``, or its module
        and class (the package read from the installed distributions' metadata)."""
        import importlib.metadata

        where = f"{cls.__module__}.{cls.__qualname__}"
        try:
            found = importlib.metadata.packages_distributions().get(cls.__module__.partition(".")[0]) or []
        except Exception:  # unreadable metadata: named by its class alone
            found = []
        return f"package {found[0]}, {where}" if found else where

    def _first_use(self) -> None:
        """Check what this law's methods return, once per instance (:mod:`saltation.models._law_output`).

        Called where the solvers first call a law's own methods; a flag on the
        instance makes every later call one attribute look-up.
        """
        if not getattr(self, "_saltation_output_checked", False):
            from ._law_output import check_law_output

            check_law_output(self)

    def with_flux(self, J: float) -> SaltationModel:
        """The same saltation law at another flux ``J``."""
        return dataclasses.replace(self, J=J)

    @property
    def parameter_values(self) -> dict[str, float]:
        """The law's physical parameters and their values (empty for a relation without any)."""
        return {key: float(getattr(self, key)) for key in self.parameters}

    def with_parameter(self, name: str, value: float) -> SaltationModel:
        """The same law with one parameter (or ``J``) changed, validated by the law."""
        if name not in self.parameters and name != "J":
            raise ValueError(f"name must be one of {', '.join(['J', *self.parameters])}, got {name!r}")
        return dataclasses.replace(self, **{name: value})

    # ------------------------------------------------------------------ linear
    def creep_symbol(self, k: np.ndarray, ky: np.ndarray | float = 0.0) -> np.ndarray:
        """Fourier symbol of the creep term, :math:`-(k^2 + k_y^2)` [KBH eqs. 8, 20]."""
        self._first_use()  # the first call of a solver that reads the law's parts itself (the comoving frame)
        k = np.asarray(k, dtype=float)
        return -(k**2) - np.asarray(ky, dtype=float) ** 2 + 0j

    @abstractmethod
    def saltation_symbol(self, k: np.ndarray) -> np.ndarray:
        """Fourier symbol of the linearised gain term per unit flux ``J``."""

    def linear_symbol(self, k: np.ndarray, ky: np.ndarray | float = 0.0) -> np.ndarray:
        """Complex growth rate :math:`\\sigma_k - i\\omega_k` of the mode e^{ikx} [KBH eq. 12].

        A perturbation evolves as :math:`h_k(t) \\propto e^{(\\sigma_k - i\\omega_k)t}`.
        """
        self._first_use()
        k = np.asarray(k, dtype=float)
        return self.creep_symbol(k, ky) + self.J * self.saltation_symbol(k)

    def unstable_wavenumber_bound(self) -> float:
        """A wave number above which no mode grows.

        For a saltation symbol with :math:`|\\mathrm{Re}\\,S(k)| \\le k` (flight length
        one, as in both relations of the paper), :math:`\\sigma_k < 0` for ``k > J``.
        Subclasses with other saltation laws override this.
        """
        return max(self.J, 2.0 * np.pi) + 2.0 * np.pi

    # --------------------------------------------------------------- nonlinear
    @abstractmethod
    def landing_points(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile, guess: np.ndarray | None = None
    ) -> np.ndarray:
        """Landing point :math:`T(\\xi)` of a grain taking off at each ``xi``.

        Parameters
        ----------
        xi : array
            Takeoff points (equispaced over one period).
        h_xi : array
            Profile height at ``xi``.
        profile : Profile
            The profile, for values at points off the grid.
        guess : array, optional
            Landing points of a nearby profile, to start an implicit relation's
            solver from (explicit relations ignore it).
        """

    def landing_points_rows(
        self,
        xi: np.ndarray,
        h_xi: np.ndarray,
        coefficients: np.ndarray,
        length: float,
        guess: np.ndarray | None = None,
    ) -> np.ndarray:
        """Landing points of many profiles on the same takeoff points: the rows of a 2D bed.

        Parameters
        ----------
        xi : array, shape (n,)
            Takeoff points, shared by every row.
        h_xi : array, shape (rows, n)
            Each row's height at ``xi``.
        coefficients : complex array, shape (rows, M)
            Each row's normalised real-FFT coefficients (period ``length``, units of L0).
        length : float
            Period of the rows (units of L0).
        guess : array, shape (rows, n), optional
            As in :meth:`landing_points`, per row.

        Returns
        -------
        array, shape (rows, n)
            Row j is :meth:`landing_points` of row j. This default solves row by row;
            a relation with a faster way to do all rows at once overrides it.
        """
        self._first_use()
        out = np.empty(np.shape(h_xi), dtype=float)
        for j in range(len(out)):
            profile = PeriodicProfile(coefficients[j], length)
            out[j] = self.landing_points(xi, h_xi[j], profile, guess=None if guess is None else guess[j])
        return out

    @abstractmethod
    def landing_sensitivity(
        self,
        xi: np.ndarray,
        landing: np.ndarray,
        profile: Profile,
        dh_xi: np.ndarray,
        dh_landing: np.ndarray,
    ) -> np.ndarray:
        """Change of the landing points under a profile change ``dh``.

        ``dh_xi`` and ``dh_landing`` are ``dh`` at the takeoff and landing points;
        they may carry a trailing axis of several directions at once.
        """

    def paper_takeoff_rule(self, h: np.ndarray, dx: float, length: float) -> tuple[np.ndarray, np.ndarray | float]:
        """The saltation relation on the sites of the paper's finite-difference scheme [KBH Sec. V].

        Returns ``(e, b)``: a grain from site ``j`` lands at ``x_j + e_j``, and the
        sites ``x_i`` are read as ``x_i + b_i``. The scheme finds the takeoff
        points of the grains that land at ``x_i`` as the nearest upwind sign
        change of :math:`G_i(p) = e_{i-p} - p\\,\\Delta x - b_i` and uses
        :math:`d\\xi/dx = (1 + b'_i)\\,\\Delta x / (G_i(p) - G_i(p+1))`.

        The default takes the landing points of this law itself
        (:meth:`landing_points` of the sites, the profile interpolated
        spectrally) and ``b = 0``, which is right for any law; the paper's
        relations override it with their printed rule.

        Parameters
        ----------
        h : array
            Heights on the ``n`` sites ``x_j = j dx``.
        dx : float
            Site spacing (L0).
        length : float
            Period (L0).
        """
        self._first_use()
        n = h.size
        profile = PeriodicProfile(from_grid(h, n // 2), length)
        xi = np.arange(n) * dx
        return self.landing_points(xi, h, profile) - xi, 0.0

    def landing_map(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None
    ) -> tuple[np.ndarray, np.ndarray, PeriodicProfile]:
        """Takeoff grid, landing points and profile for the state ``coefficients``."""
        self._first_use()
        coefficients = np.asarray(coefficients, dtype=complex)
        n_modes = coefficients.shape[-1]
        n_quad = quadrature_size(n_modes) if n_quad is None else check_integer("n_quad", n_quad, minimum=2 * n_modes)
        length = check_positive("length", length)
        profile = PeriodicProfile(coefficients, length)
        xi = _takeoff_grid(n_quad, length)
        h_xi = to_grid(coefficients, n_quad)
        return xi, self.landing_points(xi, h_xi, profile), profile

    def gain_coefficients(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None, *, nufft_eps: float = 0.0
    ) -> np.ndarray:
        """Fourier coefficients of the gain term :math:`J\\,d\\xi/dx` [KBH eq. 8].

        Computed as the density of landing points,
        :math:`G_m = (J/N_q) \\sum_j e^{-i\\kappa_m T(\\xi_j)}`, by :func:`landing_density`
        (powers by recurrence or finufft, whichever is faster at this size, at the
        accuracy ``nufft_eps`` if > 0); :meth:`gain_coefficients_direct` is the
        direct-sum reference.
        """
        _xi, landing, _ = self.landing_map(coefficients, length, n_quad)
        return self.J * landing_density(landing, np.shape(coefficients)[-1], length, nufft_eps)

    def gain_coefficients_direct(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None
    ) -> np.ndarray:
        """Reference for :meth:`gain_coefficients`: the direct sum, one ``exp`` per point and mode."""
        _xi, landing, _ = self.landing_map(coefficients, length, n_quad)
        kappa = wavenumbers(np.shape(coefficients)[-1], length)
        phases = np.exp(-1j * np.multiply.outer(landing, kappa))
        return self.J * phases.mean(axis=0)

    def _symbols(self, n_modes: int, length: float) -> tuple[np.ndarray, np.ndarray]:
        """Creep and linear symbols on ``n_modes`` modes of a period ``length``: computed once per size.

        A time stepper asks for them at every right-hand side (the saltation
        symbol's exponentials were a tenth of a long bed's right-hand side).
        """
        try:
            return _cached_symbols(self, int(n_modes), float(length))
        except TypeError:  # a law with an unhashable field: no cache
            kappa = wavenumbers(n_modes, length)
            creep = np.asarray(self.creep_symbol(kappa), dtype=complex)
            return creep, np.asarray(self.linear_symbol(kappa), dtype=complex)

    def rhs(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None, *, nufft_eps: float = 0.0
    ) -> np.ndarray:
        """Time derivative of the coefficients, :math:`\\partial_t \\hat h_m` [KBH eq. 8].

        ``nufft_eps`` > 0: the accuracy asked of the landing sums' NUFFT (:meth:`gain_coefficients`).
        """
        c = np.asarray(coefficients, dtype=complex)
        creep, _ = self._symbols(c.shape[-1], length)
        out = creep * c + call_with_nufft_eps(self.gain_coefficients, c, length, n_quad, nufft_eps=nufft_eps)
        out[..., 0] -= self.J
        return out

    def nonlinear_remainder(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None, *, nufft_eps: float = 0.0
    ) -> np.ndarray:
        """:meth:`rhs` minus the linear symbol times the state: the part an ETD scheme integrates."""
        c = np.asarray(coefficients, dtype=complex)
        _, linear = self._symbols(c.shape[-1], length)
        out = call_with_nufft_eps(self.rhs, c, length, n_quad, nufft_eps=nufft_eps)
        out -= linear * c
        return out

    def min_landing_slope(self, coefficients: np.ndarray, length: float, n_quad: int | None = None) -> float:
        """Minimum of :math:`dT/d\\xi` over the takeoff points.

        Negative where the landing map folds (several takeoff points land at one
        point). The gain term stays correct there, but the integrand has kinks in
        the profile's smoothness class and spectral accuracy degrades.
        """
        xi, landing, _ = self.landing_map(coefficients, length, n_quad)
        return min_landing_slope(xi, landing, length)
