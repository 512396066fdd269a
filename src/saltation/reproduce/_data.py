"""Data that travel with the package: the errata and the paper's printed expansions.

``pip install saltation`` has neither ``docs/`` nor the paper beside it, so the
report reads both from package data:

* ``data/errata.md``: ``docs/errata.md``, copied into the wheel when it is built
  (``setup.py``), so the table lives in one place; a checkout reads ``docs/errata.md``;
* ``data/printed_expansions.json``: the printed right-hand sides of
  [KBH eqs. 38–42, 49–53] and the figure captions as parsed from the paper's TeX source by
  :func:`saltation.reproduce.printed_expansions`, with the file's name, size and
  SHA-256 as provenance. It is *generated when the wheel is built* (``setup.py``'s
  ``build_py`` parses the paper found by ``$SALTATION_PAPER`` or ``shared/paper``
  beside the source tree), so the source tree holds no printed number. In a checkout
  (an editable install) the file is absent and the paper is parsed directly; where
  neither exists the report leaves the printed columns out and says so. These are
  the paper's printed text, set beside the program's numbers; no computation reads them.
"""

from __future__ import annotations

import datetime as _dt
import json
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from ._printed import PrintedExpansion, find_paper, printed_data

__all__ = [
    "ERRATA_RESOURCE",
    "PRINTED_RESOURCE",
    "errata_text",
    "packaged_captions",
    "packaged_printed",
    "printed_data",
    "write_printed_data",
]

ERRATA_RESOURCE = "errata.md"
PRINTED_RESOURCE = "printed_expansions.json"


def _data_file(name: str) -> Any:
    return resources.files("saltation.reproduce").joinpath("data", name)


def errata_text() -> str:
    """The errata (Markdown): shipped in the wheel, or ``docs/errata.md`` of the checkout.

    Raises
    ------
    LookupError
        If neither is there (a wheel built without ``docs/``).
    """
    resource = _data_file(ERRATA_RESOURCE)
    if resource.is_file():
        return resource.read_text(encoding="utf-8")
    for folder in Path(__file__).resolve().parents:
        candidate = folder / "docs" / ERRATA_RESOURCE
        if candidate.is_file():
            return candidate.read_text(encoding="utf-8")
    raise LookupError("the errata are not available: this installation was built without docs/errata.md")


def _printed_document() -> dict[str, Any]:
    """The shipped document, or one parsed from the paper found beside a checkout."""
    resource = _data_file(PRINTED_RESOURCE)
    if resource.is_file():
        return json.loads(resource.read_text(encoding="utf-8"))
    paper = find_paper()
    if paper is None:
        raise LookupError(
            "the paper's printed values are not available: this installation was built without the paper "
            "and none was found (give --paper FILE or set SALTATION_PAPER)"
        )
    return printed_data(paper)


def packaged_printed() -> tuple[dict[str, dict[str, PrintedExpansion]], dict[str, Any]]:
    """The printed expansions shipped with the package and their provenance.

    Raises
    ------
    LookupError
        If the package was built without the paper and none is found.
    """
    data = _printed_document()
    out: dict[str, dict[str, PrintedExpansion]] = {}
    for model, quantities in data["expansions"].items():
        out[model] = {q: PrintedExpansion(**fields) for q, fields in quantities.items()}
    return out, data["provenance"]


def packaged_captions() -> dict[int, str]:
    """The paper's figure captions shipped with the package (figure number -> text)."""
    return {int(n): text for n, text in _printed_document()["captions"].items()}


def write_printed_data(paper: str | Path, target: str | Path | None = None) -> Path:
    """Parse ``paper`` and write a ``printed_expansions.json`` to ``target`` (default: the package's data folder)."""
    from .._output import write_text_atomic

    doc = printed_data(paper)
    doc["provenance"]["written"] = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d")
    path = Path(target) if target is not None else Path(__file__).parent / "data" / PRINTED_RESOURCE
    return write_text_atomic(json.dumps(doc, indent=1, ensure_ascii=False, sort_keys=True) + "\n", path)


if __name__ == "__main__":  # pragma: no cover - maintenance command
    print(write_printed_data(sys.argv[1]))
