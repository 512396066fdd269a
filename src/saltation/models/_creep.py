"""A creep law with a nonlinear flux: slope-limited (critical-slope) creep.

The law is registered through the entry-point group ``saltation.laws`` and uses the
optional nonlinear creep flux of :class:`~saltation.models.SaltationLaw`
(:meth:`~saltation.models.SaltationLaw.creep_flux`): everything else (the
right-hand side, the linear symbol, the Newton Jacobian, the Bloch operator, the
weakly nonlinear coefficients, :func:`~saltation.models.check_law`) is derived.
Lengths in units of L0, heights in L0/b, times in L0²/D.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from ._base import LandingPointError
from ._law import LandingCoefficients, SaltationLaw
from ._parameters import LawParameter

__all__ = ["CriticalSlopeCreep", "CriticalSlopeError"]

#: Impact angle (degree) of the field preset (saltation.field.FINE_SAND): b = cot of it [KBH eq. 3].
TYPICAL_IMPACT_ANGLE = 12.0
#: Angle of repose (degree) of dry quartz sand, as in that preset.
TYPICAL_REPOSE_ANGLE = 32.0
#: s = 1/S_c with S_c = b tan(repose) in the model's units (slopes are measured in units of 1/b).
TYPICAL_INVERSE_CRITICAL_SLOPE = float(
    np.tan(np.radians(TYPICAL_IMPACT_ANGLE)) / np.tan(np.radians(TYPICAL_REPOSE_ANGLE))
)


class CriticalSlopeError(LandingPointError):
    """The bed's slope reached the critical slope of the creep law (where its flux diverges).

    A :class:`~saltation.models.LandingPointError`, so that the time stepper
    rejects the stage and retries a smaller step, and Newton backtracks, as for a
    landing map that cannot be solved.
    """


@dataclass(frozen=True)
class CriticalSlopeCreep(SaltationLaw):
    r"""Slope-limited creep: the creep flux diverges at a critical slope :math:`S_c`.

    .. math:: q = -\frac{h_x}{1 - (h_x/S_c)^2}, \qquad
       h_t = -\partial_x q + J\left(\frac{d\xi}{dx} - 1\right), \quad x = \xi + 1 + h(\xi)

    **Motivation.** KBH take the creep flux :math:`J_l = -D h_x` as no more than
    the downhill rolling of grains (Sec. II, Discussion). A granular bed does not
    relax linearly up to any slope: the
    downslope flux of grains grows without bound as the slope approaches the
    angle of repose, where the surface fails by avalanching. Roering, Kirchner &
    Dietrich (Water Resour. Res. 35, 853 (1999)) measured and modelled exactly
    this for granular hillslope transport, :math:`q = -K\nabla z / (1 -
    (|\nabla z|/S_c)^2)`; it is the standard nonlinear creep law of
    geomorphology. Here it replaces the NO creep with the same small-slope
    diffusivity, so the linear theory is the paper's and only finite-amplitude
    ripples (whose lee and stoss faces steepen) feel it. In the model's units a
    physical critical slope :math:`\tan\phi_r` (angle of repose
    :math:`\phi_r \approx 32°`) is :math:`S_c = b\tan\phi_r`, about 3 for
    :math:`b = \cot 12° = 4.7` (the field preset :data:`saltation.field.FINE_SAND`):
    ``inverse_critical_slope`` :math:`\approx 0.34`, the parameter's ``typical``
    value. The range [0, 1] keeps :math:`S_c \ge 1`, i.e. :math:`b\tan\phi_r \ge 1`.

    The part beyond the linear creep is the nonlinear flux
    :math:`q_{nl} = -s^2 h_x^3 / (1 - s^2 h_x^2)`, :math:`s = 1/S_c`
    (:meth:`creep_flux`); it is odd in :math:`h_x`, so the creep stays unbiased
    (it steepens no face preferentially) and its linearisation at the flat bed
    is zero. :math:`s = 0` is the Nishimori–Ouchi law exactly. A bed at or
    beyond the critical slope raises :class:`CriticalSlopeError` (the time
    stepper then takes a smaller step). In 2D the flux acts along the wind
    within each row (:math:`q` of :math:`h_x`), as the saltation does.

    Parameters
    ----------
    J : float
        Dimensionless flux, > 0.
    inverse_critical_slope : float
        :math:`s = 1/S_c` (per unit slope in the model's units, i.e. in units
        of 1/b), in [0, 1]; 0 is linear creep.
    """

    inverse_critical_slope: float = 0.0

    name: ClassVar[str] = "critical-slope-creep"
    #: A right-hand side over NO's (benchmarks/bench_laws.py, 32 to 128 modes).
    relative_cost: ClassVar[float] = 1.4
    label: ClassVar[str] = "slope-limited (critical-slope) creep"
    equation: ClassVar[str] = (
        "q = -h_x / (1 - (s h_x)^2), x = xi + 1 + h(xi); Roering, Kirchner & Dietrich, WRR 35, 853 (1999)"
    )
    parameters: ClassVar = {
        "inverse_critical_slope": LawParameter(
            0.0,
            0.0,
            1.0,
            "1",
            "1/b",
            "inverse of the critical slope S_c at which the creep flux diverges",
            typical=TYPICAL_INVERSE_CRITICAL_SLOPE,
        ),
    }
    implements: ClassVar = frozenset({"creep_flux"})

    def creep_flux(self, h, h_x):
        s2 = self.inverse_critical_slope**2
        h_x = np.asarray(h_x)
        u = s2 * h_x**2
        if not np.iscomplexobj(u) and u.size and float(np.max(u)) >= 1.0:
            raise CriticalSlopeError(
                f"{self.label}: the bed's slope {float(np.max(np.abs(h_x))):.4g} reached the critical slope "
                f"S_c = {1.0 / self.inverse_critical_slope:.4g}, where the creep flux diverges; use a lower "
                "`amplitude` or a smaller inverse_critical_slope (a law parameter)"
            )
        denominator = 1.0 - u
        q = -s2 * h_x**3 / denominator
        # d/dh_x of -h_x / (1 - s^2 h_x^2), minus the linear creep's -1
        q_p = 1.0 - (1.0 + u) / denominator**2
        return q, np.zeros_like(q), q_p

    def landing_points(self, xi, h_xi, profile, guess=None):
        return xi + 1.0 + h_xi

    def landing_coefficients(self, xi, landing, profile):
        return LandingCoefficients(a=1.0, a1=0.0, b=0.0, b1=0.0)
