# The public names of ``saltation.weakly_nonlinear``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._amplitude import (
    HarmonicCoefficients,
    WeaklyNonlinearPrediction,
    harmonic_coefficients,
    landau_coefficient,
    ripple_prediction,
)
from ._appendix import AppendixConstants, EckhausPrinted, appendix_applies, appendix_constants, eckhaus_printed
from ._eckhaus import EckhausRederived, eckhaus_rederived
from ._ginzburg_landau import GinzburgLandau, ginzburg_landau, sideband_growth
from ._interactions import RippleInteractions, ripple_interactions
from ._mean_mode import MeanModeFeedback, MeanModeSidebands, mean_mode_feedback, mean_mode_sidebands
from ._series import WeaklyNonlinearSeries, series

__all__ = [
    "ripple_prediction",
    "WeaklyNonlinearPrediction",
    "series",
    "WeaklyNonlinearSeries",
    "ginzburg_landau",
    "GinzburgLandau",
    "eckhaus_rederived",
    "EckhausRederived",
    "eckhaus_printed",
    "appendix_applies",
    "EckhausPrinted",
    "appendix_constants",
    "AppendixConstants",
    "landau_coefficient",
    "sideband_growth",
    "mean_mode_feedback",
    "MeanModeFeedback",
    "mean_mode_sidebands",
    "MeanModeSidebands",
    "harmonic_coefficients",
    "HarmonicCoefficients",
    "ripple_interactions",
    "RippleInteractions",
]
