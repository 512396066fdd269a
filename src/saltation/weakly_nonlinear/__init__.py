"""Weakly nonlinear theory of the ripples near onset [KBH Sec. IV and Appendix].

Everything is derived from the model: the quadratic and cubic Fourier
interaction coefficients are extracted from the model's own gain functional by
Cauchy integrals over complex profiles (:mod:`._interactions`), so a new
saltation relation (a subclass of :class:`~saltation.SaltationModel`) gets its
Landau constant, harmonics, velocities, expansions and Eckhaus boundary without
new algebra. No number printed in the paper is typed in; docs/errata.md compares.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
