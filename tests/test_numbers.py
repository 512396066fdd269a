"""The one number formatter: a value prints with the digits its error supports, never more."""

from __future__ import annotations

import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from saltation._numbers import MAX_DIGITS, format_error, format_number, supported_digits


def _significant(text: str) -> int:
    """Significant digits of a printed number (``"0.00120"`` has 3, ``"1.20e-07"`` has 3)."""
    mantissa = text.lstrip("-").split("e")[0]
    digits = mantissa.replace(".", "").lstrip("0")
    if "." not in mantissa:
        digits = digits.rstrip("0")  # the trailing zeros of an integer hold its place, not digits
    return max(len(digits), 1)


def _last_place(text: str) -> int:
    """The decimal exponent of the last printed digit."""
    mantissa, _, exponent = text.lstrip("-").partition("e")
    if "." not in mantissa and not exponent:  # an integer: its trailing zeros hold the place
        return len(mantissa) - len(mantissa.rstrip("0")) if mantissa.strip("0") else 0
    decimals = len(mantissa.partition(".")[2])
    return (int(exponent) if exponent else 0) - decimals


@pytest.mark.parametrize(
    ("value", "error", "printed"),
    [
        (89.1789705, 1.1e-6, "89.1789705 ± 1.1e-06"),  # a leading 1 keeps two digits of the error
        (89.178688, 3e-5, "89.17869 ± 3e-05"),
        (-0.681234, 2e-3, "-0.681 ± 0.002"),
        (0.002, 0.15, "0.00 ± 0.15"),  # an error larger than the value: no digit of it is supported
        (9.96, 0.5, "10.0 ± 0.5"),  # rounding carries into a new digit
        (123.456, 20.0, "120 ± 20"),
        (3.0, 21.0, "0 ± 20"),
        (1.2e-7, 3e-9, "1.20e-07 ± 3e-09"),
    ],
)
def test_examples_read_as_a_referee_expects(value, error, printed):
    assert format_number(value, error) == printed


def test_without_an_error_a_stated_precision():
    assert format_number(9.333333) == "9.33" and format_number(3.60186, digits=4) == "3.602"
    assert format_number(float("nan"), 1e-3) == "—" and format_number(float("inf")) == "—"
    assert format_number(2.5, float("nan")) == "2.5"  # an error that is not a number says nothing
    assert format_number(6.0, digits=6) == "6" and format_number(1.5e-7, digits=6) == "1.5e-07"
    assert format_number(0.1 + 0.2, 0.0) == format_number(0.1 + 0.2)  # nor does a zero error


@settings(max_examples=300, deadline=None)
@given(
    value=st.floats(min_value=-1e8, max_value=1e8, allow_nan=False).filter(lambda v: abs(v) > 1e-9),
    relative=st.floats(min_value=1e-14, max_value=0.5),  # larger errors: the examples above
)
def test_the_printed_value_is_the_value_to_the_errors_last_digit(value, relative):
    error = abs(value) * relative
    text, _, err_text = format_number(value, error).partition(" ± ")
    place = _last_place(text) if text.strip("-0.") else _last_place(err_text)  # a bare 0 holds no place
    # the last printed digit of the value is that of the error, unless capped at MAX_DIGITS (an integer's
    # trailing zeros may hide where its last digit is)
    if ("." in err_text or "e" in err_text) and ("." in text or "e" in text):
        assert place == _last_place(err_text) or _significant(text) == MAX_DIGITS
    # the value is rounded, not truncated, to that place
    assert abs(float(text) - value) <= 0.5 * 10.0**place * (1 + 1e-9) + 1e-15 * abs(value)
    # and it shows no more significant digits than the error supports
    assert _significant(text) <= supported_digits(value, error) + (1 if float(text) != 0 else 0)
    # the error reads back to within its own rounding
    assert float(err_text) == pytest.approx(error, rel=0.5)


@settings(max_examples=200, deadline=None)
@given(error=st.floats(min_value=1e-300, max_value=1e300))
def test_an_error_prints_with_one_digit_or_two_for_a_leading_one(error):
    text = format_error(error)
    digits = _significant(text)
    # two digits where the printed leading digit is 1 (9.5e133 rounds to 1.0e+134), else one
    assert digits == (2 if text.lstrip("0.").startswith("1") else 1) or re.fullmatch(r"\d+", text)
    assert float(text) == pytest.approx(error, rel=0.26)


def test_supported_digits_counts_from_the_value_to_the_error():
    assert supported_digits(89.1789705, 1.1e-6) == 9
    assert supported_digits(4.5169, 2.8e-3) == 4
    assert supported_digits(0.002, 0.15) == 1  # at least one
    assert supported_digits(1.0, 1e-30) == MAX_DIGITS  # at most what a double holds
    assert math.isclose(float(format_number(math.pi, 1e-30, show_error=False)), math.pi, rel_tol=1e-11)
