"""Periodic profiles as truncated Fourier series.

The state of every solver in saltation is the array of normalised real-FFT
coefficients ``c_m`` (``m = 0..M``) of a real, ``length``-periodic profile

.. math:: h(x) = c_0 + 2\\,\\mathrm{Re}\\sum_{m=1}^{M} c_m e^{i\\kappa_m x},
   \\qquad \\kappa_m = 2\\pi m/\\ell .

There is no Nyquist term: grids always have more than ``2M`` points, so the
truncation is exact and the grid <-> coefficient maps are inverse to round-off.

Off-grid sums at many modes use non-uniform FFTs (finufft); every one goes
through :func:`nufft`, at the accuracy :func:`nufft_tolerance` derives from the
transform's size.
"""

from __future__ import annotations

import functools
import math
import threading
from collections import OrderedDict
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ._errors import SaltationError

__all__ = [
    "NufftAccuracyError",
    "PeriodicProfile",
    "nufft",
    "nufft_tolerance",
    "planned_nufft",
    "to_grid",
    "from_grid",
    "wavenumbers",
    "min_grid_size",
    "fourier_powers",
    "mode_powers",
]


def min_grid_size(n_modes: int) -> int:
    """Smallest even grid that represents ``n_modes`` coefficients without a Nyquist term."""
    return 2 * n_modes


def wavenumbers(n_modes: int, length: float) -> np.ndarray:
    """Wave numbers ``kappa_m = 2 pi m / length`` for ``m = 0..n_modes-1``."""
    return 2.0 * np.pi * np.arange(n_modes) / length


