"""``simulate``: integrate the ripple equation to a steady state [KBH eq. 8, Sec. V]."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._errors import SaltationError
from .._fourier import from_grid
from .._validation import check_choice, check_integer, check_positive
from ..diagnostics import ripple_shape
from ..models import SaltationModel
from ._options import SteadyStateCriterion
from ._result import SimulationResult, SimulationStatus
from ._schemes import Scheme, get_method
from ._steady import SteadyStateDetector

__all__ = ["simulate", "initial_coefficients", "INITS", "DEFAULT_MODES_PER_WAVELENGTH"]

#: Default Fourier coefficients per ripple wavelength in the domain (c_0 included
#: once): harmonics up to about 30 k, far below round-off for the paper's ripples.
DEFAULT_MODES_PER_WAVELENGTH = 32
#: Fewest coefficients per wavelength: the fundamental and two harmonics must be
#: resolved for the diagnostics.
MIN_MODES_PER_WAVELENGTH = 4
#: Default amplitudes a1 of the initial conditions (units of L0/b).
DEFAULT_AMPLITUDE = {"sine": 0.1, "noise": 1e-3}
#: Initial conditions by name (or pass an array).
INITS = ("sine", "noise")
#: Most stored profile snapshots; older ones are thinned by half when exceeded.
DEFAULT_MAX_SNAPSHOTS = 400


def initial_coefficients(
    init: str | np.ndarray,
    n_modes: int,
    wavelengths: int,
    amplitude: float | None = None,
    seed: int | None = None,
) -> np.ndarray:
    """Coefficients of an initial profile.

    Parameters
    ----------
    init : {"sine", "noise"} or array
        ``"sine"``: ``h = A cos(k x)``, centred on ``h = 0`` (the paper's start);
        ``"noise"``: seeded random coefficients in every mode ``m >= 1`` with
        r.m.s. height ``A / sqrt 2`` (that of a sinusoid of amplitude ``A``);
        a complex array: coefficients (truncated or zero-padded to ``n_modes``);
        a real array: heights on equispaced points of one period.
    amplitude : float, optional
        ``A`` (units of L0/b); default :data:`DEFAULT_AMPLITUDE`.
    seed : int, optional
        Seed of ``numpy.random.default_rng`` for ``"noise"``.
    """
    if isinstance(init, str):
        check_choice("init", init, INITS)
        A = DEFAULT_AMPLITUDE[init] if amplitude is None else check_positive("amplitude", amplitude)
        c = np.zeros(n_modes, dtype=complex)
        if init == "sine":
            c[wavelengths] = A / 2.0
        else:
            rng = np.random.default_rng(seed)
            z = rng.standard_normal((n_modes - 1, 2)) @ np.array([1.0, 1j])
            # sum_m 2 |c_m|^2 = A^2 / 2, the mean square of A cos.
            c[1:] = z * (A / (2.0 * np.sqrt(np.sum(np.abs(z) ** 2))))
        return c
    arr = np.asarray(init)
    if arr.ndim != 1 or arr.size < 2:
        raise ValueError(f"init must be 'sine', 'noise' or a 1-D array; got an array of shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError("init must be finite everywhere")
    if np.iscomplexobj(arr):
        c = np.zeros(n_modes, dtype=complex)
        m = min(n_modes, arr.size)
        c[:m] = arr[:m]
        c[0] = c[0].real
        return c
    if arr.size < 2 * n_modes - 1:
        raise ValueError(f"init grid must have >= {2 * n_modes - 1} points for {n_modes} modes, got {arr.size}")
    return from_grid(arr.astype(float), n_modes)


def _validate_model(model: Any) -> SaltationModel:
    if not isinstance(model, SaltationModel):
        raise TypeError(f"model must be a SaltationModel instance (e.g. saltation.get_model('no', J)), got {model!r}")
    return model


def simulate(
    model: SaltationModel,
    k: float,
    *,
    wavelengths: int = 1,
    n_modes: int | None = None,
    method: str | type[Scheme] = "spectral",
    init: str | np.ndarray = "sine",
    amplitude: float | None = None,
    seed: int | None = None,
    t_end: float | None = None,
    steady_tol: float = SteadyStateCriterion.steady_tol,
    check_interval: float = SteadyStateCriterion.check_interval,
    flat_tol: float = SteadyStateCriterion.flat_tol,
    max_time: float = SteadyStateCriterion.max_time,
    max_steps: int = SteadyStateCriterion.max_steps,
    options: Any = None,
    max_snapshots: int = DEFAULT_MAX_SNAPSHOTS,
    snapshot_interval: float | None = None,
    progress: bool = False,
) -> SimulationResult:
    """Integrate :math:`h_t = h_{xx} + J(d\\xi/dx - 1)` [KBH eq. 8] on a periodic domain.

    The domain holds ``wavelengths`` ripples of wave number ``k`` (length
    ``wavelengths * 2 pi / k``, in units of L0). The run ends at a steady ripple
    (see :class:`SteadyStateCriterion`), at the flat bed, at ``t_end`` (or
    ``max_time``), at ``max_steps``, or on Ctrl-C (status ``INTERRUPTED``, the
    data so far kept).

    Parameters
    ----------
    model : SaltationModel
        The saltation relation and flux, e.g. ``get_model("no", 4.7)``.
    k : float
        Wave number of the initial ripple (1/L0), > 0.
    wavelengths : int
        Ripples per period.
    n_modes : int, optional
        Fourier coefficients ``c_0..c_{n_modes-1}``; default
        ``32 * wavelengths`` (spectral) or ``n_sites // 2`` (paper); at least
        ``4 * wavelengths``.
    method : {"spectral", "paper"} or Scheme subclass
        See :data:`saltation.simulation.METHODS`.
    init, amplitude, seed
        Initial condition, see :func:`initial_coefficients`.
    t_end : float, optional
        Latest time (units of L0^2/D); default ``max_time``.
    steady_tol, check_interval, flat_tol, max_time, max_steps
        Stopping rules, see :class:`SteadyStateCriterion`.
    options : SpectralOptions or PaperOptions, optional
        Options of the scheme.
    max_snapshots : int
        Most profile snapshots kept (thinned evenly when exceeded).
    snapshot_interval : float, optional
        Store profiles at exactly t = 0, dt, 2 dt, ... (units of L0^2/D): the
        steps are shortened to land on those times, so a kymograph is evenly
        sampled. When more than ``max_snapshots`` accrue, every other one is
        dropped and the interval doubled (still evenly spaced). Default: a
        profile at every steady-state check.
    progress : bool
        Show a tqdm progress bar (on stderr) over simulated time.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError, TypeError
        Bad input, naming the argument.
    SaltationError
        Blow-up (non-finite state), failing step control or landing-point solver.
    """
    model = _validate_model(model)
    k = check_positive("k", k)
    wavelengths = check_integer("wavelengths", wavelengths)
    scheme_class = get_method(method)
    criterion = SteadyStateCriterion(
        steady_tol=steady_tol, check_interval=check_interval, flat_tol=flat_tol, max_time=max_time, max_steps=max_steps
    )
    t_stop = criterion.max_time if t_end is None else check_positive("t_end", t_end)
    max_snapshots = check_integer("max_snapshots", max_snapshots, minimum=2)
    if snapshot_interval is not None:
        snapshot_interval = check_positive("snapshot_interval", snapshot_interval)
    if seed is not None:
        seed = check_integer("seed", seed, minimum=0)
    if not isinstance(progress, bool):
        raise TypeError(f"progress must be a bool, got {progress!r}")
    if n_modes is None:
        if scheme_class.name == "paper":
            n_sites = (options or scheme_class.options_class()).n_sites
            n_modes = n_sites // 2
        else:
            n_modes = DEFAULT_MODES_PER_WAVELENGTH * wavelengths
    n_modes = check_integer("n_modes", n_modes, minimum=MIN_MODES_PER_WAVELENGTH * wavelengths)
    length = wavelengths * 2.0 * np.pi / k
    c0 = initial_coefficients(init, n_modes, wavelengths, amplitude, seed)
    scheme = scheme_class(model, length, n_modes, options, fundamental=wavelengths)
    scheme.start(c0)

    parameters: dict[str, Any] = {
        "model": model.name,
        "J": model.J,
        "k": k,
        "wavelengths": wavelengths,
        "n_modes": n_modes,
        "method": scheme.name,
        "init": init if isinstance(init, str) else "array",
        "amplitude": amplitude if amplitude is not None else DEFAULT_AMPLITUDE.get(str(init), math.nan),
        "seed": seed,
        "t_end_requested": t_end,
        "steady_tol": criterion.steady_tol,
        "check_interval": criterion.check_interval,
        "flat_tol": criterion.flat_tol,
        "max_time": criterion.max_time,
        "max_steps": criterion.max_steps,
    }
    parameters.update(scheme.parameters())
    for name, value in vars(model).items():
        parameters.setdefault(f"model_{name}", value)

    detector = SteadyStateDetector(criterion, k)
    means: list[float] = []
    snap_t: list[float] = []
    snaps: list[np.ndarray] = []
    stride = 1
    n_checks = 0
    min_slope = math.inf
    n_quad = getattr(scheme.options, "n_quad", None)

    def sample() -> None:
        nonlocal stride, n_checks, min_slope
        c = scheme.coefficients()
        shape = ripple_shape(c, wavelengths=wavelengths, n_harmonics=1)
        detector.add(scheme.t, shape.a1, scheme.phase)
        means.append(shape.mean_height)
        if snapshot_interval is None and n_checks % stride == 0:
            snap_t.append(scheme.t)
            snaps.append(c)
            if len(snaps) > max_snapshots:
                del snap_t[1::2], snaps[1::2]
                stride *= 2
        n_checks += 1
        slope = model.min_landing_slope(c, length, n_quad)
        min_slope = min(min_slope, slope)

    snap_dt = snapshot_interval

    def next_snapshot() -> float:
        return math.inf if snap_dt is None else len(snap_t) * snap_dt

    def snapshot_if_due() -> None:
        # Evenly spaced profiles (snapshot_interval): the step was capped to land on the time.
        nonlocal snap_dt
        if snap_dt is None or scheme.t < next_snapshot() * (1.0 - 1e-12):
            return
        snap_t.append(scheme.t)
        snaps.append(scheme.coefficients())
        if len(snaps) > max_snapshots:
            del snap_t[1::2], snaps[1::2]
            snap_dt *= 2.0

    start = time.perf_counter()
    status, message = SimulationStatus.T_END, ""
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=t_stop, unit="t", desc=f"simulate {model.name} J={model.J:g} k={k:g}", leave=False)
    try:
        sample()
        snapshot_if_due()
        while True:
            if detector.flat:
                status, message = SimulationStatus.FLAT, f"decayed to the flat bed (a1 < {criterion.flat_tol:g})"
                break
            if detector.steady:
                status = SimulationStatus.STEADY
                message = f"steady ripple: a1 and phase velocity stationary to {criterion.steady_tol:g}"
                break
            if scheme.t >= t_stop:
                status = SimulationStatus.T_END
                message = f"reached t = {scheme.t:.6g} before a steady state"
                break
            if scheme.steps >= criterion.max_steps:
                status = SimulationStatus.MAX_STEPS
                message = f"reached max_steps = {criterion.max_steps} at t = {scheme.t:.6g} before a steady state"
                break
            t_before = scheme.t
            try:
                scheme.advance(min(t_stop, next_snapshot()))
            except FloatingPointError as exc:
                raise SaltationError(
                    f"{scheme.name} scheme: floating-point failure ({exc}) near t = {scheme.t:.6g}; use a "
                    "smaller step (rtol or dt_factor), more modes, or a lower initial amplitude"
                ) from exc
            snapshot_if_due()
            if bar is not None:
                bar.update(scheme.t - t_before)
            if detector.due(scheme.t) or scheme.t >= t_stop:
                sample()
    except KeyboardInterrupt:
        status = SimulationStatus.INTERRUPTED
        message = f"interrupted at t = {scheme.t:.6g}; the data up to then are kept"
        if not detector.times or detector.times[-1] < scheme.t:
            try:
                sample()
            except KeyboardInterrupt:  # pragma: no cover - a second Ctrl-C
                pass
    finally:
        if bar is not None:
            bar.close()
    final = scheme.coefficients()
    if not snap_t or snap_t[-1] < scheme.t:
        snap_t.append(scheme.t)
        snaps.append(final)
    if min_slope < 0:
        message += (
            f"; the landing map folded (min dT/dxi = {min_slope:.3g}): several takeoff points land at one "
            "point, the gain is still exact but spectral accuracy is reduced"
        )
    n_samples = len(detector.times)
    return SimulationResult(
        status=status,
        message=message,
        parameters=parameters,
        length=length,
        wavelengths=wavelengths,
        times=np.asarray(detector.times),
        a1=np.asarray(detector.amplitudes),
        phase=np.asarray(detector.phases),
        phase_velocity=np.asarray(detector.velocities),
        mean_height=np.asarray(means[:n_samples]),
        snapshot_times=np.asarray(snap_t),
        snapshots=np.asarray(snaps, dtype=complex).reshape(len(snaps), n_modes),
        final_coefficients=final,
        t_end=scheme.t,
        steps=scheme.steps,
        evaluations=scheme.evaluations,
        min_landing_slope=float(min_slope) if math.isfinite(min_slope) else math.nan,
        wall_time=time.perf_counter() - start,
    )
