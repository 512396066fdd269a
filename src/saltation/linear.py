"""Linear stability of the flat bed [KBH Sec. III].

Everything here is computed from the model's linear symbol
:meth:`SaltationModel.linear_symbol`; no result of the paper is typed in.
A mode :math:`e^{i(kx + k_y y)}` grows as :math:`e^{(\\sigma - i\\omega)t}`, so it
travels with the phase velocity :math:`\\omega/k` (positive downwind).
"""

from __future__ import annotations

import dataclasses
import functools
import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from ._results import NetCDFResult, plain, scalar_dataset, status_fields
from ._status import Outcome
from ._validation import check_positive_array, check_real_array
from .limits import J_MAX, check_count, check_domain, check_memory, scan_memory
from .models import SaltationModel, get_model
from .models._lookup import model_at

__all__ = [
    "OnsetError",
    "NoOnsetError",
    "LongWaveOnsetError",
    "CriticalPoint",
    "UnstableBand",
    "LinearStability",
    "growth_rate",
    "frequency",
    "phase_velocity",
    "group_velocity",
    "neutral_flux",
    "critical_point",
    "unstable_bands",
    "linear_stability",
    "FastestMode",
    "fastest_mode",
    "fastest_mode_reversal",
]

#: Grid points used to scan for unstable bands before refining with root finders.
SCAN_POINTS = 2048
#: Absolute tolerance on wave numbers found by root finding and maximisation.
WAVENUMBER_XTOL = 1e-13
#: Least density of the scan for unstable bands, in points per pi of k.
SCAN_POINTS_PER_PI = 16
#: Lower end of wave-number scans (k = 0 is the neutral mean mode).
K_SCAN_MIN = 1e-6
#: A saltation symbol's real part counts as destabilising only above this many ulps of its modulus:
#: a law whose real part vanishes identically (slope ejection at alpha = 1) leaves rounding noise
#: of about one ulp, which would otherwise read as a neutral flux of ~1e16.
SALTATION_ROUNDING_ULPS = 16.0
#: Step of the Richardson extrapolation of the neutral flux to k -> 0 (a long-wave onset); J_n is even
#: in k, so the extrapolation from h and 2h is exact to O(h^4).
LONG_WAVE_STEP = 1e-3


class OnsetError(ValueError):
    """The flat bed has no critical point (k_c > 0, J_c) [KBH eq. 15]: a property of the law, not a failure.

    ``model`` and ``law_parameters`` name the law. The CLI prints the message
    as one line (exit 2) in the commands that need an onset; ``saltation
    linear`` reports it as its answer.
    """

    def __init__(self, message: str, model: str = "", law_parameters: dict[str, float] | None = None) -> None:
        super().__init__(message)
        self.model = model
        self.law_parameters = dict(law_parameters or {})

    def __reduce__(self):  # picklable with its attributes (a Dask worker sends it back)
        return type(self), (str(self), self.model, self.law_parameters)


class NoOnsetError(OnsetError):
    """The flat bed is stable at every flux J: saltation destabilises no wave number.

    Where the real part of the saltation symbol is <= 0 at every wave number up
    to the law's bound on growing modes at the largest flux
    (:meth:`SaltationModel.unstable_wavenumber_bound` at ``J_MAX``), creep alone
    decides and no J makes a mode grow. Also raised where the neutral curve's
    lowest flux lies beyond the flux range ``J <= J_MAX``.
    """


class LongWaveOnsetError(OnsetError):
    """The onset is long-wave: the neutral curve's infimum ``J_c`` is its limit at k -> 0.

    Above ``J_c`` the unstable band reaches down to k = 0 (a band ``0 < k <
    k_high``), and no finite critical wave number exists, so the weakly nonlinear
    theory about a finite k_c does not apply. ``J_c`` is the limit, extrapolated
    from the neutral flux at small k.
    """

    def __init__(
        self,
        message: str,
        model: str = "",
        law_parameters: dict[str, float] | None = None,
        J_c: float = float("nan"),
    ) -> None:
        super().__init__(message, model, law_parameters)
        self.J_c = float(J_c)

    def __reduce__(self):
        return type(self), (str(self), self.model, self.law_parameters, self.J_c)


def _shaped(values) -> np.ndarray:
    # A scalar wave number gives a numpy scalar, an array gives an array.
    values = np.asarray(values)
    return values[()] if values.ndim == 0 else values


