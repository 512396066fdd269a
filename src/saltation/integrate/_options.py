"""Options of the exponential integrator: frozen and validated."""

from __future__ import annotations

from dataclasses import dataclass

from .._validation import check_choice, check_integer, check_positive
from ..limits import check_domain
from ._steppers import METHODS

__all__ = ["SpectralOptions", "VARIANTS"]

#: Names of the registered exponential integrators (:data:`METHODS`), the choices of ``variant``.
VARIANTS = tuple(METHODS)


@dataclass(frozen=True)
class SpectralOptions:
    """Options of the exponential integrator (the 1D ``method="spectral"`` and the 2D simulator).

    Parameters
    ----------
    rtol, change_tol, atol : float
        Local error per step, estimated by step doubling, must stay below
        ``atol + max(rtol * max_m |c_m|, change_tol * dt * max_m |dc_m/dt|)``
        (modes ``m >= 1``; the mean is exact; ``dc/dt`` in the co-moving frame).
        The larger term sets the step: in a transient that is the second, so
        ``change_tol`` controls the step and the accuracy of the transient (the
        CLI's ``--rtol``), while ``rtol`` binds only where the bed barely changes over
        a step (near a steady ripple, which is a fixed point of the scheme and is
        reached exactly whatever the tolerances). ``rtol`` alone changes nothing
        in a transient unless ``change_tol`` is set below it.
    dt_initial : float
        First step (units of L0^2/D); the controller adapts it.
    dt_max : float
        Largest step. An exponential integrator is exact for a frozen remainder,
        so near a steady state the step may become large; this bounds it for the
        diagnostics.
    safety, min_factor, max_factor : float
        Step-size controller: ``dt *= clip(safety * err**(-1/(p+1)), min_factor, max_factor)``
        with ``p`` the declared order of the variant (:attr:`Stepper.order`); a
        failed stage shrinks ``dt`` by ``min_factor``.
    contour_points : int
        Points of the contour integral that evaluates the phi-functions at
        small ``|L dt|`` [Kassam & Trefethen 2005].
    n_quad : int, optional
        Quadrature points in the takeoff coordinate (default: the model's rule).
    co_moving : bool
        Integrate in a frame moving with the current phase velocity. The
        equation is translation invariant, so this is the same scheme with the
        symbol ``L_m + i kappa_m s``; the ripple is then nearly frozen and the
        controller takes long steps.
    dt_min : float
        Floor of the step size. A step whose error is too large, in which a
        stage fails (a landing point that does not converge, a non-finite
        value), or that ends on a bed the law cannot evaluate, is rejected and
        retried with a smaller ``dt``; the run fails
        (:class:`~saltation.integrate.StepSizeError`) only when ``dt`` would fall
        below this floor.
    variant : str
        The exponential integrator, a name of :data:`saltation.integrate.METHODS`:
        ``"hochbruck-ostermann"`` (five stages, stiff order 4, the default),
        ``"krogstad"`` (four stages, stiff order 3), ``"cox-matthews"`` (four
        stages, stiff order 2) or ``"etd2rk"`` (two stages, order 2). All treat the
        linear symbol exactly and share the phi-functions; Cox–Matthews drops to
        its stiff order here (the remainder couples the fundamental to strongly
        damped, fast-rotating harmonics), so the default is Hochbruck–Ostermann,
        which needed 5-10x fewer right-hand sides to a steady state at J = 4.62
        (benchmarks/bench_simulation.py).
    nufft_eps : float, optional
        Relative accuracy to ask of the non-uniform FFTs of the landing sums, in
        (0, 1e-3]. By default each is as accurate as its size allows (about
        ``2 M eps_mach`` for ``M`` modes, ``nufft_accuracy``:
        5e-13 at 2048 modes). A long bed integrated to a step tolerance far above
        that can ask for less: 1e-9 makes the right-hand side of a 2048-mode bed
        about 1.2x faster (benchmarks/bench_dynamics.py) and changes it by about
        1e-9 of its size. The accuracy the transform gets is never below the
        size's floor. Range: :data:`saltation.limits.DOMAINS` ``["nufft_eps"]``.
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
    nufft_eps: float | None = None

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
        if self.nufft_eps is not None:
            object.__setattr__(self, "nufft_eps", check_domain("nufft_eps", self.nufft_eps))
        if not isinstance(self.co_moving, bool):
            raise TypeError(f"co_moving must be a bool, got {self.co_moving!r}")
