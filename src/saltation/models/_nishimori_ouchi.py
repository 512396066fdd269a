"""The Nishimori–Ouchi saltation relation [KBH eq. 7]."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._base import Profile
from ._law import LandingCoefficients, SaltationLaw

__all__ = ["NishimoriOuchi"]


@dataclass(frozen=True)
class NishimoriOuchi(SaltationLaw):
    r"""Nishimori–Ouchi model: flight length grows with the takeoff height.

    .. math::
        h_t = h_{xx} + J\left(\frac{d\xi}{dx} - 1\right), \qquad x = \xi + 1 + h(\xi)

    [KBH eqs. 7–8]. Linearising gives :math:`\sigma_k = -k^2 - Jk\sin k` and
    :math:`\omega_k = Jk\cos k` [KBH eqs. 13–14]. The model is not invariant under
    :math:`h \to h + c`; a flat bed at :math:`h_0 > -1` maps onto
    :math:`h_0 = 0` by rescaling lengths (see :func:`saltation.flat_bed_rescaling`).

    The law of every default of :class:`~saltation.models.SaltationLaw` (uniform
    takeoff, one landing point, :math:`h_{xx}` creep, nothing in ``implements``);
    its symbol, landing response and the paper's site rule are in closed form.

    Parameters
    ----------
    J : float
        Dimensionless saltation flux, > 0.
    """

    name: ClassVar[str] = "no"
    label: ClassVar[str] = "Nishimori–Ouchi"
    equation: ClassVar[str] = "x = xi + 1 + h(xi) [KBH eq. 7]"
    printed_appendix: ClassVar[bool] = True
    relative_cost: ClassVar[float] = 1.0
    height_shift_invariant: ClassVar[bool] = False
    series_equations: ClassVar[dict[str, str]] = {
        "a1": "38",
        "phase_velocity": "39",
        "r2": "41",
        "theta2": "41",
        "r3": "42",
        "theta3": "42",
    }

    def saltation_symbol(self, k: np.ndarray) -> np.ndarray:
        # Linearised gain of x = xi + 1 + h(xi): -ik e^{-ik} h_k.
        k = np.asarray(k, dtype=float)
        return -1j * k * np.exp(-1j * k)

    def landing_points(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile, guess: np.ndarray | None = None
    ) -> np.ndarray:
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        # dT = dh(xi)
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):
        return dh_xi

    def unstable_wavenumber_bound(self) -> float:
        # |Re S(k)| = k |sin k| <= k: no mode grows beyond k = J (in closed form, not sampled)
        return max(self.J, 2.0 * np.pi) + 2.0 * np.pi

    def paper_takeoff_rule(self, h, dx, length):
        # The printed rule [KBH Sec. V]: the sign change of xi + 1 + h(xi) - x (the default, without interpolation).
        return 1.0 + h, 0.0
