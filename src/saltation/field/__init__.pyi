# The public names of ``saltation.field``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._presets import (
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
from ._speeds import FieldComparison, LawSpeed, ParameterSweep, field_comparison, physical_drift

__all__ = [
    "SAND_PRESETS",
    "SandPreset",
    "FINE_SAND",
    "get_sand_preset",
    "FieldComparison",
    "FieldObservation",
    "LawSpeed",
    "ParameterSweep",
    "field_comparison",
    "physical_drift",
    "FIELD_SPEEDS",
    "growth_time_min",
    "height_cm",
    "length_cm",
    "speed_cm_per_min",
    "time_min",
    "wavelength_cm",
]
