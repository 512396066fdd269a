"""Frozen, validated option sets of the simulator."""

from __future__ import annotations

from dataclasses import dataclass

from .._validation import check_choice, check_integer, check_positive

__all__ = ["SpectralOptions", "PaperOptions", "SteadyStateCriterion", "VARIANTS"]

#: ETDRK4 variants of the spectral scheme.
VARIANTS = ("hochbruck-ostermann", "cox-matthews")


@dataclass(frozen=True)
class SpectralOptions:
    """Options of the exponential integrator (``method="spectral"``).

    Parameters
    ----------
    rtol, change_tol, atol : float
        Local error per step, estimated by step doubling, must stay below
        ``atol + max(rtol * max_m |c_m|, change_tol * dt * max_m |dc_m/dt|)``
        (modes ``m >= 1``; the mean is exact; ``dc/dt`` in the co-moving frame).
        The second term lets the transient be integrated to a relative accuracy
        ``change_tol`` while the steady ripple, a fixed point of the scheme, is
        still reached exactly. Set ``change_tol`` tiny to resolve transients to ``rtol``.
    dt_initial : float
        First step (units of L0^2/D); the controller adapts it.
    dt_max : float
        Largest step. ETDRK4 is exact for a frozen remainder, so near a steady
        state the step may become large; this bounds it for the diagnostics.
    safety, min_factor, max_factor : float
        Step-size controller: ``dt *= clip(safety * err**(-1/(p+1)), min_factor, max_factor)``
        with ``p`` the scheme's declared order (:attr:`Scheme.order`); a failed
        stage shrinks ``dt`` by ``min_factor``.
    contour_points : int
        Points of the contour integral that evaluates the phi-functions for
        ``|L dt| < 1`` [Kassam & Trefethen 2005].
    n_quad : int, optional
        Quadrature points in the takeoff coordinate (default: the model's rule).
    co_moving : bool
        Integrate in a frame moving with the current phase velocity. The
        equation is translation invariant, so this is the same ETDRK4 with the
        symbol ``L_m + i kappa_m s``; the ripple is then nearly frozen and the
        controller takes long steps.
    dt_min : float
        Floor of the step size. A step whose error is too large, or in which a
        stage fails (a landing point that does not converge, a non-finite
        value), is rejected and retried with a smaller ``dt``; the run fails
        (:class:`~saltation.simulation.StepSizeError`) only when ``dt`` would fall
        below this floor.
    variant : {"hochbruck-ostermann", "cox-matthews"}
        ETDRK4 of Cox & Matthews (2002) or the five-stage ETDRK4 of Hochbruck &
        Ostermann (2005). Both treat the linear symbol exactly and share the
        phi-functions; Cox–Matthews drops to stiff order 2 here (the remainder
        couples the fundamental to strongly damped, fast-rotating harmonics), so
        the default is Hochbruck–Ostermann, which needed 5-10x fewer right-hand
        sides to a steady state at J = 4.62 (benchmarks/bench_simulation.py).
    """

    rtol: float = 1e-12
    change_tol: float = 1e-2
    atol: float = 1e-15
    dt_initial: float = 1e-2
    dt_max: float = 10.0
    safety: float = 0.9
    min_factor: float = 0.2
    max_factor: float = 4.0
    contour_points: int = 64
    n_quad: int | None = None
    co_moving: bool = True
    dt_min: float = 1e-12
    variant: str = "hochbruck-ostermann"

    def __post_init__(self) -> None:
        for name in (
            "rtol",
            "change_tol",
            "atol",
            "dt_initial",
            "dt_max",
            "dt_min",
            "safety",
            "min_factor",
            "max_factor",
        ):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        if not self.safety <= 1.0:
            raise ValueError(f"safety must be in (0, 1], got {self.safety!r}")
        if not self.min_factor < 1.0 < self.max_factor:
            raise ValueError(
                f"min_factor must be < 1 < max_factor, got min_factor={self.min_factor!r}, "
                f"max_factor={self.max_factor!r}"
            )
        object.__setattr__(self, "contour_points", check_integer("contour_points", self.contour_points, minimum=8))
        if self.n_quad is not None:
            object.__setattr__(self, "n_quad", check_integer("n_quad", self.n_quad, minimum=2))
        if not self.dt_min < self.dt_max:
            raise ValueError(f"dt_min must be < dt_max, got dt_min={self.dt_min!r}, dt_max={self.dt_max!r}")
        check_choice("variant", self.variant, VARIANTS)
        if not isinstance(self.co_moving, bool):
            raise TypeError(f"co_moving must be a bool, got {self.co_moving!r}")


@dataclass(frozen=True)
class PaperOptions:
    """Options of the paper's explicit scheme (``method="paper"``) [KBH Sec. V].

    Parameters
    ----------
    n_sites : int
        Grid sites per period (the paper: 2^9).
    dt_factor : float
        ``dt = dt_factor * dx**2``. The paper prints ``(dx)^2/dt = 1/4``
        (``dt = 4 dx^2``), which forward Euler cannot run stably (diffusion
        alone needs ``dt <= dx^2/2``); ``1/4`` is the reading that runs
        (docs/simulation.md, errata).
    batch_steps : int
        Time steps per call of the scheme between progress updates and checks.
    """

    n_sites: int = 2**9
    dt_factor: float = 0.25
    batch_steps: int = 2000

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_sites", check_integer("n_sites", self.n_sites, minimum=8))
        object.__setattr__(self, "dt_factor", check_positive("dt_factor", self.dt_factor))
        object.__setattr__(self, "batch_steps", check_integer("batch_steps", self.batch_steps))


@dataclass(frozen=True)
class SteadyStateCriterion:
    """When a run has reached a steady ripple (or the flat bed).

    The fundamental amplitude ``a1`` and phase ``phi`` are sampled every
    ``check_interval`` (or at the first step after it). Over each window between
    samples the amplitude's relative rate ``|ln(a1_i / a1_{i-1})| / dt`` and the
    drift velocity ``v_i = (phi_i - phi_{i-1}) / (k dt)`` (phase unwrapped) are
    formed; the run is steady when, for ``windows`` consecutive windows, the rate
    is below ``steady_tol`` and ``|v_i - v_{i-1}| <= steady_tol * max(1, |v_i|)``.
    The amplitude then still differs from its limit by about
    ``steady_tol / (2 sigma)`` relatively, with ``sigma`` the linear growth rate.

    Parameters
    ----------
    steady_tol : float
        Tolerance (units of D/L0^2 for the rate, relative for the velocity).
    check_interval : float
        Shortest window between samples (units of L0^2/D).
    windows : int
        Consecutive windows that must satisfy the tolerance.
    flat_tol : float
        The run ends as "flat" when ``a1`` falls below this (units of L0/b).
    max_time : float
        Longest simulated time when no ``t_end`` is given.
    max_steps : int
        Most time steps of any scheme.
    """

    steady_tol: float = 1e-8
    check_interval: float = 1.0
    windows: int = 2
    flat_tol: float = 1e-10
    max_time: float = 1e4
    max_steps: int = 10**8

    def __post_init__(self) -> None:
        object.__setattr__(self, "steady_tol", check_positive("steady_tol", self.steady_tol))
        object.__setattr__(self, "check_interval", check_positive("check_interval", self.check_interval))
        object.__setattr__(self, "windows", check_integer("windows", self.windows))
        object.__setattr__(self, "flat_tol", check_positive("flat_tol", self.flat_tol, allow_zero=True))
        object.__setattr__(self, "max_time", check_positive("max_time", self.max_time))
        object.__setattr__(self, "max_steps", check_integer("max_steps", self.max_steps))
