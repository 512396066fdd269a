"""The printed expansions read from a TeX source: the cross-check of the package's printed values.

The paper's printed values travel with the package as data
(``data/printed.toml``, :func:`saltation.reproduce.printed_values`). This parser
reads the printed expansions [KBH eqs. 37–42, 48–53] from a TeX source instead,
for ``saltation reproduce --paper FILE`` and for the test that compares the
data file with the paper. A printed formula that does not parse (a misprint in
the paper) is reported as such, not guessed. Nothing here is read unless a file
is named: :func:`find_paper` looks only at ``$SALTATION_PAPER`` (or a folder it
is handed).

The formulas are read by a small iterative parser of their grammar (numbers,
``e`` and ``q``, ``+ - *``, integer powers, brackets), bounded in the file's
size (:data:`MAX_PAPER_BYTES`), a formula's length (:data:`MAX_TOKENS`) and its
bracket depth (:data:`MAX_DEPTH`); every formula is evaluated once when the file
is read, so a number that overflows (``10^{400}``) is refused before any work.
"""

from __future__ import annotations

import math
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
#: Largest TeX file read (bytes): the paper's source is about 100 kB.
MAX_PAPER_BYTES = 16 * 2**20
#: Most tokens of one printed right-hand side: the longest expansion has about 60.
MAX_TOKENS = 10_000
#: Deepest nesting of brackets in one formula: the paper's is 2.
MAX_DEPTH = 100
#: Where every formula is evaluated when read: inside the expansions' range (eps <= 0.5, |q| <= 1).
PROBE_POINTS = ((0.5, 1.0), (0.5, -1.0))
#: Environment variable that points at the paper's TeX source, wherever it lies.
PAPER_ENV = "SALTATION_PAPER"


class FormulaRefused(ValueError):
    """A formula past the parser's bounds, or one whose value overflows: the file is refused, not reported."""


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
    _compile(expression)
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
        """The expansion at ``(eps, q)``; NaN if it does not parse.

        Raises
        ------
        ValueError
            If the value overflows (not a finite float).
        """
        if self.expression is None:
            return float("nan")
        return _evaluate(_compile(self.expression), {"e": float(eps), "q": float(q)})


#: Binding power and right-associativity of the binary operators; unary signs bind below ``**``.
_BINARY: dict[str, tuple[int, bool]] = {"+": (1, False), "-": (1, False), "*": (2, False), "**": (4, True)}
_UNARY_POWER = 3
_BINARY_OPS: dict[str, Callable[[float, float], float]] = {
    "+": operator.add,
    "-": operator.sub,
    "*": operator.mul,
    "**": operator.pow,
}


def _compile(expression: str) -> list[str]:
    """The formula in postfix order (shunting-yard), checked for shape; ValueError if it is not one.

    Written by hand rather than with :mod:`ast`: Python's parser and a recursive
    walk of its tree both recurse once per term of a sum, so a long formula ends
    in a RecursionError; this loop holds an explicit stack, bounded by MAX_TOKENS
    and MAX_DEPTH.
    """
    tokens = _TOKEN.findall(expression)
    _check_length(len(tokens))
    out: list[str] = []
    stack: list[str] = []
    depth = 0
    expect_operand = True
    for tok in tokens:
        if expect_operand:
            if tok in "+-" and len(tok) == 1:
                stack.append("u" + tok)  # a sign
            elif tok == "(":
                depth += 1
                if depth > MAX_DEPTH:
                    raise FormulaRefused(f"brackets nested deeper than {MAX_DEPTH} (the paper's are 2 deep)")
                stack.append(tok)
            elif tok[0].isdigit() or tok[0] == "." or tok[0].isalpha() or tok[0] == "_":
                out.append(tok)
                expect_operand = False
            else:
                raise ValueError(f"{tok!r} where a number, e, q or a bracket belongs")
        elif tok == ")":
            while stack and stack[-1] != "(":
                out.append(stack.pop())
            if not stack:
                raise ValueError("a closing bracket without its opening one")
            stack.pop()
            depth -= 1
        elif tok in _BINARY:
            power, right = _BINARY[tok]
            while stack and stack[-1] != "(":
                top = stack[-1]
                top_power = _UNARY_POWER if top.startswith("u") else _BINARY[top][0]
                if top_power > power or (top_power == power and not right):
                    out.append(stack.pop())
                else:
                    break
            stack.append(tok)
            expect_operand = True
        else:
            raise ValueError(f"{tok!r} where an operator belongs")
    if expect_operand:
        raise ValueError("the formula ends where a number, e or q belongs")
    while stack:
        top = stack.pop()
        if top == "(":
            raise ValueError("an opening bracket without its closing one")
        out.append(top)
    return out


