"""Every printed number shows no more digits than its error supports, or than its stated precision.

The quick report (the suite's one ``saltation reproduce --quick``) and the text of several
commands are parsed: every ``value ± error`` pair must show at most the significant digits
:func:`saltation._numbers.supported_digits` gives for the printed error, and numbers whose
precision the text states by their kind (ratios ``3.2×``, timings ``0.41 s``, error estimates)
at most :data:`saltation._numbers.RATIO_DIGITS` digits (an error at most two).
"""

from __future__ import annotations

import contextlib
import io
import re

import pytest

from saltation._numbers import RATIO_DIGITS, supported_digits

NUMBER = r"[-+−]?(?:\d+\.\d*|\.\d+|\d+)(?:e[-+]?\d+)?"
PAIR = re.compile(rf"(?<![\w.])(?P<value>{NUMBER})\s*(?:±|\+-|\+/-)\s*(?P<error>{NUMBER})(?![\w.])")
RATIO = re.compile(rf"(?<![\w.])(?P<value>{NUMBER})\s?×")
TIMING = re.compile(rf"(?<![\w.=])(?P<value>{NUMBER}) s(?=[),;.]|\s|$)")
ERROR = re.compile(rf"(?:relative error|error estimate|estimated error)(?: of [\w ]+?)? (?P<value>{NUMBER})(?![\w.])")


def significant(text: str) -> int:
    """Significant digits of a printed number (``"0.00120"`` has 3, ``"1.20e-07"`` 3, ``"120"`` 2)."""
    mantissa = text.lstrip("-+−").split("e")[0]
    digits = mantissa.replace(".", "").lstrip("0")
    if "." not in mantissa:
        digits = digits.rstrip("0")  # an integer's trailing zeros hold its place
    return max(len(digits), 1)


def _float(text: str) -> float:
    return float(text.replace("−", "-"))


def unsupported(text: str) -> list[str]:
    """Every number in ``text`` printed with more digits than its error or its stated precision allows."""
    bad = []
    for m in PAIR.finditer(text):
        value, error = m["value"], m["error"]
        allowed = supported_digits(_float(value), _float(error)) if _float(value) != 0 else 1
        if significant(value) > allowed:
            bad.append(f"{m[0]!r}: {significant(value)} digits, the error supports {allowed}")
    for pattern, kind, allowed in ((RATIO, "ratio", RATIO_DIGITS), (TIMING, "timing", RATIO_DIGITS),
                                   (ERROR, "error estimate", 2)):  # fmt: skip
        for m in pattern.finditer(text):
            if significant(m["value"]) > allowed:
                bad.append(f"{kind} {m[0]!r}: {significant(m['value'])} digits, stated precision {allowed}")
    return bad


def test_the_check_fails_on_digits_the_error_does_not_support():
    text = (
        "the drift reverses at impact_angle = 89.17890502 ± 3e-05; 9.33333× slower; (0.04561 s); "
        "estimated relative error 2.234e-07; k = 4.2860322299 +- 4.3e-05"
    )
    found = unsupported(text)
    assert len(found) == 5, found
    fine = "impact_angle = 89.17894 ± 3e-05; 9.33× slower; (0.0456 s); relative error 2.2e-07; 0.00 ± 0.15; 120 ± 20"
    assert unsupported(fine) == []


@pytest.mark.xdist_group("reproduce")
def test_the_quick_report_prints_only_supported_digits(reproduction):
    md = (reproduction.out / "report.md").read_text(encoding="utf-8")
    assert "±" in md  # the report prints values with their errors
    assert unsupported(md) == []
    assert unsupported(reproduction.stdout + reproduction.stderr) == []


COMMANDS = [
    ["travelling", "--model", "no", "--J", "4.8", "--k", "4.5", "--modes", "16"],
    ["branch", "--model", "no", "--J", "4.8", "--modes", "16"],
    [
        "drift",
        "--law",
        "shadowing",
        "--vary",
        "impact_angle",
        "--range",
        "90",
        "88",
        "--J",
        "6",
        "--points",
        "3",
        "--no-eckhaus",
        "--max-modes",
        "64",
    ],
    ["simulate", "--model", "no", "--J", "4.8", "--k", "4.5", "--modes", "16"],
    ["simulate", "--model", "no", "--J", "4.7", "--k", "4.5", "--method", "paper", "--sites", "32", "--t-end", "1.3"],
    ["eckhaus", "--model", "no", "--J", "4.8"],
    ["linear", "--model", "no", "--J", "4.8"],
]


@pytest.mark.parametrize("args", COMMANDS, ids=lambda a: "-".join(a[:2]))
def test_cli_text_prints_only_supported_digits(args):
    from saltation.cli import main

    stdout, stderr = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(stdout), contextlib.redirect_stderr(stderr):
        status = main([*args, "--quiet"] if args[0] in {"drift", "branch", "simulate", "travelling"} else args)
    assert status == 0, stderr.getvalue()
    text = stdout.getvalue()
    assert text.strip()
    assert unsupported(text) == []