def _model(model: str | type[SaltationModel] | SaltationModel) -> SaltationModel:
    # Critical values do not depend on J; any positive J gives the symbol's shape.
    return model if isinstance(model, SaltationModel) else get_model(model, J=1.0)


def _at_flux(model: str | type[SaltationModel] | SaltationModel, J: float | None) -> SaltationModel:
    # A model instance (at J if given), or a law's name or class at the flux J (required then).
    return model_at(model, J)


def growth_rate(
    model: str | type[SaltationModel] | SaltationModel,
    k: np.ndarray | float,
    ky: np.ndarray | float = 0.0,
    *,
    J: float | None = None,
) -> np.ndarray:
    """Linear growth rate :math:`\\sigma(k, k_y)` [KBH eqs. 13, 20].

    Parameters
    ----------
    model : SaltationModel, law name or class
        The model (its flux J is used), or a law of :data:`saltation.LAWS` by name at ``J``.
    k : float or array
        Wave number along the wind, in units of 1/L0, > 0.
    ky : float or array
        Transverse wave number (2D bed), in units of 1/L0.
    J : float, optional
        Flux: required with a law's name or class, replaces an instance's J.
        The other functions of the linear theory take ``model`` and ``J`` alike.
    """
    model = _at_flux(model, J)
    k = check_positive_array("k", k)
    ky = check_real_array("ky", ky)
    return _shaped(np.real(model.linear_symbol(k, ky)))


def frequency(
    model: str | type[SaltationModel] | SaltationModel, k: np.ndarray | float, *, J: float | None = None
) -> np.ndarray:
    """Linear frequency :math:`\\omega_k` [KBH eq. 14 and the symmetric form after it]."""
    model = _at_flux(model, J)
    k = check_positive_array("k", k)
    return _shaped(-np.imag(model.linear_symbol(k)))


def phase_velocity(
    model: str | type[SaltationModel] | SaltationModel, k: np.ndarray | float, *, J: float | None = None
) -> np.ndarray:
    """Phase velocity :math:`\\omega_k/k` in units of D/L0; negative means upwind [KBH Sec. III]."""
    model = _at_flux(model, J)
    k = check_positive_array("k", k)
    return _shaped(frequency(model, k) / k)


def group_velocity(
    model: str | type[SaltationModel] | SaltationModel, k: np.ndarray | float, *, J: float | None = None
) -> np.ndarray:
    """Group velocity :math:`d\\omega_k/dk` in units of D/L0 [KBH Sec. III].

    The derivative is taken numerically (adaptive finite differences), so it
    holds for any model's symbol.
    """
    # scipy loads on first use: ``import saltation`` stays quick (tests/test_startup.py).
    from scipy.differentiate import derivative

    model = _at_flux(model, J)
    k = check_positive_array("k", k)
    res = derivative(lambda kk: -np.imag(model.linear_symbol(kk)), k)
    return _shaped(np.asarray(res.df))


def neutral_flux(model: str | type[SaltationModel] | SaltationModel, k: np.ndarray | float) -> np.ndarray:
    """Flux :math:`J_n(k)` on the neutral curve :math:`\\sigma(k; J_n) = 0`.

    The symbol is creep plus J times saltation, so :math:`J_n = -\\mathrm{Re}\\,C(k) /
    \\mathrm{Re}\\,S(k)`; it is ``inf`` where saltation does not destabilise
    (:math:`\\mathrm{Re}\\,S \\le 0`, rounding noise of a real part that vanishes
    identically included).
    """
    m = _model(model)
    k = check_positive_array("k", k)
    return _neutral_flux(m, k)


