# The public names of ``saltation.field``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._presets import FIELD_SPEEDS, FINE_SAND, SAND_PRESETS, FieldObservation, SandPreset, get_sand_preset
from ._presets import growth_time_min as growth_time_min
from ._presets import height_cm as height_cm
from ._presets import length_cm as length_cm
from ._presets import speed_cm_per_min as speed_cm_per_min
from ._presets import time_min as time_min
from ._presets import wavelength_cm as wavelength_cm

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._speeds import FIELD_FLUXES as FIELD_FLUXES
from ._speeds import SWEEP_FLUXES as SWEEP_FLUXES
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
]
