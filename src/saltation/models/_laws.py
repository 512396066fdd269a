"""The saltation laws of the KBH Discussion, beyond the paper's two relations.

Each is a :class:`~saltation.models.SaltationLaw` registered through the
entry-point group ``saltation.laws`` (pyproject.toml), as a law of any other
package is; each declares what it implements beyond the Nishimori–Ouchi law in
``implements``. At zero strength (every parameter at
its default) each reproduces the Nishimori–Ouchi relation [KBH eq. 7] to
round-off (tests/test_laws.py). All lengths in units of L0, heights in L0/b,
times in L0²/D.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._law import LandingCoefficients, SaltationLaw
from ._parameters import LawParameter
from ._symmetric import Symmetric

__all__ = ["BiasedCreep", "GammaHops", "Shadowing", "SlopeEjection"]


class _ScaledProfile:
    """The profile :math:`\\sigma h`, so that the symmetric relation's solver solves :math:`x + \\sigma h(x) = c`."""

    def __init__(self, profile, sigma: float) -> None:
        self._profile = profile
        self._sigma = sigma
        self.length = profile.length
        coefficients = getattr(profile, "coefficients", None)
        if coefficients is not None:
            self.coefficients = sigma * np.asarray(coefficients)

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        return self._sigma * self._profile(x, derivative)


@dataclass(frozen=True)
class Shadowing(SaltationLaw):
    r"""Shadowing by straight impact rays at the impact angle :math:`\theta`.

    .. math:: T + \cot\theta\, h(T) = \xi + 1 + h(\xi)

    **Motivation.** KBH's Discussion: real grains descend at a shallow angle,
    so a stoss face intercepts them early and a lee face lies in the shadow of
    the crest. A grain from :math:`\xi` reaches the datum at the
    Nishimori–Ouchi point :math:`x_0 = \xi + 1 + h(\xi)` [KBH eq. 7] along the
    straight ray :math:`y = \tan\theta\,(x_0 - x)`; it lands where that ray
    first meets the bed. This is the impact-ray geometry of Anderson's ripple
    model (R. S. Anderson, Sedimentology 34, 943 (1987); Anderson & Haff 1988)
    grafted on the KBH flight law. :math:`\theta = 90°` is the
    Nishimori–Ouchi relation exactly; :math:`\theta = 45°` is the symmetric
    relation [KBH eq. 9] exactly; natural impact angles are 10–15°.

    The root is the first crossing downwind, found by the symmetric relation's
    safeguarded Newton applied to :math:`\cot\theta\, h`; the response is
    :math:`(1 + \cot\theta\, h'(T))\,\delta T = \delta h(\xi) - \cot\theta\,\delta h(T)`.

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    impact_angle : float
        Impact angle :math:`\theta` (degrees), in [5, 90].
    """

    impact_angle: float = 90.0

    name: ClassVar[str] = "shadowing"
    #: A right-hand side over NO's (benchmarks/bench_laws.py, 32 to 128 modes).
    relative_cost: ClassVar[float] = 5.0
    label: ClassVar[str] = "shadowing (impact rays)"
    equation: ClassVar[str] = "T + cot(theta) h(T) = xi + 1 + h(xi); Anderson, Sedimentology 34, 943 (1987)"
    parameters: ClassVar = {
        "impact_angle": LawParameter(90.0, 5.0, 90.0, "degree", description="impact angle of the descending ray"),
    }
    implements: ClassVar = frozenset({"implicit_landing"})

    @property
    def cot(self) -> float:
        """:math:`\\cot\\theta` (exactly 0 at 90°)."""
        return 0.0 if self.impact_angle == 90.0 else float(1.0 / np.tan(np.radians(self.impact_angle)))

    @property
    def analytic_amplitude_scale(self) -> float:
        # The landing map T + cot(theta) h(T) = ... is singular where 1 + cot(theta) h'(T) = 0: complex
        # profiles must keep cot(theta) |h'| well below 1 (at 20 deg the default radius gave a wrong
        # cubic coefficient without any failure; min(1, tan theta) keeps 5-90 deg analytic).
        return min(1.0, 1.0 / self.cot) if self.cot > 0 else 1.0

    @functools.cached_property
    def _solver(self) -> Symmetric:
        # the symmetric relation's landing solver, built once (a frozen dataclass validates on construction)
        return Symmetric(J=self.J)

    def landing_points(self, xi, h_xi, profile, guess=None):
        sigma = self.cot
        if sigma == 0.0:
            return xi + 1.0 + h_xi
        return self._solver.landing_points(xi, h_xi, _ScaledProfile(profile, sigma), guess)

    def landing_coefficients(self, xi, landing, profile):
        sigma = self.cot
        slope = 1.0 + sigma * profile(landing, 1) if sigma else np.ones(np.shape(landing))
        return LandingCoefficients(a=1.0 / slope, a1=0.0, b=-sigma / slope, b1=0.0)


