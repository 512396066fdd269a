"""Ripple speeds in physical units beside the field speeds [KBH Sec. II units].

:class:`SandPreset` (and the preset :data:`FINE_SAND` for 0.2–0.3 mm sand) turns
documented, sourced inputs into KBH's units L0, b, D; the conversion functions
take dimensionless results to cm, cm/min and minutes (:func:`saltation.io.to_physical`
converts a whole dataset to SI units with a preset of :data:`SAND_PRESETS`); :func:`field_comparison`
computes the speed of every registered law and where its drift reverses (the report
section "Drift in physical units" of ``saltation reproduce`` shows them).
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
