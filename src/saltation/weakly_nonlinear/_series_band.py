"""Where the weakly nonlinear expansion's ripple exists: the band of positive M² [KBH eqs. 38, 49]."""

from __future__ import annotations

from typing import Any

import numpy as np

from .. import linear as lin
from ..continuation._band_edges import BandEdges, band_edges
from ..models import get_model

__all__ = ["SERIES_BAND_SCAN", "SERIES_BAND_XTOL", "series_existence_band"]

#: Scan points from k_c to each edge of the band of growing modes.
SERIES_BAND_SCAN = 200
#: Absolute tolerance on each edge (1/L0): M² is a polynomial, cheap to evaluate to round-off.
SERIES_BAND_XTOL = 1e-12


def series_existence_band(series: Any, model: str, J: float) -> BandEdges | None:
    """Where the weakly nonlinear ripple of flux ``J`` exists: ``(k_low, k_high)`` with errors, or None.

    The band around k_c where the expansion's M² (``series.amplitude_squared``) is
    positive, cut to the band of growing modes of the flat bed
    (:func:`saltation.linear.unstable_bands`): a ripple bifurcates from the flat bed
    only where the flat bed is unstable. The expansion's M² is a polynomial in q that
    turns positive again far from k_c (its ε q³ term), where no ripple exists; the band
    is the run of positive M² that contains k_c, its edges the first roots on each side
    (:func:`saltation.continuation._band_edges.band_edges`).

    Parameters
    ----------
    series : WeaklyNonlinearSeries
        The expansion (:func:`saltation.weakly_nonlinear.series`).
    model : str
        Registered name of its relation.
    J : float
        Flux.

    Returns
    -------
    BandEdges or None
        None below onset, or where M² is not positive at k_c.
    """
    if not J > series.J_c:
        return None
    eps = float(np.sqrt(J - series.J_c))
    k_c = float(series.k_c)

    def minus_m2(k: float) -> float:
        return -float(series.amplitude_squared(eps, (k - k_c) / eps))

    bands = [b for b in lin.unstable_bands(get_model(model, float(J))) if b.k_low <= k_c <= b.k_high]
    if not bands:
        return None
    # From k_c out to each edge of growth, k_c once.
    ks = np.concatenate(
        [np.linspace(bands[0].k_low, k_c, SERIES_BAND_SCAN), np.linspace(k_c, bands[0].k_high, SERIES_BAND_SCAN)[1:]]
    )
    values = np.array([minus_m2(k) for k in ks])
    return band_edges(minus_m2, ks, values, xtol=SERIES_BAND_XTOL, around=SERIES_BAND_SCAN - 1)
