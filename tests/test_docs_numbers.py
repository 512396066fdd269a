"""The numbers the docs quote about results are the program's: computed again here, compared with the stored text."""

from __future__ import annotations

import copy
import importlib.util
import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _generator():
    spec = importlib.util.spec_from_file_location("quoted_numbers", DOCS / "quoted_numbers.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="module")
def numbers():
    generator = _generator()
    stored = json.loads(generator.NUMBERS_FILE.read_text(encoding="utf-8"))
    return generator, stored, generator.compute()


def test_the_stored_numbers_are_what_the_program_computes(numbers):
    generator, stored, computed = numbers
    assert set(stored) == set(generator.QUANTITIES)
    assert generator.check(stored, computed) == [], "run: python docs/quoted_numbers.py"


def test_the_check_fails_on_a_number_the_program_does_not_give(numbers):
    """One stored number moved by two units of its last digit, one printed value changed: both are caught."""
    generator, stored, computed = numbers
    wrong = copy.deepcopy(stored)
    text = wrong["eckhaus_exact_no_461"]["text"]
    decimals = len(text.partition(".")[2])
    wrong["eckhaus_exact_no_461"]["text"] = f"{float(text) + 2 * 10.0**-decimals:.{decimals}f}"
    wrong["eckhaus_printed_no"]["text"] = "0.9096"
    problems = generator.check(wrong, computed)
    assert len(problems) == 2
    assert problems[0].startswith("eckhaus_exact_no_461") or problems[1].startswith("eckhaus_exact_no_461")
    # and a number one unit of the last digit off the rounding is still caught: the tolerance is the rounding
    near = copy.deepcopy(stored)
    value = computed["eckhaus_rederived_no"]["value"]
    near["eckhaus_rederived_no"]["text"] = f"{value + 1.0e-4:.4f}"
    assert generator.check(near, computed) != []


def test_every_substitution_of_the_pages_is_a_computed_number():
    used = set()
    for page in DOCS.rglob("*.md"):
        used |= set(re.findall(r"\{\{\s*(\w+)\s*\}\}", page.read_text(encoding="utf-8")))
    stored = json.loads((DOCS / "_numbers.json").read_text(encoding="utf-8"))
    assert used and used <= set(stored), sorted(used - set(stored))
    quoted = used | set(_generator().README_QUOTES)
    assert set(stored) <= quoted, f"computed but quoted nowhere: {sorted(set(stored) - quoted)}"


def test_the_readme_quotes_the_computed_numbers(numbers):
    generator, _, computed = numbers
    assert generator.readme_problems(computed) == [], "run: python docs/quoted_numbers.py"
    # a README whose onset or reversal differs from the program's is caught, one problem each
    readme = generator.README.read_text(encoding="utf-8")
    wrong = readme.replace(f"J_c ≈ {computed['onset_J_c_no_4']['text']}", "J_c ≈ 4.604", 1)
    wrong = wrong.replace(computed["shadowing_reversal_J6"]["text"], "89.17897 ± 1.4e-05", 1)
    problems = generator.readme_problems(computed, wrong)
    assert [p.split(":")[0] for p in problems] == ["onset_J_c_no_4", "shadowing_reversal_J6"]
