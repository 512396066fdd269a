"""``simulate_planform``: the 2D ripple equation from an initial bed [KBH eq. 8 in 2D, eq. 20].

.. math:: h_t = \\nabla^2 h + J\\left(\\frac{\\partial\\xi}{\\partial x} - 1\\right)

on a doubly periodic domain: creep diffuses in x and y, and grains hop along the
wind (x) within each row ``y = const`` by the model's saltation relation, so the
gain of each row is the model's 1D landing-point density of that row's profile
(Nishimori–Ouchi: :math:`x = \\xi + 1 + h(\\xi, y)`; symmetric:
:math:`x + h(x, y) = \\xi + 1 + h(\\xi, y)`; any registered law the same way).
Linearised, a mode :math:`e^{i(kx + k_y y)}` grows at
:math:`\\sigma(k, k_y) - i\\omega(k, k_y)` = ``model.linear_symbol(k, ky)`` [KBH eq. 20].
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from .._status import Outcome
from .._validation import check_choice, check_integer, check_positive
from ..integrate import SpectralOptions
from ..limits import check_memory, planform_memory
from ..models import SaltationModel
from ._layout import coefficients_from_grid, mean_square, nyquist_row
from ._measure import coarsening_rate, count_defects, fine_grid, straightness, structure_peak
from ._result import SERIES, PlanformResult
from ._scheme import PlanformETDRK4

__all__ = ["simulate_planform", "planform_initial", "PLANFORM_INITS", "DEFAULT_T_END"]

PLANFORM_INITS = ("noise", "sine")
#: Default amplitudes of the initial beds (L0/b), as in 1D.
DEFAULT_AMPLITUDE = {"sine": 0.1, "noise": 1e-3}
#: Default end time (L0^2/D).
DEFAULT_T_END = 100.0
#: Default measurement interval (L0^2/D).
DEFAULT_SAMPLE_INTERVAL = 1.0
#: Default number of evenly spaced snapshots when no times are given.
DEFAULT_SNAPSHOTS = 21
#: Amplitude below which the bed counts as flat (L0/b).
FLAT_TOL = 1e-10
#: The mean wavelength "keeps growing" when it grew by more than this (relative)
#: over the last third of the run.
COARSENING_TOL = 0.02


def planform_initial(
    init: str | np.ndarray,
    shape: tuple[int, int],
    length_x: float,
    *,
    k: float | None = None,
    amplitude: float | None = None,
    seed: int | None = None,
) -> np.ndarray:
    """Coefficients ``c[q, m]`` of an initial bed.

    Parameters
    ----------
    init : {"noise", "sine"} or array
        ``"noise"``: seeded white noise in every mode but the mean, r.m.s. height
        ``A/sqrt 2``; ``"sine"``: ``A cos(k x)`` (y-independent) with ``k`` rounded to
        the nearest wave number of the domain; a complex ``(N_y, M')`` array:
        coefficients; a complex 1-D array: a y-independent bed from 1D coefficients;
        a real ``(N_y, N_x)`` array: heights on the grid.
    shape : (N_y, M)
    """
    ny, m = shape
    if isinstance(init, str):
        check_choice("init", init, PLANFORM_INITS)
        A = DEFAULT_AMPLITUDE[init] if amplitude is None else check_positive("amplitude", amplitude)
        c = np.zeros(shape, dtype=complex)
        if init == "sine":
            if k is None:
                raise TypeError("k is required for init='sine'")
            n = round(check_positive("k", k) * length_x / (2.0 * np.pi))
            if not 1 <= n < m:
                raise ValueError(f"k = {k} gives mode {n} of the domain, outside 1..{m - 1}: change k or the size")
            c[0, n] = A / 2.0
            return c
        rng = np.random.default_rng(seed)
        c = coefficients_from_grid(rng.standard_normal((ny, 2 * m)), m)
        c[0, 0] = 0.0
        c *= A / np.sqrt(2.0 * mean_square(c))
        return c
    arr = np.asarray(init)
    if not np.all(np.isfinite(arr)):
        raise ValueError("init must be finite everywhere")
    if np.iscomplexobj(arr):
        c = np.zeros(shape, dtype=complex)
        if arr.ndim == 1:
            c[0, : min(m, arr.size)] = arr[:m]
            c[0, 0] = c[0, 0].real
            return c
        if arr.ndim != 2 or arr.shape[0] != ny:
            raise ValueError(f"init coefficients must have shape ({ny}, M') or be 1-D, got {arr.shape}")
        c[:, : min(m, arr.shape[1])] = arr[:, :m]
        return c
    if arr.ndim != 2 or arr.shape[0] != ny:
        raise ValueError(f"init heights must have shape ({ny}, >= {2 * m - 1}), got {arr.shape}")
    return coefficients_from_grid(arr.astype(float), m)


def _pair(name: str, value: Any, check) -> tuple:
    if not isinstance(value, Sequence) or isinstance(value, str) or len(value) != 2:
        raise TypeError(f"{name} must be a pair (x, y), got {value!r}")
    return check(f"{name}[0]", value[0]), check(f"{name}[1]", value[1])


def simulate_planform(
    model: SaltationModel,
    size: tuple[float, float],
    modes: tuple[int, int],
    *,
    init: str | np.ndarray = "noise",
    k: float | None = None,
    amplitude: float | None = None,
    seed: int | None = None,
    t_end: float = DEFAULT_T_END,
    sample_interval: float = DEFAULT_SAMPLE_INTERVAL,
    snapshot_times: Sequence[float] | None = None,
    measure_defects: bool = True,
    options: SpectralOptions | None = None,
    gain_method: str = "auto",
    fundamental: tuple[int, int] | None = None,
    max_steps: int = 10**7,
    coarsening_tol: float = COARSENING_TOL,
    nthreads: int = 1,
    nufft_eps: float | None = None,
    progress: bool = False,
) -> PlanformResult:
    """Integrate :math:`h_t = \\nabla^2 h + J(\\partial\\xi/\\partial x - 1)` on a periodic 2D domain.

    Parameters
    ----------
    model : SaltationModel
        Saltation law and flux, e.g. ``get_model("no", 4.7)``.
    size : (float, float)
        Domain lengths ``(L_x, L_y)`` along and across the wind (units of L0).
    modes : (int, int)
        ``(M, N_y)``: x Fourier coefficients ``c_0..c_{M-1}`` (as ``n_modes`` in 1D)
        and rows, i.e. y Fourier modes (FFT order, Nyquist held at zero).
    init, k, amplitude, seed
        Initial bed, see :func:`planform_initial`.
    t_end : float
        End time (L0^2/D).
    sample_interval : float
        Measurements at the first step after every multiple of this (L0^2/D).
    snapshot_times : sequence of float, optional
        Times of stored beds (landed on from the last accepted step, for output only:
        they do not change the steps of the run); default 21 evenly spaced
        over ``[0, t_end]``; pass ``()`` for the final bed only.
    measure_defects : bool
        Count crest ends and junctions at each sample (skeletonisation costs a few ms).
    options : SpectralOptions, optional
        Integrator options (the 1D ones).
    gain_method : {"auto", "rows", "nufft2d"}
        How the row densities are formed (see :class:`PlanformGain`).
    fundamental : (q, m), optional
        Mode whose phase velocity drives the co-moving frame (default: least squares over all modes).
    max_steps : int
    coarsening_tol : float
        Relative growth of the mean wavelength over the last third of the run
        above which ``coarsening`` is True.
    nthreads : int
        finufft threads.
    nufft_eps : float, optional
        Requested accuracy of the 2D NUFFT of the gain (default: round-off for its size,
        the accuracy finufft accepts); from 1e-9 on finufft's low-accuracy mode, about
        1.5x faster at 256 x 256 modes. The accuracy used is ``parameters["nufft_eps"]``.
    progress : bool
        tqdm bar over simulated time (stderr).

    Returns
    -------
    PlanformResult
        Status ``INTERRUPTED`` after Ctrl-C, with the data so far.

    Raises
    ------
    ValueError, TypeError
        Bad input, naming the argument.
    SaltationError
        The step size fell below ``dt_min`` (:class:`PlanformStepError`).
    """
    if not isinstance(model, SaltationModel):
        raise TypeError(f"model must be a SaltationModel instance (e.g. saltation.get_model('no', J)), got {model!r}")
    length_x, length_y = _pair("size", size, check_positive)
    m, ny = _pair("modes", modes, lambda n, v: check_integer(n, v, minimum=2))
    m = check_integer("modes[0]", m, minimum=4)
    check_memory(planform_memory(m, ny), label="modes", value=f"{m} {ny}", what="the 2D run")
    t_end = check_positive("t_end", t_end)
    sample_interval = check_positive("sample_interval", sample_interval)
    max_steps = check_integer("max_steps", max_steps)
    coarsening_tol = check_positive("coarsening_tol", coarsening_tol)
    nthreads = check_integer("nthreads", nthreads)
    if not isinstance(measure_defects, bool):
        raise TypeError(f"measure_defects must be a bool, got {measure_defects!r}")
    if seed is not None:
        seed = check_integer("seed", seed, minimum=0)
    if not isinstance(progress, bool):
        raise TypeError(f"progress must be a bool, got {progress!r}")
    if snapshot_times is None:
        snaps_at = list(np.linspace(0.0, t_end, DEFAULT_SNAPSHOTS))
    else:
        snaps_at = sorted(float(check_positive("snapshot_times", s, allow_zero=True)) for s in snapshot_times)
        if snaps_at and snaps_at[-1] > t_end:
            raise ValueError(f"snapshot_times must lie in [0, t_end = {t_end:g}], got {snaps_at[-1]:g}")
    c0 = planform_initial(init, (ny, m), length_x, k=k, amplitude=amplitude, seed=seed)
    if nyquist_row(ny) is not None:
        c0[ny // 2] = 0.0
    scheme = PlanformETDRK4(model, length_x, length_y, m, ny, options, gain_method, fundamental, nthreads, nufft_eps)
    scheme.start(c0)
    parameters: dict[str, Any] = {
        "model": model.name,
        "law_parameters": dict(model.parameter_values),
        "J": model.J,
        "length_x": length_x,
        "length_y": length_y,
        "modes_x": m,
        "rows": ny,
        "n_quad": scheme.gainer.n_quad,
        "gain_method": scheme.gainer.method,
        "gain_method_reason": scheme.gainer.reason,
        "nufft_eps": scheme.gainer.nufft_eps,
        "init": init if isinstance(init, str) else "array",
        "k": k,
        "amplitude": amplitude if amplitude is not None else DEFAULT_AMPLITUDE.get(str(init), math.nan),
        "seed": seed,
        "t_end_requested": t_end,
        "sample_interval": sample_interval,
    }
    parameters.update({f"spectral_{key}": value for key, value in vars(scheme.options).items()})
    for name, value in vars(model).items():
        parameters.setdefault(f"model_{name}", value)

    times: list[float] = []
    series: dict[str, list[float]] = {name: [] for name in SERIES}
    snap_t: list[float] = []
    snaps: list[np.ndarray] = []

    def sample() -> None:
        with np.errstate(under="ignore"):  # squares of tiny modes
            _sample()

    def _sample() -> None:
        c = scheme.coefficients()
        peak = structure_peak(c, length_x, length_y)
        times.append(scheme.t)
        series["amplitude"].append(math.sqrt(2.0 * mean_square(c)))
        series["mean_height"].append(float(c[0, 0].real))
        series["wavelength"].append(peak.wavelength)
        series["mean_wavelength"].append(peak.mean_wavelength)
        series["orientation"].append(peak.orientation)
        series["phase_velocity"].append(scheme.velocity if scheme.steps else math.nan)
        ends = junctions = math.nan
        if measure_defects and math.isfinite(peak.wavelength):
            spacing = peak.wavelength / 12.0
            h = fine_grid(c, length_x, length_y, spacing)
            px = peak.wavelength / max(length_x / h.shape[1], length_y / h.shape[0])
            e, j = count_defects(h, px)
            ends, junctions = float(e), float(j)
        series["crest_ends"].append(ends)
        series["junctions"].append(junctions)
        series["defects"].append(ends + junctions)
        series["straightness"].append(straightness(c, length_x, length_y, peak.wavelength))

    def snapshot(t: float) -> None:
        # The bed at t from the last accepted step (a landing step, for output only): the run's
        # steps do not depend on the snapshot times.
        at = scheme.t if t >= scheme.t - 1e-12 * max(1.0, t_end) else t
        snap_t.append(at)
        snaps.append(scheme.land(at))

    start = time.perf_counter()
    status, message = Outcome.T_END, ""
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=t_end, unit="t", desc=f"planform {model.name} J={model.J:g}", leave=False)
    next_sample = 0.0
    pending = [s for s in snaps_at]
    try:
        while True:
            if scheme.t >= next_sample:
                sample()
                next_sample = (math.floor(scheme.t / sample_interval + 1e-9) + 1) * sample_interval
            while pending and pending[0] <= scheme.t + 1e-12 * max(1.0, t_end):
                snapshot(pending.pop(0))
            if series["amplitude"] and series["amplitude"][-1] < FLAT_TOL:
                status, message = Outcome.FLAT, f"decayed to the flat bed (amplitude < {FLAT_TOL:g})"
                break
            if scheme.t >= t_end:
                status, message = Outcome.T_END, f"reached t = {scheme.t:.6g}"
                break
            if scheme.steps >= max_steps:
                status = Outcome.MAX_STEPS
                message = f"reached max_steps = {max_steps} at t = {scheme.t:.6g}"
                break
            before = scheme.t
            scheme.advance(t_end)
            if bar is not None:
                bar.update(scheme.t - before)
    except KeyboardInterrupt:
        status = Outcome.INTERRUPTED
        message = f"interrupted at t = {scheme.t:.6g}; the data up to then are kept"
    finally:
        if bar is not None:
            bar.close()
    try:
        if not times or times[-1] < scheme.t:
            sample()
    except KeyboardInterrupt:  # pragma: no cover - a second Ctrl-C
        pass
    final = scheme.coefficients()
    # Every mode of the domain decays (linear growth rate < 0): no ripple can form, whatever the bed shows.
    sigma_max = float(np.max(scheme.L.real[1:][scheme._keep[1:]], initial=-math.inf))
    parameters["below_onset"] = bool(sigma_max < 0.0)
    if not snap_t or snap_t[-1] < scheme.t:
        snap_t.append(scheme.t)
        snaps.append(final)
    arrays = {name: np.asarray(values[: len(times)], dtype=float) for name, values in series.items()}
    t_arr = np.asarray(times)
    rate = coarsening_rate(t_arr, arrays["mean_wavelength"])
    span = (t_arr[-1] - t_arr[0]) / 3.0 if t_arr.size else 0.0
    coarsening = bool(math.isfinite(rate) and rate * span > math.log1p(coarsening_tol))
    if status is Outcome.FLAT or parameters["below_onset"]:
        # No ripple: the wavelength of decaying noise is no pattern, and it does not coarsen.
        coarsening = False
        if status is not Outcome.FLAT:
            message += (
                f"; below onset: every mode of the domain decays (largest growth rate {sigma_max:.3g}), "
                "so the bed goes flat: no ripple, no wavelength, no phase velocity"
            )
    elif math.isfinite(rate):
        message += (
            f"; mean wavelength {'still grows' if coarsening else 'has stopped growing'} "
            f"(d ln lambda/dt = {rate:.3g} over the last third)"
        )
    return PlanformResult(
        status=status,
        message=message,
        parameters=parameters,
        length_x=length_x,
        length_y=length_y,
        times=t_arr,
        series=arrays,
        snapshot_times=np.asarray(snap_t),
        snapshots=np.asarray(snaps, dtype=complex).reshape(len(snaps), ny, m),
        final_coefficients=final,
        t_end=scheme.t,
        steps=scheme.steps,
        evaluations=scheme.evaluations,
        rejections=scheme.total_rejections,
        coarsening_rate=rate,
        coarsening=coarsening,
        wall_time=time.perf_counter() - start,
    )
