"""Build hook: the paper's printed values and the errata become package data when the wheel is built.

The source tree holds no number printed in the paper. ``build_py`` parses the
paper's TeX source (``$SALTATION_PAPER``, or ``shared/paper`` beside or above the
source tree) with ``saltation.reproduce._printed`` -- standard library only, so it
is loaded on its own -- and writes ``saltation/reproduce/data/printed_expansions.json``
into the build, with the file's name, size and SHA-256 as provenance. Without the
paper the wheel is built without it, and the report says that the printed values
are not available. ``docs/errata.md`` is copied in the same way, so the errata
table exists once. Everything else is in ``pyproject.toml``.
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path

from setuptools import setup
from setuptools.command.build_py import build_py

HERE = Path(__file__).resolve().parent
PRINTED = HERE / "src" / "saltation" / "reproduce" / "_printed.py"


class BuildWithPrintedValues(build_py):
    """``build_py`` that also writes the parsed printed values into the built package."""

    def run(self) -> None:
        super().run()
        if getattr(self, "editable_mode", False):
            return  # an editable checkout reads docs/ and the paper beside it at run time
        spec = importlib.util.spec_from_file_location("_saltation_printed", PRINTED)
        assert spec is not None and spec.loader is not None
        printed = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = printed  # dataclasses look their module up there
        spec.loader.exec_module(printed)
        paper = printed.find_paper(HERE)
        if paper is None:
            self.warn("the paper's TeX source was not found: the wheel ships without its printed values")
            return
        data = Path(self.build_lib) / "saltation" / "reproduce" / "data"
        data.mkdir(parents=True, exist_ok=True)
        errata = HERE / "docs" / "errata.md"
        if errata.is_file():  # one errata table, docs/errata.md, shipped as it is
            (data / "errata.md").write_text(errata.read_text(encoding="utf-8"), encoding="utf-8")
        else:
            self.warn("docs/errata.md was not found: the wheel ships without the errata")
        target = data / "printed_expansions.json"
        document = printed.printed_data(paper)
        target.write_text(json.dumps(document, indent=1, ensure_ascii=False, sort_keys=True) + "\n", encoding="utf-8")


setup(cmdclass={"build_py": BuildWithPrintedValues})
