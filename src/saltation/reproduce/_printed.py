"""The printed expansions read from a TeX source: the cross-check of the package's printed values.

The paper's printed values travel with the package as data
(``data/printed.toml``, :func:`saltation.reproduce.printed_values`). This parser
reads the printed expansions [KBH eqs. 37–42, 48–53] from a TeX source instead,
for ``saltation reproduce --paper FILE`` and for the test that compares the
data file with the paper. A printed formula that does not parse (a misprint in
the paper) is reported as such, not guessed. Nothing here is read unless a file
is named: :func:`find_paper` looks only at ``$SALTATION_PAPER`` (or a folder it
is handed).
"""

from __future__ import annotations

import ast
import operator
import os
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

__all__ = ["PrintedExpansion", "PrintedTerm", "find_paper", "printed_expansions", "read_paper"]

#: Equation numbers of the expansions, per relation [KBH Sec. IV].
EQUATIONS = {"no": (37, 38, 39, 40, 41, 42), "symmetric": (48, 49, 50, 51, 52, 53)}
#: Left-hand sides (whitespace removed) -> quantity.
LEFT_SIDES = {
    "\\lambda": "landau",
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
class PrintedTerm:
    """One term ``coefficient`` :math:`\\epsilon^a q^b` of a printed expansion.

    Attributes
    ----------
    coefficient : str
        The printed digits, with the sign the term has once the printed brackets
        are multiplied out (``"-1.250"`` for ``- (… + 1.250 q^2)``); a misprint is kept as printed.
    eps, q : int
        The powers of epsilon and q.
    reading : str
        How a coefficient that is not a number as printed is read (empty otherwise).
    """

    coefficient: str
    eps: int
    q: int
    reading: str = ""

    @property
    def value(self) -> float:
        """The coefficient as a number (its reading where it has one)."""
        return float(self.reading or self.coefficient)


def expression_of_terms(terms: Sequence[PrintedTerm]) -> str:
    """The Python expression (``e`` = epsilon) of a sum of terms, as :class:`PrintedExpansion` evaluates it."""
    if not terms:
        raise ValueError("terms must hold at least one PrintedTerm; got none")
    out: list[str] = []
    for term in terms:
        digits = term.reading or term.coefficient
        negative = digits.startswith("-")
        factors = [digits.lstrip("+-")]
        for name, power in (("e", term.eps), ("q", term.q)):
            if power:
                factors.append(f"{name} ** {power}" if power > 1 else name)
        body = " * ".join(factors)
        out.append(f"{'-' if negative else '+'} {body}" if out else f"{'-' if negative else ''}{body}")
    expression = " ".join(out)
    ast.parse(expression, mode="eval")
    return expression


@dataclass(frozen=True)
class PrintedExpansion:
    """One printed expansion in epsilon and q.

    Attributes
    ----------
    model, quantity : str
        The relation (``no``, ``symmetric``) and what is expanded (``amplitude_squared`` ...).
    equation : int
        Its number in the paper.
    tex : str
        The printed right-hand side (TeX).
    expression : str or None
        As read (Python syntax, ``e`` = epsilon); None if it does not parse.
    error : str
        Why it did not parse (empty if it did).
    lhs : str
        The printed left-hand side, whitespace removed.
    terms : tuple of PrintedTerm
        The terms with their printed digits (the package data; empty when parsed from TeX).
    convention : str
        What the quantity means and the expansion's order (the package data).
    note : str
        A remark on the printed form (a misprint, a convention), if any.
    """

    model: str
    quantity: str
    equation: int
    tex: str
    expression: str | None
    error: str = ""
    lhs: str = ""
    terms: tuple[PrintedTerm, ...] = ()
    convention: str = ""
    note: str = ""

    def __call__(self, eps: float, q: float) -> float:
        """The expansion at ``(eps, q)``; NaN if it does not parse."""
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


def find_paper() -> Path | None:
    """The paper's TeX source named by ``$SALTATION_PAPER``, or None: nothing else is searched.

    Raises
    ------
    ValueError
        If ``SALTATION_PAPER`` is set to a path that is not a file.
    """
    env = os.environ.get(PAPER_ENV)
    if not env:
        return None
    path = Path(env)
    if not path.is_file():
        raise ValueError(f"{PAPER_ENV} must name the paper's TeX file; got {env!r}, which does not exist")
    return path


def _clean_tex(rhs: str) -> str:
    """A printed right-hand side without line breaks, ``\\nonumber`` and the closing punctuation."""
    text = " ".join(rhs.replace("\\nonumber", " ").replace("\\\\", " ").split())
    return text.rstrip(",.").rstrip()


def printed_expansions(path: str | Path) -> dict[str, dict[str, PrintedExpansion]]:
    """Printed expansions per relation and quantity, parsed from the TeX file at ``path``.

    A relation whose expansions are not in the file has an empty mapping (see
    :func:`read_paper` for a check that the file is the paper).
    """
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
                out[model][quantity] = PrintedExpansion(model, quantity, number, _clean_tex(rhs), expr, err, lhs)
    return out


def read_paper(path: str | Path, *, name: str = "paper") -> dict[str, dict[str, PrintedExpansion]]:
    """The printed expansions of the TeX file ``path``, refusing a file that holds none.

    Parameters
    ----------
    path : str or Path
        The paper's TeX source.
    name : str
        How the argument is called in the message (``--paper`` for the command line).

    Raises
    ------
    ValueError
        If ``path`` is not a file, or no printed expansion [KBH eqs. 37–42, 48–53] is found in it.
    """
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"{name} must name the paper's TeX file; got {str(path)!r}, which does not exist")
    try:
        printed = printed_expansions(file)
    except OSError as exc:
        raise ValueError(f"{name} must name a readable TeX file; got {str(path)!r}: {exc.strerror}") from exc
    if not any(printed.values()):
        raise ValueError(
            f"{name} must name the paper's TeX source with its printed expansions (eqs. 37–42, 48–53); "
            f"got {str(path)!r}, in which none was found"
        )
    return printed
