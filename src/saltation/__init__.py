"""saltation: windblown-sand ripples after Kurtze, Both & Hong.

The models of the paper (Nishimori–Ouchi and symmetric saltation relations) as
one abstraction, :class:`SaltationModel`, that linear theory, the weakly
nonlinear theory, the simulator and the travelling-ripple solver all consume.

References
----------
[KBH] D. A. Kurtze, J. A. Both and D. C. Hong, *Surface instability in windblown
sand*. Equation numbers in docstrings refer to this paper.
"""

from __future__ import annotations

from importlib.metadata import PackageNotFoundError, version

from ._errors import SaltationError
from ._fourier import PeriodicProfile
from ._status import Status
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

try:
    __version__ = version("saltation")
except PackageNotFoundError:  # pragma: no cover - running from a source tree
    __version__ = "0+unknown"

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
    "Status",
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
