"""Physical units for real sand: a documented choice of L0, b and D, and the field ripple speeds.

KBH measure horizontal lengths in the flight length :math:`L_0`, heights in
:math:`L_0/b`, times in :math:`L_0^2/D` and velocities in :math:`D/L_0`
[KBH Sec. II]; :class:`~saltation.models.PhysicalParameters` holds them.
:class:`SandPreset` computes the three from physical inputs that each carry a
source or are marked as a choice, with a documented range, so that a
dimensionless phase velocity can be set beside ripples measured in the field
(:data:`FIELD_SPEEDS`). Lengths are in cm, times in minutes, speeds in cm/min.

The presets sit with the core, below the science and the files, so that
:func:`saltation.io.to_physical` needs nothing above them; :mod:`saltation.field` exports them.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from types import MappingProxyType
from typing import Any

from ._validation import check_positive
from .models._units import PhysicalParameters

__all__ = [
    "FIELD_SPEEDS",
    "FINE_SAND",
    "SAND_PRESETS",
    "FieldObservation",
    "SandPreset",
    "get_sand_preset",
    "growth_time_min",
    "height_cm",
    "length_cm",
    "speed_cm_per_min",
    "time_min",
    "wavelength_cm",
]

#: von Kármán's constant of the logarithmic wind profile.
KARMAN = 0.4
#: Standard gravity [m/s^2].
GRAVITY = 9.81
#: Reference grain diameter of Bagnold's transport law [mm].
BAGNOLD_REFERENCE_DIAMETER = 0.25
#: m^2/s -> cm^2/min.
M2_PER_S_IN_CM2_PER_MIN = 1e4 * 60.0


@dataclass(frozen=True)
class FieldObservation:
    """A ripple measured in the field: wavelength [cm], migration speed [cm/min, > 0 downwind], wind [m/s]."""

    wavelength: float
    speed: float
    wind_speed: float
    source: str

    def to_dict(self) -> dict[str, Any]:
        return dataclasses.asdict(self)


_GSD = (
    "time-lapse imaging at Great Sand Dunes National Park, Colorado, during one movement episode "
    "(R. D. Lorenz & A. Valdez, Geomorphology 2011)"
)
#: The field speeds the model is compared with: ripples of several sizes moving at once
#: under winds averaging about 10 m/s, smaller ones faster.
FIELD_SPEEDS: tuple[FieldObservation, ...] = (
    FieldObservation(10.0, 1.4, 10.0, _GSD),
    FieldObservation(80.0, 0.15, 10.0, _GSD),
)


def _tan_root() -> float:
    """The first positive root of tan x = x: the critical wave number k_c of the Nishimori–Ouchi
    relation [KBH Sec. III].

    Newton's method on x cos x - sin x (derivative -x sin x) from 3 pi / 2 + 1/4, the root's side
    of its pole: four steps reach round-off. Computed here, not taken from linear theory, so that
    the sand presets (and :func:`saltation.io.to_physical`) sit below it; tests/test_layers.py
    checks it against :func:`saltation.linear.critical_point`.
    """
    x = 1.5 * math.pi - 0.25
    for _ in range(50):
        step = (x * math.cos(x) - math.sin(x)) / (-x * math.sin(x))
        x -= step
        if abs(step) <= 4.0 * math.ulp(x):
            break
    return x


#: KBH's critical wavelength of the Nishimori–Ouchi relation in units of L0, 2 pi / k_c.
NO_CRITICAL_WAVELENGTH = 2.0 * math.pi / _tan_root()


def _critical_wavelength() -> float:
    """KBH's critical wavelength in units of L0 (2 pi / k_c of the Nishimori–Ouchi relation)."""
    return NO_CRITICAL_WAVELENGTH


#: Documented ranges of the inputs of :data:`FINE_SAND` (low, high), for the sensitivity table.
_FINE_SAND_RANGES: Mapping[str, tuple[float, float]] = MappingProxyType(
    {
        "grain_diameter": (0.02, 0.03),
        "ripple_wavelength": (7.0, 15.0),
        "impact_angle": (10.0, 15.0),
        "wind_height": (0.5, 2.0),
        "roughness": (1e-5, 1e-3),
        "transport_coefficient": (1.5, 2.8),
        "air_density": (0.95, 1.225),
        "creep_fraction": (0.15, 0.3),
        "repose_angle": (30.0, 35.0),
        "packing": (0.55, 0.64),
    }
)


