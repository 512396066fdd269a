"""The general saltation law: takeoff rate, landing rule and creep, derived generically.

A :class:`SaltationLaw` is still one small frozen dataclass, a
:class:`~saltation.models.SaltationModel`, so every solver that takes a model
takes a law. It is built from three pieces [KBH eq. 8 and its Discussion]:

* a **takeoff rate** :math:`N[h](\\xi)` relative to the flat bed (default 1),
  with its sensitivity :math:`\\delta N = n_0\\,\\delta h(\\xi) + n_1\\,\\delta h'(\\xi)`;
* a **landing rule**: the (mean) landing point :math:`T[h](\\xi)` with
  :math:`\\delta T = a\\,\\delta h(\\xi) + a_1\\,\\delta h'(\\xi) + b\\,\\delta h(T) + b_1\\,\\delta h'(T)`
  (:meth:`SaltationLaw.landing_coefficients`), and optionally a distribution of
  hop lengths about it given by its characteristic function
  :math:`\\chi(\\kappa, L) = E[e^{-i\\kappa \\ell}]` for mean hop :math:`L = T - \\xi`
  (:meth:`SaltationLaw.hop_characteristic`; default the deterministic
  :math:`e^{-i\\kappa L}`);
* a **creep law**: its Fourier symbol (:meth:`SaltationModel.creep_symbol`,
  default :math:`-k^2`) and optionally a nonlinear local creep flux
  :math:`q_{nl}(h, h_x)` beyond it (:meth:`SaltationLaw.creep_flux`, with
  declares ``"creep_flux"`` in ``implements``), which adds :math:`-\\partial_x q_{nl}` to
  :math:`h_t` (:meth:`SaltationLaw.creep_flux_coefficients`).

The saltation term is the pushforward of the takeoff rate minus the takeoff
itself,

.. math:: \\hat s_m = \\frac{J}{N_q}\\sum_j N_j\\, e^{-i\\kappa_m \\xi_j}
   \\left[\\chi(\\kappa_m, L_j) - 1\\right],

whose :math:`m = 0` entry is exactly zero (:math:`\\chi(0, L) = 1`): mass is
conserved for every law. For a deterministic law with uniform takeoff this is
the landing density of ``landing_density`` (NUFFT at
large sizes). A hop-length distribution makes the phase non-linear in
:math:`\\kappa`, so no NUFFT applies; the sum is then the direct
:math:`O(N_q M)` trapezoid sum over a smooth periodic integrand, spectrally
accurate in :math:`N_q` and exact at each node (the characteristic function is
in closed form) — the same cost as one block of the Newton Jacobian.

Linear symbol, the exact Newton Jacobian and the Bloch operator follow from the
same coefficients with no per-law algebra (:mod:`saltation.travelling`).
:func:`~saltation.models.check_law` verifies a new law numerically; run it on
every law you write.
"""

from __future__ import annotations

import itertools
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from .._errors import SaltationError
from .._fourier import PeriodicProfile, from_grid, to_grid, wavenumbers
from .._validation import check_finite
from ._base import (
    Profile,
    SaltationModel,
    call_with_nufft_eps,
    quadrature_size,
    weighted_landing_density,
)
from ._parameters import LawParameter
from ._parts import declared_parts, fast_paths
from ._registry import LAWS

__all__ = [
    "LandingCoefficients",
    "LawNotSupportedError",
    "SaltationLaw",
]


class LawNotSupportedError(SaltationError, ValueError):
    """A method cannot run this law (a refusal, not a numerical failure: the CLI exits 2)."""


#: Largest wave number (1/L0) sampled by :meth:`SaltationLaw.unstable_wavenumber_bound`.
BOUND_SAMPLE_KMAX = 200.0


@dataclass(frozen=True)
class LandingCoefficients:
    """Linear response of the landing point and takeoff rate to a bed change.

    :math:`\\delta T = a\\,\\delta h(\\xi) + a_1\\,\\delta h'(\\xi) + b\\,\\delta h(T) + b_1\\,\\delta h'(T)`
    and :math:`\\delta N = n_0\\,\\delta h(\\xi) + n_1\\,\\delta h'(\\xi)`; arrays
    over the takeoff points (or scalars broadcasting to them).
    """

    a: np.ndarray | float
    a1: np.ndarray | float
    b: np.ndarray | float
    b1: np.ndarray | float