@dataclass(frozen=True)
class SlopeEjection(SaltationLaw):
    r"""Slope-dependent ejection: takeoff rate :math:`N = 1 + \alpha\, h'(\xi)`.

    .. math:: h_t = h_{xx} + J\left(\frac{d}{dx}\int^{\xi(x)} N\,d\xi' - N\right),
       \quad x = \xi + 1 + h(\xi)

    **Motivation.** KBH's Discussion: grains are blown off the stoss side.
    Impacting grains arrive at the angle :math:`\theta` to the datum and at
    :math:`\theta + \arctan h'` to the bed, and the number they eject grows
    with that angle; to first order :math:`\sin(\theta + \arctan h')/\sin\theta
    \approx 1 + \cot\theta\, h'`, so :math:`\alpha \approx \cot\theta` (splash
    functions: Anderson & Haff, Science 241, 820 (1988); Rioual et al. 2000).
    The landing is Nishimori–Ouchi's; :math:`\alpha = 0` is that relation.
    Mass is conserved for any :math:`\alpha`: what takes off lands.

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    alpha : float
        Slope sensitivity of the takeoff rate (dimensionless, per unit slope
        measured in b), in [-4, 4]; keep :math:`1 + \alpha h' > 0`.
    """

    alpha: float = 0.0

    name: ClassVar[str] = "slope-ejection"
    #: A right-hand side over NO's (benchmarks/bench_laws.py, 32 to 128 modes).
    relative_cost: ClassVar[float] = 2.0
    label: ClassVar[str] = "slope-dependent ejection"
    equation: ClassVar[str] = "N = 1 + alpha h'(xi), x = xi + 1 + h(xi); Anderson & Haff, Science 241, 820 (1988)"
    parameters: ClassVar = {
        "alpha": LawParameter(0.0, -4.0, 4.0, "1", "b", "slope sensitivity of the takeoff rate"),
    }
    implements: ClassVar = frozenset({"takeoff_rate"})

    def takeoff_rate(self, xi, h_xi, profile):
        return 1.0 + self.alpha * profile(xi, 1)

    def takeoff_coefficients(self, xi, h_xi, profile):
        return 0.0, self.alpha

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)


