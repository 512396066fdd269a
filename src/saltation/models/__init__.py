"""Saltation models: the one abstraction that theory and solvers consume."""

from __future__ import annotations

from ._base import LandingPointError, SaltationModel
from ._law import LandingCoefficients, LawNotSupportedError, SaltationLaw
from ._law_output import LawOutputError
from ._nishimori_ouchi import NishimoriOuchi
from ._parameters import LawParameter
from ._parts import LAW_PARTS
from ._plugins import ENTRY_POINT_GROUP, LawPluginWarning
from ._registry import LAWS, discover_laws, register_law
from ._symmetric import Symmetric
from ._units import FlatBedRescaling, PhysicalParameters, flat_bed_rescaling

#: Registry of the paper's two saltation relations by CLI name (``--model``).
MODELS: dict[str, type[SaltationModel]] = {
    NishimoriOuchi.name: NishimoriOuchi,
    Symmetric.name: Symmetric,
}

# Every law, the paper's two included, is registered in LAWS through the entry-point group
# "saltation.laws" (pyproject.toml; other packages add theirs the same way), on the first use of LAWS.
from ._check import LawCheck, check_law  # noqa: E402

# The law classes are defined in the order of the entry-point table, which builtin_law_names gives
# (the definition order; tests/test_plugins.py checks it): the other laws, then the creep law.
# isort: off
from ._laws import BiasedCreep, GammaHops, Shadowing, SlopeEjection  # noqa: E402
from ._creep import CriticalSlopeCreep, CriticalSlopeError  # noqa: E402
# isort: on


from ._lookup import describe_laws, get_law, get_model, law_parameters, parse_law_spec  # noqa: E402

__all__ = [
    "LAW_PARTS",
    "ENTRY_POINT_GROUP",
    "LAWS",
    "LawOutputError",
    "LawPluginWarning",
    "discover_laws",
    "MODELS",
    "BiasedCreep",
    "CriticalSlopeCreep",
    "CriticalSlopeError",
    "GammaHops",
    "LandingCoefficients",
    "LawCheck",
    "LawNotSupportedError",
    "LawParameter",
    "SaltationLaw",
    "Shadowing",
    "SlopeEjection",
    "check_law",
    "describe_laws",
    "get_law",
    "law_parameters",
    "parse_law_spec",
    "register_law",
    "FlatBedRescaling",
    "LandingPointError",
    "NishimoriOuchi",
    "PhysicalParameters",
    "SaltationModel",
    "Symmetric",
    "flat_bed_rescaling",
    "get_model",
]
