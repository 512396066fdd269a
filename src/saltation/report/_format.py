"""Numbers as the report's tables print them."""

from __future__ import annotations

import math
from typing import Any

__all__ = ["DEVIATION_DIGITS", "DIGITS", "fmt", "fmt_dev"]

#: Significant digits of the numbers in the tables.
DIGITS = 6
#: Significant digits of deviations, slopes and timings (their own error is larger).
DEVIATION_DIGITS = 3


def fmt(value: Any, digits: int = DIGITS) -> str:
    """A number as in the report's tables, to ``digits`` significant digits (``—`` for missing)."""
    try:
        v = float(value)
    except (TypeError, ValueError):
        return str(value)
    return "—" if not math.isfinite(v) else f"{v:.{digits}g}"


def fmt_dev(value: Any) -> str:
    """A deviation, slope or time: :data:`DEVIATION_DIGITS` significant digits."""
    return fmt(value, DEVIATION_DIGITS)
