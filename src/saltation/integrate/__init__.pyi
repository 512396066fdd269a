# The public names of ``saltation.integrate``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._control import StepSizeError
from ._control import doubling_error as doubling_error
from ._control import step_factor as step_factor

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._integrator import CREEP_EXPLICIT_DIFFUSIVITY as CREEP_EXPLICIT_DIFFUSIVITY
from ._integrator import STAGE_FAILURES as STAGE_FAILURES
from ._integrator import ETDIntegrator, SemilinearProblem
from ._options import VARIANTS as VARIANTS
from ._options import SpectralOptions
from ._phi import etdrk4_coefficients, phi_functions
from ._steppers import METHODS, Stepper, get_stepper

__all__ = [
    "METHODS",
    "Stepper",
    "get_stepper",
    "ETDIntegrator",
    "SemilinearProblem",
    "SpectralOptions",
    "StepSizeError",
    "phi_functions",
    "etdrk4_coefficients",
]
