"""The registered laws at a test strength, computed from each law's own parameter ranges (no law named)."""

from __future__ import annotations

from saltation.models import LAWS, get_law

#: The usual test strength: a tenth of the way from each default towards the far end of its range.
STRENGTH = 0.1


def at_strength(name: str, fraction: float = STRENGTH, J: float = 4.8):
    """The law with every parameter ``fraction`` of the way from its default towards the far end of its range."""
    cls = LAWS[name]
    params = {}
    for key, p in cls.parameters.items():
        far = p.max if p.max - p.default >= p.default - p.min else p.min
        params[key] = p.default + fraction * (far - p.default)
    return get_law(name, J, **params)
