"""Weakly nonlinear theory of the ripples near onset [KBH Sec. IV and Appendix].

Everything is derived from the model: the quadratic and cubic Fourier
interaction coefficients are extracted from the model's own gain functional by
Cauchy integrals over complex profiles (:mod:`._interactions`), so a new
saltation relation (a subclass of :class:`~saltation.SaltationModel`) gets its
Landau constant, harmonics, velocities, expansions and Eckhaus boundary without
new algebra. No number printed in the paper is typed in; docs/errata.md compares.
"""

from __future__ import annotations

from ._amplitude import (
    HarmonicCoefficients,
    PredictionStatus,
    WeaklyNonlinearPrediction,
    check_expansion,
    harmonic_coefficients,
    landau_coefficient,
    landau_constant,
    ripple_prediction,
)
from ._appendix import (
    AppendixConstants,
    EckhausPrinted,
    appendix_a4,
    appendix_a11_sides,
    appendix_a12_stable,
    appendix_a13,
    appendix_applies,
    appendix_constants,
    eckhaus_printed,
)
from ._eckhaus import EckhausRederived, eckhaus_rederived
from ._ginzburg_landau import GinzburgLandau, ginzburg_landau, sideband_growth
from ._interactions import (
    CAUCHY_RADIUS,
    ComplexFourierProfile,
    RippleInteractions,
    interaction_coefficient,
    ripple_interactions,
)
from ._mean_mode import (
    MeanModeFeedback,
    MeanModeSidebands,
    mean_mode_coupling,
    mean_mode_feedback,
    mean_mode_sidebands,
)
from ._series import Series, WeaklyNonlinearSeries, series

__all__ = [
    "AppendixConstants",
    "ComplexFourierProfile",
    "EckhausPrinted",
    "EckhausRederived",
    "GinzburgLandau",
    "HarmonicCoefficients",
    "PredictionStatus",
    "RippleInteractions",
    "Series",
    "WeaklyNonlinearPrediction",
    "WeaklyNonlinearSeries",
    "appendix_a4",
    "appendix_a11_sides",
    "appendix_a12_stable",
    "appendix_a13",
    "appendix_applies",
    "appendix_constants",
    "eckhaus_printed",
    "eckhaus_rederived",
    "ginzburg_landau",
    "check_expansion",
    "harmonic_coefficients",
    "interaction_coefficient",
    "CAUCHY_RADIUS",
    "landau_coefficient",
    "landau_constant",
    "mean_mode_coupling",
    "mean_mode_feedback",
    "mean_mode_sidebands",
    "MeanModeFeedback",
    "MeanModeSidebands",
    "ripple_interactions",
    "ripple_prediction",
    "series",
    "sideband_growth",
]
