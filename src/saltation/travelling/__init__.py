"""Travelling ripples of the full model: Newton, continuation and Floquet–Bloch stability."""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
