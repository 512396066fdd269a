"""Data that travel with the package: the paper's printed values and the errata.

Both are package data in ``saltation/reproduce/data/``, read with
:mod:`importlib.resources`, so a wheel and a checkout give the same report and
nothing outside the package is read:

* ``printed.toml``: every number printed in Sections III, IV and the Appendix of
  the paper, typed by hand from its TeX source, with the equation (or section)
  it is printed in, the relation, the printed digits as a string, the convention
  and a note; the expansions [KBH eqs. 37–42, 48–53] as printed (TeX) and as
  terms with their printed digits. The provenance block names the paper and the
  SHA-256 of the file the numbers were typed from; ``tests/test_printed_data.py``
  compares every entry with that file where it is present. These are the
  paper's numbers, set beside the program's; no computation of the package reads them.
* ``errata.md``: the errata table (the documentation's errata page includes it).

:func:`printed_values` is the one entry point to the printed values.
"""

from __future__ import annotations

import functools
import math
import tomllib
from collections.abc import Mapping
from dataclasses import dataclass
from importlib import resources
from types import MappingProxyType
from typing import Any

from ._printed import PrintedExpansion, PrintedTerm, expression_of_terms

__all__ = [
    "ERRATA_RESOURCE",
    "PRINTED_RESOURCE",
    "RELATIONS",
    "PrintedNumber",
    "PrintedProvenance",
    "PrintedValues",
    "errata_text",
    "printed_values",
]

ERRATA_RESOURCE = "errata.md"
PRINTED_RESOURCE = "printed.toml"
#: Values of ``relation`` in the data: one of the paper's two relations, or both alike.
RELATIONS = ("no", "symmetric", "both")


def _data_file(name: str) -> Any:
    return resources.files("saltation.reproduce").joinpath("data", name)


def errata_text() -> str:
    """The errata (Markdown), shipped with the package."""
    return _data_file(ERRATA_RESOURCE).read_text(encoding="utf-8")


@dataclass(frozen=True)
class PrintedProvenance:
    """Where the printed values come from.

    Attributes
    ----------
    reference : str
        The paper.
    source : str
        The name of the TeX file the values were typed from.
    bytes : int
        Its size.
    sha256 : str
        Its SHA-256 (hex).
    method : str
        How the values were taken from it.
    """

    reference: str
    source: str
    bytes: int
    sha256: str
    method: str

    def describe(self) -> str:
        """One line for the report."""
        return f"typed from {self.source} (sha256 {self.sha256[:12]}…, {self.bytes} bytes), shipped with saltation"


@dataclass(frozen=True)
class PrintedNumber:
    """One number printed in the paper.

    Attributes
    ----------
    key : str
        Its name in the data (``k_c``, ``stable_fraction`` ...); unique per relation.
    equation : str
        The equation (``"A-13"``) or section (``"Sec. III"``) it is printed in.
    relation : str
        ``no``, ``symmetric`` or ``both``.
    quantity : str
        What it is, in words.
    printed : str
        The printed digits.
    convention : str
        Units, normalisation or order of the expansion it is printed in.
    note : str
        A remark (a misprint, how it relates to the program's value), if any.
    also : tuple of str
        Other places where the same number is printed.
    """

    key: str
    equation: str
    relation: str
    quantity: str
    printed: str
    convention: str
    note: str = ""
    also: tuple[str, ...] = ()

    @property
    def value(self) -> float:
        """The printed number as a float."""
        return float(self.printed)


@dataclass(frozen=True)
class PrintedValues:
    """The paper's printed values (:func:`printed_values`).

    Attributes
    ----------
    provenance : PrintedProvenance
    numbers : tuple of PrintedNumber
        Sections III, IV and the Appendix, in the paper's order.
    expansions : mapping
        Relation -> quantity -> :class:`PrintedExpansion` (eqs. 37–42, 48–53),
        callable at ``(eps, q)``.
    """

    provenance: PrintedProvenance
    numbers: tuple[PrintedNumber, ...]
    expansions: Mapping[str, Mapping[str, PrintedExpansion]]

    def number(self, key: str, relation: str) -> PrintedNumber:
        """The printed number ``key`` for ``relation`` (an entry for ``both`` relations serves either).

        Raises
        ------
        ValueError
            If ``relation`` is not one of :data:`RELATIONS` or no such number is printed.
        """
        if relation not in RELATIONS:
            raise ValueError(f"relation must be one of {', '.join(map(repr, RELATIONS))}; got {relation!r}")
        for n in self.numbers:
            if n.key == key and n.relation in (relation, "both"):
                return n
        keys = sorted({n.key for n in self.numbers if n.relation in (relation, "both")})
        raise ValueError(
            f"key must be a printed number of the {relation!r} relation, one of {', '.join(keys)}; got {key!r}"
        )

    def value(self, key: str, relation: str) -> float:
        """The printed number ``key`` for ``relation`` as a float (see :meth:`number`)."""
        return self.number(key, relation).value


def _expansion(entry: Mapping[str, Any]) -> PrintedExpansion:
    terms = tuple(PrintedTerm(**t) for t in entry["terms"])
    for t in terms:
        if not math.isfinite(t.value):
            raise ValueError(f"printed.toml: a coefficient of eq. {entry['equation']} is not finite: {t!r}")
    return PrintedExpansion(
        model=entry["relation"],
        quantity=entry["quantity"],
        equation=int(entry["equation"]),
        tex=entry["tex"],
        expression=expression_of_terms(terms),
        lhs=entry["lhs"],
        terms=terms,
        convention=entry["convention"],
        note=entry.get("note", ""),
    )


@functools.cache
def printed_values() -> PrintedValues:
    """The paper's printed values, from the package data ``data/printed.toml``.

    Examples
    --------
    >>> from saltation.reproduce import printed_values
    >>> pv = printed_values()
    >>> pv.number("stable_fraction", "no").equation
    'Sec. IV'
    >>> pv.expansions["no"]["amplitude_squared"].equation
    38
    """
    data = tomllib.loads(_data_file(PRINTED_RESOURCE).read_text(encoding="utf-8"))
    numbers = tuple(PrintedNumber(**{**entry, "also": tuple(entry.get("also", ()))}) for entry in data["numbers"])
    for n in numbers:
        if n.relation not in RELATIONS:
            raise ValueError(f"printed.toml: relation must be one of {RELATIONS}; got {n.relation!r} for {n.key}")
    expansions: dict[str, dict[str, PrintedExpansion]] = {}
    for entry in data["expansions"]:
        e = _expansion(entry)
        expansions.setdefault(e.model, {})[e.quantity] = e
    frozen = MappingProxyType({m: MappingProxyType(q) for m, q in expansions.items()})
    return PrintedValues(PrintedProvenance(**data["provenance"]), numbers, frozen)
