"""Fourier interaction coefficients of the gain term, extracted from the model itself.

The gain term of every saltation model [KBH eq. 8],

.. math:: G_m[h] = \\frac{J}{\\ell}\\int_0^\\ell e^{-i\\kappa_m T(\\xi)}\\,d\\xi
   \\approx \\frac{J}{N_q}\\sum_j e^{-i\\kappa_m T(\\xi_j)},

is an analytic functional of the profile. Evaluated on a *complex* profile
:math:`h = \\sum_j z_j e^{i\\kappa n_j x}` with independent complex amplitudes
:math:`z_j`, it is a convergent power series in the :math:`z_j`; its Taylor
coefficients are the quadratic, cubic, ... Fourier interaction coefficients of
the evolution equation (the all-orders form of KBH eq. 29 for Nishimori–Ouchi,
the first terms of KBH eq. 43 for the symmetric relation). They are extracted
here by discrete Cauchy integrals: :math:`z_j = r e^{i\\phi_j}` on an equispaced
grid of phases, and an FFT over the phases picks out one monomial. The error is
aliasing from monomials whose degrees differ by a multiple of the phase-grid
size, of relative size :math:`(\\kappa r)^{P}`: spectrally small.

No expansion is typed in, so any subclass of :class:`SaltationModel` gets its
weakly nonlinear theory from its :meth:`~SaltationModel.landing_points` alone
(a general law's nonlinear creep flux, analytic in :math:`(h, h')`, is
evaluated on the same complex profiles and adds its own Taylor coefficients).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, cast

import numpy as np

from .._results import NetCDFResult, build_dataset, plain, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_count, check_memory, interaction_memory
from ..models import SaltationLaw, SaltationModel

__all__ = [
    "ComplexFourierProfile",
    "interaction_coefficient",
    "RippleInteractions",
    "ripple_interactions",
    "CAUCHY_RADIUS",
    "CAUCHY_PHASES",
    "INTERACTION_QUADRATURE",
]

#: Size of the complex amplitudes on the Cauchy circle, as a fraction of one
#: flight length per radian of the largest wave number involved (kappa * r).
#: Small enough that aliasing from monomials P degrees higher is below round-off,
#: large enough that round-off divided by r**degree stays ~1e-12.
CAUCHY_RADIUS = 0.15
#: Phases per amplitude on the Cauchy grid (P): monomials whose degrees agree
#: modulo P alias onto each other.
CAUCHY_PHASES = 12
#: Quadrature points in xi per period of the base wave number.
INTERACTION_QUADRATURE = 16


@dataclass(frozen=True)
class ComplexFourierProfile:
    """A batch of complex profiles :math:`h_b(x) = \\sum_j z_{bj} e^{i\\kappa n_j x}`.

    Implements the ``Profile`` protocol for complex
    amplitudes, so that a model's own :meth:`landing_points` can be evaluated
    off the real axis of profile space. ``x`` passed to :meth:`__call__` has the
    batch as its trailing axis.

    Parameters
    ----------
    amplitudes : complex array, shape (B, d)
        :math:`z_{bj}` for batch member ``b`` and mode ``j``.
    modes : int array, shape (d,)
        Mode indices :math:`n_j` (may be negative).
    length : float
        Period :math:`\\ell`; :math:`\\kappa = 2\\pi/\\ell`.
    """

    amplitudes: np.ndarray
    modes: np.ndarray
    length: float

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        modes = np.asarray(self.modes, dtype=int)
        kappa = 2.0 * np.pi / self.length
        weights = self.amplitudes * (1j * kappa * modes) ** derivative  # (B, d)
        # e^{i kappa n x} as an integer power of one exponential: the landing-point Newton
        # evaluates the profile some hundred times on (Nq, B) points, and the complex
        # exponentials of every mode were most of its time (measured on 48 x 12^3 points:
        # 14-17 ms -> 4.5-10 ms a call; the values agree to 1e-14 of their size up to mode 7).
        base = np.exp(1j * kappa * np.asarray(x, dtype=complex))  # (..., B)
        powers = {0: np.ones_like(base), 1: base}
        out = np.zeros_like(base)
        for j, n in enumerate(modes):
            out += weights[:, j] * _integer_power(base, int(n), powers)
        return out


def _integer_power(base: np.ndarray, n: int, known: dict[int, np.ndarray]) -> np.ndarray:
    """``base**n`` by products of the powers in ``known`` (which it extends)."""
    if n not in known:
        if n < 0:
            known[n] = 1.0 / _integer_power(base, -n, known)
        else:
            half = _integer_power(base, n // 2, known)
            known[n] = half * half * (base if n % 2 else 1.0)
    return known[n]


def interaction_coefficient(
    model: SaltationModel,
    length: float,
    modes: tuple[int, ...] | list[int],
    powers: tuple[int, ...] | list[int],
    out_mode: int,
    *,
    radius: float = CAUCHY_RADIUS,
    n_phase: int = CAUCHY_PHASES,
    n_quad: int | None = None,
) -> complex:
    """Taylor coefficient of :math:`\\prod_j z_j^{p_j}` in the gain :math:`G_{\\rm out}[h]`.

    With :math:`h = \\sum_j z_j e^{i\\kappa n_j x}` (two-sided Fourier amplitudes,
    :math:`\\kappa = 2\\pi/\\ell`), the gain's Fourier coefficient at
    :math:`\\kappa n_{\\rm out}` is :math:`\\sum_p c_p z^p`; this returns
    :math:`c_p` for ``p = powers``. It vanishes unless
    :math:`\\sum_j p_j n_j = n_{\\rm out}`.

    Parameters
    ----------
    model : SaltationModel
        The model (its J multiplies the gain).
    length : float
        Period of the profile (units of L0).
    modes : sequence of int
        Mode indices :math:`n_j` of the independent amplitudes.
    powers : sequence of int
        Exponents :math:`p_j \\ge 0`, each below ``n_phase``.
    out_mode : int
        Mode index of the gain coefficient.
    radius : float
        :math:`\\kappa_{\\max} |z_j|` on the Cauchy circle (dimensionless).
    n_phase : int
        Phases per amplitude (P).
    n_quad : int, optional
        Quadrature points in one period; by default
        :data:`INTERACTION_QUADRATURE` times the largest abs(mode).
    """
    length = check_positive("length", length)
    modes_a = np.asarray(modes, dtype=int)
    powers_a = np.asarray(powers, dtype=int)
    if modes_a.ndim != 1 or modes_a.shape != powers_a.shape or modes_a.size == 0:
        raise ValueError(f"modes and powers must be equal-length 1-D sequences, got {modes!r} and {powers!r}")
    n_phase = check_count("n_phase", n_phase)
    if np.any(powers_a < 0) or np.any(powers_a >= n_phase):
        raise ValueError(f"powers must lie in [0, n_phase = {n_phase}), got {powers!r}")
    radius = check_positive("radius", radius)
    n_max = int(max(np.max(np.abs(modes_a)), abs(int(out_mode)), 1))
    n_quad = INTERACTION_QUADRATURE * n_max if n_quad is None else check_integer("n_quad", n_quad, minimum=4)
    # every phase point of the Cauchy torus is a complex profile sampled at n_quad points
    need = interaction_memory(n_quad, n_phase**modes_a.size)
    check_memory(need, label="n_quad" if n_quad > n_phase else "n_phase", value=max(n_quad, n_phase),
                 what="the interaction coefficient")  # fmt: skip
    kappa = 2.0 * np.pi / length
    r = radius * model.analytic_amplitude_scale / (kappa * n_max)
    d = modes_a.size
    phi = 2.0 * np.pi * np.arange(n_phase) / n_phase
    grids = np.meshgrid(*([phi] * d), indexing="ij")
    z = r * np.exp(1j * np.stack([g.reshape(-1) for g in grids], axis=-1))  # (B, d)
    profile = ComplexFourierProfile(amplitudes=z, modes=modes_a, length=length)
    xi = np.arange(n_quad)[:, None] * (length / n_quad) + np.zeros(z.shape[0])  # (Nq, B)
    h_xi = profile(xi)
    if model.uniform_takeoff and model.deterministic and not model.nonlinear_creep:
        # A uniform takeoff pushed forward by the landing map (the paper's relations): the landing density.
        landing = model.landing_points(xi, h_xi, profile)
        gain = model.J * np.mean(np.exp(-1j * kappa * out_mode * landing), axis=0)  # (B,)
    else:
        # A general law (only a law declares these parts): takeoff rate, hop distribution and loss term.
        law = cast(SaltationLaw, model)
        gain = law.saltation_sum(xi, h_xi, profile, kappa * out_mode)
        if law.nonlinear_creep:
            # a nonlinear creep flux, analytic in (h, h'), evaluated on the same complex profiles
            gain = gain + law.creep_flux_sum(xi, h_xi, profile, kappa * out_mode)
    spectrum = np.fft.fftn(gain.reshape((n_phase,) * d)) / n_phase**d
    return complex(spectrum[tuple(powers_a)] / r ** int(powers_a.sum()))


@dataclass(frozen=True)
class RippleInteractions(NetCDFResult):
    """The interaction coefficients a ripple of wave number k needs [KBH eqs. 32–35].

    Two-sided amplitudes: :math:`h = A e^{ikx} + B e^{2ikx} + C e^{3ikx} + \\mathrm{c.c.}`.
    Each coefficient multiplies the named monomial in :math:`\\dot{\\hat h}` of the
    named mode (``q11``: :math:`A^2 \\to 2k`; ``q2m1``: :math:`B\\bar A \\to k`;
    ``c11m1``: :math:`A^2\\bar A \\to k`; ``q12``: :math:`AB \\to 3k`;
    ``c111``: :math:`A^3 \\to 3k`), and ``linear`` holds :math:`L_{nk}`, n = 1, 2, 3.
    """

    k: float
    linear: np.ndarray
    q11: complex
    q2m1: complex
    c11m1: complex
    q12: complex
    c111: complex
    model: str = ""
    law_parameters: dict[str, float] = field(default_factory=dict)

    #: The coefficients, each complex.
    COEFFICIENTS = ("q11", "q2m1", "c11m1", "q12", "c111")

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"interaction coefficients of the ripple k = {self.k:.6g} [KBH eqs. 32-35]"

    def to_dict(self) -> dict[str, Any]:
        """k, the linear symbols L_nk and the coefficients, complex numbers as [re, im]."""
        d: dict[str, Any] = {"model": self.model, "law_parameters": dict(self.law_parameters), "k": self.k}
        d.update(status_fields(self.status, self.message))
        d["linear"] = [complex(v) for v in self.linear]
        d.update({name: complex(getattr(self, name)) for name in self.COEFFICIENTS})
        return plain(d)

    def to_dataset(self):
        """The coefficients as a CF :class:`xarray.Dataset` (real and imaginary parts; ``harmonic`` n = 1..3)."""
        unit = "units of D/L0^2 per (L0/b)^(order - 1)"
        data: dict[str, Any] = {}
        for part, fn in (("real", np.real), ("imag", np.imag)):
            data[f"linear_{part}"] = (
                "harmonic",
                fn(np.asarray(self.linear, dtype=complex)),
                {"long_name": f"{part} part of the linear symbol L_nk (units of D/L0^2)", "units": "1"},
            )
            for name in self.COEFFICIENTS:
                value = float(fn(complex(getattr(self, name))))
                data[f"{name}_{part}"] = ((), value, {"long_name": f"{part} part of {name} ({unit})", "units": "1"})
        harmonic = ("harmonic", np.arange(1, 4), {"long_name": "harmonic n of the wave number n k", "units": "1"})
        return build_dataset(
            data,
            {"harmonic": harmonic},
            command="saltation.weakly_nonlinear.ripple_interactions",
            kind="theory",
            status=self.status,
            message=self.message,
            parameters={"model": self.model, "law_parameters": self.law_parameters, "k": self.k},
        )


def ripple_interactions(model: SaltationModel, k: float) -> RippleInteractions:
    """Interaction coefficients of a ripple with fundamental wave number ``k``."""
    k = check_positive("k", k)
    length = 2.0 * np.pi / k
    linear = np.asarray(model.linear_symbol(k * np.arange(1, 4)), dtype=complex)
    return RippleInteractions(
        model=model.name,
        law_parameters=dict(model.parameter_values),
        k=k,
        linear=linear,
        q11=interaction_coefficient(model, length, (1,), (2,), 2),
        q2m1=interaction_coefficient(model, length, (2, -1), (1, 1), 1),
        c11m1=interaction_coefficient(model, length, (1, -1), (2, 1), 1),
        q12=interaction_coefficient(model, length, (1, 2), (1, 1), 3),
        c111=interaction_coefficient(model, length, (1,), (3,), 3),
    )
