# The public names of ``saltation.integrate``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._control import StepSizeError
from ._integrator import ETDIntegrator, SemilinearProblem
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
