"""The Eckhaus test by simulation: does a uniform train of ripples keep its crests?

A train of ``N`` identical travelling ripples of wave number ``k`` (the exact
ripple of :func:`~saltation.travelling.travelling_ripple`, so that the start is
a fixed point of the same discretisation) is seeded with random coefficients
of r.m.s. amplitude ``noise / sqrt 2`` in every mode and integrated. On the
periodic domain of ``N`` wavelengths a perturbation is a sum of Bloch modes
with the wave numbers ``mu_r = r k / N``: the Fourier modes ``j N +- r`` belong
to ``mu_r`` (:func:`sideband_norms`). While the sidebands are small they grow
at the leading Floquet–Bloch rate of their ``mu``; a sideband that grows until
it is as large as the ripple makes the local amplitude vanish somewhere: a
phase slip (:mod:`._slips`), after which the train has a new wave number.

The measurements:

* the crest count ``N(t)`` and the phase slips;
* the sideband growth rates before the first slip: the slope of
  ``log ||c_{mu_r}||`` of each sideband by least squares over the second half of
  the linear regime (until the sidebands reach :data:`LINEAR_FRACTION` of the
  ripple's amplitude); that of the sideband whose Bloch rate leads on the domain
  (:func:`domain_bloch_growth`) is compared with that rate, and the leading
  rate over the whole Brillouin zone is given beside it;
* the final wave number ``2 pi N(t_end) / length``, against the exact band of
  Bloch-stable ripples (:func:`~saltation.travelling.eckhaus_boundary`).
"""

from __future__ import annotations

import dataclasses
import functools
import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, build_dataset, law_fields, plain, status_fields
from .._status import Outcome
from .._validation import check_finite, check_integer, check_positive
from ..limits import check_memory
from ..models import SaltationModel, get_model
from ._bed import BedRun, run_bed, spread_ripple
from ._demodulation import DEFAULT_BAND, envelope, winding_number
from ._measures import LocalMeasures, local_measures
from ._slips import PhaseSlip, find_slips

if TYPE_CHECKING:
    import xarray as xr

    from ..simulation import SpectralOptions
    from ..travelling import TravellingRipple

__all__ = [
    "DEFAULT_NOISE",
    "DEFAULT_T_END",
    "DEFAULT_WAVELENGTHS",
    "DYNAMICS_CHANGE_TOL",
    "EckhausTest",
    "domain_bloch_growth",
    "dynamics_options",
    "eckhaus_memory",
    "eckhaus_test",
    "exact_band",
    "modes_per_wavelength_needed",
    "sideband_norms",
]

#: Ripples in the domain, last time and seeded noise of the test (the noise's r.m.s. is noise / sqrt 2).
DEFAULT_WAVELENGTHS = 128
DEFAULT_T_END = 2000.0
DEFAULT_NOISE = 1e-4
#: Fourier coefficients per wavelength: the ripple's harmonics up to 7 k. At J = 4.70 (NO) the leading
#: Bloch rates of the 8-mode and the 16-mode ripples agree to 3e-6 (k = 4.33 to 4.63).
DEFAULT_MODES_PER_WAVELENGTH = 8
#: Time between samples (L0^2/D): a slip is timed to within it, and the growth fit has its samples.
DEFAULT_SAMPLE_INTERVAL = 2.0
#: Step-size tolerance on the change per step (SpectralOptions.change_tol) of the dynamics runs. The
#: simulator's default (1e-2, enough to reach a steady ripple, which is exact at any step) integrates a
#: sideband's growth 22 % too slowly (NO, J = 4.70, k = 4.63, 128 wavelengths: 0.145 against Bloch's
#: 0.186); 1e-3 gives 0.1837 (1.3 %) at 1.5x the steps, 3e-4 0.1857 (0.2 %) at 2.2x.
DYNAMICS_CHANGE_TOL = 2e-4
#: The sidebands are linear until their norm reaches this fraction of the ripple's amplitude a1
#: (their quadratic interaction is then ~1e-3 of the linear growth).
LINEAR_FRACTION = 0.03
#: The growth fit uses the samples after this fraction of the linear regime (the other Bloch branches
#: of the same mu, which the noise seeds too, have decayed by then).
FIT_START = 0.5
#: Fewest samples in the growth fit.
MIN_FIT_SAMPLES = 4
#: Measured and Bloch growth rates are compared where Bloch's exceeds this (D/L0^2): slower growth
#: has too few e-folds before t_end to be measured against the noise's other components.
GROWTH_COMPARISON_FLOOR = 1e-3
#: The bed's highest mode, (modes_per_wavelength) k, must lie this far above the top of the highest
#: band of growing modes: a growing mode the domain drops is physics the run leaves out, and the
#: quadratic cascade of the top band reaches twice its wave number, damped beyond about 1.5 times.
#: Near onset (NO, J = 4.70, one band up to k = 4.70) that asks for 2 modes per wavelength, the
#: default 8 keeps harmonics to 7 k; at J = 50 eight bands grow, up to k = 48.9, and k = 4.5 needs 17.
RESOLUTION_MARGIN = 1.5
#: Copies of the samples (modes x samples, complex) the run and its measurements hold at once: the
#: samples, the envelope, the sideband powers and their norms (counted from the arrays).
SAMPLE_COPIES = 4.0