def to_grid(coefficients: np.ndarray, n_points: int) -> np.ndarray:
    """Values of the profile on ``n_points`` equispaced points of one period."""
    c = np.asarray(coefficients)
    n_modes = c.shape[-1]
    if n_points < 2 * n_modes - 1:
        raise ValueError(f"n_points must be >= {2 * n_modes - 1} for {n_modes} modes, got {n_points}")
    padded = np.zeros((*c.shape[:-1], n_points // 2 + 1), dtype=complex)
    padded[..., :n_modes] = c
    return np.fft.irfft(padded * n_points, n_points)


def from_grid(values: np.ndarray, n_modes: int) -> np.ndarray:
    """Normalised real-FFT coefficients ``c_0..c_{n_modes-1}`` of grid values."""
    v = np.asarray(values, dtype=float)
    n_points = v.shape[-1]
    return np.fft.rfft(v)[..., :n_modes] / n_points


def fourier_powers(x: np.ndarray, n_modes: int, length: float, sign: int = 1) -> np.ndarray:
    """The matrix ``exp(sign * i * kappa_m * x_j)``, shape ``x.shape + (n_modes,)``.

    Built as powers of ``exp(sign * i * kappa_1 * x)`` by a cumulative product:
    one complex exponential per point instead of one per point and mode. At
    the sizes the solvers use (32-256 modes) this is about 3x faster than the
    direct ``exp`` of the outer product (measured, see benchmarks/bench_simulation.py);
    the recurrence loses about ``m`` ulps at mode ``m``, i.e. it agrees with the
    direct exponential to round-off (tests/test_simulation_kernels.py).
    """
    x = np.asarray(x, dtype=float)
    powers = np.empty((*x.shape, n_modes), dtype=complex)
    powers[..., 0] = 1.0
    if n_modes > 1:
        powers[..., 1:] = np.exp((sign * 2j * np.pi / length) * x)[..., None]
        np.cumprod(powers, axis=-1, out=powers)
    return powers


#: From this many modes on, :class:`PeriodicProfile` evaluates off-grid points by a
#: type-2 NUFFT (finufft) instead of the direct sum. Measured on the 2-core
#: machine, value and slope at 4 points per mode: 128 modes 0.83 ms direct /
#: 0.77 ms NUFFT, 256 modes 3.6 / 0.8 ms, 1024 modes 79 / 1.3 ms (below ~128 modes
#: the NUFFT's fixed cost loses).
PROFILE_NUFFT_MIN_MODES = 160


class NufftAccuracyError(SaltationError):
    """finufft refused the accuracy :func:`nufft` asked for, even ten times looser."""


#: Accuracies that finufft refused at nufft_tolerance() and accepted ten times looser,
#: by (mode counts, requested): later calls of that size ask for the accepted one at once
#: (finufft prints a line on stderr for every refusal) and report it as the one used.
_LOOSENED: dict[tuple[tuple[int, ...], float], float] = {}


def _mode_counts(n_modes: int | Sequence[int]) -> tuple[int, ...]:
    counts = (n_modes,) if isinstance(n_modes, int | np.integer) else n_modes
    if not isinstance(counts, Sequence) or not all(isinstance(n, int | np.integer) for n in counts):
        raise TypeError(f"n_modes must be an integer or a sequence of integers, got {n_modes!r}")
    if not 1 <= len(counts) <= 3 or min(counts) < 1:
        raise ValueError(f"n_modes must be 1 to 3 mode counts, each >= 1, got {n_modes!r}")
    return tuple(int(n) for n in counts)


def nufft_tolerance(n_modes: int | Sequence[int], requested: float = 0.0) -> float:
    """The relative accuracy to ask finufft for: ``max(requested, |N| eps_mach)``.

    finufft's documentation (Troubleshooting, "Mathematical issues and error
    size") states that one cannot demand a type-1 or type-2 NUFFT relative
    output error below about ``N_max eps_mach``: the outputs' derivative with
    respect to a point ``x_j`` grows like the mode index, so the unavoidable
    rounding of ``x_j`` is amplified by the transform's size; there is no
    dependence on the number of points. finufft 2.6 refuses such a request
    (``RuntimeError: FINUFFT eps tolerance too small to achieve``). Measured on
    finufft 2.6.0 (tests/test_nufft.py): it refuses below about
    ``0.35 eps_mach |N|`` with ``|N|`` the Euclidean norm of the mode counts, in
    1D and 2D, for either type and any number of points (in 2D this is more
    than the largest count, up to ``sqrt(d)`` times it: the gradient of
    ``k . x`` has that norm; the total count would be far too pessimistic).
    ``|N| eps_mach`` is the documented rule with that norm and sits a factor
    of about 3 above 2.6's limit. (Below about 4 modes finufft's kernel, not
    rounding, limits it to about 1e-15; :func:`nufft`'s retry covers that.)

    Parameters
    ----------
    n_modes : int or tuple of int
        Mode counts of the transform as finufft is given them (for the 1D landing
        sums ``2 M - 1``; for the 2D density ``(2 M - 1, N_y)``).
    requested : float
        The accuracy the caller would like (0: as accurate as the size allows).

    Returns
    -------
    float
        The accuracy :func:`nufft` asks for: after finufft refused it at this size
        and accepted ten times it, that one (so it is the accuracy actually used,
        for error estimates).
    """
    counts = _mode_counts(n_modes)
    requested = float(requested)
    if not (math.isfinite(requested) and 0.0 <= requested < 1.0):
        raise ValueError(f"requested must be a relative accuracy in [0, 1), got {requested!r}")
    loosened = _LOOSENED.get((counts, requested))
    if loosened is not None:
        return loosened
    size = math.sqrt(math.fsum(float(n) * n for n in counts))
    return max(requested, size * float(np.finfo(float).eps))


def _refused(exc: RuntimeError) -> bool:
    return "tolerance too small" in str(exc)


def nufft(
    transform: int,
    points: Sequence[np.ndarray],
    values: np.ndarray,
    n_modes: int | Sequence[int] | None = None,
    *,
    isign: int,
    requested: float = 0.0,
    nthreads: int = 1,
    **options: Any,
) -> np.ndarray:
    """A finufft type-1 or type-2 transform at the accuracy :func:`nufft_tolerance` gives for its size.

    Every NUFFT of saltation goes through here. If finufft refuses that accuracy
    (a release with a stricter rule), it is asked once more at ten times it
    (remembered for this size), and if it refuses that too,
    :class:`NufftAccuracyError` says so in one line.

    Parameters
    ----------
    transform : {1, 2}
        Type 1 (points to ``n_modes`` modes) or type 2 (modes ``values`` to points).
    points : sequence of float arrays
        One coordinate array per dimension (angles, any real values; finufft folds them).
    values : complex array
        Strengths at the points (type 1) or the modes, finufft's centred order (type 2).
    n_modes : int or tuple of int
        Mode counts of a type-1 transform (type 2: ``values.shape``).
    isign : {-1, 1}
        Sign of the exponent.
    requested : float
        Accuracy the caller would like (see :func:`nufft_tolerance`).
    nthreads : int
        finufft threads.
    **options
        Further finufft options (``upsampfac``, ...).
    """
    import finufft

    dim = len(points)
    if transform == 1:
        if n_modes is None:
            raise ValueError("n_modes is required for a type-1 NUFFT")
        counts = _mode_counts(n_modes)
        args: tuple[Any, ...] = (*points, values, counts[0] if dim == 1 else counts)
    elif transform == 2:
        counts = tuple(int(n) for n in np.shape(values)[-dim:])
        args = (*points, values)
    else:
        raise ValueError(f"transform must be 1 or 2, got {transform!r}")
    if len(counts) != dim or dim not in (1, 2, 3):
        raise ValueError(f"{dim} point coordinates for modes {counts}: give one coordinate array per dimension")
    function = getattr(finufft, f"nufft{dim}d{transform}")
    eps = nufft_tolerance(counts, requested)
    try:
        return function(*args, isign=isign, eps=eps, nthreads=nthreads, **options)
    except RuntimeError as exc:
        if not _refused(exc):
            raise
    looser = 10.0 * eps
    try:
        out = function(*args, isign=isign, eps=looser, nthreads=nthreads, **options)
    except RuntimeError as exc:
        if not _refused(exc):
            raise
        size = " x ".join(map(str, counts))
        raise NufftAccuracyError(
            f"finufft {getattr(finufft, '__version__', '?')} refuses the accuracy of a {dim}D type-{transform} "
            f"NUFFT of {size} modes: asked {eps:.1e}, then {looser:.1e} ({exc}); use fewer modes, or report "
            "this as a bug of saltation with the finufft version"
        ) from None
    _LOOSENED[(counts, float(requested))] = looser
    return out


#: finufft plans kept per thread by :func:`planned_nufft` (least recently used dropped first).
PLAN_CACHE_SIZE = 16
_PLANS = threading.local()


def _cached_plan(key: tuple, make: Any) -> Any:
    plans = getattr(_PLANS, "plans", None)
    if plans is None:
        plans = _PLANS.plans = OrderedDict()
    plan = plans.get(key)
    if plan is None:
        plan = plans[key] = make()
        if len(plans) > PLAN_CACHE_SIZE:
            plans.popitem(last=False)
    else:
        plans.move_to_end(key)
    return plan


def _drop_plan(key: tuple) -> None:
    plans = getattr(_PLANS, "plans", None)
    if plans is not None:
        plans.pop(key, None)


def planned_nufft(
    transform: int,
    points: Sequence[np.ndarray],
    values: np.ndarray,
    n_modes: int | Sequence[int] | None = None,
    *,
    isign: int,
    requested: float = 0.0,
    nthreads: int = 1,
    **options: Any,
) -> np.ndarray:
    """:func:`nufft` with the finufft plan of its size kept for the next call (same result).

    finufft's one-call functions make a plan per call, whose set-up (kernel and
    FFT tables) costs about as much as the transform at the sizes of a long
    bed (measured, 8192 points to 4095 modes: 1.3 ms per call against 0.7 ms
    with the plan kept). A solver calls the same sizes every right-hand side,
    so the plan is built once per size, accuracy and thread (plans are not
    shared between threads) and only the points are set per call. The
    accuracy is :func:`nufft_tolerance`'s; if finufft refuses it, the call goes
    through :func:`nufft`, which retries ten times looser and remembers it, so
    the next plan of that size is built at the accepted accuracy.

    Parameters are those of :func:`nufft`; ``values`` is one vector (no batch axis).
    """
    import finufft

    dim = len(points)
    if transform == 1:
        if n_modes is None:
            raise ValueError("n_modes is required for a type-1 NUFFT")
        counts = _mode_counts(n_modes)
    elif transform == 2:
        counts = tuple(int(n) for n in np.shape(values))
    else:
        raise ValueError(f"transform must be 1 or 2, got {transform!r}")
    single = np.ndim(values) == (1 if transform == 1 else dim)
    if len(counts) != dim or dim not in (1, 2, 3) or not single:
        return nufft(transform, points, values, n_modes, isign=isign, requested=requested, nthreads=nthreads, **options)
    eps = nufft_tolerance(counts, requested)
    key = (transform, counts, eps, isign, nthreads, tuple(sorted(options.items())))
    try:
        plan = _cached_plan(
            key, lambda: finufft.Plan(transform, counts, eps=eps, isign=isign, nthreads=nthreads, **options)
        )
        plan.setpts(*(np.ascontiguousarray(p, dtype=float) for p in points))
        return plan.execute(np.ascontiguousarray(values, dtype=complex))
    except RuntimeError as exc:
        _drop_plan(key)
        if not _refused(exc):
            raise
    return nufft(transform, points, values, n_modes, isign=isign, requested=requested, nthreads=nthreads, **options)


def mode_powers(x: np.ndarray, n_modes: int, length: float) -> np.ndarray:
    """:math:`e^{i\\kappa_m x_j}` for m = 0..n_modes-1, modes-major: shape (n_modes, x.size).

    One complex exponential per point; the higher powers by repeated doubling
    (rows n..2n-1 are rows 0..n-1 times :math:`e^{i\\kappa_n x}`), so mode m carries
    about log2(m) roundings instead of m (the cumulative product of
    :func:`fourier_powers`) and each step is one vectorised multiply over a
    contiguous block. Modes-major, the sum over modes is one BLAS product
    ``weights @ powers``: measured 3-10x faster than an ``einsum`` over the
    points-major matrix at 32-128 modes (2-core machine, any BLAS threads).
    """
    x = np.ravel(np.asarray(x, dtype=float))
    p = np.empty((n_modes, x.size), dtype=complex)
    p[0] = 1.0
    if n_modes > 1:
        p[1] = np.exp((2.0 * np.pi / length) * 1j * x)
    n = 2
    while n < n_modes:
        width = min(n, n_modes - n)
        np.multiply(p[:width], p[n // 2] * p[n // 2], out=p[n : n + width])
        n += width
    return p


@functools.lru_cache(maxsize=64)
def _shared_wavenumbers(n_modes: int, length: float) -> np.ndarray:
    # A solver builds one profile per iterate at the same (modes, period): share the wave numbers.
    kappa = wavenumbers(n_modes, length)
    kappa.setflags(write=False)
    return kappa


@dataclass(frozen=True)
class PeriodicProfile:
    """A real periodic profile given by its Fourier coefficients: the one off-grid evaluator.

    Every solver evaluates profiles off the grid through this class (the
    saltation relations' landing points, the Newton and Bloch operators of
    travelling ripples, the 2D rows). It is fast at repeated points: the phases
    :math:`e^{i\\kappa_m x}` of the last points (:meth:`powers`, modes-major) are
    kept, because the symmetric relation's Newton asks for h and h' at the same
    iterates, and a comoving state asks for its landing sensitivity at the
    landing points whose phases it already holds. A solver that knows the phases
    at some points (the previous landing points) can :meth:`seed` them.

    Parameters
    ----------
    coefficients : complex array, shape (M+1,)
        Normalised real-FFT coefficients (see module docstring).
    length : float
        Period of the profile, in units of the saltation length ``L0``.
    """

    coefficients: np.ndarray
    length: float
    # The last points and their phases, and the weights of each derivative.
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    @property
    def n_modes(self) -> int:
        return self.coefficients.shape[-1]

    def seed(self, x: np.ndarray, powers: np.ndarray) -> None:
        """Take ``powers`` (from :func:`mode_powers`) as the phases at ``x`` (neither is modified later)."""
        self._cache["x"], self._cache["powers"] = x, powers

    def _cached_powers(self, x: np.ndarray) -> np.ndarray | None:
        cx = self._cache.get("x")
        if cx is not None and x.shape == cx.shape and (x is cx or (x == cx).all()):
            return self._cache["powers"]
        return None

    def powers(self, x: np.ndarray) -> np.ndarray:
        """:math:`e^{i\\kappa_m x_j}`, modes (rows) by points (columns, ``x`` flattened); kept for the next call."""
        x = np.asarray(x, dtype=float)
        p = self._cached_powers(x)
        return self._new_powers(x) if p is None else p

    def _new_powers(self, x: np.ndarray) -> np.ndarray:
        p = mode_powers(x, self.n_modes, self.length)
        self._cache["x"], self._cache["powers"] = np.array(x, copy=True), p
        return p

    def weights(self, derivative: int = 0) -> np.ndarray:
        """Coefficients of the ``derivative``-th derivative in the sum over :math:`e^{i\\kappa_m x}`, m = 0..M."""
        cache = self._cache
        w = cache.get(derivative)  # int keys: the weights; str keys: the phases
        if w is None:
            if derivative == 0:
                w = np.array(self.coefficients, dtype=complex)
                w[1:] *= 2.0
            else:
                # (i kappa)^d times the 0th weights: as the comoving solver always computed them.
                w = (1j * _shared_wavenumbers(self.n_modes, self.length)) ** derivative * self.weights(0)
            cache[derivative] = w
        return w

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """The ``derivative``-th x-derivative of ``h`` at arbitrary points ``x``.

        Exact for points off the grid, which the landing points are: the sum
        over the modes with the phases of :meth:`powers` (reused at the same
        points), or a type-2 NUFFT from ``PROFILE_NUFFT_MIN_MODES`` modes at new points.
        """
        x = np.asarray(x, dtype=float)
        p = self._cached_powers(x)
        if p is None:
            if self.n_modes >= PROFILE_NUFFT_MIN_MODES and x.size >= self.n_modes:
                return self._nufft(x, derivative)
            p = self._new_powers(x)
        return (self.weights(derivative) @ p).real.reshape(x.shape)

    def _nufft(self, x: np.ndarray, derivative: int) -> np.ndarray:
        # Type-2 NUFFT: O(M log M + points) instead of the O(M * points) sum; the
        # one-sided weights sit at k = 0..M of the symmetric mode range, Re() does the rest.
        n = self.n_modes
        f = np.zeros(2 * n, dtype=complex)
        f[n:] = self.weights(derivative)
        angles = np.mod(np.ravel(x) * (2.0 * np.pi / self.length), 2.0 * np.pi)
        values = planned_nufft(2, (angles,), f, isign=1)
        return values.real.reshape(x.shape)

    def direct(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        """Reference for :meth:`__call__`: the direct sum with one ``exp`` per point and mode."""
        x = np.asarray(x, dtype=float)
        kappa = wavenumbers(self.n_modes, self.length)
        phase = np.exp(1j * np.multiply.outer(x, kappa))
        return (phase @ self.weights(derivative)).real

    def on_grid(self, n_points: int, derivative: int = 0) -> np.ndarray:
        """Values (or derivatives) on ``n_points`` equispaced points, by FFT."""
        kappa = wavenumbers(self.n_modes, self.length)
        return to_grid((1j * kappa) ** derivative * self.coefficients, n_points)
