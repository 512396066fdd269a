# The public names of ``saltation``: what ``__init__.py`` loads on first use (lazy_loader reads this
# file), and what mypy and the API docs see.

# The subpackages (``as`` re-exports them: they are public, but not in ``__all__``).
from . import continuation as continuation
from . import diagnostics as diagnostics
from . import dynamics as dynamics
from . import field as field
from . import figures as figures
from . import integrate as integrate
from . import io as io
from . import lattice as lattice
from . import limits as limits
from . import linear as linear
from . import models as models
from . import planform as planform
from . import report as report
from . import reproduce as reproduce
from . import simulation as simulation
from . import sweeps as sweeps
from . import travelling as travelling
from . import weakly_nonlinear as weakly_nonlinear
from ._errors import SaltationError
from ._fourier import PeriodicProfile
from ._status import Outcome
from .linear import (
    CriticalPoint,
    LinearStability,
    LongWaveOnsetError,
    NoOnsetError,
    OnsetError,
    UnstableBand,
    critical_point,
    frequency,
    group_velocity,
    growth_rate,
    linear_stability,
    neutral_flux,
    phase_velocity,
    unstable_bands,
)
from .models import (
    LAWS,
    MODELS,
    FlatBedRescaling,
    LandingPointError,
    NishimoriOuchi,
    PhysicalParameters,
    SaltationLaw,
    SaltationModel,
    Symmetric,
    check_law,
    flat_bed_rescaling,
    get_law,
    get_model,
)

__version__: str

__all__ = [
    "LAWS",
    "MODELS",
    "SaltationLaw",
    "check_law",
    "get_law",
    "CriticalPoint",
    "FlatBedRescaling",
    "LandingPointError",
    "LinearStability",
    "LongWaveOnsetError",
    "NishimoriOuchi",
    "NoOnsetError",
    "OnsetError",
    "PeriodicProfile",
    "Outcome",
    "PhysicalParameters",
    "SaltationError",
    "SaltationModel",
    "Symmetric",
    "UnstableBand",
    "__version__",
    "critical_point",
    "flat_bed_rescaling",
    "frequency",
    "get_model",
    "group_velocity",
    "growth_rate",
    "linear_stability",
    "neutral_flux",
    "phase_velocity",
    "unstable_bands",
]
