"""Which sections a study computes, and whether a stored study is a ``--quick`` one.

Both :func:`~saltation.reproduce.reproduce` and the report writer ask these questions, so they live
below both.
"""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from ..report import Section
from .sections._paper_tasks import points_grid

#: The study's record in ``out/sweeps``: whether it is a ``--quick`` one.
STUDY_FILE = "study.json"


def select_sections(names: str | Iterable[str | Section] | None) -> tuple[Section, ...]:
    """The sections of ``names`` (comma-separated or a sequence), in report order.

    None: every section of :data:`~saltation.reproduce.SECTIONS` but those computed
    only on request (:attr:`~saltation.report.Section.on_request`); ``"all"``: every
    one. A :class:`~saltation.report.Section` among them is taken as it is (a study
    of one's own sections), in the order given. Raises ValueError naming the valid
    ones for an unknown or empty name.
    """
    from ._sections import SECTIONS

    if names is None:
        return tuple(s for s in SECTIONS if not s.on_request)
    given = [n.strip() for n in names.split(",")] if isinstance(names, str) else list(names)
    own = [n for n in given if isinstance(n, Section)]
    asked = [str(n).strip() for n in given if not isinstance(n, Section)]
    if own and not asked:
        return tuple(own)
    if asked == ["all"]:
        return SECTIONS
    valid = [s.name for s in SECTIONS]
    bad = [n for n in asked if n not in valid]
    if bad or not asked or own:
        raise ValueError(
            f"sections must be names among {', '.join(valid)} (comma-separated), or all; got {','.join(asked)!r}"
        )
    return tuple(s for s in SECTIONS if s.name in asked)


def held_grid(path: Path) -> str | None:
    """The grid id of the Zarr store at ``path``, or None if there is no complete store."""
    import zarr

    try:
        held = zarr.open_group(str(path), mode="r").attrs.get("grid_id")
    except Exception:  # a missing or half-created store holds no grid
        return None
    return None if held is None else str(held)


def stored_quick(out: str | Path) -> bool:
    """Whether the study stored in ``out`` is a ``--quick`` one (False if it says nothing)."""
    try:
        return bool(json.loads((Path(out) / "sweeps" / STUDY_FILE).read_text(encoding="utf-8"))["quick"])
    except (OSError, ValueError, KeyError, TypeError):
        return held_grid(Path(out) / "sweeps" / "points.zarr") == points_grid(quick=True).grid_id
