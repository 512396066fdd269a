"""The mean-height modulation of a long train: its early growth and the state it reaches.

Where the conserved mean height couples to the ripples at leading order (the
shadowing law between its limits; :class:`~saltation.weakly_nonlinear.MeanModeFeedback`),
every ripple near onset is unstable to long-wave modulations of the mean bed
height. :func:`mean_height_modulation` starts ``N`` exact ripples at ``k``
plus seeded noise and integrates them (:func:`~saltation.dynamics.run_bed`);
the mean height's modes are the domain's modes ``r = 1..N/2`` (wave numbers
``mu_r = r k / N``), each belonging to the Bloch component ``mu_r`` of the
ripple (``sideband_norms``). It measures

* the early growth of each mean-height mode ``|c_r|`` (least squares of
  ``log |c_r|`` over the second half of the linear regime, until the
  modulation's r.m.s. reaches :data:`LINEAR_FRACTION` of the ripple's
  amplitude), against the leading Floquet–Bloch rate at ``mu_r``, the
  weakly nonlinear three-mode model with the dynamic mean mode
  (:func:`~saltation.weakly_nonlinear.mean_mode_sidebands`) and the
  quasi-static leading-order rate ``mean_branch_growth |A|^2``
  (:attr:`~saltation.weakly_nonlinear.MeanModeFeedback.mean_branch_growth`,
  valid for ``mu >> J - J_c``);
* the state it reaches: the modulation spectrum ``|c_r|^2`` at the end, the
  spatial variances of the mean height and of the envelope ``A`` against time,
  the crest count, and a verdict (:func:`classify_state`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from .._results import NetCDFResult, build_dataset, law_fields, plain, status_fields
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..models import SaltationModel
from ._bed import BedRun, run_bed, spread_ripple
from ._demodulation import envelope, winding_number
from ._eckhaus import FIT_START, LINEAR_FRACTION, MIN_FIT_SAMPLES, domain_bloch_growth, dynamics_options

if TYPE_CHECKING:
    import xarray as xr

    from ..simulation import SpectralOptions

__all__ = ["ModulationRun", "classify_state", "mean_height_modulation"]

#: Mean-height modes whose early growth is compared (r = 1..COMPARED_MODES).
COMPARED_MODES = 6
#: The late state is judged over the last this fraction of the run.
LATE_FRACTION = 0.25
#: Steady: the variances change by less than this (relative) over the late part.
STEADY_RTOL = 1e-3


def classify_state(
    times: np.ndarray, mean_variance: np.ndarray, phase: np.ndarray, *, initial_variance: float
) -> tuple[Outcome, dict[str, float]]:
    """Verdict on the late state from the mean-height variance and the phase of its dominant mode.

    Uniform: the variance fell below its initial value. Growing: it still grows
    by more than ``STEADY_RTOL`` per unit relative change over the late part.
    Otherwise its relative fluctuation over the late part decides steady
    (below ``STEADY_RTOL``) against irregular, and a steady one whose dominant
    mode's phase drifts (by more than a radian over the late part) is travelling.
    """
    t = np.asarray(times, dtype=float)
    v = np.asarray(mean_variance, dtype=float)
    late = t >= t[-1] - LATE_FRACTION * (t[-1] - t[0])
    tl, vl = t[late], v[late]
    evidence = {
        "late_start": float(tl[0]),
        "variance_mean": float(vl.mean()),
        "variance_fluctuation": float(vl.std() / vl.mean()) if vl.mean() > 0 else math.nan,
        "variance_trend": float(np.polyfit(tl, np.log(np.maximum(vl, 1e-300)), 1)[0]) if tl.size > 2 else math.nan,
        "phase_drift": float(abs(phase[late][-1] - phase[late][0])),
    }
    if vl.mean() < initial_variance:
        return Outcome.UNIFORM, evidence
    if evidence["variance_trend"] * (tl[-1] - tl[0]) > 0.5:
        return Outcome.GROWING, evidence
    if evidence["variance_fluctuation"] < STEADY_RTOL:
        state = Outcome.TRAVELLING if evidence["phase_drift"] > 1.0 else Outcome.STEADY
        return state, evidence
    return Outcome.IRREGULAR, evidence


@dataclass(frozen=True)
class ModulationRun(NetCDFResult):
    """Outcome of :func:`mean_height_modulation`.

    Attributes
    ----------
    model : SaltationModel
    k : float
    wavelengths : int
    length : float
    times : array
    mean_variance, amplitude_variance, amplitude_mean : arrays
        Spatial variance of the slowly varying mean height and of the envelope, and the envelope's mean.
    crests : int array
    spectrum : array, shape (n_t, N // 2)
        ``|c_r|^2`` of the mean-height modes ``r = 1..N/2`` at every sample.
    mu : array
        ``mu_r = r k / N`` (1/L0).
    measured, bloch, three_mode : arrays, shape (COMPARED_MODES,)
        Early growth of ``|c_r|`` for ``r = 1..COMPARED_MODES``, the leading Bloch rate at
        ``mu_r`` and the three-mode model's leading rate there.
    quasi_static : float
        ``mean_branch_growth |A|^2``: the leading-order quasi-static rate (NaN if the mean mode does not enter).
    fit_window : (float, float)
    state : Outcome
    evidence : dict
    run : BedRun
    message : str
    """

    model: SaltationModel
    k: float
    wavelengths: int
    length: float
    times: np.ndarray
    mean_variance: np.ndarray
    amplitude_variance: np.ndarray
    amplitude_mean: np.ndarray
    crests: np.ndarray
    spectrum: np.ndarray
    mu: np.ndarray
    measured: np.ndarray
    bloch: np.ndarray
    three_mode: np.ndarray
    quasi_static: float
    fit_window: tuple[float, float]
    state: Outcome
    evidence: dict[str, float]
    run: BedRun = field(repr=False)
    message: str = ""

    @property
    def status(self) -> Outcome:
        return self.state

    @property
    def success(self) -> bool:
        return self.state.success

    def comparison(self) -> list[dict[str, float]]:
        """Per compared mode: mu, measured, Bloch, three-mode, and the relative differences to Bloch."""
        rows = []
        for i in range(self.measured.size):
            b = float(self.bloch[i])
            rows.append(
                {
                    "r": i + 1,
                    "mu": float(self.mu[i]),
                    "measured": float(self.measured[i]),
                    "bloch": b,
                    "three_mode": float(self.three_mode[i]),
                    "relative_difference": abs(float(self.measured[i]) - b) / abs(b) if b != 0 else math.nan,
                }
            )
        return rows

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                **law_fields(self.model),
                "J": self.model.J,
                "k": self.k,
                "wavelengths": self.wavelengths,
                "t_end": float(self.times[-1]),
                "comparison": self.comparison(),
                "quasi_static": self.quasi_static,
                "fit_window": list(self.fit_window),
                "state": self.state.name,
                "evidence": self.evidence,
                "crests_initial": int(self.crests[0]),
                "crests_final": int(self.crests[-1]),
                "final_spectrum_peak_r": int(np.argmax(self.spectrum[-1]) + 1),
                **status_fields(self.state, self.message),
            }
        )

    def to_dataset(self, command: str = "mean_height_modulation") -> xr.Dataset:
        h2 = {"units": "1", "scale": "(L0/b)^2"}
        data = {
            "mean_height_variance": (("time",), self.mean_variance, {"long_name": "variance of the mean height", **h2}),
            "amplitude_variance": (("time",), self.amplitude_variance, {"long_name": "variance of A", **h2}),
            "amplitude_mean": (
                ("time",),
                self.amplitude_mean,
                {"long_name": "mean of A", "units": "1", "scale": "L0/b"},
            ),
            "crest_count": (("time",), self.crests.astype(np.int32), {"long_name": "number of crests", "units": "1"}),
            "modulation_spectrum": (
                ("time", "mean_mode"),
                self.spectrum,
                {"long_name": "power |c_r|^2 of the mean-height mode r", **h2},
            ),
        }
        coords = {
            "time": ("time", self.times),
            "mean_mode": (
                "mean_mode",
                np.arange(1, self.spectrum.shape[1] + 1),
                {"long_name": "mean-height mode r (wave number r k / N)", "units": "1"},
            ),
        }
        record = self.to_dict()
        parameters = {key: record[key] for key in ("model", "law_parameters", "J", "k", "wavelengths", "t_end")}
        parameters.update(state=self.state.name, quasi_static=self.quasi_static)
        return build_dataset(
            data,
            coords,
            command=command,
            kind="mean_height_modulation",
            status=self.state,
            message=self.message,
            parameters=parameters,
            title="mean-height modulation of a long train: variances, spectrum and crest count against time",
        )


def _fit(times: np.ndarray, values: np.ndarray, total: np.ndarray, a1: float, t_stop: float) -> tuple:
    before = np.flatnonzero(times <= t_stop)
    over = np.flatnonzero(total[before] > LINEAR_FRACTION * a1)
    end = int(over[0]) if over.size else int(before[-1])
    end = max(end, MIN_FIT_SAMPLES - 1)
    start = min(int(np.searchsorted(times, FIT_START * times[end])), end - MIN_FIT_SAMPLES + 1)
    window = slice(start, end + 1)
    y = values[window]
    slopes = np.full(values.shape[1], math.nan)
    ok = np.all(y > 0, axis=0)
    if np.any(ok):
        slopes[ok] = np.polyfit(times[window], np.log(y[:, ok]), 1)[0]
    return slopes, (float(times[start]), float(times[end]))


def mean_height_modulation(
    model: SaltationModel,
    k: float,
    *,
    wavelengths: int = 300,
    t_end: float = 3000.0,
    noise: float = 1e-4,
    seed: int = 0,
    modes_per_wavelength: int = 8,
    sample_interval: float = 10.0,
    options: SpectralOptions | None = None,
) -> ModulationRun:
    """Grow the mean-height modulation of ``N`` ripples at ``k`` from noise; compare, then watch its state.

    Parameters
    ----------
    model : SaltationModel
        The law at its flux (just above onset for the comparison with the weakly nonlinear rates).
    k : float
        Wave number of the ripples (1/L0).
    wavelengths, t_end, noise, seed, modes_per_wavelength, sample_interval, options
        As for :func:`~saltation.dynamics.eckhaus_test`.
    """
    from ..simulation._run import initial_coefficients
    from ..travelling import travelling_ripple
    from ..weakly_nonlinear import harmonic_coefficients, mean_mode_feedback, mean_mode_sidebands

    k = check_positive("k", k)
    n = check_integer("wavelengths", wavelengths, minimum=2 * COMPARED_MODES + 2)
    per = check_integer("modes_per_wavelength", modes_per_wavelength, minimum=4)
    ripple = travelling_ripple(model, k, n_modes=per)
    n_modes = per * n
    length = n * 2.0 * math.pi / k
    c0 = spread_ripple(ripple.coefficients, n, n_modes) + initial_coefficients("noise", n_modes, n, noise, seed)
    run = run_bed(
        model,
        length,
        c0,
        t_end=check_positive("t_end", t_end),
        sample_interval=check_positive("sample_interval", sample_interval),
        fundamental=n,
        options=options if options is not None else dynamics_options(),
    )
    c = run.coefficients
    half = n // 2
    mean_modes = np.abs(c[:, 1 : half + 1]) ** 2  # the modes below the ripple band: the mean height
    mean_variance = 2.0 * mean_modes.sum(axis=1)
    psi = envelope(c, m0=n)
    amplitude = np.abs(psi)
    crests = winding_number(psi)
    a1 = float(2.0 * abs(c[0, n]))
    changes = np.flatnonzero(np.diff(crests) != 0)
    t_stop = float(run.times[changes[0]]) if changes.size else float(run.times[-1])
    measured, window = _fit(run.times, np.sqrt(mean_modes[:, :COMPARED_MODES]), np.sqrt(mean_variance), a1, t_stop)
    mu = k * np.arange(1, half + 1) / n
    bloch = domain_bloch_growth(ripple, n)[:COMPARED_MODES]
    three = np.array([float(mean_mode_sidebands(model, k, n // r).eigenvalues.real.max()) if n % r == 0 else math.nan
                      for r in range(1, COMPARED_MODES + 1)])  # fmt: skip
    feedback = mean_mode_feedback(model, k)
    hc = harmonic_coefficients(model, k)
    intensity = -hc.linear.real / hc.gamma.real
    quasi = feedback.mean_branch_growth * intensity if feedback.enters else math.nan
    dominant = int(np.argmax(mean_modes[-1]))
    phase = np.unwrap(np.angle(c[:, 1 + dominant]))
    state, evidence = classify_state(run.times, mean_variance, phase, initial_variance=float(mean_variance[0]))
    if run.status == Outcome.INTERRUPTED:
        state = Outcome.INTERRUPTED
    rel = np.abs(measured - bloch) / np.abs(bloch)
    message = (
        f"{model.name} J = {model.J:.6g}, k = {k:.6g}, {n} wavelengths: mean-height modes r = 1..{COMPARED_MODES} "
        f"grew at {', '.join(f'{g:.3g}' for g in measured)} against Bloch {', '.join(f'{g:.3g}' for g in bloch)} "
        f"(largest relative difference {np.nanmax(rel):.2g}); the quasi-static rate mean_branch_growth |A|^2 = "
        f"{quasi:.3g}; then {state.message} (t = {run.times[-1]:.6g}, crests {crests[0]} -> {crests[-1]})"
    )
    return ModulationRun(
        model=model,
        k=k,
        wavelengths=n,
        length=length,
        times=run.times,
        mean_variance=mean_variance,
        amplitude_variance=amplitude.var(axis=1),
        amplitude_mean=amplitude.mean(axis=1),
        crests=crests,
        spectrum=mean_modes,
        mu=mu,
        measured=measured,
        bloch=bloch,
        three_mode=three,
        quasi_static=float(quasi),
        fit_window=window,
        state=state,
        evidence=evidence,
        run=run,
        message=message,
    )
