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

from __future__ import annotations

from ._control import StepSizeError, doubling_error, step_factor
from ._integrator import CREEP_EXPLICIT_DIFFUSIVITY, STAGE_FAILURES, ETDIntegrator, SemilinearProblem
from ._options import VARIANTS, SpectralOptions
from ._phi import etdrk4_coefficients, phi_functions
from ._steppers import METHODS, Stepper, get_stepper

__all__ = [
    "CREEP_EXPLICIT_DIFFUSIVITY",
    "METHODS",
    "STAGE_FAILURES",
    "VARIANTS",
    "ETDIntegrator",
    "SemilinearProblem",
    "SpectralOptions",
    "StepSizeError",
    "Stepper",
    "doubling_error",
    "etdrk4_coefficients",
    "get_stepper",
    "phi_functions",
    "step_factor",
]
