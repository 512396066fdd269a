"""The 2D gain term: landing-point densities of all rows at once [KBH eq. 8, 2D form].

Grains hop along the wind (x) within each row ``y = const``, so the gain of row
``y_j`` is the 1D gain of that row's profile, :math:`J\\,(1/N_q)\\sum_i
e^{-i\\kappa_m T_j(\\xi_i)}`, and the 2D gain coefficients are its Fourier
transform over the rows. The landing points come from the model's own
:meth:`~saltation.models.SaltationModel.landing_points`, called row by row with
that row's 1D profile (:class:`saltation._fourier.PeriodicProfile`, the 1D
simulator's): a relation may scan or bracket its profile as a whole (the
symmetric relation does where the map folds), so rows are not stacked into one
call; for an implicit relation each row's solve is warm-started from that row's
previous landing points.

Two ways to form the nonlinear remainder, chosen by measurement
(``benchmarks/bench_planform.py``):

* ``"rows"``: the model's own 1D remainder
  (:meth:`~saltation.models.SaltationModel.nonlinear_remainder`) row by row, then
  a Fourier transform over the rows. The y part of the linear operator is creep
  only, so the 2D remainder is exactly this, for any law (takeoff rates, hop
  distributions, loss terms included): the 1D code itself;
* ``"nufft2d"``: the landing points from ``model.landing_points`` row by row and
  one 2D type-1 NUFFT (finufft) over all ``N_y N_q`` landing points ``(T, y_j)``,
  which gives the 2D density directly: at 256 x 256 modes it took 42 ms against
  142 ms for the row loop (2-core machine, one thread), the per-row call overhead
  of the 1D transform dominating there. It assumes the gain is ``J`` times the
  plain landing density (both relations of the paper), so before it is used it is
  checked against the rows on a test bed and replaced by them if it differs.

``"auto"`` takes the 2D NUFFT from :data:`NUFFT2D_MIN_POINTS` landing points on
when that check passes.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from .._fourier import nufft_tolerance, planned_nufft, to_grid
from .._validation import check_choice
from ..models import SaltationLaw, SaltationModel
from ..models._base import landing_density
from ._layout import coefficients_from_rows, nyquist_row, rows_from_coefficients

__all__ = ["GAIN_METHODS", "NUFFT2D_MIN_POINTS", "PlanformGain"]

GAIN_METHODS = ("auto", "rows", "nufft2d")
#: From this many landing points (rows times quadrature points) on, ``"auto"``
#: uses the 2D NUFFT. Measured (benchmarks/bench_planform.py, one thread, 2 points
#: per mode, shared machine): 32 x 16 modes (1024 points) rows 0.35 ms / nufft2d
#: 0.78 ms; 64 x 64 (8192): 19.8 / 6.6 ms; 128 x 128: 42 / 9.6 ms; 256 x 256: 142 / 42 ms.
NUFFT2D_MIN_POINTS = 8192
#: Largest difference (relative to the remainder's size) between the two methods on
#: the test bed for which the 2D NUFFT counts as the model's own gain.
FAST_PATH_RTOL = 1e-10
#: From this accuracy on, finufft's low-accuracy upsampling factor 1.25
#: is used (a smaller fine grid and kernel; finufft's own recommendation).
NUFFT_LOW_ACCURACY = 1e-9


class PlanformGain:
    """Gain coefficients and nonlinear remainder of the 2D equation for one domain.

    Parameters
    ----------
    model : SaltationModel
    length_x, length_y : float
        Domain (units of L0).
    n_modes_x, n_rows : int
        x coefficients ``M`` and rows ``N_y`` (= y Fourier modes).
    n_quad : int, optional
        Takeoff points per row (default: the model's rule for ``M`` modes).
    method : {"auto", "rows", "nufft2d"}
    nthreads : int
        finufft threads.
    nufft_eps : float, optional
        Requested relative accuracy of the 2D NUFFT; a looser one is faster
        (benchmarks/bench_planform.py measures both). Default: the accuracy finufft
        accepts for the size (:func:`saltation._fourier.nufft_tolerance` of
        ``(2 M - 1, N_y)`` modes, round-off times the size); a smaller request is
        raised to that. :attr:`nufft_eps` is the accuracy used.
    """

    def __init__(
        self,
        model: SaltationModel,
        length_x: float,
        length_y: float,
        n_modes_x: int,
        n_rows: int,
        n_quad: int,
        method: str = "auto",
        nthreads: int = 1,
        nufft_eps: float | None = None,
    ) -> None:
        from .._validation import check_positive

        self.model = model
        self._requested_eps = 0.0 if nufft_eps is None else check_positive("nufft_eps", nufft_eps)
        self.length_x = float(length_x)
        self.length_y = float(length_y)
        self.M = int(n_modes_x)
        self.ny = int(n_rows)
        self.n_quad = int(n_quad)
        check_choice("gain_method", method, GAIN_METHODS)
        self.nthreads = int(nthreads)
        #: Takeoff points of every row (the 1D quadrature grid).
        self.xi = np.arange(self.n_quad) * (self.length_x / self.n_quad)
        self.evaluations = 0
        self._guess: np.ndarray | None = None
        #: Why the method was chosen, in words.
        self.reason = f"{method} as requested"
        if method == "auto":
            method = "rows"
            self.reason = f"rows: fewer than {NUFFT2D_MIN_POINTS} landing points"
            if self.ny * self.n_quad >= NUFFT2D_MIN_POINTS:
                self.method = "nufft2d"
                ok, dev = self.fast_path_agrees()
                method = "nufft2d" if ok else "rows"
                self.reason = (
                    f"nufft2d: {self.ny * self.n_quad} landing points, agrees with the model's rows to {dev:.1e}"
                    if ok
                    else f"rows: the 2D landing density differs from the model's own gain by {dev:.1e}"
                )
        self.method = method
        self.evaluations = 0

    @property
    def nufft_modes(self) -> tuple[int, int]:
        """Mode counts of the 2D NUFFT: ``2 M - 1`` orders along x, ``N_y`` along y."""
        return (2 * self.M - 1, self.ny)

    @property
    def nufft_eps(self) -> float:
        """Relative accuracy the 2D NUFFT is computed to (the request, raised to what finufft accepts)."""
        return nufft_tolerance(self.nufft_modes, self._requested_eps)

    def fast_path_agrees(self) -> tuple[bool, float]:
        """Whether the 2D-NUFFT remainder equals the model's own row remainders on a test bed."""
        from ._layout import coefficients_from_grid

        rng = np.random.default_rng(12345)
        c = coefficients_from_grid(rng.standard_normal((self.ny, 2 * self.M)), self.M)
        c[0, 0] = 0.0
        c *= 0.02 / max(float(np.abs(c).max()), 1e-300)
        with np.errstate(under="ignore"):
            a = self._remainder_nufft(c)
            b = self._remainder_rows(c)
        scale = max(float(np.abs(b).max()), 1e-300)
        dev = float(np.abs(a - b).max()) / scale
        return dev <= max(FAST_PATH_RTOL, 100.0 * self.nufft_eps), dev

    def remainder(self, c: np.ndarray) -> np.ndarray:
        """The nonlinear remainder :math:`N = \\mathrm{rhs} - Lc` of the 2D state [KBH eq. 8]."""
        self.evaluations += 1
        with np.errstate(under="ignore"):  # tiny modes of a noisy bed underflow harmlessly
            out = self._remainder_rows(c) if self.method == "rows" else self._remainder_nufft(c)
        ny = nyquist_row(self.ny)
        if ny is not None:
            out[ny] = 0.0
        return out

    def _remainder_rows(self, c: np.ndarray) -> np.ndarray:
        rows = rows_from_coefficients(c)
        n = np.array([self.model.nonlinear_remainder(rows[j], self.length_x, self.n_quad) for j in range(self.ny)])
        return coefficients_from_rows(n)

    def _remainder_nufft(self, c: np.ndarray) -> np.ndarray:
        # N = creep_x c + J density - J delta_00 - L_x c, as the 1D model computes it per row.
        kappa = 2.0 * np.pi * np.arange(self.M) / self.length_x
        out = self.model.creep_symbol(kappa)[None, :] * c + self.model.J * self._density_nufft(self.landing(c))
        out[0, 0] -= self.model.J
        if self.model.nonlinear_creep:
            # a nonlinear creep flux acts along x within each row, as the saltation does (only a law declares one)
            law = cast(SaltationLaw, self.model)
            rows = rows_from_coefficients(c)
            flux = [law.creep_flux_coefficients(rows[j], self.length_x, self.n_quad) for j in range(self.ny)]
            out += coefficients_from_rows(np.array(flux))
        return out - np.asarray(self.model.linear_symbol(kappa))[None, :] * c

    def landing(self, c: np.ndarray) -> np.ndarray:
        """Landing points ``T[j, i]`` of the takeoff grid of every row."""
        rows = rows_from_coefficients(c)
        h_xi = to_grid(rows, self.n_quad)
        xi = self.xi
        implicit = self.model.implicit_landing
        guess = self._guess if implicit else None
        landing = self.model.landing_points_rows(xi, h_xi, rows, self.length_x, guess)
        if implicit and np.all(np.isfinite(landing)):
            # The stages of a step are close to each other: warm-start the next solve.
            self._guess = landing
        return landing

    def density(self, landing: np.ndarray) -> np.ndarray:
        """2D coefficients of the plain landing-point density (the ``(0, 0)`` entry exactly 1)."""
        if self.method == "rows":
            rows = np.array([landing_density(landing[j], self.M, self.length_x) for j in range(self.ny)])
            out = coefficients_from_rows(rows)
            out[0, 0] = 1.0
            return out
        return self._density_nufft(landing)

    def _density_nufft(self, landing: np.ndarray) -> np.ndarray:
        xs = np.mod(landing.ravel() * (2.0 * np.pi / self.length_x), 2.0 * np.pi)
        ys = np.broadcast_to((2.0 * np.pi * np.arange(self.ny) / self.ny)[:, None], landing.shape).ravel()
        # the plan of this size is kept between right-hand sides (same numbers as a one-call transform)
        full = planned_nufft(
            1,
            (xs, ys),
            np.ones(xs.size, dtype=complex),
            self.nufft_modes,
            isign=-1,
            requested=self._requested_eps,
            nthreads=self.nthreads,
            upsampfac=1.25 if self.nufft_eps >= NUFFT_LOW_ACCURACY else 2.0,
        )
        # full[m + M - 1, q + N/2] (centred orders); keep m >= 0, y in FFT order.
        out = np.fft.ifftshift(full[self.M - 1 :, :].T, axes=0) / landing.size
        ny = nyquist_row(self.ny)
        if ny is not None:
            out[ny] = 0.0
        out[0, 0] = 1.0
        return out

    def gain(self, c: np.ndarray) -> np.ndarray:
        """Coefficients of the plain landing-density gain :math:`J\\,d\\xi/dx` of every row [KBH eq. 8]."""
        return self.model.J * self.density(self.landing(c))
