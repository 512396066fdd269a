"""Ripple speeds in physical units beside the field speeds [KBH Sec. II units].

:class:`SandPreset` (and the preset :data:`FINE_SAND` for 0.2–0.3 mm sand) turns
documented, sourced inputs into KBH's units L0, b, D; the conversion functions
take dimensionless results to cm, cm/min and minutes (:func:`saltation.io.to_physical`
converts a whole dataset to SI units with a preset of :data:`SAND_PRESETS`); :func:`field_comparison`
computes the speed of every registered law and where its drift reverses (the report
section "Drift in physical units" of ``saltation reproduce`` shows them).
"""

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
from ._speeds import (
    FIELD_FLUXES,
    SWEEP_FLUXES,
    FieldComparison,
    FieldStatus,
    LawSpeed,
    ParameterSweep,
    field_comparison,
    physical_drift,
)

__all__ = [
    "FIELD_FLUXES",
    "FIELD_SPEEDS",
    "FINE_SAND",
    "SAND_PRESETS",
    "SWEEP_FLUXES",
    "FieldComparison",
    "FieldObservation",
    "FieldStatus",
    "LawSpeed",
    "ParameterSweep",
    "SandPreset",
    "field_comparison",
    "get_sand_preset",
    "growth_time_min",
    "height_cm",
    "length_cm",
    "physical_drift",
    "speed_cm_per_min",
    "time_min",
    "wavelength_cm",
]
