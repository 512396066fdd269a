"""Exponential Runge–Kutta steps for :math:`\\partial_t c = L c + N(c)`, registered with their order.

Each scheme treats the linear symbol ``L`` (diagonal, elementwise) exactly and
integrates the remainder ``N`` through its stages. A step is stateless: it takes
the coefficients ``u``, the remainder ``N(u)`` already evaluated there, the
remainder as a function, the symbols and the step size, and returns the new
coefficients; arrays of any shape work (a 1D spectrum, a 2D one, a batch of
independent beds along a leading axis), as long as ``L`` broadcasts against
``u`` and ``remainder`` maps an array of ``u``'s shape to one of the same shape.
The coefficients of a step (exponentials and phi-functions) depend only on
``L h``; :meth:`Stepper.coefficients` computes them once so that a controller
which takes two half steps pays for them once.

Every scheme has the fixed points of the semi-discrete equations
(``L c + N(c) = 0``) as fixed points for every step size, because its weights
sum to the exact :math:`\\varphi_1` at every stage.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import check_choice
from ._phi import etdrk4_coefficients, phi_functions

__all__ = ["METHODS", "Stepper", "get_stepper"]

Remainder = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class Stepper:
    """One exponential Runge–Kutta scheme.

    Attributes
    ----------
    name : str
        Registry name (the value of :attr:`SpectralOptions.variant`).
    order : int
        Classical order in time: the step-size controller's exponent and the rate
        at which the error falls as ``dt`` halves (tests/test_integrate.py).
    stages : int
        Remainder evaluations per step, the given ``N(u)`` included.
    reference : str
        Where the scheme is published.
    coefficients : callable
        ``coefficients(L, h, contour_points)``: the step's weights for symbols ``L``.
    apply : callable
        ``apply(weights, u, N_u, remainder, h)``: the new coefficients.
    """

    name: str
    order: int
    stages: int
    reference: str
    coefficients: Callable[[np.ndarray, float, int], Any]
    apply: Callable[[Any, np.ndarray, np.ndarray, Remainder, float], np.ndarray]

    def step(
        self,
        u: np.ndarray,
        N_u: np.ndarray,
        remainder: Remainder,
        L: np.ndarray,
        h: float,
        contour_points: int = 64,
    ) -> np.ndarray:
        """One step of size ``h`` from ``u`` (``N_u = remainder(u)``); a new array."""
        return self.apply(self.coefficients(L, h, contour_points), u, N_u, remainder, h)


# ------------------------------------------------------------ Hochbruck–Ostermann
def _ho_coefficients(L: np.ndarray, h: float, points: int) -> tuple[np.ndarray, ...]:
    z = np.asarray(L, dtype=complex) * h
    with np.errstate(under="ignore"):
        E, E2 = np.exp(z), np.exp(z / 2)
    P1, P2, P3 = phi_functions(z, points)
    Q1, Q2, Q3 = phi_functions(z / 2, points)
    a52 = 0.5 * Q2 - P3 + 0.25 * P2 - 0.5 * Q3
    a54 = 0.25 * Q2 - a52
    a51 = 0.5 * Q1 - 2.0 * a52 - a54
    return (
        E,
        E2,
        h * 0.5 * Q1,
        0.5 * Q1 - Q2,
        Q2,
        P1 - 2.0 * P2,
        P2,
        a51,
        a52,
        a54,
        P1 - 3.0 * P2 + 4.0 * P3,
        4.0 * P3 - P2,
        4.0 * P2 - 8.0 * P3,
    )


def _ho_apply(w: tuple[np.ndarray, ...], u: np.ndarray, N1: np.ndarray, N: Remainder, h: float) -> np.ndarray:
    E, E2, hq, a31, a32, a41, a42, a51, a52, a54, b1, b4, b5 = w
    N2 = N(E2 * u + hq * N1)
    N3 = N(E2 * u + h * (a31 * N1 + a32 * N2))
    N4 = N(E * u + h * (a41 * N1 + a42 * (N2 + N3)))
    N5 = N(E2 * u + h * (a51 * N1 + a52 * (N2 + N3) + a54 * N4))
    return E * u + h * (b1 * N1 + b4 * N4 + b5 * N5)


# --------------------------------------------------------------------- Krogstad
def _krogstad_coefficients(L: np.ndarray, h: float, points: int) -> tuple[np.ndarray, ...]:
    z = np.asarray(L, dtype=complex) * h
    with np.errstate(under="ignore"):
        E, E2 = np.exp(z), np.exp(z / 2)
    P1, P2, P3 = phi_functions(z, points)
    Q1, Q2, _Q3 = phi_functions(z / 2, points)
    return (
        E,
        E2,
        h * 0.5 * Q1,
        0.5 * Q1 - Q2,
        Q2,
        P1 - 2.0 * P2,
        2.0 * P2,
        P1 - 3.0 * P2 + 4.0 * P3,
        2.0 * P2 - 4.0 * P3,
        4.0 * P3 - P2,
    )


def _krogstad_apply(w: tuple[np.ndarray, ...], u: np.ndarray, N1: np.ndarray, N: Remainder, h: float) -> np.ndarray:
    E, E2, hq, a31, a32, a41, a43, b1, b23, b4 = w
    N2 = N(E2 * u + hq * N1)
    N3 = N(E2 * u + h * (a31 * N1 + a32 * N2))
    N4 = N(E * u + h * (a41 * N1 + a43 * N3))
    return E * u + h * (b1 * N1 + b23 * (N2 + N3) + b4 * N4)


# ---------------------------------------------------------------- Cox–Matthews
def _cm_coefficients(L: np.ndarray, h: float, points: int) -> tuple[np.ndarray, ...]:
    E, E2, Q, f1, f2, f3 = etdrk4_coefficients(L, h, points)
    return E, E2, Q, f1, 2.0 * f2, f3


def _cm_apply(w: tuple[np.ndarray, ...], u: np.ndarray, Nu: np.ndarray, N: Remainder, h: float) -> np.ndarray:
    E, E2, Q, f1, f2x2, f3 = w
    a = E2 * u + Q * Nu
    Na = N(a)
    b = E2 * u + Q * Na
    Nb = N(b)
    c = E2 * a + Q * (2.0 * Nb - Nu)
    Nc = N(c)
    return E * u + f1 * Nu + f2x2 * (Na + Nb) + f3 * Nc


# ---------------------------------------------------------------------- ETD2RK
def _etd2_coefficients(L: np.ndarray, h: float, points: int) -> tuple[np.ndarray, ...]:
    z = np.asarray(L, dtype=complex) * h
    with np.errstate(under="ignore"):
        E = np.exp(z)
    P1, P2, _P3 = phi_functions(z, points)
    return E, P1, P1 - P2, P2


def _etd2_apply(w: tuple[np.ndarray, ...], u: np.ndarray, N1: np.ndarray, N: Remainder, h: float) -> np.ndarray:
    E, P1, b1, b2 = w
    N2 = N(E * u + h * (P1 * N1))
    return E * u + h * (b1 * N1 + b2 * N2)


#: The exponential integrators by name, each with its declared order.
METHODS: dict[str, Stepper] = {
    s.name: s
    for s in (
        Stepper(
            "hochbruck-ostermann",
            4,
            5,
            "Hochbruck & Ostermann, SIAM J. Numer. Anal. 43, 1069 (2005), eq. (5.19): stiff order 4",
            _ho_coefficients,
            _ho_apply,
        ),
        Stepper(
            "krogstad",
            4,
            4,
            "Krogstad, J. Comput. Phys. 203, 72 (2005), ETDRK4-B: stiff order 3 in the worst case",
            _krogstad_coefficients,
            _krogstad_apply,
        ),
        Stepper(
            "cox-matthews",
            4,
            4,
            "Cox & Matthews, J. Comput. Phys. 176, 430 (2002), ETDRK4: stiff order 2 in the worst case",
            _cm_coefficients,
            _cm_apply,
        ),
        Stepper(
            "etd2rk",
            2,
            2,
            "Cox & Matthews, J. Comput. Phys. 176, 430 (2002), ETD2RK",
            _etd2_coefficients,
            _etd2_apply,
        ),
    )
}


def get_stepper(name: str | Stepper) -> Stepper:
    """A registered :class:`Stepper` by name (or the stepper itself)."""
    if isinstance(name, Stepper):
        return name
    return METHODS[check_choice("variant", name, tuple(METHODS))]
