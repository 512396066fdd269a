"""The weakly nonlinear expansions as printed, read from the paper's TeX source.

No coefficient of the paper is typed into the package: the printed expansions
[KBH eqs. 38–42, 49–53] are parsed from the source file at run time, so the
report can set the program's numbers beside the printed ones. A printed formula
that does not parse (a typo in the paper) is reported as such.
"""

from __future__ import annotations

import ast
import hashlib
import operator
import os
import re
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

__all__ = ["PrintedExpansion", "find_paper", "paper_captions", "printed_data", "printed_expansions"]

#: Equation numbers of the expansions, per relation [KBH Sec. IV].
EQUATIONS = {"no": (38, 39, 40, 41, 42), "symmetric": (49, 50, 51, 52, 53)}
#: Left-hand sides (whitespace removed) -> quantity.
LEFT_SIDES = {
    "M^2": "amplitude_squared",
    "v_{ph}": "phase_velocity",
    "v_{gr}": "group_velocity",
    "M_2/M^2": "r2",
    "\\theta_2/\\pi": "theta2_over_pi",
    "M_3/M^3": "r3",
    "\\theta_3/\\pi": "theta3_over_pi",
}
PAPER_NAME = "surface-instability-in-windblown-sand.tex"
#: Environment variable that points at the paper's TeX source, wherever it lies.
PAPER_ENV = "SALTATION_PAPER"

_OPS: dict[type, Callable] = {
    ast.Add: operator.add,
    ast.Sub: operator.sub,
    ast.Mult: operator.mul,
    ast.Pow: operator.pow,
    ast.USub: operator.neg,
    ast.UAdd: operator.pos,
}


@dataclass(frozen=True)
class PrintedExpansion:
    """One printed expansion in epsilon and q.

    Attributes
    ----------
    model, quantity : str
    equation : int
        Its number in the paper.
    tex : str
        The printed right-hand side.
    expression : str or None
        As parsed (Python syntax, ``e`` = epsilon); None if it does not parse.
    error : str
        Why it did not parse (empty if it did).
    """

    model: str
    quantity: str
    equation: int
    tex: str
    expression: str | None
    error: str = ""

    def __call__(self, eps: float, q: float) -> float:
        if self.expression is None:
            return float("nan")
        return float(_evaluate(ast.parse(self.expression, mode="eval").body, {"e": eps, "q": q}))


def _evaluate(node: ast.AST, names: dict[str, float]) -> float:
    if isinstance(node, ast.Constant) and isinstance(node.value, int | float):
        return float(node.value)
    if isinstance(node, ast.Name) and node.id in names:
        return names[node.id]
    if isinstance(node, ast.BinOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_evaluate(node.left, names), _evaluate(node.right, names))
    if isinstance(node, ast.UnaryOp) and type(node.op) in _OPS:
        return _OPS[type(node.op)](_evaluate(node.operand, names))
    raise ValueError(f"unexpected {ast.dump(node)}")


_TOKEN = re.compile(r"\s*(\d+\.\d*|\d*\.\d+|\d+|[A-Za-z_]\w*|\*\*|[-+*()])")


def _to_python(tex: str) -> str:
    text = re.sub(r"[+-]\s*O\([^)]*\)", "", tex)
    for junk in ("\\nonumber", "\\\\", "\\,", "\\;", "$"):
        text = text.replace(junk, " ")
    text = text.replace("\\epsilon", " e ").strip().rstrip(",.").strip()
    text = re.sub(r"\^\s*\{?(\d+)\}?", r"**\1", text)
    tokens, pos = [], 0
    while pos < len(text):
        m = _TOKEN.match(text, pos)
        if m is None:
            if text[pos:].strip() == "":
                break
            raise ValueError(f"cannot read {text[pos:]!r}")
        tokens.append(m.group(1))
        pos = m.end()
    out: list[str] = []
    for tok in tokens:
        operand_start = tok == "(" or tok[0].isalnum() or tok[0] in "._"
        if out and operand_start and (out[-1] == ")" or out[-1][-1].isalnum() or out[-1][-1] == "."):
            out.append("*")  # implicit multiplication, as in "4.49 \epsilon q"
        out.append(tok)
    expression = " ".join(out)
    bad = sorted({t for t in tokens if t[0].isalpha() and t not in ("e", "q")})
    if bad:
        raise ValueError(f"unknown symbol(s) {', '.join(bad)}")
    ast.parse(expression, mode="eval")
    return expression


