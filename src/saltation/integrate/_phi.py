"""The phi-functions of exponential integrators, stable at small arguments.

:math:`\\varphi_1(z) = (e^z - 1)/z`, :math:`\\varphi_2 = (e^z - 1 - z)/z^2`,
:math:`\\varphi_3 = (e^z - 1 - z - z^2/2)/z^3` and the Cox–Matthews weights built
from them. The closed forms cancel catastrophically for small ``|z|``; there each
function is the mean of its closed form over a circle around 0 weighted by the
Cauchy kernel [Kassam & Trefethen, SIAM J. Sci. Comput. 26, 1214 (2005)], exact
for ``z = 0`` (the mean mode) to round-off. Every function works elementwise on
arrays of any shape.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = [
    "PHI_CONTOUR_RADIUS",
    "PHI_HO_CONTOUR_RADIUS",
    "PHI_HO_SERIES_RADIUS",
    "PHI_SERIES_RADIUS",
    "etdrk4_coefficients",
    "phi_functions",
]

#: |L dt| below which the Cox–Matthews weights come from a contour integral instead of
#: their closed forms, whose cancellation would lose digits there.
PHI_SERIES_RADIUS = 1.0
#: Radius of that contour (centred at 0, so it stays away from the removable
#: singularity); with |z| < 1 the trapezoid rule converges like (1/2)^points.
PHI_CONTOUR_RADIUS = 2.0
#: The same two radii for :func:`phi_functions`, whose closed forms cancel more (up to ``1/z^3``).
PHI_HO_SERIES_RADIUS = 2.0
PHI_HO_CONTOUR_RADIUS = 4.0


def _closed_forms(z: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    ez = np.exp(z)
    z3 = z**3
    q = (np.exp(z / 2) - 1.0) / z
    f1 = (-4.0 - z + ez * (4.0 - 3.0 * z + z**2)) / z3
    f2 = (2.0 + z + ez * (z - 2.0)) / z3
    f3 = (-4.0 - 3.0 * z - z**2 + ez * (4.0 - z)) / z3
    return q, f1, f2, f3


def etdrk4_coefficients(
    L: np.ndarray, dt: float, contour_points: int = 64
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Cox–Matthews ETDRK4 coefficients ``E, E2, Q, f1, f2, f3`` for symbols ``L`` and step ``dt``.

    In the notation of Kassam & Trefethen (2005): ``E = e^{L dt}``,
    ``E2 = e^{L dt/2}``, ``Q = dt (e^{z/2} - 1)/z`` and the three weights
    ``f1, f2, f3`` (times ``dt``), ``z = L dt``. For ``|z| < PHI_SERIES_RADIUS``
    the closed forms cancel catastrophically; there each is the mean of the
    closed form over a circle of radius ``PHI_CONTOUR_RADIUS`` around 0 weighted
    by the Cauchy kernel.
    """
    z = np.asarray(L, dtype=complex) * dt
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        E = np.exp(z)
        E2 = np.exp(z / 2)
        small = np.abs(z) < PHI_SERIES_RADIUS
        q = np.empty_like(z)
        f1 = np.empty_like(z)
        f2 = np.empty_like(z)
        f3 = np.empty_like(z)
        big = ~small
        if np.any(big):
            q[big], f1[big], f2[big], f3[big] = _closed_forms(z[big])
        if np.any(small):
            _contour_means((q, f1, f2, f3), _closed_forms, z, small, PHI_CONTOUR_RADIUS, contour_points)
    return E, E2, dt * q, dt * f1, dt * f2, dt * f3


def _phi_closed(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    e = np.exp(t)
    return (e - 1.0) / t, (e - 1.0 - t) / t**2, (e - 1.0 - t - t**2 / 2) / t**3


def phi_functions(z: np.ndarray, contour_points: int = 64) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:math:`\\varphi_1, \\varphi_2, \\varphi_3` of ``z``, stable for small ``|z|``.

    Closed forms for ``|z| >= PHI_HO_SERIES_RADIUS``, a Cauchy integral over the
    circle of radius ``PHI_HO_CONTOUR_RADIUS`` otherwise (trapezoid error about
    ``2^-contour_points``).
    """
    z = np.asarray(z, dtype=complex)
    out = tuple(np.empty_like(z) for _ in range(3))
    with np.errstate(under="ignore", over="ignore", invalid="ignore", divide="ignore"):
        small = np.abs(z) < PHI_HO_SERIES_RADIUS
        big = ~small
        if np.any(big):
            for o, value in zip(out, _phi_closed(z[big]), strict=True):
                o[big] = value
        if np.any(small):
            _contour_means(out, _phi_closed, z, small, PHI_HO_CONTOUR_RADIUS, contour_points)
    return out[0], out[1], out[2]


def _contour_means(
    outs: tuple[np.ndarray, ...],
    closed: Callable[[np.ndarray], tuple[np.ndarray, ...]],
    z: np.ndarray,
    where: np.ndarray,
    radius: float,
    points: int,
) -> None:
    """Fill ``outs[i][where]`` with the Cauchy integral of ``closed(t)[i]`` at ``z[where]``.

    Each function is the mean of its closed form over the circle ``|t| = radius``
    weighted by the Cauchy kernel ``t / (t - z)`` (trapezoid rule with ``points``
    nodes), which avoids the cancellation of the closed forms near ``z = 0``.
    """
    theta = 2.0 * np.pi * (np.arange(points) + 0.5) / points
    t = radius * np.exp(1j * theta)
    kernel = t[None, :] / (t[None, :] - z[where][:, None])
    for out, value in zip(outs, closed(t), strict=True):
        out[where] = (value[None, :] * kernel).mean(axis=1)
