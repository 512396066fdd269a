"""The symmetric saltation relation of Kurtze, Both & Hong [KBH eq. 9]."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._fourier import to_grid, wavenumbers
from .._validation import check_integer, check_positive
from ._base import LandingPointError, Profile
from ._law import LandingCoefficients, SaltationLaw

__all__ = ["Symmetric"]

#: Points of the fine grid, per takeoff point, on which a folded profile is
#: scanned for the first crossing downwind (finer than the profile's shortest
#: wavelength by this factor times the quadrature's oversampling).
FOLD_SCAN_POINTS_PER_POINT = 4
#: Farthest (in periods) that the scan looks downwind before the profile is
#: declared too rough to have a landing point within reach.
FOLD_SCAN_MAX_PERIODS = 4
#: Fewest points of that grid.
FOLD_SCAN_MIN_POINTS = 256
#: Safety factor on the sampled Newton constant max|h''| / (2 min(1 + h')).
NEWTON_CONSTANT_SAFETY = 2.0
#: Relative margin below the sampled minimum height, so that ``target - min h``
#: brackets the landing point although the sampled minimum is above the true one.
FOLD_BRACKET_MARGIN = 1e-3


def _fine_values(profile: Profile, x_fine: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``h``, ``1 + h'`` and ``h''`` on the equispaced grid ``x_fine``: by FFT when the profile has coefficients."""
    coefficients = getattr(profile, "coefficients", None)
    if coefficients is None or np.ndim(coefficients) != 1 or x_fine.size < 2 * np.size(coefficients):
        return profile(x_fine), 1.0 + profile(x_fine, 1), profile(x_fine, 2)
    c = np.asarray(coefficients, dtype=complex)
    ik = 1j * wavenumbers(c.size, float(profile.length))
    # One transform for the three (the landing solver calls this once per profile).
    h, slope, curvature = to_grid(np.stack((c, ik * c, ik * ik * c)), x_fine.size)
    return h, 1.0 + slope, curvature


def _coefficient_bounds(profile: Profile) -> tuple[float, float, float] | None:
    r"""Rigorous bounds from the Fourier coefficients: ``(min h, min (1 + h'), max |h''|)``, or None.

    With :math:`h = c_0 + 2\,\mathrm{Re}\sum_{m \ge 1} c_m e^{i\kappa_m x}`,
    :math:`|h - c_0| \le 2\sum|c_m|`, :math:`|h'| \le 2\sum\kappa_m|c_m|`,
    :math:`|h''| \le 2\sum\kappa_m^2|c_m|`: O(modes) work, against a transform
    to a fine grid, and sharp enough for the ripples a solver meets (the fine
    grid is used where the slope bound does not prove :math:`1 + h' > 0`).
    """
    coefficients = getattr(profile, "coefficients", None)
    if coefficients is None or np.ndim(coefficients) != 1 or np.size(coefficients) < 2:
        return None
    h_low, slope_low, curvature_max = _bounds(np.asarray(coefficients), float(profile.length))
    return float(h_low), float(slope_low), float(curvature_max)


