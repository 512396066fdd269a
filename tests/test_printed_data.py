"""The printed values shipped as package data (data/printed.toml), and their cross-check with the paper's TeX.

The data file is checked on its own everywhere. Where the paper's TeX source is
present ($SALTATION_PAPER, or shared/paper/ beside the checkout) every expansion
and every number of the data file is compared with it; elsewhere those tests skip.
"""

from __future__ import annotations

import hashlib
import itertools
import os
import re
from pathlib import Path

import numpy as np
import pytest

from saltation.reproduce import printed_values
from saltation.reproduce._data import RELATIONS
from saltation.reproduce._printed import EQUATIONS, PAPER_ENV, PAPER_NAME, PrintedTerm, printed_expansions

#: Where a checkout's paper lies: shared/paper/ beside the repository.
BESIDE = Path(__file__).resolve().parents[2] / "shared" / "paper" / PAPER_NAME
#: Sections of the TeX source (first and end markers) the data file was typed from.
SECTIONS = {
    "Sec. III": (r"\section{Linear Stability Analysis}", r"\section{Nonlinear Analysis}"),
    "Sec. IV": (r"\section{Nonlinear Analysis}", r"\section{Numerical solutions}"),
    "Appendix": ("\\appendix", "Figure Captions"),
}
EQNO = re.compile(r"\\eqno\s*\(?\s*((?:A-)?\d+)\s*\)?")
#: (eps, q) grid on which two printed polynomials are compared: degree <= 3 in each, so 5 x 5 points decide.
GRID = list(itertools.product((0.0, 0.07, 0.3, 0.55, 1.0), (-1.3, -0.4, 0.0, 0.6, 1.1)))


def _paper() -> Path | None:
    env = os.environ.get(PAPER_ENV)
    if env:
        return Path(env)
    return BESIDE if BESIDE.is_file() else None


@pytest.fixture(scope="module")
def paper() -> Path:
    path = _paper()
    if path is None:
        pytest.skip(f"the paper's TeX source is not here (set {PAPER_ENV} or put it at {BESIDE})")
    assert path.is_file(), f"{PAPER_ENV} names {path}, which does not exist"
    return path


@pytest.fixture(scope="module")
def tex(paper) -> str:
    return paper.read_text(encoding="utf-8")


def _section(tex: str, name: str) -> str:
    start, end = SECTIONS[name]
    return tex[tex.index(start) : tex.index(end)]


def _region(tex: str, place: str) -> str:
    """The text of a section, or around an equation: from the equation number before it to the one after."""
    if place in SECTIONS:
        return _section(tex, place)
    marks = list(EQNO.finditer(tex))
    (i,) = [n for n, m in enumerate(marks) if m.group(1) == place]
    start = marks[i - 1].end() if i > 0 else 0
    end = marks[i + 1].start() if i + 1 < len(marks) else len(tex)
    return tex[start:end]


def _printed_in(digits: str, text: str) -> bool:
    """Whether ``digits`` is printed in ``text`` as a whole number (not part of a longer one)."""
    return re.search(r"(?<![\d.])" + re.escape(digits) + r"(?![\d])", text) is not None


def _scale(terms: tuple[PrintedTerm, ...], eps: float, q: float) -> float:
    return sum(abs(t.value) * eps**t.eps * abs(q) ** t.q for t in terms)


# ------------------------------------------------------------------ the data file on its own


def test_data_file_is_well_formed():
    pv = printed_values()
    assert pv is printed_values()  # read once
    assert re.fullmatch(r"[0-9a-f]{64}", pv.provenance.sha256) and pv.provenance.bytes > 0
    assert "Kurtze" in pv.provenance.reference and pv.provenance.source == PAPER_NAME
    # every expansion of both relations, under its printed equation number
    for model, equations in EQUATIONS.items():
        assert {e.equation for e in pv.expansions[model].values()} == set(equations)
        assert len(pv.expansions[model]) == 8
    for model, exps in pv.expansions.items():
        for name, e in exps.items():
            assert e.model == model and e.quantity == name and e.error == "" and e.convention
            assert e.terms and len({(t.eps, t.q) for t in e.terms}) == len(e.terms)
            # the expansion is the sum of its terms
            for eps, q in GRID:
                direct = sum(t.value * eps**t.eps * q**t.q for t in e.terms)
                assert e(eps, q) == pytest.approx(direct, rel=0, abs=1e-13 * (1 + _scale(e.terms, eps, q)))
            for t in e.terms:
                # a reading only where the printed digits are not a number
                if t.reading:
                    with pytest.raises(ValueError):
                        float(t.coefficient)
                else:
                    float(t.coefficient)
    seen = set()
    for n in pv.numbers:
        assert n.relation in RELATIONS and n.quantity and n.convention and n.equation
        assert (n.key, n.relation) not in seen
        seen.add((n.key, n.relation))
        assert np.isfinite(n.value) and n.printed == n.printed.strip()


