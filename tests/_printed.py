"""Comparison with numbers as the paper prints them (shared by the theory tests)."""

from __future__ import annotations


def agrees(value: float, printed: str) -> bool:
    """True if ``value`` rounds to the printed decimal string (to its printed digits)."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(value - float(printed)) <= 0.5 * 10.0**-decimals * (1 + 1e-9)
