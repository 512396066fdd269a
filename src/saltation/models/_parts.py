"""What a law implements beyond the Nishimori–Ouchi defaults, and the fast paths that follow from it.

A law declares its parts in one place, :attr:`SaltationLaw.implements
<saltation.models.SaltationLaw.implements>`; the flags the solvers branch on
(uniform takeoff, deterministic hops, the pushforward fast path, ...) are
derived from that declaration here, never set by hand.
"""

from __future__ import annotations

from collections.abc import Iterable

__all__ = ["LAW_PARTS", "declared_parts", "fast_paths"]

#: The parts a law may implement beyond the Nishimori–Ouchi defaults, declared in one place,
#: :attr:`SaltationLaw.implements`; each names what the solvers then use (and check_law checks).
LAW_PARTS: dict[str, str] = {
    "takeoff_rate": "a takeoff rate N[h] other than 1 (takeoff_rate, takeoff_coefficients)",
    "slope_landing": "a landing point that depends on the slope h' (landing_coefficients with a1 or b1)",
    "hop_distribution": "a distribution of hop lengths (hop_characteristic)",
    "creep_symbol": "a linear creep other than h_xx (creep_symbol)",
    "creep_flux": "a nonlinear creep flux (creep_flux)",
    "implicit_landing": "landing points solved by iteration, warm-started from a guess (landing_points)",
}


def declared_parts(owner: str, implements: Iterable[str]) -> frozenset[str]:
    """The parts of a law class's ``implements``; a TypeError naming ``owner`` for one not in :data:`LAW_PARTS`."""
    declared = set(implements)
    unknown = sorted(str(p) for p in declared - set(LAW_PARTS))
    if unknown:
        raise TypeError(f"{owner}.implements: unknown part {unknown[0]!r}; the parts are {', '.join(LAW_PARTS)}")
    return frozenset(declared)


def fast_paths(parts: frozenset[str]) -> dict[str, bool]:
    """The flags derived from a law's declared parts, by attribute name.

    ``uniform_takeoff`` (no ``"takeoff_rate"``), ``deterministic`` (no
    ``"hop_distribution"``), ``slope_dependent`` (``"slope_landing"`` or
    ``"takeoff_rate"``: the solvers then take the general Jacobian, with the
    slope terms), ``nonlinear_creep`` (``"creep_flux"``) and
    ``implicit_landing``. A law that declares none of takeoff_rate,
    hop_distribution, creep_flux is a pushforward of a uniform takeoff by a
    landing map: its right-hand side is SaltationModel's landing density (the
    fast path, ``pushforward``).
    """
    return {
        "uniform_takeoff": "takeoff_rate" not in parts,
        "deterministic": "hop_distribution" not in parts,
        "slope_dependent": bool(parts & {"slope_landing", "takeoff_rate"}),
        "nonlinear_creep": "creep_flux" in parts,
        "implicit_landing": "implicit_landing" in parts,
        "pushforward": not parts & {"takeoff_rate", "hop_distribution", "creep_flux"},
    }
