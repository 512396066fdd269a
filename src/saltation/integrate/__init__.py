"""Exponential time differencing: the one integrator core under the 1D and the 2D simulator.

For :math:`\\partial_t c = L c + N(c)` with a diagonal linear symbol ``L``
treated exactly (creep, the linearised saltation term [KBH eqs. 12, 20]) and the
nonlinear remainder ``N`` integrated:

* :data:`METHODS`: the exponential Runge–Kutta schemes by name, each a
  :class:`Stepper` with its declared order: stateless steps on coefficient
  arrays of any shape (1D, 2D, a batch of independent beds along a leading axis);
* :func:`phi_functions`, :func:`etdrk4_coefficients`: their weights, by
  closed forms or a contour integral near 0 [Kassam & Trefethen 2005];
* :func:`doubling_error`, :func:`step_factor`: the one step-size controller,
  which takes the scheme's order;
* :class:`ETDIntegrator`: adaptive stepping of a :class:`SemilinearProblem` in
  the co-moving frame, with the stiff-creep shift and the rejection (retry
  smaller) of a step that fails or leaves the law's domain;
  :class:`StepSizeError` below the step floor.

:func:`saltation.simulation.simulate` (1D) and
:func:`saltation.planform.simulate_planform` (2D) both run on it.
"""

from .. import _lazy

# The names load on first use (scientific-Python SPEC 1), listed in __init__.pyi.
__getattr__, __dir__, __all__ = _lazy.attach(__name__, __file__)
