"""The printed expansions' parser: iterative and bounded, every check before any work."""

from __future__ import annotations

import math

import pytest

from saltation.cli import main
from saltation.reproduce import read_paper
from saltation.reproduce._printed import MAX_DEPTH, MAX_TOKENS, PrintedExpansion, printed_expansions


def _paper(tmp_path, rhs: str, equation: int = 38, lhs: str = "M^2"):
    path = tmp_path / "paper.tex"
    path.write_text(f"Text.\n$$ {lhs} = {rhs} \\eqno ({equation})$$\n", encoding="utf-8")
    return path


def _expansion(expression: str) -> PrintedExpansion:
    return PrintedExpansion("no", "amplitude_squared", 38, expression, expression)


def test_the_grammar_binds_as_python_does():
    # Signs bind below powers, powers to the right, products above sums.
    for expression, e, q in [
        ("- q ** 2 + 2 * e", 0.5, 3.0),
        ("2 ** 3 ** 2", 0.0, 0.0),
        ("-(1 - q) * (e + 1)", 2.0, 5.0),
    ]:
        assert _expansion(expression)(e, q) == eval(expression, {}, {"e": e, "q": q})


def test_a_long_sum_within_the_bounds_is_read_and_summed(tmp_path):
    n = 1500  # "- 0.25 * q ** 2": 6 tokens a term, 9000 in all, within MAX_TOKENS
    assert 6 * n + 1 < MAX_TOKENS
    path = _paper(tmp_path, "1 " + " ".join(["- 0.25 q^2"] * n) + " + O(\\epsilon^4)")
    expansion = printed_expansions(path)["no"]["amplitude_squared"]
    # q = 2: every term is -1, exactly representable
    assert expansion(0.1, 2.0) == 1.0 - n


def test_a_200000_term_sum_is_one_line_not_a_recursion_error(tmp_path):
    path = _paper(tmp_path, " + ".join(["0.001 q^2"] * 200_000))
    with pytest.raises(
        ValueError, match=rf"^--paper must name .* eq\. \(38\), M\^2 = \.\.\.: a formula of more than {MAX_TOKENS}"
    ):
        read_paper(path, name="--paper")


def test_brackets_deeper_than_the_bound_are_refused(tmp_path):
    depth = MAX_DEPTH + 1
    path = _paper(tmp_path, "(" * depth + "q" + ")" * depth)
    with pytest.raises(ValueError, match=f"brackets nested deeper than {MAX_DEPTH}"):
        read_paper(path)
    # Within the bound the same nesting is read.
    ok = _paper(tmp_path, "(" * MAX_DEPTH + "q" + ")" * MAX_DEPTH)
    assert read_paper(ok)["no"]["amplitude_squared"](0.0, 0.75) == 0.75


@pytest.mark.parametrize("rhs", ["10^{400} - 4 q^2", "1" + "0" * 400 + " q", "2^{1100} \\epsilon"])
def test_a_number_that_overflows_is_refused_when_the_file_is_read(tmp_path, rhs):
    with pytest.raises(ValueError, match=r"eq\. \(38\).*overflows a float"):
        read_paper(_paper(tmp_path, rhs), name="--paper")


def test_a_misprint_is_still_reported_not_refused(tmp_path):
    # An unknown symbol is the paper's own misprint (eq. 52 has one): read, flagged, NaN.
    path = _paper(tmp_path, "0.5 - x0.4443 q^2", equation=38)
    expansion = read_paper(path)["no"]["amplitude_squared"]
    assert expansion.expression is None and "x0" in expansion.error
    assert math.isnan(expansion(0.1, 0.1))


def test_reproduce_refuses_the_file_before_any_work(tmp_path, capsys):
    out = tmp_path / "never"
    for rhs in ["10^{400}", " + ".join(["0.001 q^2"] * 200_000)]:
        path = _paper(tmp_path, rhs)
        assert main(["reproduce", "--quick", "--sections", "paper", "--paper", str(path), "--out", str(out)]) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("saltation: error: --paper must name") and "eq. (38)" in err[0]
        assert not out.exists()
