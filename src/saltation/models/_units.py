"""Physical units of the ripple model [KBH Secs. II–III].

The dimensionless model measures horizontal lengths in the saltation length
:math:`L_0`, heights in :math:`L_0/b`, time in :math:`L_0^2/D`, and the flux as
:math:`J = A b L_0 N / D` [KBH eq. 6 and the text before it].
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

from .._validation import check_finite, check_positive
from ._base import SaltationModel

__all__ = ["PhysicalParameters", "FlatBedRescaling", "flat_bed_rescaling"]


@dataclass(frozen=True)
class PhysicalParameters:
    """Dimensional parameters of the sand bed.

    Parameters
    ----------
    L0 : float
        Flight length of a grain from a flat bed at h = 0 [length], > 0.
    b : float
        Growth of the flight length with takeoff height [dimensionless], > 0
        [KBH eq. 3].
    D : float
        Creep (relaxation) coefficient [length^2 / time], > 0.
    A : float
        Saltation scale parameter [length / number], > 0 [KBH eq. 2].
    N : float
        Outward saltation flux of grains [number / (length time)], > 0.
    """

    L0: float
    b: float
    D: float
    A: float
    N: float

    def __post_init__(self) -> None:
        for field in dataclasses.fields(self):
            object.__setattr__(self, field.name, check_positive(field.name, getattr(self, field.name)))

    @property
    def J(self) -> float:
        """Dimensionless flux :math:`J = A b L_0 N / D`."""
        return self.A * self.b * self.L0 * self.N / self.D

    @property
    def length_unit(self) -> float:
        """Unit of horizontal length, :math:`L_0`."""
        return self.L0

    @property
    def height_unit(self) -> float:
        """Unit of height, :math:`L_0 / b`."""
        return self.L0 / self.b

    @property
    def time_unit(self) -> float:
        """Unit of time, :math:`L_0^2 / D`."""
        return self.L0**2 / self.D

    @property
    def velocity_unit(self) -> float:
        """Unit of velocity, :math:`D / L_0`."""
        return self.D / self.L0

    @property
    def wavenumber_unit(self) -> float:
        """Unit of wave number, :math:`1 / L_0`."""
        return 1.0 / self.L0

    @property
    def rate_unit(self) -> float:
        """Unit of growth rates and frequencies, :math:`D / L_0^2`."""
        return self.D / self.L0**2

    # Conversions of dimensionless results to the units L0 and D are given in (e.g. cm and
    # cm^2/min give cm, min and cm/min). Each is the product with one unit above, so a value's
    # sign (upwind < 0 < downwind) is kept.

    def length(self, x: float) -> float:
        """A horizontal length ``x`` (units L0) in physical units."""
        return float(x) * self.length_unit

    def height(self, h: float) -> float:
        """A height ``h`` (units L0/b) in physical units."""
        return float(h) * self.height_unit

    def time(self, t: float) -> float:
        """A time ``t`` (units L0^2/D) in physical units."""
        return float(t) * self.time_unit

    def velocity(self, v: float) -> float:
        """A phase velocity ``v`` (units D/L0, > 0 downwind) in physical units."""
        return float(v) * self.velocity_unit

    def wavelength(self, k: float) -> float:
        """The wavelength 2 pi / k of a wave number ``k`` (units 1/L0) in physical units."""
        return 2.0 * math.pi / check_positive("k", k) * self.length_unit

    def growth_time(self, sigma: float) -> float:
        """The e-folding time 1/sigma of a growth rate ``sigma`` (units D/L0^2) in physical units."""
        return self.time_unit / check_positive("sigma", sigma)

    def dimensionless_velocity(self, c: float) -> float:
        """A physical speed ``c`` in units D/L0 (the inverse of :meth:`velocity`)."""
        return float(c) / self.velocity_unit

    def model(self, model_class: type[SaltationModel]) -> SaltationModel:
        """The dimensionless model of class ``model_class`` at this flux."""
        return model_class(J=self.J)

    @classmethod
    def from_dimensionless(cls, J: float, *, L0: float, b: float, D: float, A: float) -> PhysicalParameters:
        """The physical parameters with given ``L0, b, D, A`` that give flux ``J``."""
        J = check_positive("J", J)
        L0, b, D, A = (check_positive(n, v) for n, v in (("L0", L0), ("b", b), ("D", D), ("A", A)))
        return cls(L0=L0, b=b, D=D, A=A, N=J * D / (A * b * L0))


@dataclass(frozen=True)
class FlatBedRescaling:
    """Map of a Nishimori–Ouchi flat bed at height ``h0`` onto ``h0 = 0``.

    Attributes
    ----------
    h0 : float
        Height of the flat bed in the original units.
    J : float
        Flux in the rescaled units, :math:`J(1 + h_0)`.
    length_factor : float
        New horizontal length unit over the old one, :math:`1 + h_0`.
    """

    h0: float
    J: float
    length_factor: float

    @property
    def time_factor(self) -> float:
        """New time unit over the old one, :math:`(1 + h_0)^2`."""
        return self.length_factor**2

    def wavenumber(self, k: float) -> float:
        """A wave number in the rescaled units."""
        return k * self.length_factor

    def velocity(self, v_rescaled: float) -> float:
        """A velocity back in the original units (lengths / times scale as 1/(1 + h0))."""
        return v_rescaled / self.length_factor


def flat_bed_rescaling(J: float, h0: float) -> FlatBedRescaling:
    """Rescale a Nishimori–Ouchi bed of mean height ``h0`` to mean height 0.

    The horizontal length unit becomes :math:`L_0(1 + h_0)` and the flux
    :math:`J(1 + h_0)` [KBH Sec. III, first paragraph]. Heights are measured
    from the flat bed, in the new height unit :math:`L_0(1+h_0)/b`.

    Parameters
    ----------
    J : float
        Flux in the original units, > 0.
    h0 : float
        Mean height of the bed in units of :math:`L_0/b`, > -1 (below -1
        grains would fly backwards).
    """
    J = check_positive("J", J)
    h0 = check_finite("h0", h0)
    if h0 <= -1.0:
        raise ValueError(f"h0 must be > -1 (a flat bed below -1 has a negative flight length), got {h0!r}")
    return FlatBedRescaling(h0=h0, J=J * (1.0 + h0), length_factor=1.0 + h0)
