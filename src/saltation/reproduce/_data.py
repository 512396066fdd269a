"""Data that travel with the package: the errata and the paper's printed expansions.

``pip install saltation`` has neither ``docs/`` nor the paper beside it, so the
report reads both from package data:

* ``data/errata.md``: a copy of ``docs/errata.md`` (a test keeps them identical);
* ``data/printed_expansions.json``: the printed right-hand sides of
  [KBH eqs. 38–42, 49–53] and the figure captions as parsed from the paper's TeX source by
  :func:`saltation.reproduce.printed_expansions`, with the file's name, size and
  SHA-256 as provenance. It is written by ``python -m saltation.reproduce._data
  PAPER.tex`` and a test checks it against the paper. These are the paper's
  printed text, shipped to be set beside the program's numbers; no computation
  reads them.
"""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import sys
from importlib import resources
from pathlib import Path
from typing import Any

from ._printed import PrintedExpansion, paper_captions, printed_expansions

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
    """The errata shipped with the package (Markdown, as ``docs/errata.md``)."""
    return _data_file(ERRATA_RESOURCE).read_text(encoding="utf-8")


def packaged_printed() -> tuple[dict[str, dict[str, PrintedExpansion]], dict[str, Any]]:
    """The printed expansions shipped with the package and their provenance."""
    data = json.loads(_data_file(PRINTED_RESOURCE).read_text(encoding="utf-8"))
    out: dict[str, dict[str, PrintedExpansion]] = {}
    for model, quantities in data["expansions"].items():
        out[model] = {q: PrintedExpansion(**fields) for q, fields in quantities.items()}
    return out, data["provenance"]


def packaged_captions() -> dict[int, str]:
    """The paper's figure captions shipped with the package (figure number -> text)."""
    data = json.loads(_data_file(PRINTED_RESOURCE).read_text(encoding="utf-8"))
    return {int(n): text for n, text in data["captions"].items()}


def printed_data(paper: str | Path) -> dict[str, Any]:
    """The JSON document of :func:`write_printed_data` for the TeX file ``paper``."""
    path = Path(paper)
    raw = path.read_bytes()
    expansions = printed_expansions(path)
    return {
        "provenance": {
            "source": path.name,
            "bytes": len(raw),
            "sha256": hashlib.sha256(raw).hexdigest(),
            "parser": "saltation.reproduce.printed_expansions",
            "paper": "D. A. Kurtze, J. A. Both and D. C. Hong, Surface instability in windblown sand",
        },
        "expansions": {
            model: {q: e.__dict__ for q, e in quantities.items()} for model, quantities in expansions.items()
        },
        "captions": {str(n): text for n, text in paper_captions(path).items()},
    }


def write_printed_data(paper: str | Path, target: str | Path | None = None) -> Path:
    """Parse ``paper`` and write the package's ``printed_expansions.json`` (or ``target``)."""
    from .._output import write_text_atomic

    doc = printed_data(paper)
    doc["provenance"]["written"] = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%d")
    path = Path(target) if target is not None else Path(__file__).parent / "data" / PRINTED_RESOURCE
    return write_text_atomic(json.dumps(doc, indent=1, ensure_ascii=False, sort_keys=True) + "\n", path)


if __name__ == "__main__":  # pragma: no cover - maintenance command
    print(write_printed_data(sys.argv[1]))
