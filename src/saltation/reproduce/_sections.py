"""The sections of the reproduction report, listed once, in report order."""

from __future__ import annotations

import functools

from ..report import Section
from .sections.dynamics import DYNAMICS_SECTION
from .sections.field import FIELD_SECTION
from .sections.lattice import LATTICE_SECTION
from .sections.paper import PAPER_SECTION
from .sections.planform import PLANFORM_SECTION

__all__ = ["SECTIONS", "section_names", "section_tasks"]

#: The report's sections, in order: the paper's study, the 2D model, the field speeds, the lattice model,
#: long beds (slips, selection).
#: Each lists its tasks and renders them (:class:`saltation.report.Section`); none registers itself.
SECTIONS: tuple[Section, ...] = (
    PAPER_SECTION,
    PLANFORM_SECTION,
    FIELD_SECTION,
    LATTICE_SECTION,
    DYNAMICS_SECTION,
)


def section_names() -> tuple[str, ...]:
    """The names of :data:`SECTIONS` (``saltation reproduce --sections``)."""
    return tuple(s.name for s in SECTIONS)


@functools.lru_cache(maxsize=32)
def section_tasks(section: Section, quick: bool) -> tuple:
    """``section.tasks(quick)``, once per process (a grid's wave numbers are solved for when it is built)."""
    return tuple(section.tasks(bool(quick)))
