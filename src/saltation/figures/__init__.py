"""Figures. Plot functions take ``ax=`` and return it; none calls ``plt.show()``.

Figures are built with :class:`matplotlib.figure.Figure` directly, not through
pyplot, so no global figure registry fills up in long sweeps or tests.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