def find_paper(start: str | Path | None = None) -> Path | None:
    """The paper's TeX source, or None if it is nowhere to be found.

    The file named by the environment variable ``SALTATION_PAPER`` comes first (a
    ValueError if it does not exist); then ``shared/paper/<name>`` or ``paper/<name>``
    in ``start`` or a parent of it. Without ``start`` the working directory and then
    the package's source tree (a checkout with ``shared/`` beside or above it) are searched.
    """
    env = os.environ.get(PAPER_ENV)
    if env:
        path = Path(env)
        if not path.is_file():
            raise ValueError(f"{PAPER_ENV} must name the paper's TeX file; got {env!r}, which does not exist")
        return path
    starts = [Path(start)] if start is not None else [Path.cwd(), Path(__file__).parent]
    for here in starts:
        for d in (here, *here.resolve().parents):
            for candidate in (d / "shared" / "paper" / PAPER_NAME, d / "paper" / PAPER_NAME):
                if candidate.is_file():
                    return candidate
    return None


def printed_expansions(path: str | Path) -> dict[str, dict[str, PrintedExpansion]]:
    """Printed expansions per relation and quantity, parsed from the TeX file at ``path``."""
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    blocks = text.split("$$")[1::2]
    numbered: list[tuple[int | None, str]] = []
    for block in blocks:
        m = re.search(r"\\eqno\s*\(?\s*(\d+)\s*\)?", block)
        numbered.append((int(m.group(1)) if m else None, block[: m.start()] if m else block))
    out: dict[str, dict[str, PrintedExpansion]] = {}
    for model, eqs in EQUATIONS.items():
        out[model] = {}
        for i, (number, body) in enumerate(numbered):
            if number not in eqs:
                continue
            parts = [body]
            # An unnumbered block just before belongs to the same equation (eqs. 41, 42 ...).
            if i > 0 and numbered[i - 1][0] is None:
                parts.insert(0, numbered[i - 1][1])
            for part in parts:
                if "=" not in part:
                    continue
                lhs = re.sub(r"\s+", "", part.split("=")[0])
                quantity = LEFT_SIDES.get(lhs)
                if quantity is None:
                    continue
                rhs = part.rsplit("=", 1)[1]
                try:
                    expr, err = _to_python(rhs), ""
                except (ValueError, SyntaxError) as exc:
                    expr, err = None, str(exc)
                out[model][quantity] = PrintedExpansion(model, quantity, number, " ".join(rhs.split()), expr, err)
    return out


_CAPTION = re.compile(r"\\noindent\s+Fig\.\s*(\d+):\s*(.*?)(?=\\noindent|\\newpage|\\end\{document\}|$)", re.DOTALL)
_TEX_SYMBOLS = {
    "\\epsilon": "ε",
    "\\theta": "θ",
    "\\xi": "ξ",
    "\\sigma": "σ",
    "\\lambda": "λ",
    "\\pi": "π",
}


def _plain_tex(text: str) -> str:
    for tex, symbol in _TEX_SYMBOLS.items():
        text = text.replace(tex, symbol)
    text = re.sub(r"_\{([^}]*)\}", r"_\1", text)  # v_{ph} -> v_ph
    text = text.replace("$", "").replace("{", "").replace("}", "")
    return " ".join(text.split())


def paper_captions(path: str | Path) -> dict[int, str]:
    """The figure captions of the paper (figure number -> caption as plain text with Unicode symbols)."""
    text = Path(path).read_text(encoding="utf-8", errors="replace")
    start = text.find("Figure Captions")
    block = text[start:] if start >= 0 else text
    return {int(m.group(1)): _plain_tex(m.group(2)) for m in _CAPTION.finditer(block)}


def printed_data(paper: str | Path) -> dict[str, Any]:
    """The printed expansions and captions of ``paper`` with its provenance, as a JSON document.

    Only the standard library is used, so that the wheel build (``setup.py``) can
    load this module on its own and ship the document as package data.
    """
    path = Path(paper)
    raw = path.read_bytes()
    return {
        "provenance": {
            "source": path.name,
            "bytes": len(raw),
            "sha256": hashlib.sha256(raw).hexdigest(),
            "parser": "saltation.reproduce.printed_expansions",
            "paper": "D. A. Kurtze, J. A. Both and D. C. Hong, Surface instability in windblown sand",
        },
        "expansions": {
            model: {q: e.__dict__ for q, e in quantities.items()}
            for model, quantities in printed_expansions(path).items()
        },
        "captions": {str(n): text for n, text in paper_captions(path).items()},
    }