def _bounds(c: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`_coefficient_bounds` of each profile along the last axis of ``c`` (one per row of a 2D bed)."""
    magnitude = 2.0 * np.abs(c[..., 1:])
    kappa = wavenumbers(c.shape[-1], length)[1:]
    return c[..., 0].real - magnitude.sum(axis=-1), 1.0 - magnitude @ kappa, magnitude @ (kappa * kappa)


def _newton_constant(slope_fine: np.ndarray, curvature_fine: np.ndarray) -> float:
    r"""Bound :math:`C = \max|h''| / (2 \min(1 + h'))` of Newton's error ``e_{n+1} <= C e_n^2`` (inf if folded).

    Sampled on the fine grid; the factor ``NEWTON_CONSTANT_SAFETY`` covers the
    extrema between samples.
    """
    slope_min = float(slope_fine.min())
    if slope_min <= 0.0:
        return float("inf")
    return NEWTON_CONSTANT_SAFETY * float(np.abs(curvature_fine).max()) / (2.0 * slope_min)


@dataclass(frozen=True)
class Symmetric(SaltationLaw):
    r"""Symmetric model: flight length set by the height difference.

    .. math::
        h_t = h_{xx} + J\left(\frac{d\xi}{dx} - 1\right), \qquad
        x = \xi + 1 + h(\xi) - h(x)

    [KBH eqs. 4, 9]. It is invariant under :math:`h \to h + c`. Linearising gives
    the same :math:`\sigma_k` as Nishimori–Ouchi and
    :math:`\omega_k = -Jk(1 - \cos k)` [KBH Sec. III].

    The landing point of a grain from :math:`\xi` solves
    :math:`x + h(x) = \xi + 1 + h(\xi)`. Where :math:`x + h(x)` is not monotone
    the equation has several roots; the one taken is the first downwind of
    :math:`\xi`, where the descending line :math:`y = \xi + 1 + h(\xi) - x` first
    meets the bed (see :meth:`landing_points`); while :math:`1 + h' > 0`
    everywhere it is the only root, the continuation of the flat-bed landing
    point :math:`\xi + 1`. It is found by Newton's method safeguarded by
    bisection, with :math:`h` and :math:`h'` summed spectrally at the iterates.

    Parameters
    ----------
    J : float
        Dimensionless saltation flux, > 0.
    landing_tol : float
        Newton stops when the landing-point update is below this times
        ``1 + max|x|`` (relative, so that long domains converge to round-off too).
    landing_max_iterations : int
        Safeguarded Newton iterations before :class:`LandingPointError` is raised
        (bisection alone halves the bracket each time, so 60 reach round-off from any bracket).
    """

    landing_tol: float = 1e-14
    landing_max_iterations: int = 80

    name: ClassVar[str] = "symmetric"
    label: ClassVar[str] = "symmetric"
    equation: ClassVar[str] = "x = xi + 1 + h(xi) - h(x) [KBH eq. 9]"
    #: The landing point solves x + h(x) = xi + 1 + h(xi), warm-started from a guess.
    implements: ClassVar[frozenset[str]] = frozenset({"implicit_landing"})
    printed_appendix: ClassVar[bool] = True
    #: A right-hand side over NO's: 1.7 for a 1D continuation point (benchmarks/bench_travelling.py
    #: --ratio symmetric), 2.6 for a step of the 2D bed at 48^2 modes (an implicit landing solve per
    #: row; 0.79 against 0.31 CPU s for 5 steps); the dearer one is declared, as the 2D work is sized by it.
    relative_cost: ClassVar[float] = 2.6
    height_shift_invariant: ClassVar[bool] = True
    series_equations: ClassVar[dict[str, str]] = {
        "a1": "49",
        "phase_velocity": "50",
        "r2": "52",
        "theta2": "52",
        "r3": "53",
        "theta3": "53",
    }

    def __post_init__(self) -> None:
        super().__post_init__()
        object.__setattr__(self, "landing_tol", check_positive("landing_tol", self.landing_tol))
        object.__setattr__(
            self,
            "landing_max_iterations",
            check_integer("landing_max_iterations", self.landing_max_iterations),
        )

    def saltation_symbol(self, k: np.ndarray) -> np.ndarray:
        # Linearised landing point: T = xi + 1 + h(xi) - h(xi + 1).
        k = np.asarray(k, dtype=float)
        return -1j * k * (np.exp(-1j * k) - 1.0)

    def landing_points(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile, guess: np.ndarray | None = None
    ) -> np.ndarray:
        """Landing points: the first root downwind of ``xi`` of :math:`x + h(x) = \\xi + 1 + h(\\xi)`.

        The grain's "trajectory" :math:`y = \\xi + 1 + h(\\xi) - x` starts above the
        bed at :math:`x = \\xi` and descends; it lands where it first meets the
        bed, the smallest root :math:`x > \\xi` of
        :math:`g(x) = x + h(x) - \\xi - 1 - h(\\xi)` (``g(xi) = -1 < 0``). Where
        :math:`1 + h' > 0` everywhere the root is unique and this is the
        continuation of the flat-bed landing point :math:`\\xi + 1`. Where the map
        folds (:math:`x + h(x)` not monotone) the first sign change of ``g`` is
        located on a fine grid downwind of each takeoff point.

        Either way the root is polished by Newton's method safeguarded by
        bisection inside a bracket where ``g`` changes sign, so it converges for
        every profile. ``guess`` (optional, the shape of ``xi``; the landing
        points of a nearby profile, as a Newton or continuation solver has them)
        is Newton's start instead of :math:`\\xi + 1`: two or three iterations
        instead of five or six.
        """
        if np.iscomplexobj(h_xi):
            # A complex profile (the weakly nonlinear engine's Cauchy integrals): the
            # analytic continuation of the landing point, by plain Newton from xi + 1.
            return self._complex_newton(xi, np.asarray(h_xi), profile, guess)
        xi = np.asarray(xi, dtype=float)
        target = xi + 1.0 + np.asarray(h_xi, dtype=float)
        bounds = _coefficient_bounds(profile)
        if bounds is not None and bounds[1] > 0.0:
            # 1 + h' > 0 is guaranteed by the coefficients: one root, bracketed by [xi, target - min h],
            # and Newton's constant bounded, without sampling the profile.
            h_low, slope_low, curvature_max = bounds
            start = xi + 1.0 if guess is None else np.asarray(guess, dtype=float)
            if start.shape != target.shape:
                raise ValueError(f"guess must have the shape of xi, {target.shape}, got {start.shape}")
            lo, hi = xi.copy(), target - h_low
            constant = curvature_max / (2.0 * slope_low)
            return self._bracketed_newton(xi, target, profile, np.clip(start, lo, hi), lo, hi, constant)
        length = float(profile.length)
        n_fine = max(FOLD_SCAN_POINTS_PER_POINT * xi.size, FOLD_SCAN_MIN_POINTS)
        x_fine = np.arange(n_fine) * (length / n_fine)
        h_fine, slope_fine, curvature_fine = _fine_values(profile, x_fine)
        low, high = float(h_fine.min()), float(h_fine.max())
        h_min = low - FOLD_BRACKET_MARGIN * (1.0 + high - low)
        # g(xi) = -1 < 0 and g(target - min h) >= 0: a root lies between.
        lo = xi.copy()
        hi = target - h_min
        if float(slope_fine.min()) <= 0.0:
            lo, hi = self._first_crossing(xi, target, x_fine, h_fine, length, hi)
            start = 0.5 * (lo + hi)
        elif guess is None:
            start = xi + 1.0
        else:
            start = np.asarray(guess, dtype=float)
            if start.shape != target.shape:
                raise ValueError(f"guess must have the shape of xi, {target.shape}, got {start.shape}")
        constant = _newton_constant(slope_fine, curvature_fine)
        return self._bracketed_newton(xi, target, profile, np.clip(start, lo, hi), lo, hi, constant)

    def landing_points_rows(
        self,
        xi: np.ndarray,
        h_xi: np.ndarray,
        coefficients: np.ndarray,
        length: float,
        guess: np.ndarray | None = None,
    ) -> np.ndarray:
        """:meth:`landing_points` of every row of a 2D bed, the rows whose slope bound holds in one compiled call.

        Where the coefficient bounds prove :math:`1 + h' > 0` on a row (as on the
        ripples and noisy beds of a 2D run), its roots are found by the same
        safeguarded Newton as :meth:`landing_points`, in the same bracket and with
        the same stopping rule, by :func:`._landing_kernels.monotone_landing_rows`,
        which stops each point on its own (the array solver stops when all
        have): the roots agree to the tolerance. The other rows are solved one by one.
        """
        from ._landing_kernels import monotone_landing_rows

        xi = np.asarray(xi, dtype=float)
        h_xi = np.asarray(h_xi, dtype=float)
        c = np.ascontiguousarray(coefficients, dtype=complex)
        if c.ndim != 2 or c.shape[1] < 2 or h_xi.shape != (c.shape[0], xi.size):
            return super().landing_points_rows(xi, h_xi, coefficients, length, guess)
        target = xi[None, :] + 1.0 + h_xi
        h_low, slope_low, curvature_max = _bounds(c, float(length))
        monotone = slope_low > 0.0
        out = np.empty(target.shape)
        if monotone.any():
            rows = np.flatnonzero(monotone)
            t = target[rows]
            lo = np.broadcast_to(xi, t.shape).copy()
            hi = t - h_low[rows, None]
            start = lo + 1.0 if guess is None else np.asarray(guess, dtype=float)[rows]
            constant = curvature_max[rows] / (2.0 * slope_low[rows])
            tol = self.landing_tol * (1.0 + np.abs(t).max(axis=1))
            roots = np.empty(t.shape)
            failed = monotone_landing_rows(
                xi, np.ascontiguousarray(t), np.ascontiguousarray(c[rows]), float(length),
                np.ascontiguousarray(start), lo, hi, constant, tol, int(self.landing_max_iterations), roots,
            )  # fmt: skip
            if failed >= 0:
                j, i = divmod(int(failed), xi.size)
                raise LandingPointError(
                    f"symmetric saltation relation: the landing point from takeoff point xi = {float(xi[i]):.6g} "
                    f"(row {int(rows[j])}) did not converge in landing_max_iterations = "
                    f"{self.landing_max_iterations} (last step {abs(float(roots[j, i])):.3g})"
                )
            out[rows] = roots
        folded = np.flatnonzero(~monotone)
        if folded.size:
            rest = None if guess is None else np.asarray(guess, dtype=float)[folded]
            out[folded] = super().landing_points_rows(xi, h_xi[folded], c[folded], length, rest)
        return out

    def _complex_newton(self, xi, h_xi, profile: Profile, guess) -> np.ndarray:
        target = xi + 1.0 + h_xi
        landing = xi + 1.0 + 0j if guess is None else np.asarray(guess) + 0j
        tol = self.landing_tol * (1.0 + float(np.max(np.abs(target.real))))
        step = np.full_like(landing, np.inf)
        for _ in range(self.landing_max_iterations):
            step = (landing + profile(landing) - target) / (1.0 + profile(landing, 1))
            landing = landing - step
            if np.max(np.abs(step)) < tol:
                return landing
        raise LandingPointError(
            f"symmetric saltation relation: the complex landing point did not converge in "
            f"landing_max_iterations = {self.landing_max_iterations} (last step {float(np.max(np.abs(step))):.3g})"
        )

    def _first_crossing(
        self, xi: np.ndarray, target: np.ndarray, x_fine: np.ndarray, h_fine: np.ndarray, length: float, hi: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Bracket ``[lo, hi]`` of the first sign change of ``g`` downwind of each ``xi`` on the fine grid."""
        n_fine = x_fine.size
        dx = length / n_fine
        first = np.floor(xi / dx).astype(int) + 1
        reach = float(np.max(hi - xi))
        if not reach < FOLD_SCAN_MAX_PERIODS * length:
            # A stage of a time step far from the state: let the integrator retry it smaller.
            raise LandingPointError(
                f"symmetric saltation relation: the height range {reach - 1.0:.3g} spans more than "
                f"{FOLD_SCAN_MAX_PERIODS} periods of the domain; the profile is not a ripple"
            )
        width = int(np.ceil(reach / dx)) + 2
        offsets = np.arange(width)
        index = first[:, None] + offsets[None, :]
        x = index * dx
        g = x + h_fine[index % n_fine] - target[:, None]
        up = g >= 0.0
        j = np.argmax(up, axis=1)
        found = up[np.arange(xi.size), j]
        if not np.all(found):  # pragma: no cover - hi bounds the root, so the scan always finds it
            raise LandingPointError("symmetric saltation relation: no landing point found downwind")
        hi_new = x[np.arange(xi.size), j]
        lo_new = np.where(j > 0, hi_new - dx, xi)
        return np.maximum(lo_new, xi), hi_new

    def _bracketed_newton(
        self,
        xi: np.ndarray,
        target: np.ndarray,
        profile: Profile,
        x: np.ndarray,
        lo: np.ndarray,
        hi: np.ndarray,
        constant: float = float("inf"),
    ) -> np.ndarray:
        """Newton safeguarded by bisection in ``[lo, hi]``.

        Stops when every update is below the tolerance, or when every update was
        a Newton step whose quadratic error bound ``constant * step**2`` is (the
        next update would be below the tolerance: it is not computed, which saves
        the confirming evaluation of h and h' that a continuation's good guess
        would otherwise cost).
        """
        tol = self.landing_tol * (1.0 + float(np.max(np.abs(target))))
        lo, hi = lo.copy(), hi.copy()
        step = np.full(x.shape, np.inf)
        # A finite Newton constant comes with 1 + h' > 0 proven everywhere: no zero slope to guard.
        monotone = np.isfinite(constant)
        for _ in range(self.landing_max_iterations):
            g = x + profile(x) - target
            slope = 1.0 + profile(x, 1)
            below = g < 0.0
            np.copyto(lo, x, where=below)
            np.copyto(hi, x, where=~below)
            if monotone:
                newton = x - g / slope
                inside = (newton >= lo) & (newton <= hi)
            else:
                with np.errstate(divide="ignore", invalid="ignore"):
                    newton = x - g / slope
                inside = (slope > 0.0) & (newton >= lo) & (newton <= hi)
            # Newton where it stays inside the bracket; bisection where it would leave it.
            every = bool(inside.all())
            new = newton if every else np.where(inside, newton, 0.5 * (lo + hi))
            step = new - x
            x = new
            size = float(np.abs(step).max())
            if size < tol or (every and constant * size * size < tol):
                return x
        worst = int(np.argmax(np.abs(step)))
        raise LandingPointError(
            f"symmetric saltation relation: the landing point from takeoff point xi = {float(xi.flat[worst]):.6g} "
            f"did not converge in landing_max_iterations = {self.landing_max_iterations} "
            f"(bracket width {float(hi.flat[worst] - lo.flat[worst]):.3g}, "
            f"last step {abs(float(step.flat[worst])):.3g})"
        )

    def paper_takeoff_rule(self, h, dx, length):
        # The printed rule [KBH Sec. V]: the sign change of xi + 1 + h(xi) - h(x) - x, with
        # dxi/dx = (1 + h'(x)) / (1 + h'(xi)) from differentiating x + h(x) = xi + 1 + h(xi).
        return 1.0 + h, h

    def landing_coefficients(self, xi, landing, profile):
        # Differentiate T + h(T) = xi + 1 + h(xi): (1 + h'(T)) dT = dh(xi) - dh(T).
        inverse = 1.0 / (1.0 + profile(landing, 1))
        return LandingCoefficients(a=inverse, a1=0.0, b=-inverse, b1=0.0)

    def unstable_wavenumber_bound(self) -> float:
        # |Re S(k)| = k |sin k| <= k, as for NO: no mode grows beyond k = J
        return max(self.J, 2.0 * np.pi) + 2.0 * np.pi

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):
        # Differentiate T + h(T) = xi + 1 + h(xi): (1 + h'(T)) dT = dh(xi) - dh(T).
        slope = 1.0 + profile(landing, 1)
        if np.ndim(dh_xi) > np.ndim(slope):
            slope = slope[..., None]
        return (dh_xi - dh_landing) / slope