def _check_length(n_tokens: int) -> None:
    if n_tokens > MAX_TOKENS:
        raise FormulaRefused(f"a formula of {n_tokens} tokens, more than {MAX_TOKENS} (a printed expansion has ~60)")


def _evaluate(program: list[str], names: dict[str, float]) -> float:
    """Value of a postfix formula of :func:`_compile`; ValueError if a number or a result is not a finite float."""
    values: list[float] = []
    for tok in program:
        if tok in _BINARY_OPS:
            right, left = values.pop(), values.pop()
            try:
                value = _BINARY_OPS[tok](left, right)
            except (OverflowError, ZeroDivisionError):
                raise FormulaRefused(f"{left:.6g} {tok} {right:.6g} overflows a float") from None
            if isinstance(value, complex):
                raise FormulaRefused(f"{left:.6g} {tok} {right:.6g} is not a real number")
        elif tok == "u-":
            value = -values.pop()
        elif tok == "u+":
            value = values.pop()
        elif tok in names:
            value = names[tok]
        else:
            value = float(tok)
            if not math.isfinite(value):
                raise FormulaRefused(f"the number {tok[:20]}{'...' if len(tok) > 20 else ''} overflows a float")
        if not math.isfinite(value):
            raise FormulaRefused(f"the formula overflows a float at {tok!r}")
        values.append(value)
    return values[0]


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
        if len(tokens) > MAX_TOKENS:
            raise FormulaRefused(f"a formula of more than {MAX_TOKENS} tokens (a printed expansion has ~60)")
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
    _compile(expression)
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
    file = Path(path)
    size = file.stat().st_size
    if size > MAX_PAPER_BYTES:
        raise FormulaRefused(f"a file of {size} bytes, more than {MAX_PAPER_BYTES} (the paper's source is ~100 kB)")
    text = file.read_text(encoding="utf-8", errors="replace")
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
                except FormulaRefused as exc:
                    raise FormulaRefused(f"eq. ({number}), {lhs} = ...: {exc}") from None
                except (ValueError, SyntaxError) as exc:
                    expr, err = None, str(exc)
                expansion = PrintedExpansion(model, quantity, number, _clean_tex(rhs), expr, err, lhs)
                for eps, q in PROBE_POINTS:  # a value that overflows is known now, not after the work
                    try:
                        expansion(eps, q)
                    except FormulaRefused as exc:
                        raise FormulaRefused(f"eq. ({number}), {lhs} = ... at eps = {eps}, q = {q}: {exc}") from None
                out[model][quantity] = expansion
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
        If ``path`` is not a file, or no printed expansion [KBH eqs. 37–42, 48–53]
        is found in it, or a formula is past the parser's bounds (file size,
        length, bracket depth) or has a value that overflows a float.
    """
    file = Path(path)
    if not file.is_file():
        raise ValueError(f"{name} must name the paper's TeX file; got {str(path)!r}, which does not exist")
    try:
        printed = printed_expansions(file)
    except OSError as exc:
        raise ValueError(f"{name} must name a readable TeX file; got {str(path)!r}: {exc.strerror}") from exc
    except FormulaRefused as exc:
        raise ValueError(
            f"{name} must name the paper's TeX source with printed expansions that a float can hold; "
            f"got {str(path)!r}: {exc}"
        ) from None
    if not any(printed.values()):
        raise ValueError(
            f"{name} must name the paper's TeX source with its printed expansions (eqs. 37–42, 48–53); "
            f"got {str(path)!r}, in which none was found"
        )
    return printed
