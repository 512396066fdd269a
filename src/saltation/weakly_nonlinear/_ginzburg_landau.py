"""The complex Ginzburg–Landau equation of the ripples near onset, derived from the model.

Near onset the fundamental's amplitude obeys a complex Ginzburg–Landau equation
whose coefficients all come from the model:

.. math:: \\partial_T A = \\ell(\\partial_X) A + \\Gamma |A|^2 A,\\qquad
   \\ell(q) = \\partial_J L(k_c) - D q^2,\\quad D = -\\tfrac12 \\partial_k^2 L(k_c),

in scaled variables (:math:`J = J_c + \\epsilon^2`, :math:`k = k_c + \\epsilon q`,
:math:`T = \\epsilon^2 t`, :math:`X = \\epsilon x`, in the frame moving with the
group velocity, which drops out of the sideband growth rates), with
:math:`\\Gamma` the cubic coefficient of :func:`harmonic_coefficients`. A ripple
:math:`A = \\sqrt{m}\\,e^{iqX - i\\Omega T}` with :math:`m = -\\mathrm{Re}\\,\\ell(q)/
\\mathrm{Re}\\,\\Gamma` is perturbed by sidebands :math:`u e^{i(q+p)X}`,
:math:`\\bar w e^{-i(q-p)X}`; their growth matrix is

.. math:: \\begin{pmatrix} \\ell(q+p) - \\ell(q) + \\Gamma m & \\Gamma m \\\\
   \\bar\\Gamma m & \\bar\\ell(q-p) - \\bar\\ell(q) + \\bar\\Gamma m \\end{pmatrix}.

:func:`sideband_growth` gives the largest real part of its eigenvalues; the
sideband stability it decides is :mod:`._eckhaus`, the conserved mean mode that
may add to the matrix is :mod:`._mean_mode`.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._status import Outcome
from ..linear import critical_point
from ..models import SaltationModel, get_model
from ._amplitude import harmonic_coefficients, symbol_curvature

__all__ = ["GinzburgLandau", "ginzburg_landau", "sideband_growth"]

#: Step in J of the central difference for the growth coefficient dL/dJ.
FLUX_DERIVATIVE_STEP = 1e-3


@dataclass(frozen=True)
class GinzburgLandau(NetCDFResult):
    """Coefficients of the scaled amplitude equation at the critical point.

    Attributes
    ----------
    k_c, J_c : float
    growth : complex
        :math:`\\partial_J L` at :math:`(k_c, J_c)` (its real part is the growth per unit J - J_c).
    diffusion : complex
        :math:`D = -\\tfrac12 \\partial_k^2 L`.
    cubic : complex
        :math:`\\Gamma`.
    """

    k_c: float
    J_c: float
    growth: complex
    diffusion: complex
    cubic: complex

    @property
    def q0(self) -> float:
        """:math:`q_0 = \\sqrt{\\mathrm{Re}\\,\\partial_J L/\\mathrm{Re}\\,D}`."""
        return float(np.sqrt(self.growth.real / self.diffusion.real))

    @property
    def b(self) -> float:
        """Linear dispersion parameter of the normalised CGLE, Im D / Re D."""
        return float(self.diffusion.imag / self.diffusion.real)

    @property
    def c(self) -> float:
        """Nonlinear dispersion parameter: :math:`\\Gamma/|\\mathrm{Re}\\,\\Gamma| = -(1 + ic)`."""
        return float(-self.cubic.imag / abs(self.cubic.real))

    def ell(self, q: np.ndarray | float) -> np.ndarray:
        return self.growth - self.diffusion * np.asarray(q, dtype=float) ** 2

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"amplitude equation at k_c = {self.k_c:.6g}, J_c = {self.J_c:.6g}: b = {self.b:.6g}, c = {self.c:.6g}"

    def to_dict(self) -> dict[str, Any]:
        """Coefficients (complex as [re, im]), q0 and the normalised CGLE parameters b, c."""
        d = {
            "k_c": self.k_c,
            "J_c": self.J_c,
            "growth": self.growth,
            "diffusion": self.diffusion,
            "cubic": self.cubic,
            "q0": self.q0,
            "cgle_b": self.b,
            "cgle_c": self.c,
        }
        return plain({**d, **status_fields(self.status, self.message)})

    def to_dataset(self, command: str = "ginzburg_landau"):
        record: dict[str, Any] = {"k_c": self.k_c, "J_c": self.J_c, "q0": self.q0, "cgle_b": self.b, "cgle_c": self.c}
        metadata = {
            "q0": ("q0: half-width of the existence band per sqrt(J - J_c), units of 1/L0", "1"),
            "cgle_b": ("linear dispersion parameter of the normalised CGLE, Im D / Re D", "1"),
            "cgle_c": ("nonlinear dispersion parameter of the normalised CGLE", "1"),
        }
        for name, label in (("growth", "dL/dJ at the critical point"), ("diffusion", "D = -L''(k_c)/2"),
                            ("cubic", "cubic coefficient Gamma")):  # fmt: skip
            value = complex(getattr(self, name))
            for part, x in (("real", value.real), ("imag", value.imag)):
                record[f"{name}_{part}"] = x
                metadata[f"{name}_{part}"] = (f"{part} part of {label} (the model's units)", "1")
        return scalar_dataset(
            record, metadata, command=command, kind="ginzburg_landau", status=self.status, message=self.message
        )


def ginzburg_landau(model: str | type[SaltationModel] | SaltationModel) -> GinzburgLandau:
    """The model's amplitude equation at onset, all coefficients derived numerically."""
    cp = critical_point(model)
    m = model.with_flux(cp.J_c) if isinstance(model, SaltationModel) else get_model(model, J=cp.J_c)
    dJ = FLUX_DERIVATIVE_STEP
    kc = np.asarray(cp.k_c)
    growth = (complex(m.with_flux(cp.J_c + dJ).linear_symbol(kc)) -
              complex(m.with_flux(cp.J_c - dJ).linear_symbol(kc))) / (2 * dJ)  # fmt: skip
    second = symbol_curvature(m, cp.k_c)
    cubic = harmonic_coefficients(m, cp.k_c).gamma
    return GinzburgLandau(k_c=cp.k_c, J_c=cp.J_c, growth=growth, diffusion=-0.5 * second, cubic=cubic)


