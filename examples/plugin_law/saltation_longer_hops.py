"""An example saltation law as a package of its own: hops lengthened on rising ground.

.. math:: x = \\xi + 1 + h(\\xi) + s\\,h'(\\xi)

A grain taking off from a face rising into the wind (h' > 0) flies farther by
s h'. The law is a :class:`saltation.models.SaltationLaw`: its parameter, its
landing rule and the linear response of that rule, and, in ``implements``, the
one part of the general law it uses beyond the Nishimori–Ouchi relation (a
landing point that depends on the slope). Everything else (linear theory, the
simulators, travelling ripples, continuation, Bloch stability) is derived.
The package's ``pyproject.toml`` registers it in the entry-point group
``saltation.laws``; ``saltation.models.check_law`` verifies it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from saltation.models import LandingCoefficients, LawParameter, SaltationLaw

__all__ = ["LongerHops"]


@dataclass(frozen=True)
class LongerHops(SaltationLaw):
    """Hops lengthened on rising ground: x = xi + 1 + h(xi) + s h'(xi).

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    s : float
        Extra hop length per unit slope (units of L0 per unit slope in b), in [-0.5, 0.5]; 0 is the
        Nishimori–Ouchi relation.
    """

    s: float = 0.0

    name: ClassVar[str] = "longer-hops"
    label: ClassVar[str] = "slope-lengthened hops"
    equation: ClassVar[str] = "x = xi + 1 + h(xi) + s h'(xi)"
    parameters: ClassVar = {"s": LawParameter(0.0, -0.5, 0.5, "1", description="extra hop length per unit slope")}
    # the one part beyond the Nishimori-Ouchi relation: the landing point reads the slope h'
    implements: ClassVar = frozenset({"slope_landing"})

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi + self.s * profile(xi, 1)

    def landing_coefficients(self, xi, landing, profile):
        # dT = dh(xi) + s dh'(xi): a = 1, a1 = s
        return LandingCoefficients(a=1.0, a1=self.s, b=0.0, b1=0.0)
