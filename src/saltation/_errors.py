"""Exceptions of saltation.

Input errors are plain :class:`ValueError`/:class:`TypeError`. Numerical failures
derive from :class:`SaltationError`; each message says where the failure
happened and which parameter to change.
"""

from __future__ import annotations

__all__ = ["SaltationError"]


class SaltationError(ArithmeticError):
    """A computation failed numerically (blow-up, no convergence, ...)."""
