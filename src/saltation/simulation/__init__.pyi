# The public names of ``saltation.simulation``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._io import open_simulation
from ._io import result_to_dataset as result_to_dataset
from ._io import write_netcdf as write_netcdf
from ._options import VARIANTS as VARIANTS
from ._options import InitialBed, Output, PaperOptions, Resolution, SpectralOptions, SteadyStateCriterion
from ._options import simulate_arguments as simulate_arguments
from ._result import SimulationResult

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._run import DEFAULT_MODES_PER_WAVELENGTH as DEFAULT_MODES_PER_WAVELENGTH
from ._run import INITS, simulate
from ._run import initial_coefficients as initial_coefficients
from ._schemes import METHODS, PaperFTCS, SpectralETDRK4
from ._schemes import Scheme as Scheme
from ._schemes import StepSizeError as StepSizeError
from ._schemes import doubling_error as doubling_error
from ._schemes import etdrk4_coefficients as etdrk4_coefficients
from ._schemes import get_method as get_method
from ._schemes import phi_functions as phi_functions
from ._schemes import step_factor as step_factor
from ._steady import SteadyStateDetector as SteadyStateDetector
from ._verify import SteadyCheck, check_steady
from ._verify import dominant_mode as dominant_mode

__all__ = [
    "simulate",
    "SimulationResult",
    "Resolution",
    "Output",
    "InitialBed",
    "SteadyStateCriterion",
    "PaperOptions",
    "SpectralOptions",
    "METHODS",
    "INITS",
    "open_simulation",
    "check_steady",
    "SteadyCheck",
    "PaperFTCS",
    "SpectralETDRK4",
]