def _symbol_parts(m: SaltationModel, k: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The J-independent part of the symbol (creep, and a creep flux's linearisation) and saltation per unit J."""
    salt = np.asarray(m.saltation_symbol(k))
    return np.asarray(m.linear_symbol(k)) - m.J * salt, salt


def _neutral_flux(m: SaltationModel, k: np.ndarray) -> np.ndarray:
    # neutral_flux without the check of k (the derivative's stencil stays at k > 0 by its step)
    creep_symbol, salt_symbol = _symbol_parts(m, k)
    creep, salt = np.real(creep_symbol), np.real(salt_symbol)
    grows = salt > SALTATION_ROUNDING_ULPS * np.finfo(float).eps * np.abs(salt_symbol)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(grows, -creep / np.where(grows, salt, 1.0), np.inf)


#: CF metadata of the linear results' scalars (the model's units; the long name states the scale).
LINEAR_METADATA: dict[str, tuple[str, str]] = {
    "k_c": ("critical wave number k_c (units of 1/L0)", "1"),
    "J_c": ("critical flux J_c", "1"),
    "wavelength_c": ("critical wavelength 2 pi / k_c (units of L0)", "1"),
    "frequency_c": ("frequency omega at the critical point (units of D/L0^2)", "1"),
    "phase_velocity_c": ("phase velocity at the critical point (units of D/L0)", "1"),
    "group_velocity_c": ("group velocity at the critical point (units of D/L0)", "1"),
    "k_low": ("lower edge of the unstable band (units of 1/L0)", "1"),
    "k_high": ("upper edge of the unstable band (units of 1/L0)", "1"),
    "k_max": ("wave number of the fastest-growing mode (units of 1/L0)", "1"),
    "sigma_max": ("growth rate of the fastest-growing mode (units of D/L0^2)", "1"),
}


@dataclass(frozen=True)
class CriticalPoint(NetCDFResult):
    """Onset of the ripple instability [KBH eqs. 15–17].

    Attributes
    ----------
    model : str
        Name of the saltation relation.
    k_c, J_c : float
        Critical wave number (1/L0) and flux.
    wavelength_c : float
        :math:`2\\pi/k_c`, in units of L0.
    frequency_c, phase_velocity_c, group_velocity_c : float
        :math:`\\omega`, :math:`\\omega/k` and :math:`d\\omega/dk` at the critical point.
    law_parameters : dict
        The law's parameters (empty for the paper's relations).
    """

    model: str
    k_c: float
    J_c: float
    wavelength_c: float
    frequency_c: float
    phase_velocity_c: float
    group_velocity_c: float
    law_parameters: dict[str, float] = field(default_factory=dict)

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"onset at k_c = {self.k_c:.10g}, J_c = {self.J_c:.10g} [KBH eqs. 15-17]"

    def to_dict(self) -> dict[str, Any]:
        return plain({**asdict(self), **status_fields(self.status, self.message)})

    def to_dataset(self):
        """The critical point as a CF :class:`xarray.Dataset` of scalars."""
        return scalar_dataset(
            self.to_dict(),
            LINEAR_METADATA,
            command="saltation.critical_point",
            kind="linear",
            status=self.status,
            message=self.message,
        )


def critical_point(
    model: str | type[SaltationModel] | SaltationModel,
    *,
    k_scan_max: float = 4.0 * np.pi,
    scan_points: int = SCAN_POINTS,
) -> CriticalPoint:
    """Critical point: minimum of the neutral curve, where σ = 0 and ∂σ/∂k = 0 [KBH eq. 15].

    Parameters
    ----------
    model : name, class or instance
        The saltation relation (an instance's J is ignored).
    k_scan_max : float
        Wave numbers up to this are scanned for the minimum of :func:`neutral_flux`;
        the scan goes on up to the law's bound on growing modes at the lowest
        neutral flux found (:meth:`SaltationModel.unstable_wavenumber_bound`), so
        the minimum is the neutral curve's, wherever it lies.
    scan_points : int
        Points of the coarse scan before root polishing.

    Raises
    ------
    NoOnsetError
        The flat bed is stable at every flux (the saltation symbol's real part
        is <= 0 at every wave number that could grow), or at every flux of the
        range ``J <= J_MAX``.
    LongWaveOnsetError
        The neutral curve's infimum is its limit at k -> 0 (``J_c`` attribute):
        above it the unstable band reaches k = 0, and there is no finite k_c.
    """
    m = _model(model)
    k_scan_max = check_domain("k_scan_max", k_scan_max, domain="k")
    scan_points = _scan_points(scan_points)
    try:
        # The critical point does not depend on J: one solve per law and parameters (every
        # weakly nonlinear prediction and every field-speed row asks for it again).
        cached = _critical_point_cached(m.with_flux(1.0), float(k_scan_max), int(scan_points))
    except TypeError:  # a model with unhashable fields: solved every time
        return _critical_point(m, k_scan_max, scan_points)
    return dataclasses.replace(cached, law_parameters=dict(cached.law_parameters))


@functools.lru_cache(maxsize=256)
def _critical_point_cached(m: SaltationModel, k_scan_max: float, scan_points: int) -> CriticalPoint:
    return _critical_point(m, k_scan_max, scan_points)


def _law_phrase(m: SaltationModel) -> str:
    """``the slope-ejection law (alpha = 1)``: the law and its parameters, for messages."""
    params = dict(m.parameter_values)
    values = ", ".join(f"{name} = {value:g}" for name, value in params.items())
    return f"the {m.name} law" + (f" ({values})" if values else "")


def _growth_bound(m: SaltationModel, J: float) -> float:
    """The law's wave number above which no mode grows at flux ``J`` (at most ``J_MAX``, the flux range)."""
    return float(m.with_flux(min(float(J), J_MAX)).unstable_wavenumber_bound())


def _scan_grid(k_top: float, scan_points: int) -> np.ndarray:
    """Wave numbers from K_SCAN_MIN to ``k_top``, at least SCAN_POINTS_PER_PI per pi (the bands recur ~2 pi)."""
    n = max(scan_points, int(np.ceil(SCAN_POINTS_PER_PI * k_top / np.pi)))
    check_memory(scan_memory(n), label="scan_points", value=n, what="the scan of the neutral curve")
    return np.linspace(K_SCAN_MIN, k_top, n)


def _critical_point(m: SaltationModel, k_scan_max: float, scan_points: int) -> CriticalPoint:
    from scipy import optimize
    from scipy.differentiate import derivative

    k = _scan_grid(k_scan_max, scan_points)
    creep = np.real(_symbol_parts(m, k)[0])
    if np.any(creep > 0):
        i = int(np.argmax(creep))
        raise ValueError(
            f"the flat bed of {_law_phrase(m)} is unstable at every flux J, J -> 0 included: its creep symbol "
            f"has a positive real part ({creep[i]:.3g} at k = {k[i]:.4g}), so no onset exists"
        )
    jn = _neutral_flux(m, k)
    if not np.any(np.isfinite(jn)):
        # Saltation may destabilise beyond the first scan: look up to the law's bound on growing
        # modes at the largest flux, beyond which no mode grows at any J <= J_MAX.
        far = max(k_scan_max, _growth_bound(m, J_MAX))
        k = _scan_grid(far, scan_points)
        jn = _neutral_flux(m, k)
        if not np.any(np.isfinite(jn)):
            raise NoOnsetError(
                f"the flat bed of {_law_phrase(m)} is stable at every flux J: the real part of its saltation "
                f"symbol is <= 0 at every wave number up to k = {far:.6g} (no mode grows above that at any "
                f"J <= {J_MAX:g}), so saltation destabilises no mode and there is no onset and no ripple",
                m.name,
                dict(m.parameter_values),
            )
    # The scan must reach the law's bound on growing modes at the lowest neutral flux found: beyond
    # it J_n exceeds that flux, so the minimum of the scan is the neutral curve's. (The bound at a
    # lower flux is lower, so one extension suffices.)
    top = _growth_bound(m, float(np.min(jn)))
    if top > k[-1]:
        k = _scan_grid(top, scan_points)
        jn = _neutral_flux(m, k)
    i = int(np.argmin(jn))
    if jn[i] > J_MAX:
        raise NoOnsetError(
            f"the flat bed of {_law_phrase(m)} is stable at every flux J <= {J_MAX:g} (the program's range): "
            f"its neutral curve's lowest flux is J = {jn[i]:.4g}, at k = {k[i]:.4g}",
            m.name,
            dict(m.parameter_values),
        )
    if i == k.size - 1:
        raise ValueError(
            f"the neutral curve of {_law_phrase(m)} still falls at k = {k[-1]:.6g}, the end of its scan "
            "(the law's unstable_wavenumber_bound is too low): give a larger k_scan_max"
        )
    if i == 0:
        # The lowest flux at the first scan point: below it, J_n is even and analytic in k. A finer,
        # geometric look below the second point tells a minimum at small k > 0 from an infimum at k -> 0.
        fine = np.geomspace(K_SCAN_MIN, k[1], 64)
        jf = _neutral_flux(m, fine)
        j = int(np.argmin(jf))
        if j == 0:
            h = LONG_WAVE_STEP
            j1, j2 = _neutral_flux(m, np.array([h, 2.0 * h]))
            J_c = float((4.0 * j1 - j2) / 3.0)  # Richardson: J_n = J_0 + J_2 k^2 + O(k^4)
            raise LongWaveOnsetError(
                f"the onset of {_law_phrase(m)} is long-wave: the neutral flux J_n(k) falls to its infimum "
                f"J_c = {J_c:.6g} as k -> 0, so above J_c every long wave grows (a band 0 < k < k_high) and "
                "there is no finite critical wave number k_c",
                m.name,
                dict(m.parameter_values),
                J_c,
            )
        lo, hi = fine[j - 1], fine[min(j + 1, fine.size - 1)]
    else:
        lo, hi = k[i - 1], k[i + 1]

    def slope(kk):
        # Steps of at most a quarter of k keep the stencil at k > 0 (J_n is not defined at k <= 0).
        x = np.atleast_1d(kk)
        return derivative(lambda xx: _neutral_flux(m, xx), x, initial_step=np.minimum(0.5, 0.25 * x)).df[0]

    try:
        k_c = optimize.brentq(slope, lo, hi, xtol=WAVENUMBER_XTOL, rtol=4 * np.finfo(float).eps)
    except ValueError:
        # No sign change of the slope across the bracket (a kink, or an edge of a band where J_n is
        # inf on one side): bounded minimisation of J_n itself.
        res = optimize.minimize_scalar(
            lambda kk: float(_neutral_flux(m, np.atleast_1d(kk))[0]),
            bounds=(lo, hi),
            method="bounded",
            options={"xatol": WAVENUMBER_XTOL},
        )
        k_c = float(res.x)
    J_c = float(_neutral_flux(m, np.atleast_1d(k_c))[0])
    mc = m.with_flux(J_c)
    return CriticalPoint(
        model=m.name,
        k_c=float(k_c),
        J_c=J_c,
        wavelength_c=float(2 * np.pi / k_c),
        frequency_c=float(np.ravel(frequency(mc, k_c))[0]),
        phase_velocity_c=float(np.ravel(phase_velocity(mc, k_c))[0]),
        group_velocity_c=float(np.ravel(group_velocity(mc, k_c))[0]),
        law_parameters=dict(m.parameter_values),
    )


@dataclass(frozen=True)
class UnstableBand(NetCDFResult):
    """An interval of growing wave numbers and its fastest mode."""

    k_low: float
    k_high: float
    k_max: float
    sigma_max: float

    @property
    def status(self) -> Outcome:
        return Outcome.COMPUTED

    @property
    def message(self) -> str:
        return f"modes grow for {self.k_low:.6g} < k < {self.k_high:.6g}, fastest at k = {self.k_max:.6g}"

    def to_dict(self) -> dict[str, Any]:
        return plain({**asdict(self), **status_fields(self.status, self.message)})

    def to_dataset(self):
        """The band as a CF :class:`xarray.Dataset` of scalars."""
        return scalar_dataset(
            self.to_dict(),
            LINEAR_METADATA,
            command="saltation.unstable_bands",
            kind="linear",
            status=self.status,
            message=self.message,
        )


def _scan_points(scan_points: object) -> int:
    """``scan_points`` checked against its domain and the memory the scan needs."""
    n = check_count("scan_points", scan_points)
    check_memory(scan_memory(n), label="scan_points", value=n, what="the scan of the linear symbol")
    return n


def unstable_bands(
    model: str | type[SaltationModel] | SaltationModel,
    *,
    J: float | None = None,
    k_max: float | None = None,
    scan_points: int = SCAN_POINTS,
) -> list[UnstableBand]:
    """All bands of k with σ(k; J) > 0, lowest first.

    Every local maximum of σ on a scan grid is refined by bounded maximisation,
    so a band narrower than the grid spacing (J just above J_c) is not missed;
    band edges are roots of σ found by Brent's method.

    Parameters
    ----------
    model : SaltationModel, law name or class
        The model at the flux of interest (a name or class at ``J``).
    J : float, optional
        Flux: required with a law's name or class, replaces an instance's J.
    k_max : float, optional
        Upper end of the scan; by default the model's bound above which no mode
        grows (:meth:`SaltationModel.unstable_wavenumber_bound`).
    scan_points : int
        Points of the coarse scan.
    """
    from scipy import optimize

    model = _at_flux(model, J)
    bound = model.unstable_wavenumber_bound()
    k_max = bound if k_max is None else check_domain("k_max", k_max, domain="k")
    scan_points = _scan_points(scan_points)
    # Above the model's bound no mode grows: the scan stops there, whatever k_max (a scan to
    # k_max = 1e6 would refine ~1e5 local maxima of a decaying sigma, none of them a band).
    k_top = min(k_max, bound)
    # The bands of both relations recur with period 2 pi in k up to k ~ J: keep
    # SCAN_POINTS_PER_PI points per pi so that no band falls between scan points.
    scan_points = max(scan_points, int(np.ceil(SCAN_POINTS_PER_PI * k_top / np.pi)))
    check_memory(scan_memory(scan_points), label="scan_points", value=scan_points, what="the scan for unstable bands")
    k = np.linspace(K_SCAN_MIN, k_top, scan_points)

    def sigma(kk):
        return float(np.real(model.linear_symbol(kk)))

    s = np.real(model.linear_symbol(k))
    peaks = [i for i in range(1, k.size - 1) if s[i] >= s[i - 1] and s[i] >= s[i + 1]]
    bands: list[UnstableBand] = []
    for i in peaks:
        res = optimize.minimize_scalar(
            lambda kk: -sigma(kk), bounds=(k[i - 1], k[i + 1]), method="bounded", options={"xatol": 1e-12}
        )
        k_top, s_top = float(res.x), -float(res.fun)
        if s_top <= 0 or (bands and bands[-1].k_high >= k_top):
            continue
        # Bracket the edges by the nearest scan points on either side of the refined
        # peak where sigma <= 0 (the peak may lie between scan points, in a band
        # that no scan point sees); below the first scan point, sigma(0) = 0.
        j = int(np.searchsorted(k, k_top))  # k[j-1] < k_top <= k[j]
        lo = j - 1
        while lo >= 0 and s[lo] > 0:
            lo -= 1
        hi = j
        while hi < k.size and s[hi] > 0:
            hi += 1
        lo_bracket = k[lo] if lo >= 0 else 0.0
        hi_bracket = k[hi] if hi < k.size else k_top
        if sigma(hi_bracket) > 0:
            raise ValueError(f"k_max = {k_max!r} lies inside an unstable band; give a larger k_max")
        k_low = optimize.brentq(sigma, lo_bracket, k_top, xtol=WAVENUMBER_XTOL) if lo_bracket > 0 else 0.0
        k_high = optimize.brentq(sigma, k_top, hi_bracket, xtol=WAVENUMBER_XTOL)
        bands.append(UnstableBand(k_low=k_low, k_high=k_high, k_max=k_top, sigma_max=s_top))
    return bands


#: The critical point's fields, null where the flat bed has no finite-wavelength onset.
_CRITICAL_FIELDS = ("k_c", "J_c", "wavelength_c", "frequency_c", "phase_velocity_c", "group_velocity_c")

#: Values of :attr:`LinearStability.onset`.
ONSET_KINDS = ("finite-wavelength", "long-wave", None)


def onset_fields(model: SaltationModel, error: OnsetError | None, critical: CriticalPoint | None) -> dict[str, Any]:
    """The critical point's fields with ``onset``: its kind, ``"long-wave"`` or None (no onset).

    A long-wave onset has ``k_c`` 0 (its limit) and ``J_c`` the limit of the
    neutral flux; no onset has every field null. ``onset_message`` says which.
    """
    if critical is not None:
        return {**critical.to_dict(), "onset": "finite-wavelength", "onset_message": critical.message}
    d: dict[str, Any] = {
        "model": model.name,
        "law_parameters": dict(model.parameter_values),
        **dict.fromkeys(_CRITICAL_FIELDS),
        "onset": None,
        "onset_message": str(error),
        **status_fields(Outcome.COMPUTED, str(error)),
    }
    if isinstance(error, LongWaveOnsetError):
        d.update(onset="long-wave", k_c=0.0, J_c=error.J_c)
    return d


@dataclass(frozen=True)
class LinearStability(NetCDFResult):
    """Linear stability of the flat bed at one flux.

    Attributes
    ----------
    model : str
        Name of the saltation relation.
    J : float
        Flux.
    critical : CriticalPoint or None
        The critical point of the relation; None where it has none (``onset``
        says why).
    bands : list of UnstableBand
        Unstable bands (empty below J_c).
    k_max, sigma_max : float
        Fastest-growing mode and its rate (over all bands); NaN if stable.
    phase_velocity, group_velocity : float
        At the fastest-growing mode; NaN if stable.
    onset : str or None
        ``"finite-wavelength"`` (a critical point), ``"long-wave"`` (the onset is
        at k -> 0, ``J_c`` its flux) or None (the flat bed is stable at every flux).
    onset_message : str
        The critical point's message, or why there is none.
    """

    model: str
    J: float
    critical: CriticalPoint | None
    bands: list[UnstableBand]
    k_max: float
    sigma_max: float
    phase_velocity: float
    group_velocity: float
    law_parameters: dict[str, float] = field(default_factory=dict)
    onset: str | None = "finite-wavelength"
    onset_message: str = ""
    long_wave_J_c: float = float("nan")

    @property
    def J_c(self) -> float | None:
        """The onset flux: the critical point's, the long-wave limit, or None without onset."""
        if self.critical is not None:
            return self.critical.J_c
        return self.long_wave_J_c if self.onset == "long-wave" else None

    @property
    def stable(self) -> bool:
        return not self.bands

    @property
    def status(self) -> Outcome:
        return Outcome.STABLE if self.stable else Outcome.UNSTABLE

    @property
    def message(self) -> str:
        if self.stable:
            if self.onset is None:
                return f"the flat bed is linearly stable at J = {self.J:g}: {self.onset_message}"
            return f"the flat bed is linearly stable at J = {self.J:g} (J_c = {self.J_c:.6g}, {self.onset} onset)"
        bands = ", ".join(f"{b.k_low:.6g} < k < {b.k_high:.6g}" for b in self.bands)
        return f"the flat bed is unstable at J = {self.J:g} for {bands}; fastest k = {self.k_max:.6g}"

    def to_dict(self) -> dict[str, Any]:
        if self.critical is not None:
            d = {**self.critical.to_dict(), "onset": "finite-wavelength", "onset_message": self.critical.message}
        else:
            d = {
                "model": self.model,
                **dict.fromkeys(_CRITICAL_FIELDS),
                "onset": self.onset,
                "onset_message": self.onset_message,
            }
            if self.onset == "long-wave":
                d.update(k_c=0.0, J_c=self.long_wave_J_c)
        d.update(
            law_parameters=dict(self.law_parameters),
            J=self.J,
            band=[[b.k_low, b.k_high] for b in self.bands],
            k_max=self.k_max,
            sigma_max=self.sigma_max,
            phase_velocity=self.phase_velocity,
            group_velocity=self.group_velocity,
        )
        d.update(status_fields(self.status, self.message))
        return plain(d)

    def to_dataset(self):
        """Linear stability as a CF :class:`xarray.Dataset`: scalars, and the band edges over ``band``."""
        import xarray as xr

        record = self.to_dict()
        # netCDF has no null: a missing critical value is NaN, a missing onset the string "none"
        record.update({key: float("nan") for key in _CRITICAL_FIELDS if record[key] is None})
        record["onset"] = record["onset"] or "none"
        ds = scalar_dataset(
            record,
            LINEAR_METADATA,
            command="saltation.linear_stability",
            kind="linear",
            status=self.status,
            message=self.message,
        )
        band = np.arange(len(self.bands))
        for name in ("k_low", "k_high"):
            long_name, units = LINEAR_METADATA[name]
            values = np.array([getattr(b, name) for b in self.bands], dtype=float)
            ds[f"band_{name}"] = xr.Variable("band", values, {"long_name": long_name, "units": units})
        ds = ds.assign_coords(band=("band", band, {"long_name": "index of the unstable band", "units": "1"}))
        return ds


def linear_stability(model: str | type[SaltationModel] | SaltationModel, *, J: float | None = None) -> LinearStability:
    """Bands, fastest mode and velocities of the flat bed at the model's flux (or at ``J`` for a law's name).

    A law without a critical point (stable at every flux, or a long-wave onset)
    has ``critical`` None and ``onset`` saying which; its bands are computed
    all the same.
    """
    model = _at_flux(model, J)
    bands = unstable_bands(model)
    crit: CriticalPoint | None
    try:
        crit, error = critical_point(model), None
    except OnsetError as exc:
        crit, error = None, exc
    if bands:
        best = max(bands, key=lambda b: b.sigma_max)
        k_top, s_top = best.k_max, best.sigma_max
        vp = float(np.ravel(phase_velocity(model, k_top))[0])
        vg = float(np.ravel(group_velocity(model, k_top))[0])
    else:
        k_top = s_top = vp = vg = float("nan")
    onset = onset_fields(model, error, crit)
    return LinearStability(
        model=model.name,
        J=model.J,
        critical=crit,
        bands=bands,
        k_max=k_top,
        sigma_max=s_top,
        phase_velocity=vp,
        group_velocity=vg,
        law_parameters=dict(model.parameter_values),
        onset=onset["onset"],
        onset_message=onset["onset_message"],
        long_wave_J_c=error.J_c if isinstance(error, LongWaveOnsetError) else float("nan"),
    )


@dataclass(frozen=True)
class FastestMode:
    """The fastest-growing mode of the flat bed, or none (``k`` None) where no mode grows.

    Attributes
    ----------
    k : float or None
        Its wave number (1/L0), over all unstable bands.
    sigma : float or None
        Its growth rate (D/L0^2).
    phase_velocity : float or None
        Its linear phase velocity [KBH eq. 14] (D/L0).
    status : Outcome
    message : str
    """

    k: float | None
    sigma: float | None
    phase_velocity: float | None
    status: Outcome
    message: str

    @property
    def found(self) -> bool:
        return self.k is not None

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {"k": self.k, "sigma": self.sigma, "phase_velocity": self.phase_velocity,
             **status_fields(self.status, self.message)}
        )  # fmt: skip


def fastest_mode(model: str | type[SaltationModel] | SaltationModel, *, J: float | None = None) -> FastestMode:
    """The fastest-growing mode of the flat bed (the unstable band's largest growth rate), or none below onset.

    Below onset no mode grows and there is no fastest one: ``k``, ``sigma`` and
    ``phase_velocity`` are None and the status says so (no stand-in such as
    the critical wave number, which is the fastest mode only at onset).
    """
    model = _at_flux(model, J)
    bands = unstable_bands(model)
    if not bands:
        return FastestMode(
            None,
            None,
            None,
            Outcome.NO_GROWING_MODE,
            f"the flat bed is linearly stable at J = {model.J:g}: no mode grows",
        )
    band = max(bands, key=lambda b: b.sigma_max)
    k = float(band.k_max)
    v = float(np.ravel(phase_velocity(model, k))[0])
    return FastestMode(
        k, float(band.sigma_max), v, Outcome.COMPUTED, f"fastest-growing mode k = {k:.10g}, linear v = {v:.6g}"
    )


def fastest_mode_reversal(
    family: Callable[[float], SaltationModel],
    values: Sequence[float],
    *,
    velocities: Sequence[float] | None = None,
    xtol: float = 1e-12,
) -> tuple[float, float] | None:
    """Where the linear phase velocity of the fastest-growing mode [KBH eq. 14] first changes sign in a parameter.

    Parameters
    ----------
    family : callable
        The model at a value of the parameter (a law parameter, or the flux).
    values : sequence of float
        A scan of the parameter, in the order to search; the reversal is located
        between the first two consecutive values whose velocities have opposite signs.
    velocities : sequence of float, optional
        The fastest mode's linear phase velocity at each value, where the caller has them
        (NaN where no mode grows).
    xtol : float
        Absolute tolerance of the reversal.

    Returns
    -------
    (value, error) or None
        The reversal and a bound on its error, or None where the velocity keeps its sign
        on the scan, or the flat bed turns stable inside the bracket (no fastest mode there).
    """
    # loaded on first use, as scipy: ``import saltation`` stays quick (tests/test_startup.py)
    from .continuation._crossing import crossing

    def v(x: float) -> float:
        fast = fastest_mode(family(x))
        if fast.phase_velocity is None:
            raise ArithmeticError(f"the flat bed is stable at {x:.6g}: no fastest-growing mode")
        return fast.phase_velocity

    xs = [float(x) for x in values]
    if velocities is None:
        velocities = [_velocity_or_nan(v, x) for x in xs]
    vs = [float(u) for u in velocities]
    if len(vs) != len(xs):
        raise ValueError(f"velocities must have one value per scan value ({len(xs)}), got {len(vs)}")
    for (x0, v0), (x1, v1) in itertools.pairwise(zip(xs, vs, strict=True)):
        if math.isfinite(v0) and math.isfinite(v1) and np.sign(v0) != np.sign(v1):
            try:
                found = crossing(v, x0, x1, xtol=xtol, fa=v0, fb=v1)
            except ArithmeticError:  # the flat bed turns stable inside the bracket: no linear reversal there
                return None
            return found.value, found.error
    return None


def _velocity_or_nan(v: Callable[[float], float], x: float) -> float:
    try:
        return v(x)
    except ArithmeticError:
        return math.nan
