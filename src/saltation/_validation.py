"""Argument checks shared by the public API.

Every check raises :class:`ValueError` or :class:`TypeError` whose message names
the argument, the value it got and the range it allows, so that the CLI can
print the message as its one-line error.
"""

from __future__ import annotations

import math
from numbers import Integral, Real

import numpy as np

__all__ = [
    "check_finite",
    "check_positive",
    "check_integer",
    "check_choice",
    "check_positive_array",
    "check_real_array",
]


def check_finite(name: str, value: object, requirement: str = "finite") -> float:
    """Return ``value`` as a float, or raise if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, Real | np.floating | np.integer):
        raise TypeError(f"{name} must be a real number, got {value!r} ({type(value).__name__})")
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{name} must be {requirement}, got {value!r}")
    return value


def check_positive(name: str, value: object, *, allow_zero: bool = False) -> float:
    """Return ``value`` as a float, or raise unless it is finite and > 0 (>= 0)."""
    bound = ">= 0" if allow_zero else "> 0"
    value = check_finite(name, value, f"finite and {bound}")
    if value < 0 or (value == 0 and not allow_zero):
        raise ValueError(f"{name} must be finite and {bound}, got {value!r}")
    return value


def check_integer(name: str, value: object, *, minimum: int = 1) -> int:
    """Return ``value`` as an int, or raise unless it is an integer >= ``minimum``."""
    if isinstance(value, bool) or not isinstance(value, Integral | np.integer):
        raise TypeError(f"{name} must be an integer, got {value!r} ({type(value).__name__})")
    value = int(value)
    if value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value}")
    return value


def check_choice(name: str, value: object, choices: tuple[str, ...] | list[str]) -> str:
    """Return ``value`` if it is one of ``choices``, else raise listing them."""
    if not isinstance(value, str) or value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(map(repr, choices))}; got {value!r}")
    return value


def _real_array(name: str, value: object) -> np.ndarray:
    # A bool is no number here (True would pass as 1.0), nor is a complex, a string or an object.
    if isinstance(value, bool | np.bool_):
        raise TypeError(f"{name} must be a real number or an array of them, got {value!r} (bool)")
    try:
        arr = np.asarray(value)
    except (TypeError, ValueError) as exc:  # a ragged nesting
        raise TypeError(f"{name} must be a real number or an array of them, got {type(value).__name__}") from exc
    if arr.dtype.kind not in "iuf":
        got = f"{value!r} ({type(value).__name__})" if arr.ndim == 0 else f"an array of {arr.dtype.name}"
        raise TypeError(f"{name} must be a real number or an array of them, got {got}")
    return arr.astype(float, copy=False)


def check_real_array(name: str, value: object) -> np.ndarray:
    """Return ``value`` as a float array, or raise unless every entry is a finite real number."""
    arr = _real_array(name, value)
    bad = ~np.isfinite(arr)
    if np.any(bad):
        first = arr.reshape(-1)[np.flatnonzero(bad.reshape(-1))[0]]
        raise ValueError(f"{name} must be finite everywhere, got {first!r}")
    return arr


def check_positive_array(name: str, value: object) -> np.ndarray:
    """Return ``value`` as a float array, or raise unless every entry is finite and > 0."""
    arr = _real_array(name, value)
    if arr.size == 0:
        raise ValueError(f"{name} must not be empty")
    bad = ~np.isfinite(arr) | (arr <= 0)
    if np.any(bad):
        first = arr.reshape(-1)[np.flatnonzero(bad.reshape(-1))[0]]
        raise ValueError(f"{name} must be finite and > 0 everywhere, got {first!r}")
    return arr
