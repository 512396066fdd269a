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

from __future__ import annotations

from ._io import open_simulation, result_to_dataset, write_netcdf
from ._options import (
    VARIANTS,
    InitialBed,
    Output,
    PaperOptions,
    Resolution,
    SpectralOptions,
    SteadyStateCriterion,
    simulate_arguments,
)
from ._result import SimulationResult, SimulationStatus
from ._run import DEFAULT_MODES_PER_WAVELENGTH, INITS, initial_coefficients, simulate
from ._schemes import (
    METHODS,
    PaperFTCS,
    Scheme,
    SpectralETDRK4,
    StepSizeError,
    doubling_error,
    etdrk4_coefficients,
    get_method,
    phi_functions,
    step_factor,
)
from ._steady import SteadyStateDetector
from ._verify import SteadyCheck, check_steady, dominant_mode

__all__ = [
    "VARIANTS",
    "DEFAULT_MODES_PER_WAVELENGTH",
    "INITS",
    "InitialBed",
    "Output",
    "Resolution",
    "simulate_arguments",
    "METHODS",
    "PaperFTCS",
    "PaperOptions",
    "Scheme",
    "SimulationResult",
    "SimulationStatus",
    "SpectralETDRK4",
    "SpectralOptions",
    "SteadyStateCriterion",
    "SteadyStateDetector",
    "StepSizeError",
    "SteadyCheck",
    "check_steady",
    "dominant_mode",
    "doubling_error",
    "step_factor",
    "etdrk4_coefficients",
    "get_method",
    "initial_coefficients",
    "open_simulation",
    "phi_functions",
    "result_to_dataset",
    "simulate",
    "write_netcdf",
]
