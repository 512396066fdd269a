"""Richardson extrapolation in the resolution: a located value and its error estimate from N, 2N, 4N."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

__all__ = ["Extrapolation", "richardson"]

#: Successive differences must shrink at least by this factor (an order log2(1.5) = 0.58) for the
#: values to count as converging algebraically; otherwise nothing is extrapolated.
MIN_RATIO = 1.5
#: Factor on the last difference when the values are not (yet) in their asymptotic range.
SAFETY = 4.0


@dataclass(frozen=True)
class Extrapolation:
    """A value computed at several resolutions, extrapolated to infinite resolution.

    Attributes
    ----------
    value : float
        The extrapolated value (the finest one where no extrapolation applies).
    error_estimate : float
        Absolute error estimate of ``value``.
    order : float or None
        Fitted convergence order p (differences shrinking like N^-p), None where
        none could be fitted.
    n_modes, values : tuple
        The resolutions and the value at each.
    extrapolated : bool
        Whether ``value`` is extrapolated (else it is the finest value).
    """

    value: float
    error_estimate: float
    order: float | None
    n_modes: tuple[int, ...]
    values: tuple[float, ...]
    extrapolated: bool
    #: How the value and its estimate were found.
    how: str = ""

    @property
    def message(self) -> str:
        ladder = ", ".join(f"{v:.12g} ({n})" for n, v in zip(self.n_modes, self.values, strict=True))
        return f"{self.value:.12g} +- {self.error_estimate:.1e} ({self.how}; at N modes: {ladder})"

    def to_dict(self) -> dict[str, object]:
        return {
            "value": self.value,
            "error_estimate": self.error_estimate,
            "order": self.order,
            "n_modes": list(self.n_modes),
            "values": list(self.values),
            "extrapolated": self.extrapolated,
            "how": self.how,
        }


def richardson(n_modes: Sequence[int], values: Sequence[float], floor: float = 0.0) -> Extrapolation:
    """Extrapolate ``values`` computed at the resolutions ``n_modes`` (each twice the last) to N -> infinity.

    With the last three, x(N), x(2N), x(4N), the differences d1 = x(N) - x(2N)
    and d2 = x(2N) - x(4N) give the order p = log2(d1/d2) of an algebraic
    convergence x(N) = x* + C N^-p, and

    .. math:: x^* = x(4N) - \\frac{d_2}{2^p - 1},

    whose correction :math:`|d_2/(2^p - 1)|` is the error of x(4N) and the
    error estimate of x* (conservative: it is what the extrapolation removes).
    Spectral convergence gives a large p and a correction near round-off. If
    the differences do not shrink by :data:`MIN_RATIO` (not yet asymptotic, or
    at round-off) x(4N) is returned with ``SAFETY`` times the last difference.
    With two values the estimate is ``SAFETY`` times their difference, with one
    it is infinite. ``floor`` bounds the estimate from below (round-off, the
    root finder's tolerance).
    """
    ns = tuple(int(n) for n in n_modes)
    xs = tuple(float(x) for x in values)
    if len(ns) != len(xs) or not xs:
        raise ValueError(f"n_modes and values must be non-empty and of one length, got {len(ns)} and {len(xs)}")
    floor = float(floor)
    if len(xs) == 1:
        return Extrapolation(xs[0], math.inf, None, ns, xs, False, "one resolution: no estimate")
    if len(xs) == 2:
        err = max(SAFETY * abs(xs[0] - xs[1]), floor)
        return Extrapolation(xs[1], err, None, ns, xs, False, "two resolutions: no order to fit")
    x1, x2, x4 = xs[-3:]
    d1, d2 = x1 - x2, x2 - x4
    if abs(d2) <= floor:
        return Extrapolation(x4, max(abs(d2), floor), None, ns, xs, False, "converged to round-off")
    ratio = d1 / d2
    if not ratio >= MIN_RATIO:
        err = max(SAFETY * abs(d2), floor)
        return Extrapolation(x4, err, None, ns, xs, False, "not converging algebraically yet: no extrapolation")
    correction = d2 / (ratio - 1.0)
    order = float(np.log2(ratio))
    how = f"Richardson extrapolation in N with the fitted order {order:.2f}"
    return Extrapolation(x4 - correction, max(abs(correction), floor), order, ns, xs, True, how)
