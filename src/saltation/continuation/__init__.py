"""Continuation of steady solutions in one parameter: pseudo-arclength, folds, located events, adaptive modes.

:func:`continue_curve` follows the solutions of F(y, p) = 0 of a
:class:`Discretisation` (the problem at every number of Fourier modes) in the
scalar parameter p, through folds, with an error estimate at every point and
the resolution doubled where a point misses its tolerance. Folds and sign
changes of chosen observables are located on the curve and extrapolated in the
resolution (:func:`richardson`), each with its own error estimate. The
travelling ripples of :mod:`saltation.travelling` are one such problem
(:func:`~saltation.travelling.continue_branch`,
:func:`~saltation.travelling.drift_reversal`); this package knows nothing of them.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