@dataclass(frozen=True)
class GammaHops(SaltationLaw):
    r"""Gamma-distributed hop lengths of mean :math:`L = 1 + h(\xi)`.

    .. math:: \ell \sim \Gamma\!\left(\text{shape } 1/\vartheta,\ \text{scale } \vartheta L\right), \qquad
       \chi(\kappa, L) = E[e^{-i\kappa\ell}] = (1 + i\kappa\vartheta L)^{-1/\vartheta}

    **Motivation.** KBH's Discussion names a more realistic saltation function
    as the model's most critical improvement: real hops spread. Splash and reptation
    hop lengths are broadly distributed, close to exponential
    (:math:`\vartheta = 1`; Anderson & Haff 1988; Andreotti, J. Fluid Mech. 510,
    47 (2004)); :math:`\vartheta` is the squared coefficient of variation.
    The mean follows the Nishimori–Ouchi relation; :math:`\vartheta = 0` is
    that relation exactly (the deterministic hop).

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    spread : float
        :math:`\vartheta = \mathrm{Var}\,\ell / L^2` (dimensionless), in [0, 2].
    """

    spread: float = 0.0

    name: ClassVar[str] = "gamma-hops"
    #: A right-hand side over NO's (benchmarks/bench_laws.py, 32 to 128 modes).
    relative_cost: ClassVar[float] = 7.0
    label: ClassVar[str] = "gamma hop lengths"
    equation: ClassVar[str] = "E[exp(-i kappa l)] = (1 + i kappa spread L)^(-1/spread), L = 1 + h(xi); Andreotti (2004)"
    parameters: ClassVar = {
        "spread": LawParameter(0.0, 0.0, 2.0, "1", description="squared coefficient of variation of the hop length"),
    }
    implements: ClassVar = frozenset({"hop_distribution"})

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)

    def hop_characteristic(self, kappa, hop):
        if self.spread == 0.0:
            return super().hop_characteristic(kappa, hop)
        y = kappa * self.spread * hop
        if np.iscomplexobj(y):
            base = 1.0 + 1j * y
            # exp(-log(base)/theta): the principal log is the branch continued from real beds.
            chi = np.exp(-np.log(base) / self.spread)
            return chi, -1j * kappa * chi / base
        # Real beds: base = 1 + iy has modulus sqrt(1 + y^2) and argument arctan(y), so chi is
        # |base|^(-1/theta) e^(-i arctan(y)/theta), in real functions (1.6x faster than the complex
        # log and exp); 1/base = (1 - iy)/(1 + y^2).
        y2 = y * y
        phase = np.arctan(y) * (-1.0 / self.spread)
        magnitude = np.exp(np.log1p(y2) * (-0.5 / self.spread))
        chi = magnitude * np.cos(phase) + 1j * (magnitude * np.sin(phase))
        return chi, (-1j * kappa) * chi * ((1.0 - 1j * y) / (1.0 + y2))


@dataclass(frozen=True)
class BiasedCreep(SaltationLaw):
    r"""Downwind-biased creep: creep flux :math:`q = -h_x + \beta h`.

    .. math:: h_t = h_{xx} - \beta h_x + J\left(\frac{d\xi}{dx} - 1\right), \quad x = \xi + 1 + h(\xi)

    **Motivation.** KBH's Discussion: creep in a real bed is not the symmetric
    relaxation of the model, it is biased downwind by the wind and the
    impacts (Bagnold's surface creep, about a quarter of the flux;
    Bagnold 1941, Ch. 3). The bias is modelled as a drift of the creeping
    layer at speed :math:`\beta` (units D/L0): creep symbol
    :math:`-k^2 - i\beta k`. By Galilean invariance every solution of the NO
    law translates by :math:`\beta t`, so every phase velocity shifts by
    exactly :math:`+\beta` (tests/test_laws.py checks it on the travelling
    ripples) and the ripple turns downwind at :math:`\beta = -v_{\rm NO}`.
    :math:`\beta = 0` is the Nishimori–Ouchi relation.

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    bias : float
        Drift speed :math:`\beta` of the creep (units D/L0), in [-10, 10].
    """

    bias: float = 0.0

    name: ClassVar[str] = "biased-creep"
    #: A right-hand side over NO's (benchmarks/bench_laws.py, 32 to 128 modes).
    relative_cost: ClassVar[float] = 1.1
    label: ClassVar[str] = "downwind-biased creep"
    equation: ClassVar[str] = "h_t = h_xx - bias h_x + J (dxi/dx - 1); Bagnold (1941)"
    parameters: ClassVar = {
        "bias": LawParameter(0.0, -10.0, 10.0, "1", "D/L0", "downwind drift speed of the creeping layer"),
    }
    implements: ClassVar = frozenset({"creep_symbol"})

    def creep_symbol(self, k, ky=0.0):
        k = np.asarray(k, dtype=float)
        return super().creep_symbol(k, ky) - 1j * self.bias * k

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)