#: Definition order of the law classes, for :func:`builtin_law_names`: the package's modules define
#: its laws in the order of its entry-point table (the paper's relations first), and tests/test_plugins.py
#: checks that the two agree.
_DEFINITION_ORDER = itertools.count()


@dataclass(frozen=True)
class SaltationLaw(SaltationModel):
    """Base class of the general laws (see the module docstring).

    A subclass sets ``name``, ``label``, ``equation`` (equation reference or
    source) and ``parameters``, declares each parameter as a dataclass field,
    implements :meth:`landing_points` and :meth:`landing_coefficients`, and
    optionally :meth:`takeoff_rate` / :meth:`takeoff_coefficients`,
    :meth:`hop_characteristic` and :meth:`creep_symbol`. The saltation symbol,
    the right-hand side, the Newton Jacobian and the Bloch operator are derived.
    """

    #: Equation reference or source of the law.
    equation: ClassVar[str] = ""
    #: Physical parameters by field name.
    parameters: ClassVar[Mapping[str, LawParameter]] = {}
    #: What the law implements beyond the Nishimori–Ouchi defaults: a subset of :data:`LAW_PARTS`,
    #: the one place a law declares what it can do (``frozenset({"takeoff_rate"})``).
    #: :func:`~saltation.models.check_law` checks it against the methods.
    implements: ClassVar[frozenset[str]] = frozenset()
    # Derived from ``implements`` for every subclass (__init_subclass__), never set by hand: the flags
    # of saltation.models._parts.fast_paths (uniform_takeoff, deterministic, slope_dependent,
    # nonlinear_creep, implicit_landing and pushforward, the fast path).
    #: True if the right-hand side is the landing density of a uniform takeoff (derived, as above).
    pushforward: ClassVar[bool] = True
    # The position of the class among the package's law classes (builtin_law_names orders by it).
    _definition_index: ClassVar[int] = 0

    def __init_subclass__(cls, **kwargs: Any) -> None:
        super().__init_subclass__(**kwargs)
        cls._definition_index = next(_DEFINITION_ORDER)
        cls.implements = declared_parts(cls.__qualname__, cls.implements)
        for flag, value in fast_paths(cls.implements).items():
            setattr(cls, flag, value)

    def __post_init__(self) -> None:
        super().__post_init__()
        for key, spec in self.parameters.items():
            value = check_finite(key, getattr(self, key))
            if not spec.min <= value <= spec.max:
                raise ValueError(
                    f"{key} must lie in [{spec.min:g}, {spec.max:g}] ({spec.units}) for the {self.label} law, "
                    f"got {value!r}"
                )
            object.__setattr__(self, key, float(value))

    @classmethod
    def origin(cls) -> str:
        """Where this law comes from: the package whose entry point registered it, else as the base says."""
        name = getattr(cls, "name", "")
        LAWS._ensure()  # (only on the way to an error message: the entry points name their packages)
        package = LAWS.sources.get(name, "") if LAWS._laws.get(name) is cls else ""
        return f"package {package}, {cls.__module__}.{cls.__qualname__}" if package else super().origin()

    @classmethod
    def from_parameters(cls, J: float, **params: float) -> SaltationLaw:
        """An instance from keyword parameters, each checked against :attr:`parameters`."""
        unknown = sorted(set(params) - set(cls.parameters))
        if unknown:
            raise ValueError(
                f"param {unknown[0]!r} is not a parameter of the {cls.name!r} law; "
                f"allowed: {', '.join(cls.parameters) or 'none'}"
            )
        return cls(J=J, **params)

    @property
    def strength_is_zero(self) -> bool:
        """True if every parameter sits at its default (the law reduces to its base relation)."""
        return all(getattr(self, k) == p.default for k, p in self.parameters.items())

    # ------------------------------------------------------------- the pieces
    def takeoff_rate(self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile) -> np.ndarray:
        """Takeoff rate :math:`N[h](\\xi)` relative to the flat bed (default 1)."""
        return np.ones(np.shape(xi), dtype=np.result_type(h_xi, float))

    def takeoff_coefficients(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile
    ) -> tuple[np.ndarray | float, np.ndarray | float]:
        """:math:`(n_0, n_1)` with :math:`\\delta N = n_0\\,\\delta h(\\xi) + n_1\\,\\delta h'(\\xi)` (default 0)."""
        return 0.0, 0.0

    def landing_coefficients(self, xi: np.ndarray, landing: np.ndarray, profile: Profile) -> LandingCoefficients:
        """The response :math:`\\delta T` of the (mean) landing point; see :class:`LandingCoefficients`."""
        raise NotImplementedError(f"{type(self).__name__} must implement landing_coefficients")

    def hop_characteristic(self, kappa: np.ndarray | float, hop: np.ndarray | float) -> tuple[np.ndarray, np.ndarray]:
        """:math:`\\chi(\\kappa, L) = E[e^{-i\\kappa\\ell}]` and :math:`\\partial\\chi/\\partial L` for mean hop ``L``.

        ``kappa`` and ``hop`` broadcast. The default is the deterministic hop
        :math:`\\ell = L`.
        """
        chi = np.exp(-1j * np.asarray(kappa) * np.asarray(hop))
        return chi, -1j * np.asarray(kappa) * chi

    def landing_sensitivity(self, xi, landing, profile, dh_xi, dh_landing):
        """:meth:`SaltationModel.landing_sensitivity` from :meth:`landing_coefficients` (no slope terms)."""
        co = self.landing_coefficients(xi, landing, profile)
        if np.any(co.a1) or np.any(co.b1):
            raise TypeError(
                f"the {self.label} law's landing depends on slopes (landing_coefficients has a1 or b1) but "
                f"{type(self).__qualname__}.implements does not declare 'slope_landing': add it "
                "(check_law names what a law's declaration misses)"
            )
        a, b = np.asarray(co.a), np.asarray(co.b)
        if np.ndim(dh_xi) > np.ndim(a):
            a, b = a[..., None], b[..., None]
        return a * dh_xi + b * dh_landing

    def creep_flux(self, h: np.ndarray, h_x: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The nonlinear creep flux :math:`q_{nl}(h, h_x)` and its partial derivatives.

        Returns ``(q, dq/dh, dq/dh_x)`` at each point (arrays broadcasting to
        ``h``). The creep flux of the law is the linear one of
        :meth:`~SaltationModel.creep_symbol` plus ``q``, so that

        .. math:: h_t = \\mathcal{C}[h] - \\partial_x q_{nl}(h, h_x) + \\text{saltation},

        with :math:`\\mathcal{C}` the creep symbol's operator. A law with a flux
        declares ``"creep_flux"`` in ``implements`` and overrides this method; it must accept
        complex ``h`` and ``h_x`` (the weakly nonlinear engine evaluates it off the
        real axis), so write it with analytic functions. Its linearisation at the
        flat bed, if any, enters :meth:`linear_symbol` automatically
        (:meth:`creep_flux_symbol`). The default is no flux.
        """
        zero = np.zeros(np.broadcast(np.asarray(h), np.asarray(h_x)).shape, dtype=np.result_type(h, h_x, float))
        return zero, zero, zero

    def creep_flux_symbol(self, k: np.ndarray) -> np.ndarray:
        """Symbol of the flux linearised at the flat bed: :math:`-ik(q_h + ikq_p)`, :math:`q_{h}, q_{p}` at (0, 0).

        The flux acts along the wind (x) only, so the symbol does not depend on
        a transverse wave number. Zero without a flux.
        """
        k = np.asarray(k, dtype=float)
        if not self.nonlinear_creep:
            return np.zeros(k.shape, dtype=complex)
        _q, q_h, q_p = (complex(np.asarray(v).reshape(-1)[0]) for v in self.creep_flux(np.zeros(1), np.zeros(1)))
        return -1j * k * (q_h + 1j * k * q_p)

    def linear_symbol(self, k: np.ndarray, ky: np.ndarray | float = 0.0) -> np.ndarray:
        """Creep symbol, the creep flux's linearisation and J times the saltation symbol [KBH eq. 12]."""
        out = super().linear_symbol(k, ky)
        return out + self.creep_flux_symbol(k) if self.nonlinear_creep else out

    def creep_flux_grid(
        self, coefficients: np.ndarray, length: float, n_points: int
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``(h_x, q, dq/dh, dq/dh_x)`` on ``n_points`` equispaced points of one period (real state)."""
        self._first_use()
        c = np.asarray(coefficients, dtype=complex)
        kappa = wavenumbers(c.shape[-1], length)
        h = to_grid(c, n_points)
        h_x = to_grid(1j * kappa * c, n_points)
        q, q_h, q_p = (np.broadcast_to(v, h.shape) for v in self.creep_flux(h, h_x))
        return h_x, q, q_h, q_p

    def creep_flux_coefficients(self, coefficients: np.ndarray, length: float, n_quad: int | None = None) -> np.ndarray:
        """Fourier coefficients of :math:`-\\partial_x q_{nl}(h, h_x)`, pseudo-spectrally (zero without a flux).

        ``h`` and ``h_x`` are exact on the grid of ``n_quad`` points (default the
        law's quadrature grid, at least 4 points per retained mode); ``q`` is
        evaluated there and transformed back, and :math:`\\partial_x` is exact in
        Fourier space. The trapezoid rule on N points returns the Fourier
        coefficient m of the smooth periodic function :math:`q(h(x), h_x(x))`
        plus its aliases at :math:`m \\pm N, m \\pm 2N, \\ldots` and nothing else,
        so the result is exact up to aliasing: exact for a polynomial flux of
        degree :math:`p` when :math:`N \\ge (p + 1) M` (cubic on the default grid,
        the 3/2-rule generalised), and for an analytic flux the aliases decay
        like the flux's own spectrum beyond :math:`N - M \\ge 3M`, i.e.
        spectrally.
        """
        c = np.asarray(coefficients, dtype=complex)
        n_modes = c.shape[-1]
        if not self.nonlinear_creep:
            return np.zeros(n_modes, dtype=complex)
        n = quadrature_size(n_modes) if n_quad is None else int(n_quad)
        _h_x, q, _q_h, _q_p = self.creep_flux_grid(c, length, n)
        return -1j * wavenumbers(n_modes, length) * from_grid(q, n_modes)

    def creep_stiffness(self, coefficients: np.ndarray, length: float, n_quad: int | None = None) -> float:
        """Largest excess diffusivity :math:`\\max(0, -\\partial q_{nl}/\\partial h_x)` of the flux on this bed.

        The flux's part of the Jacobian is a diffusion with this coefficient at
        most (units of D); an exponential integrator that treats the flux
        explicitly moves that much diffusion into its exact linear part to stay
        stable at the high modes (:class:`~saltation.simulation.SpectralETDRK4`).
        0 without a flux.
        """
        if not self.nonlinear_creep:
            return 0.0
        c = np.asarray(coefficients, dtype=complex)
        n = quadrature_size(c.shape[-1]) if n_quad is None else int(n_quad)
        _h_x, _q, _q_h, q_p = self.creep_flux_grid(c, length, n)
        return max(0.0, float(np.max(-q_p)))

    def creep_flux_sum(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile, kappa: np.ndarray | float
    ) -> np.ndarray:
        """:math:`-i\\kappa (1/N_q)\\sum_j e^{-i\\kappa\\xi_j} q_{nl}(h_j, h'_j)` along axis 0, any profile.

        The flux's part of the Fourier coefficient at ``kappa`` on the takeoff
        grid ``xi`` (axis 0), like :meth:`saltation_sum`; the weakly nonlinear
        engine calls both with complex profiles.
        """
        if not self.nonlinear_creep:
            return np.zeros(np.shape(h_xi)[1:], dtype=complex)
        self._first_use()
        q, _q_h, _q_p = self.creep_flux(h_xi, profile(xi, 1))
        return -1j * kappa * np.mean(np.exp(-1j * kappa * xi) * q, axis=0)

    # ------------------------------------------------------------ derived
    def flat_bed_coefficients(self) -> tuple[float, LandingCoefficients, tuple[float, float]]:
        """Mean hop, landing and takeoff coefficients on the flat bed h = 0."""
        self._first_use()
        profile = PeriodicProfile(np.zeros(2, dtype=complex), 2.0 * np.pi)
        xi = np.zeros(1)
        h = np.zeros(1)
        landing = self.landing_points(xi, h, profile)
        co = self.landing_coefficients(xi, landing, profile)
        n0, n1 = self.takeoff_coefficients(xi, h, profile)
        flat = LandingCoefficients(*(float(np.broadcast_to(v, (1,))[0]) for v in (co.a, co.a1, co.b, co.b1)))
        n = (float(np.broadcast_to(n0, (1,))[0]), float(np.broadcast_to(n1, (1,))[0]))
        return float(landing[0]), flat, n

    def saltation_symbol(self, k: np.ndarray) -> np.ndarray:
        """Linearised saltation per unit J, derived from the flat-bed coefficients.

        .. math:: S(k) = \\chi_L(k, L_0)\\left[a + ika_1 + (b + ikb_1)e^{ikL_0}\\right]
           + (n_0 + ikn_1)\\left[\\chi(k, L_0) - 1\\right]

        (NO: :math:`-ike^{-ik}`, [KBH eq. 13]); :func:`check_law` checks it
        against the Fréchet derivative of :meth:`rhs`.
        """
        k = np.asarray(k, dtype=float)
        hop, co, (n0, n1) = self.flat_bed_coefficients()
        chi, chi_l = self.hop_characteristic(k, hop)
        out = chi_l * ((co.a + 1j * k * co.a1) + (co.b + 1j * k * co.b1) * np.exp(1j * k * hop))
        return out + (n0 + 1j * k * n1) * (chi - 1.0)

    def unstable_wavenumber_bound(self) -> float:
        """A wave number above which no mode grows: from :math:`\\sup_k \\mathrm{Re}\\,S(k)/k` sampled.

        Creep gives :math:`-k^2`, saltation :math:`J\\,\\mathrm{Re}\\,S(k) \\le J c k`,
        so no mode grows beyond :math:`Jc`; ``c`` is the sampled supremum with a
        25 % margin (the symbols of the registered laws are bounded by a multiple of k).
        """
        k = np.linspace(1e-3, BOUND_SAMPLE_KMAX, 20001)
        creep = np.asarray(self.creep_symbol(k) + self.creep_flux_symbol(k)).real / -(k**2)
        c = float(np.max(np.asarray(self.saltation_symbol(k)).real / k))
        return max(1.25 * self.J * max(c, 1.0) / max(float(creep.min()), 1e-3), 2.0 * np.pi) + 2.0 * np.pi

    def saltation_sum(
        self, xi: np.ndarray, h_xi: np.ndarray, profile: Profile, kappa: np.ndarray | float
    ) -> np.ndarray:
        """:math:`(J/N_q)\\sum_j N_j e^{-i\\kappa\\xi_j}[\\chi(\\kappa, L_j) - 1]` along axis 0, any profile.

        ``xi`` and ``h_xi`` share their shape (takeoff points along axis 0);
        ``kappa`` broadcasts against them. The weakly nonlinear engine calls this
        with complex profiles.
        """
        self._first_use()
        landing = self.landing_points(xi, h_xi, profile)
        rate = self.takeoff_rate(xi, h_xi, profile)
        chi, _ = self.hop_characteristic(kappa, landing - xi)
        return self.J * np.mean(rate * np.exp(-1j * kappa * xi) * (chi - 1.0), axis=0)

    def gain_coefficients(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None, *, nufft_eps: float = 0.0
    ) -> np.ndarray:
        """Fourier coefficients of the gain :math:`J\\,N\\,d\\xi/dx` (pushforward of the takeoff rate).

        A deterministic landing map pushes the takeoff grid forward by a NUFFT
        (``weighted_landing_density``). A hop-length
        distribution is pushed forward in expectation, exactly in the
        distribution: :math:`\\hat g_m = (J/N_q)\\sum_j N_j e^{-i\\kappa_m\\xi_j}\\chi(\\kappa_m, L_j)`
        with the characteristic function :math:`\\chi` (no sampling of hops, no
        grid in :math:`\\ell`). The only discretisation is the trapezoid rule in the
        takeoff point :math:`\\xi` of a periodic analytic integrand, which converges
        geometrically: benchmarks/bench_laws.py finds the gamma-hops gain at 2, 3 and 4
        takeoff points per mode 2e-14, 2e-16 and 1e-16 from that at 8. Because
        :math:`\\chi(\\kappa, L)` does not factor into a phase, the sum is a dense
        (points x modes) product: 6.9x, 4x and 14x the NO law's NUFFT right-hand side at
        32, 64 and 128 modes (same benchmark). ``nufft_eps`` > 0 is the accuracy asked of the NUFFT.
        """
        if self.pushforward:
            return SaltationModel.gain_coefficients(self, coefficients, length, n_quad, nufft_eps=nufft_eps)
        c = np.asarray(coefficients, dtype=complex)
        n_modes = c.shape[-1]
        xi, landing, profile = self.landing_map(c, length, n_quad)
        h_xi = to_grid(c, xi.size)
        rate = None if self.uniform_takeoff else self.takeoff_rate(xi, h_xi, profile)
        if self.deterministic:
            w = np.ones(xi.size) if rate is None else rate
            out = weighted_landing_density(landing, w, n_modes, length, nufft_eps)
        else:
            kappa = wavenumbers(n_modes, length)
            chi, _ = self.hop_characteristic(kappa[None, :], (landing - xi)[:, None])
            # e^{-i kappa_m xi_j} = e^{-2 pi i mj/N} on the takeoff grid: the N roots of unity,
            # gathered at mj mod N (one exponential per point, not per point and mode).
            n = xi.size
            roots = np.exp(-2j * np.pi * np.arange(n) / n)
            phases = roots[np.multiply.outer(np.arange(n), np.arange(n_modes)) % n]
            w = np.ones(xi.size) if rate is None else rate
            out = w @ (phases * chi) / xi.size
        if rate is None:
            out[0] = 1.0
        return self.J * out

    def loss_coefficients(self, coefficients: np.ndarray, length: float, n_quad: int | None = None) -> np.ndarray:
        """Fourier coefficients of the takeoff :math:`J N[h](x)` (``J`` at m = 0 for uniform takeoff)."""
        c = np.asarray(coefficients, dtype=complex)
        n_modes = c.shape[-1]
        out = np.zeros(n_modes, dtype=complex)
        if self.uniform_takeoff:
            out[0] = self.J
            return out
        xi, _landing, profile = self.landing_map(c, length, n_quad)
        rate = self.takeoff_rate(xi, to_grid(c, xi.size), profile)
        return self.J * np.fft.fft(rate)[:n_modes] / xi.size

    def rhs(
        self, coefficients: np.ndarray, length: float, n_quad: int | None = None, *, nufft_eps: float = 0.0
    ) -> np.ndarray:
        """:math:`\\partial_t\\hat h_m`: creep (symbol, flux) plus gain minus takeoff; the m = 0 entry is exactly 0."""
        if self.pushforward:
            # the gain's m = 0 entry is exactly J, the takeoff's: SaltationModel's subtraction leaves exactly 0
            return SaltationModel.rhs(self, coefficients, length, n_quad, nufft_eps=nufft_eps)
        c = np.asarray(coefficients, dtype=complex)
        creep, _ = self._symbols(c.shape[-1], length)
        gain = call_with_nufft_eps(self.gain_coefficients, c, length, n_quad, nufft_eps=nufft_eps)
        loss = self.loss_coefficients(c, length, n_quad)
        out = creep * c + gain - loss
        if self.nonlinear_creep:
            out += self.creep_flux_coefficients(c, length, n_quad)
        out[0] = 0.0  # both sums equal J times the mean takeoff rate: mass is conserved exactly
        return out

    @property
    def paper_scheme_refusal(self) -> str | None:
        """Why the paper's FTCS scheme cannot run this law, or None if it can.

        That scheme [KBH Sec. V] has a uniform takeoff, one landing point per
        grain and the creep :math:`h_{xx}` built in; a law with a takeoff rate, a
        hop distribution or another creep needs the spectral scheme.
        """
        reasons = []
        if not self.uniform_takeoff:
            reasons.append("a non-uniform takeoff rate")
        if not self.deterministic:
            reasons.append("a hop-length distribution")
        if "creep_symbol" in self.implements:
            reasons.append("a creep law other than h_xx")
        if self.nonlinear_creep:
            reasons.append("a nonlinear creep flux")
        if not reasons:
            return None
        return (
            f"the paper's FTCS scheme cannot run the {self.label} law ({', '.join(reasons)}: the scheme has "
            "uniform takeoff, one landing point and h_xx creep built in); use the spectral method (`method`)"
        )

    def paper_takeoff_rule(self, h: np.ndarray, dx: float, length: float) -> tuple[np.ndarray, np.ndarray | float]:
        """The site rule of the paper's scheme: this law's landing points, or an explicit refusal."""
        refusal = self.paper_scheme_refusal
        if refusal is not None:
            raise LawNotSupportedError(refusal)
        base = getattr(super(), "paper_takeoff_rule", None)
        if base is None:  # pragma: no cover - the scheme asks for the rule only where the base class has it
            raise SaltationError(self.paper_scheme_refusal or "the paper's scheme has no site rule")
        return base(h, dx, length)