@dataclass(frozen=True)
class SandPreset:
    """Physical inputs for dry quartz sand and the KBH units L0, b, D that follow from them.

    Every derived unit is computed from the inputs (never typed), so a changed
    input (``dataclasses.replace`` or :meth:`with_`) changes L0, b, D
    consistently; :meth:`sensitivity` moves each input across its documented
    range. Lengths in cm, times in minutes.

    The three choices and why (:data:`FINE_SAND` for 0.2–0.3 mm sand):

    * **L0, the flight length** (cm): fitted to the observed ripple size. The
      flat bed first goes unstable at the wavelength λ_c ≈ 1.4 L0 [KBH Sec. III]
      (computed by :func:`saltation.linear.critical_point`), so
      L0 = ``ripple_wavelength`` / λ_c; for 10 cm ripples L0 ≈ 7 cm. This lies
      between the mean hop of all moving grains, about 100 grain diameters
      (2.5 cm; DEM simulations of Lester et al., Nat. Geosci. 2025,
      arXiv:2505.00154) and the ≳ 10 cm hops of saltating grains, whose path
      length exceeds the ripple wavelength by an order of magnitude (Willetts &
      Rice 1989, Earth Surf. Proc. Landf. 14, 719): KBH's single L0 stands for
      the low-energy hops that build the ripples (Anderson 1987,
      Sedimentology 34, 943: wavelength a few mean reptation lengths). Fitting to
      the wavelength ignores that the fastest-growing mode drifts from k_c with J
      (k_max = 4.50 … 4.70 for J = 4.7 … 9, a 4 % change in L0).
    * **b, the growth of the flight length with takeoff height**: a grain that
      takes off at height h above the flat bed and descends at the impact angle
      θ flies further by h cot θ, so b = cot θ [KBH eq. 3]. Saltating grains
      descend at 10–16° (Bagnold 1941); the choice θ = 12° gives b = 4.7 (range
      3.7–5.7 for 10–15°). The mean over all hops in DEM simulations is smaller,
      ⟨cot θ⟩ ≈ 1.5 on Earth (Lester et al. 2025, Extended Data Fig. 2), since
      short reptation hops land steeply.
    * **D, the creep (relaxation) coefficient** (cm²/min): a choice, the least
      certain unit. The creep flux −D ∂h/∂x is taken to carry the whole creep
      load q_c when the bed slope reaches the angle of repose (where grains
      avalanche): D = q_c / tan(repose). The creep load is a fraction of the total
      transport (about a quarter, Bagnold 1941; choice 0.25, range 0.15–0.3), and
      the total is Bagnold's law q = C √(d/0.25 mm) (ρ_air/g) u*³ (C = 1.8 for
      naturally graded sand) in bulk volume (grain density × packing), with the
      shear velocity u* = κ U / ln(z/z0) of the logarithmic profile for the wind
      U = 10 m/s at height z = 1 m over the saltation roughness z0 = 0.1 mm
      (choices). The sea-level air density overstates Great Sand Dunes (2500 m
      altitude, ≈ 0.95 kg/m³): see the range.

    Consequences: the velocity unit D/L0 (≈ 0.4 cm/min) and the time unit
    L0²/D (≈ 18 min). The model's identity J = A b L0 N / D with A N L0 = q_s,
    the bulk flux of the hopping grains (the rest of the load), gives
    J = b q_s / D = b (1 − f_c) tan(repose) / f_c (:attr:`implied_J`, ≈ 9):
    independent of the wind, since both fluxes scale with it.

    Parameters
    ----------
    name : str
    grain_diameter : float
        Grain diameter d [cm].
    ripple_wavelength : float
        Field wavelength L0 is fitted to [cm].
    impact_angle : float
        Descent angle of saltating grains [degree], 0–90.
    wind_speed : float
        Wind speed [m/s] at ``wind_height`` [m] over the roughness length ``roughness`` [m].
    transport_coefficient : float
        Bagnold's C (1.5 nearly uniform, 1.8 naturally graded, 2.8 poorly sorted sand).
    air_density, grain_density : float
        [kg/m³].
    creep_fraction : float
        Creep load over the total transport, 0–1.
    repose_angle : float
        Angle of repose [degree].
    packing : float
        Solid volume fraction of the bed, 0–1.
    ranges : mapping
        Documented range (low, high) of each input, for :meth:`sensitivity`.
    sources : str
        The sources, in words.
    """

    name: str
    grain_diameter: float
    ripple_wavelength: float
    impact_angle: float
    wind_speed: float
    wind_height: float
    roughness: float
    transport_coefficient: float
    air_density: float
    grain_density: float
    creep_fraction: float
    repose_angle: float
    packing: float
    ranges: Mapping[str, tuple[float, float]] = field(default_factory=dict, compare=False)
    sources: str = ""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            if f.name not in ("name", "ranges", "sources"):
                object.__setattr__(self, f.name, check_positive(f.name, getattr(self, f.name)))
        for key, upper in (("impact_angle", 90.0), ("repose_angle", 90.0), ("creep_fraction", 1.0), ("packing", 1.0)):
            if getattr(self, key) >= upper:
                raise ValueError(f"{key} must be in (0, {upper:g}), got {getattr(self, key)!r}")
        if self.roughness >= self.wind_height:
            raise ValueError(f"roughness must be below wind_height ({self.wind_height!r} m), got {self.roughness!r}")

    def with_(self, **changes: Any) -> SandPreset:
        """The preset with some inputs changed (L0, b, D follow)."""
        return dataclasses.replace(self, **changes)

    # --- the three units -------------------------------------------------------------------
    @property
    def L0(self) -> float:
        """Flight length [cm]: ``ripple_wavelength`` over KBH's critical wavelength λ_c/L0."""
        return self.ripple_wavelength / _critical_wavelength()

    @property
    def b(self) -> float:
        """Height sensitivity of the flight length, cot(impact angle) [KBH eq. 3]."""
        return 1.0 / math.tan(math.radians(self.impact_angle))

    @property
    def shear_velocity(self) -> float:
        """u* = κ U / ln(z / z0) [m/s] (logarithmic wind profile)."""
        return KARMAN * self.wind_speed / math.log(self.wind_height / self.roughness)

    @property
    def transport_rate(self) -> float:
        """Total bulk volume flux per unit width [cm²/min], Bagnold's q = C √(d/D) (ρ/g) u*³ / (ρ_s φ)."""
        mass = (
            self.transport_coefficient
            * math.sqrt(10.0 * self.grain_diameter / BAGNOLD_REFERENCE_DIAMETER)
            * self.air_density
            / GRAVITY
            * self.shear_velocity**3
        )  # kg / (m s)
        return mass / (self.grain_density * self.packing) * M2_PER_S_IN_CM2_PER_MIN

    @property
    def D(self) -> float:
        """Creep coefficient [cm²/min]: the creep load carried at the angle of repose, q_c / tan(repose)."""
        return self.creep_fraction * self.transport_rate / math.tan(math.radians(self.repose_angle))

    @property
    def A(self) -> float:
        """Bed lowering per grain of a one-grain-wide strip, π d² / (6 φ) [cm²] (only A N enters, through J)."""
        return math.pi * self.grain_diameter**2 / (6.0 * self.packing)

    @property
    def implied_J(self) -> float:
        """J = b q_s / D with q_s = (1 − f_c) q the flux of the hopping grains [KBH eq. 6]."""
        return self.b * (1.0 - self.creep_fraction) * self.transport_rate / self.D

    def parameters(self, J: float | None = None) -> PhysicalParameters:
        """The :class:`~saltation.models.PhysicalParameters` (cm, min) at flux ``J`` (default :attr:`implied_J`)."""
        J = self.implied_J if J is None else check_positive("J", J)
        return PhysicalParameters.from_dimensionless(J, L0=self.L0, b=self.b, D=self.D, A=self.A)

    @property
    def velocity_unit(self) -> float:
        """D/L0 [cm/min]."""
        return self.D / self.L0

    @property
    def time_unit(self) -> float:
        """L0²/D [min]."""
        return self.L0**2 / self.D

    def sensitivity(self) -> dict[str, dict[str, Any]]:
        """Each input at the ends of its documented range, the others fixed: L0, b, D, D/L0, implied J there."""
        out: dict[str, dict[str, Any]] = {}
        for key, (lo, hi) in self.ranges.items():
            ends = [self.with_(**{key: v}) for v in (lo, hi)]
            out[key] = {
                "value": getattr(self, key),
                "range": (lo, hi),
                **{
                    unit: tuple(getattr(p, unit) for p in ends)
                    for unit in ("L0", "b", "D", "velocity_unit", "implied_J")
                },
            }
        return out

    def to_dict(self) -> dict[str, Any]:
        d = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name != "ranges"}
        d["ranges"] = {k: list(v) for k, v in self.ranges.items()}
        for unit in ("L0", "b", "D", "A", "shear_velocity", "transport_rate", "implied_J", "velocity_unit"):
            d[unit] = getattr(self, unit)
        d["time_unit"] = self.time_unit
        return d


