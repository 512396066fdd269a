"""One bed from noise: its crest count over time, the wave number it settles on, and the classifier.

A bed of ``N0`` wavelengths of the fastest-growing mode ``k_max`` (length
``N0 2 pi / k_max``) starts from seeded noise and is integrated
(:func:`~saltation.dynamics.run_bed`); its crest count ``N(t)`` (the winding
number of the envelope about the dominant mode of each sample) gives the mean
wavelength ``lambda(t) = length / N(t)``. A run ends at ``t_end`` or once the
crest count has kept its value for ``settle_time`` after the pattern formed
(``FORMATION_E_FOLDS`` e-folds of the fastest mode). A bed whose crest count
kept its value over the run's last ``settle_time`` is *frozen* (the evidence:
since when, and for how long); one whose ``lambda`` still grows over the last
half of the run *coarsens*, with the exponent ``n`` of ``lambda ~ t^n`` fitted
there by least squares in log-log (:func:`classify`).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from .._status import Outcome
from .._validation import check_integer, check_positive
from ..models import SaltationModel
from ._bed import run_bed
from ._demodulation import DEFAULT_BAND, envelope, winding_number
from ._eckhaus import dynamics_options
from ._selection_result import SelectionRun, coarsening_exponent

if TYPE_CHECKING:
    from ..simulation import SpectralOptions

__all__ = ["DEFAULT_SEEDS", "classify", "select_wavelength"]

#: Seeds of a selection study, fastest-mode wavelengths of its beds, noise amplitude (L0/b), last time.
DEFAULT_SEEDS = 10
DEFAULT_SELECTION_WAVELENGTHS = 256
DEFAULT_SELECTION_NOISE = 1e-3
DEFAULT_SELECTION_T_END = 1000.0
DEFAULT_SELECTION_SAMPLE_INTERVAL = 5.0
#: The pattern has formed after this many e-folds of the fastest mode (noise 1e-3 -> ripples ~0.1).
FORMATION_E_FOLDS = 10.0
#: A bed is frozen when its crest count kept its value over this fraction of the run (after formation).
FROZEN_FRACTION = 0.25
#: Coarsening: lambda grew by at least this fraction over the last half of the run.
COARSENING_GROWTH = 0.02


def classify(times: np.ndarray, crests: np.ndarray, length: float, t_formed: float) -> dict[str, Any]:
    """Frozen / coarsening / unsettled from the crest count after formation, with the evidence."""
    t = np.asarray(times, dtype=float)
    n = np.asarray(crests, dtype=float)
    after = t >= t_formed
    tt, nn = t[after], n[after]
    if tt.size < 2:
        return {"status": Outcome.UNSETTLED, "t_last_change": math.nan, "exponent": math.nan}
    changes = np.flatnonzero(np.diff(nn) != 0)
    t_last = float(tt[changes[-1] + 1]) if changes.size else float(tt[0])
    span = float(tt[-1] - tt[0])
    lam = np.where(nn > 0, length / np.maximum(nn, 1), np.nan)
    exponent = coarsening_exponent(tt, lam)
    half = tt >= 0.5 * (tt[0] + tt[-1])
    growth = lam[half][-1] / lam[half][0] - 1.0 if np.count_nonzero(half) > 1 else 0.0
    if tt[-1] - t_last >= FROZEN_FRACTION * span:
        status = Outcome.FROZEN
    elif growth >= COARSENING_GROWTH:
        status = Outcome.COARSENING
    else:
        status = Outcome.UNSETTLED
    return {"status": status, "t_last_change": t_last, "exponent": exponent}


def _crests_of(c: np.ndarray) -> int:
    """Crests of one sample, about its own dominant mode (a coarsening bed moves away from the first)."""
    m = 1 + int(np.argmax(np.abs(c[1:])))
    return int(winding_number(envelope(c, m0=m, band=DEFAULT_BAND)))


def select_wavelength(
    model: SaltationModel,
    *,
    seed: int,
    wavelengths: int = DEFAULT_SELECTION_WAVELENGTHS,
    t_end: float = DEFAULT_SELECTION_T_END,
    noise: float = DEFAULT_SELECTION_NOISE,
    modes_per_wavelength: int = 8,
    sample_interval: float = DEFAULT_SELECTION_SAMPLE_INTERVAL,
    settle_time: float | None = None,
    options: SpectralOptions | None = None,
) -> SelectionRun:
    """One bed from noise: its crest count over time and the wave number it ends on.

    Parameters
    ----------
    model : SaltationModel
    seed : int
        Seed of the noise.
    wavelengths : int
        Wavelengths ``N0`` of the fastest-growing mode in the domain.
    t_end : float
        Last time (L0^2/D).
    noise : float
        Amplitude of the initial noise (L0/b), see ``initial_coefficients``.
    modes_per_wavelength : int
        Fourier coefficients per fastest-mode wavelength.
    sample_interval : float
        Time between crest counts.
    settle_time : float, optional
        End the run once the crest count kept its value this long after formation
        (default ``FROZEN_FRACTION * t_end``).
    options : SpectralOptions, optional
        Default :func:`dynamics_options`.
    """
    # Over 80 lines only through its parameters' docstring: the body checks the arguments, sizes the
    # bed from the fastest mode, runs it with a stop on a settled crest count and classifies the run.
    from .. import linear as lin
    from ..simulation._run import initial_coefficients

    seed = check_integer("seed", seed, minimum=0)
    wavelengths = check_integer("wavelengths", wavelengths, minimum=4)
    t_end = check_positive("t_end", t_end)
    per = check_integer("modes_per_wavelength", modes_per_wavelength, minimum=4)
    settle = FROZEN_FRACTION * t_end if settle_time is None else check_positive("settle_time", settle_time)
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J:g} must exceed J_c = {lin.critical_point(model).J_c:.6g}: no ripples exist")
    fastest = bands[0]
    length = wavelengths * 2.0 * math.pi / fastest.k_max
    n_modes = per * wavelengths
    t_formed = min(FORMATION_E_FOLDS / fastest.sigma_max, 0.5 * t_end)
    c0 = initial_coefficients("noise", n_modes, wavelengths, check_positive("noise", noise), seed)
    state = {"count": -1, "changed": 0.0}

    def stop(t: float, c: np.ndarray) -> bool:
        count = _crests_of(c)
        if count != state["count"] or t < t_formed:
            state["count"], state["changed"] = count, t
        return t - state["changed"] >= settle

    run = run_bed(
        model,
        length,
        c0,
        t_end=t_end,
        sample_interval=sample_interval,
        fundamental=wavelengths,
        options=options if options is not None else dynamics_options(),
        stop=stop,
    )
    crests = np.array([_crests_of(c) for c in run.coefficients])
    verdict = classify(run.times, crests, length, t_formed)
    status = Outcome.INTERRUPTED if run.status == Outcome.INTERRUPTED else verdict["status"]
    return SelectionRun(
        seed=seed,
        times=run.times,
        crests=crests,
        length=length,
        k_final=2.0 * math.pi * int(crests[-1]) / length,
        t_formed=t_formed,
        t_last_change=verdict["t_last_change"],
        exponent=verdict["exponent"],
        status=status,
        steps=run.steps,
        evaluations=run.evaluations,
        wall_time=run.wall_time,
    )