def test_misprint_of_eq52_is_kept_as_printed_with_its_reading():
    e = printed_values().expansions["symmetric"]["theta2_over_pi"]
    assert e.tex.startswith("x0.4443")
    (term,) = [t for t in e.terms if t.reading]
    assert (term.coefficient, term.reading, term.value) == ("x0.4443", "0.4443", 0.4443)
    assert "misprint" in e.note and e(0.0, 0.0) == 0.4443


def test_numbers_are_looked_up_by_key_and_relation():
    pv = printed_values()
    assert pv.number("k_c", "symmetric") is pv.number("k_c", "no")  # printed once for both
    assert pv.number("stable_fraction", "no").printed != pv.number("stable_fraction", "symmetric").printed
    assert pv.value("phase_velocity_c", "no") == -1.0
    with pytest.raises(ValueError, match="relation must be one of"):
        pv.number("k_c", "shadowing")
    with pytest.raises(ValueError, match="key must be a printed number"):
        pv.number("no_such_number", "no")


def test_no_printed_number_is_typed_into_the_sources():
    pv = printed_values()
    digits = {n.printed.lstrip("-") for n in pv.numbers if "." in n.printed}
    digits |= {t.coefficient.lstrip("-x") for exps in pv.expansions.values() for e in exps.values() for t in e.terms}
    digits = {d for d in digits if len(d.replace(".", "").lstrip("0")) >= 4}  # enough digits to be telling
    src = Path(__file__).resolve().parents[1] / "src"
    hits = [
        (path.name, d) for path in src.rglob("*.py") for d in digits if _printed_in(d, path.read_text(encoding="utf-8"))
    ]
    assert not hits


# ------------------------------------------------------------------ cross-check with the TeX source


def test_provenance_is_the_file_read(paper):
    raw = paper.read_bytes()
    prov = printed_values().provenance
    assert (hashlib.sha256(raw).hexdigest(), len(raw)) == (prov.sha256, prov.bytes)


def test_every_expansion_is_the_papers(paper):
    parsed = printed_expansions(paper)
    data = printed_values().expansions
    assert {m: set(q) for m, q in parsed.items()} == {m: set(q) for m, q in data.items()}
    for model, exps in data.items():
        for name, e in exps.items():
            p = parsed[model][name]
            assert (p.equation, p.lhs, p.tex) == (e.equation, e.lhs, e.tex), (model, name)
            # every printed coefficient, digits as printed, is in the printed right-hand side
            for t in e.terms:
                assert _printed_in(t.coefficient.lstrip("-"), p.tex), (model, name, t)
            if p.expression is None:
                # only the misprint does not parse; with its reading it does, and it is the data's
                assert any(t.reading for t in e.terms) and "x0" in p.error
                fixed = p.tex
                for t in e.terms:
                    if t.reading:
                        fixed = fixed.replace(t.coefficient, t.reading)
                p = _reparse(model, e.lhs, fixed, e.equation)
            for eps, q in GRID:
                tol = 1e-13 * (1 + _scale(e.terms, eps, q))
                assert e(eps, q) == pytest.approx(p(eps, q), rel=0, abs=tol), (model, name, eps, q)


def _reparse(model: str, lhs: str, rhs: str, equation: int):
    import tempfile

    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "eq.tex"
        path.write_text(f"$$ {lhs} = {rhs} \\eqno ({equation})$$\n", encoding="utf-8")
        return next(iter(printed_expansions(path)[model].values()))


def test_every_number_is_printed_where_the_data_says(tex):
    for n in printed_values().numbers:
        for place in (n.equation, *n.also):
            assert _printed_in(n.printed, _region(tex, place)), (n.key, n.relation, place, n.printed)


def test_every_printed_decimal_of_sections_III_IV_and_the_appendix_is_in_the_data(tex):
    pv = printed_values()
    known = {n.printed.lstrip("-") for n in pv.numbers}
    known |= {(t.reading or t.coefficient).lstrip("-") for exps in pv.expansions.values() for e in exps.values()
              for t in e.terms}  # fmt: skip
    for name in SECTIONS:
        printed = set(re.findall(r"\d*\.\d+", _section(tex, name)))
        assert printed and printed <= known, (name, sorted(printed - known))
