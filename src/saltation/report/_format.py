"""Numbers as the report's tables print them, through the one number formatter (:mod:`saltation._numbers`)."""

from __future__ import annotations

from typing import Any

from .._numbers import RATIO_DIGITS, format_number

__all__ = ["DEVIATION_DIGITS", "DIGITS", "fmt", "fmt_dev"]

#: Significant digits of a table value without an error estimate: inputs, coordinates and quantities
#: solved to a tolerance of 1e-6 or finer (roots of the linear symbol, exact band edges), whose sixth
#: digit is still theirs. A value with an error prints the digits that error supports instead.
DIGITS = 6
#: Significant digits of ratios, deviations, slopes and timings (their own error is larger).
DEVIATION_DIGITS = RATIO_DIGITS


def fmt(value: Any, error: float | None = None, digits: int = DIGITS, *, show_error: bool = True) -> str:
    """A number as in the report's tables (``—`` for missing).

    With an ``error`` the value prints with the digits the error supports and ``± error``
    (only the rounded value with ``show_error=False``); without one, to ``digits``
    significant digits.
    """
    return format_number(value, error, digits=digits, show_error=show_error)


def fmt_dev(value: Any) -> str:
    """A deviation, slope, ratio or time: :data:`DEVIATION_DIGITS` significant digits."""
    return fmt(value, digits=DEVIATION_DIGITS)