def sideband_growth(gl: GinzburgLandau, q: float, p: np.ndarray, feedback: np.ndarray | None = None) -> np.ndarray:
    """Largest real part of the 2x2 sideband growth matrix at ripple q for sidebands p.

    Parameters
    ----------
    gl : GinzburgLandau
    q : float
        Scaled wave-number offset of the ripple.
    p : array
        Scaled sideband wave numbers.
    feedback : (2, 2) complex array, optional
        The quasi-static mean mode's matrix C (:attr:`MeanModeFeedback.matrix`);
        ``m C`` is added to the sideband matrix. Omitted: no mean mode.

    Returns NaN where no ripple exists (Re ell(q) <= 0).
    """
    p = np.asarray(p, dtype=float)
    lq = gl.ell(q)
    m = -lq.real / gl.cubic.real
    if m <= 0:
        return np.full(p.shape, np.nan)
    c = np.zeros((2, 2), complex) if feedback is None else m * np.asarray(feedback, dtype=complex)
    g = gl.cubic * m
    a = gl.ell(q + p) - lq + g + c[0, 0]
    d = np.conj(gl.ell(q - p) - lq) + np.conj(g) + c[1, 1]
    b, e = g + c[0, 1], np.conj(g) + c[1, 0]
    # Eigenvalues of [[a, b], [e, d]].
    tr, det = a + d, a * d - b * e
    root = np.sqrt(tr**2 / 4 - det + 0j)
    return np.maximum((tr / 2 + root).real, (tr / 2 - root).real)
