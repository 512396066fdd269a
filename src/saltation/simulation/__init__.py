"""Simulator of the full nonlocal ripple equation [KBH eq. 8, Sec. V].

``simulate(model, k, ...)`` integrates :math:`h_t = h_{xx} + J(d\\xi/dx - 1)` on a
periodic domain with one of the schemes in :data:`METHODS`, configured by a few
arguments and frozen option objects (:class:`InitialBed`, :class:`Resolution`,
:class:`SteadyStateCriterion`, :class:`Output`, the scheme's options):

* ``"spectral"``: exact gain term (density of landing points), the exponential
  integrator of :mod:`saltation.integrate` (ETDRK4 with the full linear symbol
  treated exactly, step-doubling error control);
* ``"paper"``: the paper's forward-Euler / central-difference scheme with the
  nearest-upwind-sign-change rule for ``dxi/dx``.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