#: Dry quartz sand of 0.2–0.3 mm under a 10 m/s wind, fitted to 10 cm ripples (see :class:`SandPreset`).
FINE_SAND = SandPreset(
    name="fine sand (0.2-0.3 mm), 10 m/s wind",
    grain_diameter=0.025,
    ripple_wavelength=FIELD_SPEEDS[0].wavelength,
    impact_angle=12.0,
    wind_speed=FIELD_SPEEDS[0].wind_speed,
    wind_height=1.0,
    roughness=1e-4,
    transport_coefficient=1.8,
    air_density=1.225,
    grain_density=2650.0,
    creep_fraction=0.25,
    repose_angle=32.0,
    packing=0.6,
    ranges=_FINE_SAND_RANGES,
    sources=(
        "L0: fitted to 10 cm field ripples via KBH's lambda_c; mean hop ~100 d in DEM (Lester et al. 2025, "
        "arXiv:2505.00154). b = cot(impact angle), 10-16 deg (Bagnold 1941). D: creep load (1/4 of Bagnold's "
        "transport rate, Bagnold 1941) carried at the angle of repose (a choice). Field speeds: Great Sand Dunes "
        "time-lapse study (Geomorphology 2011)."
    ),
)


#: The sand presets by name: ``--physical NAME`` on the command line, ``saltation.io.to_physical(ds, NAME)``.
SAND_PRESETS: Mapping[str, SandPreset] = MappingProxyType({"fine_sand": FINE_SAND})


