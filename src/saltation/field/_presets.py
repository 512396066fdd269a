"""The sand presets and unit conversions, which live in the core (``saltation._sand``) so that
``io.to_physical`` and the laws can use them; ``saltation.field`` shows them beside the speeds."""

from __future__ import annotations

from .._sand import (
    FIELD_SPEEDS,
    FINE_SAND,
    SAND_PRESETS,
    FieldObservation,
    SandPreset,
    get_sand_preset,
    growth_time_min,
    height_cm,
    length_cm,
    speed_cm_per_min,
    time_min,
    wavelength_cm,
)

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
