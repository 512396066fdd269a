"""A law's physical parameters: each declared once, with its default, range and units."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["LawParameter"]


@dataclass(frozen=True)
class LawParameter:
    """One physical parameter of a law: default, allowed range and units.

    ``units`` is a UDUNITS string ("1" for dimensionless, "degree" for angles);
    ``scale`` names the unit a dimensionless value is measured in; ``typical``,
    if given, is a physically typical value (its derivation in the law's
    docstring), inside the range.
    """

    default: float
    min: float
    max: float
    units: str = "1"
    scale: str = ""
    description: str = ""
    typical: float | None = None

    def __post_init__(self) -> None:
        if self.typical is not None and not self.min <= self.typical <= self.max:
            raise ValueError(f"typical must lie in [{self.min:g}, {self.max:g}], got {self.typical!r}")

    def to_dict(self) -> dict[str, Any]:
        out: dict[str, Any] = {"default": self.default, "min": self.min, "max": self.max, "units": self.units}
        if self.typical is not None:
            out["typical"] = self.typical
        return out
