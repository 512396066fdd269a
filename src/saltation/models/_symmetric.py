"""The symmetric saltation relation of Kurtze, Both & Hong [KBH eq. 9]."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from .._validation import check_integer, check_positive
from ._base import LandingPointError, Profile, SaltationModel

__all__ = ["Symmetric"]


@dataclass(frozen=True)
class Symmetric(SaltationModel):
    r"""Symmetric model: flight length set by the height difference.

    .. math::
        h_t = h_{xx} + J\left(\frac{d\xi}{dx} - 1\right), \qquad
        x = \xi + 1 + h(\xi) - h(x)

    [KBH eqs. 4, 9]. It is invariant under :math:`h \to h + c`. Linearising gives
    the same :math:`\sigma_k` as Nishimori–Ouchi and
    :math:`\omega_k = -Jk(1 - \cos k)` [KBH Sec. III].

    The landing point of a grain from :math:`\xi` solves
    :math:`x + h(x) = \xi + 1 + h(\xi)`. It is found by Newton's method started
    at the flat-bed root :math:`x = \xi + 1` (or at a given ``guess``), with
    :math:`h` and :math:`h'` summed spectrally at the iterates. Where
    :math:`x + h(x)` is not monotone the equation has several roots; the one
    taken is the root that Newton reaches from :math:`\xi + 1`, which is the
    continuation of the flat-bed landing point and the only root while
    :math:`1 + h' > 0` everywhere.

    Parameters
    ----------
    J : float
        Dimensionless saltation flux, > 0.
    landing_tol : float
        Newton stops when the landing-point update is below this times
        ``1 + max|x|`` (relative, so that long domains converge to round-off too).
    landing_max_iterations : int
        Newton iterations before :class:`LandingPointError` is raised.
    """

    landing_tol: float = 1e-14
    landing_max_iterations: int = 50

    name: ClassVar[str] = "symmetric"
    label: ClassVar[str] = "symmetric"
    height_shift_invariant: ClassVar[bool] = True
    implicit_landing: ClassVar[bool] = True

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
        """Landing points by Newton's method; see the class docstring.

        ``guess`` (optional, the shape of ``xi``) is Newton's start instead of
        :math:`\\xi + 1`: the landing points of a nearby profile, as a Newton or
        continuation solver has them from its previous iterate. From there Newton
        needs two or three iterations instead of five or six. Where
        :math:`1 + h' > 0` the root is unique, so the result is the same to the
        tolerance ``landing_tol``.
        """
        target = xi + 1.0 + h_xi
        if guess is None:
            landing = xi + 1.0
        else:
            landing = np.asarray(guess, dtype=float)
            if landing.shape != target.shape:
                raise ValueError(f"guess must have the shape of xi, {target.shape}, got {landing.shape}")
        tol = self.landing_tol * (1.0 + float(np.max(np.abs(target.real))))
        for _ in range(self.landing_max_iterations):
            slope = 1.0 + profile(landing, 1)
            step = (landing + profile(landing) - target) / slope
            landing = landing - step
            if np.max(np.abs(step)) < tol:
                return landing
        worst = int(np.argmax(np.abs(step)))
        where = np.broadcast_to(xi, np.shape(step)).flat[worst]
        raise LandingPointError(
            f"symmetric saltation relation: Newton for the landing point did not converge "
            f"from takeoff point xi = {complex(where).real:.6g} (last step {abs(step.flat[worst]):.3g}, "
            f"1 + h' = {complex(slope.flat[worst]).real:.3g} there); the profile is too steep "
            f"(1 + h' near 0). Lower the amplitude or J, or raise landing_max_iterations."
        )

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):
        # Differentiate T + h(T) = xi + 1 + h(xi): (1 + h'(T)) dT = dh(xi) - dh(T).
        slope = 1.0 + profile(landing, 1)
        if np.ndim(dh_xi) > np.ndim(slope):
            slope = slope[..., None]
        return (dh_xi - dh_landing) / slope
