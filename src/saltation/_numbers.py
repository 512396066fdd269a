"""One formatter for every number a person reads: the digits its error supports, or a stated precision.

* :func:`format_number` with an ``error``: the error to one significant digit (two
  where its leading digit is 1, so that 1.4e-6 does not read as 1e-6), the value
  rounded to the same decimal place, ``"89.178971 ± 1.1e-06"``. A value is never
  printed with more digits than its error supports, nor with more than
  :data:`MAX_DIGITS` significant digits (a double holds about 16; the last ones are
  round-off).
* without an error: at most ``digits`` significant digits (:data:`RATIO_DIGITS` for
  ratios, timings and other numbers whose own error is not computed), trailing zeros
  dropped as ``%g`` drops them.
* :func:`supported_digits`: how many significant digits of ``value`` an ``error``
  supports (what the tests of printed output check against).

Non-finite values print as ``—``; an error that is not finite, or not positive,
prints the value at ``digits`` and says nothing of the error.
"""

from __future__ import annotations

import math

__all__ = ["MAX_DIGITS", "RATIO_DIGITS", "format_error", "format_number", "supported_digits"]

#: Significant digits of a number without an error estimate that is a ratio, a timing or a deviation.
RATIO_DIGITS = 3
#: The most significant digits any value is printed with (the rest of a double is round-off).
MAX_DIGITS = 12
#: What a missing or non-finite number prints as.
MISSING = "—"


def _error_digits(error: float) -> int:
    """Significant digits an error is printed with: two where its leading digit is 1, else one."""
    leading = error / 10.0 ** math.floor(math.log10(error))
    return 2 if round(leading, 6) < 2.0 else 1


def _last_place(error: float) -> int:
    """The decimal exponent of the last digit the error supports (its last printed digit).

    The error is rounded first: 0.098 to one digit is 0.1, printed 0.10 (a leading 1), and
    1.96 to two digits is 2.0, printed 2 (a leading 2).
    """
    magnitude = math.floor(math.log10(error))
    digits = _error_digits(error)
    place = magnitude - digits + 1
    rounded = round(error, -place)
    if math.floor(math.log10(rounded)) > magnitude:  # carried into a new digit
        place = math.floor(math.log10(rounded)) - _error_digits(rounded) + 1
    elif digits == 2 and _error_digits(rounded) == 1:  # rounded up to a leading 2
        place += 1
    return place


def supported_digits(value: float, error: float) -> int:
    """Significant digits of ``value`` that ``error`` supports (at least 1, at most :data:`MAX_DIGITS`)."""
    value, error = abs(float(value)), abs(float(error))
    if not (math.isfinite(value) and math.isfinite(error)) or error <= 0.0 or value == 0.0:
        return MAX_DIGITS if error == 0.0 else 1
    return max(1, min(MAX_DIGITS, math.floor(math.log10(value)) - _last_place(error) + 1))


def format_error(error: float) -> str:
    """An error estimate as printed: one significant digit, two where the leading digit is 1."""
    error = abs(float(error))
    if not math.isfinite(error):
        return MISSING
    if error == 0.0:
        return "0"
    place = _last_place(error)
    magnitude = math.floor(math.log10(round(error, -place)))
    if error < 1e-3 or error >= 1e5:
        return f"{round(error, -place):.{magnitude - place}e}"
    return _to_place(error, place)


def _plain(value: float, significant: int) -> str:
    """``value`` to ``significant`` digits in positional notation where that reads well, else in e-notation."""
    magnitude = math.floor(math.log10(abs(value))) if value != 0.0 else 0
    if -4 <= magnitude < 6:
        place = magnitude - significant + 1
        rounded = round(value, -place)
        if rounded != 0.0 and math.floor(math.log10(abs(rounded))) > magnitude:
            place += 1  # rounding carried into a new digit (9.96 -> 10): one digit fewer after it
        return _to_place(value, place)
    return f"{value:.{significant - 1}e}"


def _to_place(value: float, place: int) -> str:
    """``value`` rounded to the digit of ``10**place`` (never past :data:`MAX_DIGITS` significant digits)."""
    magnitude = math.floor(math.log10(abs(value))) if value != 0.0 else place
    place = max(place, magnitude - MAX_DIGITS + 1)
    rounded = round(value, -place)
    if -4 <= magnitude < 6 or (value == 0.0 and place >= -6):
        return f"{rounded:.{max(0, -place)}f}"
    shown = math.floor(math.log10(abs(rounded))) if rounded != 0.0 else magnitude  # after a carry: 9.5e7 -> 1.0e8
    return f"{rounded:.{max(0, shown - place)}e}"


def _strip_zeros(text: str) -> str:
    mantissa, e, exponent = text.partition("e")
    if "." in mantissa:
        mantissa = mantissa.rstrip("0").rstrip(".")
    return mantissa + e + exponent


def format_number(
    value: float, error: float | None = None, *, digits: int = RATIO_DIGITS, show_error: bool = True
) -> str:
    """``value`` with the digits ``error`` supports (and ``± error``), or to ``digits`` significant digits.

    Parameters
    ----------
    value : float
        The number.
    error : float, optional
        Its error estimate (absolute, same units). Without one, or with one that is
        not finite and positive, the value prints to ``digits`` significant digits.
    digits : int
        Significant digits of a value without an error (default :data:`RATIO_DIGITS`).
    show_error : bool
        Append ``" ± error"`` (default) or print the value alone, still rounded to the
        digits the error supports.
    """
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    if not math.isfinite(v):
        return MISSING
    e = None if error is None else abs(float(error))
    if e is None or not math.isfinite(e) or e <= 0.0:
        # At most ``digits``: without an error, trailing zeros would claim digits nobody computed
        # (a flux given as 6 prints as 6, not 6.00000).
        return "0" if v == 0.0 else _strip_zeros(_plain(v, max(1, min(digits, MAX_DIGITS))))
    text = _to_place(v, _last_place(e))
    return f"{text} ± {format_error(e)}" if show_error else text
