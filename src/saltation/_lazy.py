"""Lazy subpackages: names listed in a ``.pyi`` stub load on first use (scientific-Python SPEC 1).

:func:`attach` is lazy_loader's ``attach_stub`` with one difference: the public
surface is the stub's ``__all__``, not every name the stub imports. A stub may
import a few names that the package's own modules still take from the package
(they load lazily like the rest) without making them public: ``dir()``, star
imports and the API docs see ``__all__`` only.
"""

from __future__ import annotations

import ast
from collections.abc import Callable
from pathlib import Path
from typing import Any

import lazy_loader

__all__ = ["attach"]


def _stub_all(stub: Path) -> list[str]:
    for node in ast.parse(stub.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return [str(ast.literal_eval(e)) for e in node.value.elts]  # type: ignore[attr-defined]
    raise ValueError(f"{stub} has no __all__ list")


def attach(package: str, filename: str) -> tuple[Callable[[str], Any], Callable[[], list[str]], list[str]]:
    """``(__getattr__, __dir__, __all__)`` of ``package``, from the stub beside ``filename``."""
    getattr_, _, _ = lazy_loader.attach_stub(package, filename)
    public = _stub_all(Path(filename).with_suffix(".pyi"))

    def __dir__() -> list[str]:
        return sorted(public)

    return getattr_, __dir__, public
