"""``check_law``: numerical verification of a saltation law, to run on every new law."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._fourier import PeriodicProfile, wavenumbers
from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..limits import check_count, check_domain
from ._base import SaltationModel
from ._law import SaltationLaw
from ._parts import LAW_PARTS

__all__ = ["LawCheck", "check_law"]

#: Default tolerance of the symbol check (relative to max |L(k)|).
SYMBOL_TOL = 1e-8
#: Default tolerance of the sensitivity check (relative, fourth-order central differences with step 1e-4).
SENSITIVITY_TOL = 1e-6
#: Default tolerance of mass conservation (absolute, on d/dt of the mean).
MASS_TOL = 1e-12
#: Slope added to the test bed's h' (heights unchanged) to find out whether a landing rule reads h'.
SLOPE_PROBE = 1e-3
#: A landing point that moves by more than this per unit of probe slope (relative to the hop) reads h':
#: an implicit landing solve's own tolerance moves it by 5.5e-9 (shadowing at 5 degrees: the slopes of
#: cot(theta) h are 11 times the bed's), a law with a slope term s by s.
SLOPE_TOL = 1e-6
#: An undeclared part may not change anything else by more than this (relative): the takeoff rate, the
#: hop characteristic, the creep symbol (each exact for a law without the part).
DECLARATION_TOL = 1e-8


@dataclass(frozen=True)
class LawCheck(NetCDFResult):
    """Result of :func:`check_law`: each error beside its tolerance, and whether all pass."""

    law: str
    symbol_error: float
    sensitivity_error: float
    mass_error: float
    tolerances: dict[str, float] = field(default_factory=dict)
    #: Where the law's declaration (:attr:`SaltationLaw.implements`) and its methods disagree, each naming the part.
    declaration_errors: tuple[str, ...] = ()

    @property
    def passed(self) -> bool:
        return (
            self.symbol_error <= self.tolerances["symbol"]
            and self.sensitivity_error <= self.tolerances["sensitivity"]
            and self.mass_error <= self.tolerances["mass"]
            and not self.declaration_errors
        )

    @property
    def status(self) -> Outcome:
        return Outcome.PASSED if self.passed else Outcome.FAILED

    def to_dataset(self):
        """The errors and their tolerances as a CF :class:`xarray.Dataset` of scalars."""
        record = dict(self.to_dict())
        record["declaration_errors"] = "; ".join(self.declaration_errors)  # an attribute: text
        for key, tol in self.tolerances.items():
            record[f"{key}_tolerance"] = tol
        metadata = {
            "symbol_error": ("linear symbol against the Frechet derivative of the rhs (relative)", "1"),
            "sensitivity_error": ("sensitivities against central differences (relative)", "1"),
            "mass_error": ("d/dt of the mean height at a random bed (units of L0/b D/L0^2)", "1"),
        }
        metadata.update({f"{k}_tolerance": (f"tolerance of the {k} check", "1") for k in self.tolerances})
        return scalar_dataset(
            record,
            metadata,
            command="saltation.models.check_law",
            kind="check",
            status=self.status,
            message=self.message,
        )

    @property
    def message(self) -> str:
        verdict = "passes" if self.passed else "FAILS"
        return (
            f"{self.law} {verdict}: symbol vs Frechet derivative {self.symbol_error:.1e} "
            f"(tol {self.tolerances['symbol']:.0e}), landing/takeoff/creep-flux sensitivities vs central differences "
            f"{self.sensitivity_error:.1e} (tol {self.tolerances['sensitivity']:.0e}), mass "
            f"{self.mass_error:.1e} (tol {self.tolerances['mass']:.0e})"
            + (f"; its declaration (implements) does not match: {'; '.join(self.declaration_errors)}"
               if self.declaration_errors else "")
        )  # fmt: skip

    def to_dict(self) -> dict[str, Any]:
        return plain({
            "law": self.law,
            "model": self.law,
            **status_fields(self.status, self.message),
            "passed": self.passed,
            "symbol_error": self.symbol_error,
            "sensitivity_error": self.sensitivity_error,
            "mass_error": self.mass_error,
            "tolerances": dict(self.tolerances),
            "declaration_errors": list(self.declaration_errors),
        })  # fmt: skip


def _test_profile(length: float, n_modes: int, amplitude: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    c = np.zeros(n_modes, complex)
    m = np.arange(1, n_modes)
    c[1:] = amplitude * (rng.standard_normal(n_modes - 1) + 1j * rng.standard_normal(n_modes - 1)) / m**3
    return c


def check_law(
    law: str | type[SaltationModel] | SaltationModel,
    *,
    J: float | None = None,
    k: float = 4.5,
    n_modes: int = 12,
    amplitude: float = 0.05,
    seed: int = 0,
    symbol_tol: float = SYMBOL_TOL,
    sensitivity_tol: float = SENSITIVITY_TOL,
    mass_tol: float = MASS_TOL,
) -> LawCheck:
    """Verify a law numerically: symbol, sensitivities, mass.

    * **Symbol**: the Fréchet derivative of :meth:`~SaltationModel.rhs` at the
      flat bed, along each Fourier mode of a domain of wave number ``k``, by
      complex-step differentiation where the law accepts complex profiles and by
      a fourth-order central difference otherwise, against
      :meth:`~SaltationModel.linear_symbol` (relative to its largest value).
    * **Sensitivities** (for a :class:`SaltationLaw`): the landing and takeoff
      coefficients at a random smooth bed against central differences of
      :meth:`landing_points` and :meth:`takeoff_rate` along random directions,
      and for a law with a nonlinear creep flux its partial derivatives
      :math:`\\partial q/\\partial h`, :math:`\\partial q/\\partial h_x` at random heights and
      slopes in :math:`[-1/2, 1/2]` against central differences of
      :meth:`~SaltationLaw.creep_flux`.
    * **Mass**: the mean of :meth:`rhs` at that bed.
    * **Declaration** (for a :class:`SaltationLaw`): every part it implements
      beyond the Nishimori–Ouchi law is declared in
      :attr:`~SaltationLaw.implements`, and every declared part is implemented
      (``LAW_PARTS``). Numerically: the landing points
      with the bed's slopes changed by :data:`SLOPE_PROBE` and its heights kept
      (a landing rule that reads h' needs ``"slope_landing"``, as do slope
      terms in its landing coefficients), the takeoff rate against 1, the hop
      characteristic against :math:`e^{-i\\kappa L}`, the creep symbol against
      :math:`-k^2` and the creep flux against 0; a declared part whose method is
      the base class's is not implemented. Each mismatch is named in
      ``declaration_errors``.

    Parameters
    ----------
    law : SaltationModel, law name or class
        The law at its flux J, or a law of :data:`saltation.LAWS` by name (or class) at ``J``.
    J : float, optional
        Flux: required with a law's name or class, replaces an instance's J.
    k : float
        Fundamental wave number of the test domain (1/L0).
    n_modes, amplitude, seed :
        Size (3 to :data:`~saltation.limits.CHECK_MODES_MAX`: the symbol check takes one
        :meth:`rhs` per mode), amplitude (L0/b) and seed of the random test bed.
    symbol_tol, sensitivity_tol, mass_tol : float
        The tolerances of the verdict, each > 0.
    """
    from ._lookup import model_at

    if not isinstance(law, SaltationModel) and not isinstance(law, str | type):
        raise TypeError(f"law must be a law's name, class or a SaltationModel instance, got {type(law).__name__}")
    try:
        law = model_at(law, J)
    except (TypeError, ValueError) as exc:  # the message names this function's argument, law
        raise type(exc)(str(exc).replace("model", "law")) from None
    k = check_domain("k", k)
    n_modes = check_count("n_modes", n_modes, domain="check_modes")
    amplitude = check_domain("amplitude", amplitude)
    seed = check_integer("seed", seed, minimum=0)
    symbol_tol = check_positive("symbol_tol", symbol_tol)
    sensitivity_tol = check_positive("sensitivity_tol", sensitivity_tol)
    mass_tol = check_positive("mass_tol", mass_tol)
    length = 2.0 * np.pi / k
    kappa = wavenumbers(n_modes, length)
    lin = np.asarray(law.linear_symbol(kappa[1:]))
    symbol_err = _symbol_error(law, lin, kappa, length)
    # The bed's amplitude over the law's slope factor max |S(k)|/k, so that no landing map folds
    # (shadowing at 5 degrees has 1 + cot(theta) h' -> 0 on a bed 12 times gentler than NO's).
    slope_factor = 1.0 + float(np.max(np.abs(lin) / kappa[1:]))
    c = _test_profile(length, n_modes, amplitude / slope_factor, seed)
    # Before the solvers' exact m = 0 clamp: the pushforward's mean against the takeoff's.
    loss = law.loss_coefficients(c, length)[0] if isinstance(law, SaltationLaw) else law.J
    mass = abs(complex(law.gain_coefficients(c, length)[0]) - loss)
    sens_err = 0.0
    declaration: tuple[str, ...] = ()
    if isinstance(law, SaltationLaw):
        declaration = tuple(declaration_errors(law, c, length, seed))
        sens_err = _sensitivity_error(law, c, length, seed)
    return LawCheck(
        law=law.name,
        symbol_error=float(symbol_err),
        sensitivity_error=float(sens_err),
        mass_error=float(mass),
        tolerances={"symbol": symbol_tol, "sensitivity": sensitivity_tol, "mass": mass_tol},
        declaration_errors=declaration,
    )


def _symbol_error(law: SaltationModel, lin: np.ndarray, kappa: np.ndarray, length: float) -> float:
    """Largest distance of the Fréchet derivative of ``rhs`` at the flat bed from ``lin``, relative to its largest.

    Per mode, (rhs(eps e_m) - rhs(-eps e_m)) / 2 eps to fourth order (real direction Re c_m). Step
    1e-4 / kappa_m: the perturbation's slope stays ~1e-4 whatever the mode, so the truncation
    (slope x law's slope factor)^4 stays below 1e-10 even for strongly slope-sensitive laws
    (shadowing at 5 degrees), and the round-off ~1e-16 kappa_m |f| / 1e-4 below 1e-10.
    """
    n_modes = kappa.size
    symbol_err = 0.0
    scale = float(np.max(np.abs(lin)))
    for m in range(1, n_modes):
        eps = 1e-4 / kappa[m]

        def f(t: float, m: int = m) -> complex:
            c = np.zeros(n_modes, complex)
            c[m] = t
            return complex(law.rhs(c, length)[m])

        d = (8 * (f(eps) - f(-eps)) - (f(2 * eps) - f(-2 * eps))) / (12 * eps)
        symbol_err = max(symbol_err, abs(d - lin[m - 1]) / scale)
    return symbol_err


class _TiltedProfile:
    """A profile whose heights are the bed's and whose slopes are the bed's plus ``tilt`` (a probe, not a bed)."""

    def __init__(self, profile: PeriodicProfile, tilt: float) -> None:
        self._profile = profile
        self._tilt = tilt
        self.length = profile.length

    def __call__(self, x: np.ndarray, derivative: int = 0) -> np.ndarray:
        out = self._profile(x, derivative)
        return out + self._tilt if derivative == 1 else out


def declaration_errors(law: SaltationLaw, c: np.ndarray, length: float, seed: int = 0) -> list[str]:
    """Where ``law.implements`` and the law's methods disagree on the bed ``c``: one line per part, naming it."""
    cls = type(law)
    parts = law.implements
    out: list[str] = []

    def own(method: str) -> bool:
        return getattr(cls, method) is not getattr(SaltationLaw, method)

    def undeclared(part: str, how: str) -> None:
        out.append(f"{how}, but {cls.__qualname__}.implements does not declare {part!r} ({LAW_PARTS[part]})")

    def missing(part: str, method: str) -> None:
        out.append(f"{cls.__qualname__}.implements declares {part!r} but the law does not implement {method}")

    n = 4 * c.size
    xi = np.arange(n) * (length / n)
    prof = PeriodicProfile(c, length)
    h_xi = prof(xi)
    landing = np.asarray(law.landing_points(xi, h_xi, prof), dtype=float)
    hop = max(float(np.max(np.abs(landing - xi))), 1.0)
    # the slope: change h' alone and see whether the landing point moves; and the coefficients' slope terms
    tilted = np.asarray(law.landing_points(xi, h_xi, _TiltedProfile(prof, SLOPE_PROBE)), dtype=float)
    moved = float(np.max(np.abs(tilted - landing))) / (SLOPE_PROBE * hop)
    co = law.landing_coefficients(xi, landing, prof)
    slope_terms = float(max(np.max(np.abs(co.a1)), np.max(np.abs(co.b1))))
    if "slope_landing" not in parts:
        if moved > SLOPE_TOL:
            undeclared("slope_landing", f"its landing point moves by {moved:.2g} per unit slope when only h' changes")
        elif slope_terms > 0:
            undeclared("slope_landing", f"its landing coefficients have slope terms (max |a1|, |b1| {slope_terms:.2g})")
    elif moved <= SLOPE_TOL and slope_terms == 0:
        out.append(
            f"{cls.__qualname__}.implements declares 'slope_landing' but its landing point does not depend on h' "
            "(and its landing coefficients have no slope terms)"
        )
    # the takeoff rate
    rate = np.asarray(law.takeoff_rate(xi, h_xi, prof), dtype=float)
    off = float(np.max(np.abs(rate - 1.0)))
    if "takeoff_rate" not in parts and off > DECLARATION_TOL:
        undeclared("takeoff_rate", f"its takeoff rate differs from 1 on the test bed (by {off:.2g})")
    if "takeoff_rate" in parts and not own("takeoff_rate"):
        missing("takeoff_rate", "takeoff_rate")
    # the hop distribution
    kappa = wavenumbers(c.size, length)[1:]
    chi, _ = law.hop_characteristic(kappa[None, :], (landing - xi)[:, None])
    spread = float(np.max(np.abs(np.asarray(chi) - np.exp(-1j * kappa[None, :] * (landing - xi)[:, None]))))
    if "hop_distribution" not in parts and spread > DECLARATION_TOL:
        undeclared("hop_distribution", f"its hop characteristic is not that of one hop length (by {spread:.2g})")
    if "hop_distribution" in parts and not own("hop_characteristic"):
        missing("hop_distribution", "hop_characteristic")
    # the linear creep
    k = np.linspace(0.5, 20.0, 40)
    creep = np.asarray(law.creep_symbol(k))
    other = float(np.max(np.abs(creep + k**2) / (k**2)))
    if "creep_symbol" not in parts and other > DECLARATION_TOL:
        undeclared("creep_symbol", f"its creep symbol is not -k^2 (relative difference {other:.2g})")
    if "creep_symbol" in parts and not own("creep_symbol"):
        missing("creep_symbol", "creep_symbol")
    # the creep flux
    rng = np.random.default_rng(seed + 2)
    h, h_x = rng.uniform(-0.1, 0.1, (2, 16))
    flux = max(float(np.max(np.abs(np.asarray(v)))) for v in law.creep_flux(h, h_x))
    if "creep_flux" not in parts and own("creep_flux") and flux > 0:
        undeclared("creep_flux", f"it has a creep flux (max |q|, |dq| = {flux:.2g} at slopes <= 0.1)")
    if "creep_flux" in parts and not own("creep_flux"):
        missing("creep_flux", "creep_flux")
    return out


def _sensitivity_error(law: SaltationLaw, c: np.ndarray, length: float, seed: int) -> float:
    rng = np.random.default_rng(seed + 1)
    n_modes = c.size
    n = 4 * n_modes
    xi = np.arange(n) * (length / n)
    dc = np.zeros(n_modes, complex)
    dc[1:] = rng.standard_normal(n_modes - 1) + 1j * rng.standard_normal(n_modes - 1)
    dc[1:] /= np.arange(1, n_modes) ** 3
    prof = PeriodicProfile(c, length)
    dprof = PeriodicProfile(dc, length)
    landing = law.landing_points(xi, prof(xi), prof)
    co = law.landing_coefficients(xi, landing, prof)
    predicted = co.a * dprof(xi) + co.a1 * dprof(xi, 1) + co.b * dprof(landing) + co.b1 * dprof(landing, 1)
    n0, n1 = law.takeoff_coefficients(xi, prof(xi), prof)
    predicted_rate = n0 * dprof(xi) + n1 * dprof(xi, 1)
    h = 1e-4

    def at(t: float) -> tuple[np.ndarray, np.ndarray]:
        p = PeriodicProfile(c + t * dc, length)
        return law.landing_points(xi, p(xi), p), law.takeoff_rate(xi, p(xi), p)

    # fourth-order central differences
    (t1, n1p), (t_1, n_1), (t2, n2), (t_2, n_2) = at(h), at(-h), at(2 * h), at(-2 * h)
    fd_t = (8 * (t1 - t_1) - (t2 - t_2)) / (12 * h)
    fd_n = (8 * (n1p - n_1) - (n2 - n_2)) / (12 * h)
    scale = max(float(np.max(np.abs(fd_t))), 1.0)
    err = max(float(np.max(np.abs(fd_t - predicted))), float(np.max(np.abs(fd_n - predicted_rate)))) / scale
    if law.nonlinear_creep:
        err = max(err, _creep_flux_error(law, rng, h))
    return err


#: Heights and slopes (model units) at which check_law compares the creep flux's derivatives:
#: uniform in [-CREEP_CHECK_RANGE, CREEP_CHECK_RANGE], where the nonlinear part of a flux is O(1)
#: (the test bed's own slopes are too gentle to exercise it).
CREEP_CHECK_RANGE = 0.5


def _creep_flux_error(law: SaltationLaw, rng: np.random.Generator, step: float) -> float:
    """The creep flux's partial derivatives (dq/dh, dq/dh_x) against fourth-order central differences."""
    h, h_x = rng.uniform(-CREEP_CHECK_RANGE, CREEP_CHECK_RANGE, (2, 64))
    _q, q_h, q_p = law.creep_flux(h, h_x)

    def diff(f) -> np.ndarray:
        return (8 * (f(step) - f(-step)) - (f(2 * step) - f(-2 * step))) / (12 * step)

    fd_h = diff(lambda t: law.creep_flux(h + t, h_x)[0])
    fd_p = diff(lambda t: law.creep_flux(h, h_x + t)[0])
    scale = max(float(np.max(np.abs(fd_h))), float(np.max(np.abs(fd_p))), 1.0)
    return max(float(np.max(np.abs(fd_h - q_h))), float(np.max(np.abs(fd_p - q_p)))) / scale
