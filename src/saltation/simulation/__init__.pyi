# The public names of ``saltation.simulation``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._io import open_simulation
from ._options import InitialBed, Output, PaperOptions, Resolution, SpectralOptions, SteadyStateCriterion
from ._result import SimulationResult
from ._run import INITS, simulate
from ._schemes import METHODS, PaperFTCS, SpectralETDRK4
from ._verify import SteadyCheck, check_steady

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