def get_sand_preset(name: str) -> SandPreset:
    """The preset of :data:`SAND_PRESETS` called ``name``; ValueError naming the presets otherwise."""
    if not isinstance(name, str) or name not in SAND_PRESETS:
        raise ValueError(f"sand preset must be one of {', '.join(map(repr, SAND_PRESETS))}; got {name!r}")
    return SAND_PRESETS[name]


def length_cm(x: float, sand: SandPreset = FINE_SAND) -> float:
    """A horizontal length (units L0) in cm."""
    return float(x) * sand.L0


def height_cm(h: float, sand: SandPreset = FINE_SAND) -> float:
    """A height (units L0/b) in cm."""
    return float(h) * sand.L0 / sand.b


def time_min(t: float, sand: SandPreset = FINE_SAND) -> float:
    """A time (units L0²/D) in minutes."""
    return float(t) * sand.time_unit


def speed_cm_per_min(v: float, sand: SandPreset = FINE_SAND) -> float:
    """A phase velocity (units D/L0, > 0 downwind) in cm/min, sign kept."""
    return float(v) * sand.velocity_unit


def wavelength_cm(k: float, sand: SandPreset = FINE_SAND) -> float:
    """The wavelength of wave number ``k`` (units 1/L0) in cm."""
    return 2.0 * math.pi / check_positive("k", k) * sand.L0


def growth_time_min(sigma: float, sand: SandPreset = FINE_SAND) -> float:
    """The e-folding time of growth rate ``sigma`` (units D/L0²) in minutes."""
    return sand.time_unit / check_positive("sigma", sigma)