def dynamics_options(**overrides: Any) -> SpectralOptions:
    """The scheme options of the dynamics runs: the simulator's, with ``change_tol = DYNAMICS_CHANGE_TOL``."""
    from ..simulation import SpectralOptions

    return SpectralOptions(**{"change_tol": DYNAMICS_CHANGE_TOL, **overrides})


def _sideband_index(n_modes: int, wavelengths: int) -> np.ndarray:
    """Bloch class ``r`` (``mu = r k / N``, ``r = 0..N/2``) of each Fourier mode of the domain."""
    m = np.arange(n_modes) % wavelengths
    return np.minimum(m, wavelengths - m)


def sideband_norms(coefficients: np.ndarray, wavelengths: int) -> np.ndarray:
    """Norm of each Bloch component ``r = 1..N/2`` of coefficients (last axis the modes): shape (..., N // 2).

    The modes ``j N + r`` (and ``j N - r``, the conjugate family) of a domain of
    ``N`` wavelengths carry the Bloch wave number ``mu_r = r k / N``; ``r = 0`` is the ripple itself.
    """
    c = np.asarray(coefficients)
    r = _sideband_index(c.shape[-1], wavelengths)
    power = np.abs(c.reshape(-1, c.shape[-1])) ** 2
    out = np.zeros((power.shape[0], wavelengths // 2 + 1))
    for j in range(power.shape[0]):
        out[j] = np.bincount(r, weights=power[j], minlength=wavelengths // 2 + 1)
    return np.sqrt(out[:, 1:]).reshape(*c.shape[:-1], wavelengths // 2)


def domain_bloch_growth(ripple: TravellingRipple, wavelengths: int) -> np.ndarray:
    """Leading Floquet–Bloch growth rate at each ``mu_r = r k / N``, ``r = 1..N/2``: the domain's sidebands."""
    from ..travelling._bloch import bloch_matrices

    mu = ripple.k * np.arange(1, wavelengths // 2 + 1) / wavelengths
    return np.linalg.eigvals(bloch_matrices(ripple, mu)).real.max(axis=-1)


def modes_per_wavelength_needed(model: SaltationModel, k: float) -> int:
    """Fewest coefficients per wavelength that keep every growing mode of ``model`` in a bed at ``k``.

    The domain of ``N`` wavelengths holds the wave numbers ``m k / N`` below
    ``modes_per_wavelength * k``; every band of growing flat-bed modes
    (:func:`saltation.linear.unstable_bands`) must lie below that, with the margin
    :data:`RESOLUTION_MARGIN` for the cascade of the highest band.
    """
    from .. import linear as lin

    bands = lin.unstable_bands(model)
    if not bands:
        return DEFAULT_MODES_PER_WAVELENGTH
    top = max(band.k_high for band in bands)
    return max(4, math.ceil(RESOLUTION_MARGIN * top / k))


def eckhaus_memory(n_modes: int, n_samples: int) -> float:
    """Peak bytes of an Eckhaus test of ``n_modes`` coefficients kept at ``n_samples`` times: scheme and samples."""
    from ..limits import SPECTRAL_BYTES_PER_MODE

    return (SPECTRAL_BYTES_PER_MODE + 16.0 * SAMPLE_COPIES * float(n_samples)) * float(n_modes)


def _check_resolution(model: SaltationModel, k: float, per: int, label: str) -> None:
    """Refuse, before any work, a bed whose modes stop below the growing modes of ``model``."""
    from .. import linear as lin

    needed = modes_per_wavelength_needed(model, k)
    if per < needed:
        bands = lin.unstable_bands(model)
        top = max(band.k_high for band in bands)
        raise ValueError(
            f"{label} = {per} keeps wave numbers up to {per * k:.4g} ({per} k), but at J = {model.J:g} the "
            f"{model.name} law has {len(bands)} band(s) of growing modes up to k = {top:.4g}: this bed needs "
            f"{label} >= {needed} (far above onset, J_c = {lin.critical_point(model).J_c:.4g}); raise it or "
            "lower J"
        )


@functools.lru_cache(maxsize=32)
def _exact_band(model: SaltationModel) -> tuple[float, float]:
    from ..travelling import eckhaus_boundary

    edges = eckhaus_boundary(model)
    return float(edges.k_low), float(edges.k_high)


def exact_band(model: SaltationModel) -> tuple[float, float]:
    """The exact Eckhaus band of ``model`` (NaN, NaN where none), computed once per model."""
    try:
        return _exact_band(model)
    except TypeError:  # an unhashable law
        from ..travelling import eckhaus_boundary

        edges = eckhaus_boundary(model)
        return float(edges.k_low), float(edges.k_high)


@dataclass(frozen=True)
class EckhausTest(NetCDFResult):
    """Outcome of :func:`eckhaus_test`.

    Attributes
    ----------
    model : SaltationModel
    k : float
        Initial wave number (1/L0).
    wavelengths : int
        Ripples of the initial train, ``N``.
    length : float
        Period of the domain, ``N 2 pi / k`` (L0).
    n_modes : int
    noise : float
    seed : int
    band : (float, float)
        Exact band of Bloch-stable ripples (NaN, NaN where there is none).
    existence_band : (float, float)
        Band of growing flat-bed modes, where ripples exist.
    times, crests, sideband, a1 : arrays
        Samples: crest count, total sideband norm (every mode off the harmonics
        ``j N``) and the ripple's amplitude ``2 |c_N|``.
    slips : list of PhaseSlip
    measured_growth, measured_mu : float
        Growth rate before the first slip (D/L0^2) of the sideband whose Bloch rate leads on the
        domain, and its ``mu`` (1/L0).
    dominant_growth, dominant_mu, bloch_growth_dominant : float
        The same for the sideband largest at the end of the fit (the one the noise let lead), with
        Bloch's rate at its ``mu``.
    fit_window : (float, float)
        The times of the growth fit.
    bloch_growth, bloch_mu : float
        Leading Bloch growth rate over the domain's ``mu_r`` and where.
    bloch_growth_continuum, bloch_mu_continuum : float
        The same over the whole Brillouin zone (:func:`~saltation.travelling.bloch_stability`).
    run : BedRun
        The samples (for :meth:`measures`); not in :meth:`to_dict`.
    status : Outcome
    message : str
    """

    model: SaltationModel
    k: float
    wavelengths: int
    length: float
    n_modes: int
    noise: float
    seed: int
    band: tuple[float, float]
    existence_band: tuple[float, float]
    times: np.ndarray
    crests: np.ndarray
    sideband: np.ndarray
    a1: np.ndarray
    slips: list[PhaseSlip]
    measured_growth: float
    measured_mu: float
    dominant_growth: float
    dominant_mu: float
    bloch_growth_dominant: float
    fit_window: tuple[float, float]
    bloch_growth: float
    bloch_mu: float
    bloch_growth_continuum: float
    bloch_mu_continuum: float
    run: BedRun = field(repr=False)
    status: Outcome = Outcome.T_END
    message: str = ""

    def __post_init__(self) -> None:
        if not self.message:
            object.__setattr__(self, "message", self.status.message)

    @property
    def success(self) -> bool:
        return self.status.success

    @property
    def t_end(self) -> float:
        return float(self.times[-1])

    @property
    def slipped(self) -> bool:
        return bool(self.slips)

    @property
    def first_slip_time(self) -> float:
        return min((s.time for s in self.slips), default=math.nan)

    @property
    def k_final(self) -> float:
        return 2.0 * math.pi * int(self.crests[-1]) / self.length

    @property
    def inside_band(self) -> bool:
        """Whether the initial ``k`` lies inside the exact band."""
        return bool(self.band[0] < self.k < self.band[1])

    @property
    def k_final_in_band(self) -> bool:
        return bool(self.band[0] <= self.k_final <= self.band[1])

    @property
    def growth_error(self) -> float:
        """Relative difference of the measured and the domain's Bloch growth (NaN below the comparison floor)."""
        if not self.bloch_growth > GROWTH_COMPARISON_FLOOR or not math.isfinite(self.measured_growth):
            return math.nan
        return abs(self.measured_growth - self.bloch_growth) / self.bloch_growth

    @property
    def agrees(self) -> bool:
        """Slipped exactly when ``k`` is outside the band, and ended inside it."""
        return bool(self.slipped == (not self.inside_band) and self.k_final_in_band)

    def measures(self, **kwargs: Any) -> LocalMeasures:
        """Local measures of the samples (fields on 8 points per wavelength unless ``n_points`` is given)."""
        kwargs.setdefault("n_points", 8 * self.wavelengths)
        kwargs.setdefault("m0", self.wavelengths)
        parameters = {**law_fields(self.model), "J": self.model.J, "k": self.k, "wavelengths": self.wavelengths}
        kwargs.setdefault("parameters", parameters)
        return local_measures(self.run.times, self.run.coefficients, self.length, **kwargs)

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                **law_fields(self.model),
                "J": self.model.J,
                "k": self.k,
                "wavelengths": self.wavelengths,
                "n_modes": self.n_modes,
                "noise": self.noise,
                "seed": self.seed,
                "t_end": self.t_end,
                "band": list(self.band),
                "existence_band": list(self.existence_band),
                "inside_band": self.inside_band,
                "slipped": self.slipped,
                "first_slip_time": self.first_slip_time if self.slipped else None,
                "n_slips": len(self.slips),
                "slips": [s.to_dict() for s in self.slips],
                "crests_initial": int(self.crests[0]),
                "crests_final": int(self.crests[-1]),
                "k_final": self.k_final,
                "k_final_in_band": self.k_final_in_band,
                "measured_growth": self.measured_growth,
                "measured_mu": self.measured_mu,
                "dominant_growth": self.dominant_growth,
                "dominant_mu": self.dominant_mu,
                "bloch_growth_dominant": self.bloch_growth_dominant,
                "fit_window": list(self.fit_window),
                "bloch_growth": self.bloch_growth,
                "bloch_mu": self.bloch_mu,
                "bloch_growth_continuum": self.bloch_growth_continuum,
                "bloch_mu_continuum": self.bloch_mu_continuum,
                "growth_error": self.growth_error,
                "agrees": self.agrees,
                "steps": self.run.steps,
                "evaluations": self.run.evaluations,
                "wall_time": self.run.wall_time,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "eckhaus_test") -> xr.Dataset:
        """Time series (crests, sideband norm, a1), the slips and every scalar of :meth:`to_dict`."""
        k_scale = {"units": "1", "scale": "1/L0"}
        data: dict[str, Any] = {
            "crest_count": (("time",), self.crests.astype(np.int32), {"long_name": "number of crests N", "units": "1"}),
            "sideband_norm": (
                ("time",),
                self.sideband,
                {"long_name": "norm of every mode off the ripple's harmonics", "units": "1", "scale": "L0/b"},
            ),
            "a1": (("time",), self.a1),
            "slip_time": (
                ("slip",),
                np.array([s.time for s in self.slips], dtype=float),
                {"long_name": "time of the phase slip", "units": "1", "scale": "L0^2/D"},
            ),
            "slip_x": (
                ("slip",),
                np.array([s.x for s in self.slips], dtype=float),
                {"long_name": "position of the phase slip", "units": "1", "scale": "L0"},
            ),
            "slip_sign": (
                ("slip",),
                np.array([s.sign for s in self.slips], dtype=np.int8),
                {"long_name": "crest created (+1) or annihilated (-1)", "units": "1"},
            ),
            "k_final": ((), self.k_final, {"long_name": "final wave number 2 pi N / length", **k_scale}),
            "measured_growth": (
                (),
                self.measured_growth,
                _rate("growth rate of Bloch's leading sideband before the first slip"),
            ),
            "bloch_growth": (
                (),
                self.bloch_growth,
                _rate("leading Floquet-Bloch growth rate over the domain's Bloch wave numbers"),
            ),
            "bloch_growth_continuum": (
                (),
                self.bloch_growth_continuum,
                _rate("leading Floquet-Bloch growth rate over the Brillouin zone"),
            ),
            "k_low": ((), self.band[0]),
            "k_high": ((), self.band[1]),
        }
        coords = {
            "time": ("time", self.times),
            "slip": ("slip", np.arange(len(self.slips)), {"long_name": "index of the phase slip", "units": "1"}),
        }
        record = self.to_dict()
        parameters = {
            key: record[key]
            for key in ("model", "law_parameters", "J", "k", "wavelengths", "n_modes", "noise", "seed", "t_end")
        }
        parameters.update(slipped=int(self.slipped), first_slip_time=self.first_slip_time, agrees=int(self.agrees))
        return build_dataset(
            data,
            coords,
            command=command,
            kind="eckhaus_test",
            status=self.status,
            message=self.message,
            parameters=parameters,
            title="Eckhaus test by simulation: crest count, sideband growth and phase slips of a uniform train",
        )


def _rate(long_name: str) -> dict[str, str]:
    return {"long_name": long_name, "units": "1", "scale": "D/L0^2"}


def _growth_fit(
    times: np.ndarray, norms: np.ndarray, total: np.ndarray, a1: float, t_stop: float
) -> tuple[np.ndarray, int, tuple[float, float]]:
    """Slopes of log(norm) of every sideband over the second half of the linear regime before ``t_stop``.

    Returns the slopes (NaN where a norm vanishes), the sideband largest at the window's end, and the window.
    """
    slopes = np.full(norms.shape[-1], math.nan)
    before = np.flatnonzero(times <= t_stop)
    if before.size < MIN_FIT_SAMPLES:
        return slopes, -1, (math.nan, math.nan)
    over = np.flatnonzero(total[before] > LINEAR_FRACTION * a1)
    end = int(over[0]) if over.size else int(before[-1])
    end = max(end, MIN_FIT_SAMPLES - 1)
    start = min(int(np.searchsorted(times, FIT_START * times[end])), end - MIN_FIT_SAMPLES + 1)
    window = slice(start, end + 1)
    y = norms[window]
    ok = np.all(y > 0, axis=0)
    if np.any(ok):
        slopes[ok] = np.polyfit(times[window], np.log(y[:, ok]), 1)[0]
    return slopes, int(np.argmax(norms[end])), (float(times[start]), float(times[end]))


def eckhaus_test(
    model: str | SaltationModel,
    k: float,
    *,
    J: float | None = None,
    wavelengths: int = DEFAULT_WAVELENGTHS,
    t_end: float = DEFAULT_T_END,
    noise: float = DEFAULT_NOISE,
    seed: int = 0,
    modes_per_wavelength: int = DEFAULT_MODES_PER_WAVELENGTH,
    sample_interval: float = DEFAULT_SAMPLE_INTERVAL,
    settle_time: float | None = None,
    options: SpectralOptions | None = None,
    band: tuple[float, float] | None = None,
    max_time: float | None = None,
    progress: bool = False,
) -> EckhausTest:
    """Integrate a uniform train at ``k`` plus noise; record slips, sideband growth and the final wave number.

    The sizes are checked before any work: ``modes_per_wavelength`` must keep
    every growing mode of the law (:func:`modes_per_wavelength_needed`; far above
    onset many bands grow) and the run must fit in memory (:func:`eckhaus_memory`).

    Parameters
    ----------
    model : SaltationModel or law name
        The law (a name needs ``J``).
    k : float
        Wave number of the train (1/L0), inside the band of growing modes.
    J : float, optional
        Flux (replaces the model's).
    wavelengths : int
        Ripples ``N`` in the domain (>= 4).
    t_end : float
        Last time (L0^2/D).
    noise : float
        Amplitude of the seeded noise (its r.m.s. is ``noise / sqrt 2``, see
        ``initial_coefficients``), L0/b.
    seed : int
        Seed of the noise.
    modes_per_wavelength : int
        Fourier coefficients per wavelength.
    sample_interval : float
        Time between samples.
    settle_time : float, optional
        Stop once the crest count has kept its value this long after a slip
        (default: run to ``t_end``).
    options : SpectralOptions, optional
        Scheme options; default :func:`dynamics_options`.
    band : (float, float), optional
        The exact Eckhaus band ``(k_low, k_high)``, ``k_low < k_high``, if known
        (default: :func:`~saltation.travelling.eckhaus_boundary`).
    max_time : float, optional
        Wall-clock seconds the integration may take; it then stops with status
        ``TIME_LIMIT`` and the measurements cover the samples so far (default: no limit).
    progress : bool
        Progress bar of the integration on stderr.

    Returns
    -------
    EckhausTest

    Raises
    ------
    ValueError, TypeError
        Bad input, naming the argument (``k`` outside the band of growing modes, an
        inverted ``band``, too few ``modes_per_wavelength`` among them).
    InsufficientMemoryError
        The run would not fit in memory (a ValueError).
    SaltationError
        The ripple or the time integration failed.
    """
    from .. import linear as lin
    from ..simulation._run import initial_coefficients
    from ..travelling import bloch_stability, travelling_ripple

    if isinstance(model, SaltationModel):
        model = model if J is None else model.with_flux(check_positive("J", J))
    else:
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    k = check_positive("k", k)
    wavelengths = check_integer("wavelengths", wavelengths, minimum=4)
    t_end = check_positive("t_end", t_end)
    noise = check_positive("noise", noise)
    seed = check_integer("seed", seed, minimum=0)
    per = check_integer("modes_per_wavelength", modes_per_wavelength, minimum=4)
    sample_interval = check_positive("sample_interval", sample_interval)
    if settle_time is not None:
        settle_time = check_positive("settle_time", settle_time)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(
            f"J = {model.J:g} must exceed J_c = {lin.critical_point(model).J_c:.6g} for the {model.name} law: "
            "no ripples exist"
        )
    growing = bands[0]
    if not growing.k_low < k < growing.k_high:
        raise ValueError(
            f"k must lie in the band of growing modes ({growing.k_low:.6g}, {growing.k_high:.6g}) at J = "
            f"{model.J:g}, where ripples exist; got {k!r}"
        )
    if band is not None:
        if len(band) != 2:
            raise ValueError(f"band must be a pair (k_low, k_high), got {band!r}")
        band = (check_finite("band[0]", band[0]), check_finite("band[1]", band[1]))
        if not band[0] < band[1]:
            raise ValueError(
                f"band must be (k_low, k_high) with k_low < k_high, got ({band[0]!r}, {band[1]!r}): "
                "an inverted or empty band"
            )
    if max_time is not None:
        max_time = check_positive("max_time", max_time)
    _check_resolution(model, k, per, "modes_per_wavelength")
    n_samples = math.floor(t_end / sample_interval + 1e-9) + 1
    check_memory(
        eckhaus_memory(per * wavelengths, n_samples),
        label="wavelengths",
        value=wavelengths,
        what=f"the Eckhaus test ({per * wavelengths} modes kept at {n_samples} times)",
    )
    if band is None:
        band = exact_band(model)
    n_modes = per * wavelengths
    length = wavelengths * 2.0 * math.pi / k
    ripple = travelling_ripple(model, k, n_modes=per)
    c0 = spread_ripple(ripple.coefficients, wavelengths, n_modes)
    c0 = c0 + initial_coefficients("noise", n_modes, wavelengths, noise, seed)
    m0 = wavelengths
    start_crests = int(winding_number(envelope(c0, m0=m0)))
    state = {"count": start_crests, "changed": math.nan}

    def stop(t: float, c: np.ndarray) -> bool:
        count = int(winding_number(envelope(c, m0=m0)))
        if count != state["count"]:
            state["count"], state["changed"] = count, t
        return settle_time is not None and t - state["changed"] >= settle_time

    run = run_bed(
        model,
        length,
        c0,
        t_end=t_end,
        sample_interval=sample_interval,
        fundamental=m0,
        options=options if options is not None else dynamics_options(),
        stop=stop,
        max_time=max_time,
        progress=progress,
    )
    samples = run.coefficients
    psi = envelope(samples, m0=m0, band=DEFAULT_BAND)
    crests = winding_number(psi)
    slips = find_slips(run.times, np.abs(psi), crests, length, m0)
    norms = sideband_norms(samples, wavelengths)
    total = np.sqrt((norms**2).sum(axis=-1))
    a1 = 2.0 * np.abs(samples[:, m0])
    mu = k * np.arange(1, wavelengths // 2 + 1) / wavelengths
    t_stop = slips[0].t_before if slips else float(run.times[-1])
    slopes, dominant, window = _growth_fit(run.times, norms, total, float(a1[0]), t_stop)
    growth = domain_bloch_growth(ripple, wavelengths)
    # Every sideband grows on its own while they are small: the one Bloch puts first is measured
    # like for like (the noise may let a nearly as fast neighbour lead at the slip).
    r = int(np.argmax(growth))
    stability = bloch_stability(ripple)
    status = {
        Outcome.T_END: Outcome.T_END,
        Outcome.STOPPED: Outcome.SETTLED,
        Outcome.INTERRUPTED: Outcome.INTERRUPTED,
        Outcome.TIME_LIMIT: Outcome.TIME_LIMIT,
    }[run.status]
    result = EckhausTest(
        model=model,
        k=k,
        wavelengths=wavelengths,
        length=length,
        n_modes=n_modes,
        noise=noise,
        seed=seed,
        band=(float(band[0]), float(band[1])),
        existence_band=(float(growing.k_low), float(growing.k_high)),
        times=run.times,
        crests=crests,
        sideband=total,
        a1=a1,
        slips=slips,
        measured_growth=float(slopes[r]),
        measured_mu=float(mu[r]),
        dominant_growth=float(slopes[dominant]) if dominant >= 0 else math.nan,
        dominant_mu=float(mu[dominant]) if dominant >= 0 else math.nan,
        bloch_growth_dominant=float(growth[dominant]) if dominant >= 0 else math.nan,
        fit_window=window,
        bloch_growth=float(growth[r]),
        bloch_mu=float(mu[r]),
        bloch_growth_continuum=float(stability.max_growth),
        bloch_mu_continuum=float(stability.mu_max),
        run=run,
        status=status,
    )
    where = "inside" if result.inside_band else "outside"
    slip_text = (
        f"first slip at t = {result.first_slip_time:.4g}, {len(slips)} slips, crests {crests[0]} -> {crests[-1]}"
        if slips
        else f"no slip, {crests[0]} crests kept"
    )
    message = (
        f"{status.message} (t = {result.t_end:.6g}); k = {k:.6g} {where} the band [{band[0]:.6g}, {band[1]:.6g}]: "
        f"{slip_text}; final k = {result.k_final:.6g} ({'inside' if result.k_final_in_band else 'outside'}); "
        f"growth of Bloch's leading sideband (mu = {result.bloch_mu:.4g}) {result.measured_growth:.4g}, "
        f"Bloch {result.bloch_growth:.4g}"
    )
    return dataclasses.replace(result, message=message)
