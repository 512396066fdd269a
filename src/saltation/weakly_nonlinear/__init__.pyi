# The public names of ``saltation.weakly_nonlinear``: what ``__init__.py`` loads on first use (lazy_loader
# reads this file), and what mypy and the API docs see. Everything else is private.

from ._amplitude import (
    HarmonicCoefficients,
    WeaklyNonlinearPrediction,
    harmonic_coefficients,
    landau_coefficient,
    ripple_prediction,
)
from ._amplitude import check_expansion as check_expansion
from ._amplitude import landau_constant as landau_constant
from ._appendix import AppendixConstants, EckhausPrinted, appendix_constants, eckhaus_printed
from ._appendix import appendix_a4 as appendix_a4
from ._appendix import appendix_a11_sides as appendix_a11_sides
from ._appendix import appendix_a12_stable as appendix_a12_stable
from ._appendix import appendix_a13 as appendix_a13
from ._appendix import appendix_applies as appendix_applies
from ._eckhaus import EckhausRederived, eckhaus_rederived
from ._ginzburg_landau import GinzburgLandau, ginzburg_landau, sideband_growth

# Not public (out of __all__); still importable from here while code beside the package moves on.
from ._interactions import CAUCHY_RADIUS as CAUCHY_RADIUS
from ._interactions import ComplexFourierProfile as ComplexFourierProfile
from ._interactions import RippleInteractions, ripple_interactions
from ._interactions import interaction_coefficient as interaction_coefficient
from ._mean_mode import MeanModeFeedback, MeanModeSidebands, mean_mode_feedback, mean_mode_sidebands
from ._mean_mode import mean_mode_coupling as mean_mode_coupling
from ._series import Series as Series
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
