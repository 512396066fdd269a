"""Ripples in two dimensions: the 2D continuum model, its measurements and transverse stability.

* :func:`simulate_planform`: :math:`h_t = \\nabla^2 h + J(\\partial\\xi/\\partial x - 1)`
  with grains hopping along the wind within each row, for any saltation model,
  by the 1D simulator's exponential integrator [KBH eqs. 8, 20];
* measurements: structure-factor wavelength and orientation, drift velocity,
  crest defects, straightness, coarsening;
* :func:`transverse_stability`: Floquet–Bloch spectrum of the straight travelling
  ripple against perturbations :math:`e^{i\\mu x + i\\ell y} p(x)`.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
