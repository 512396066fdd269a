"""``simulate``: integrate the ripple equation to a steady state [KBH eq. 8, Sec. V]."""

from __future__ import annotations

import math
import time
from typing import Any

import numpy as np

from .._fourier import from_grid
from .._validation import check_choice, check_integer, check_positive
from ..diagnostics import DEFAULT_ACCURACY, ripple_shape
from ..limits import check_memory, paper_memory, spectral_memory
from ..models import SaltationModel
from ._options import SteadyStateCriterion
from ._result import SimulationResult, SimulationStatus
from ._schemes import Scheme, StepSizeError, get_method
from ._steady import SteadyStateDetector
from ._verify import SteadyCheck, check_steady, dominant_mode

__all__ = ["simulate", "initial_coefficients", "INITS", "DEFAULT_MODES_PER_WAVELENGTH"]

#: Default Fourier coefficients per ripple wavelength in the domain (c_0 included
#: once): harmonics up to about 30 k, far below round-off for the paper's ripples.
DEFAULT_MODES_PER_WAVELENGTH = 32
#: Coefficients per wavelength the adaptive resolution starts from (it doubles them
#: as needed): the resolution that meets 1e-8 over the paper's range (J <= 4.8).
ADAPTIVE_START_MODES_PER_WAVELENGTH = 32
#: Default cap of the adaptive resolution, per wavelength.
DEFAULT_MAX_MODES_PER_WAVELENGTH = 256
#: A steady state is verified once its distance from the fixed point is below
#: this fraction of ``tol`` (the distance decays exponentially: cheap to wait).
TIME_ERROR_FRACTION = 0.1
#: The approach to the fixed point counts as stalled when the time error did not
#: fall below this fraction of its value at the previous check (a slow but
#: steady exponential approach is waited for).
STAGNATION = 0.99
#: Another mode becomes the tracked fundamental when it exceeds the current one by this factor.
FUNDAMENTAL_SWITCH_RATIO = 1.5
#: Longest period (L0) on which a flight of length 1 is resolved: the round-off of x
#: must stay below 1e-3 of it.
UNRESOLVABLE_LENGTH = 1e-3 / float(np.finfo(float).eps)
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
    tol: float = DEFAULT_ACCURACY,
    max_modes: int | None = None,
    verify: bool = True,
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
        Force this many Fourier coefficients ``c_0..c_{n_modes-1}`` (at least
        ``4 * wavelengths``). By default the spectral scheme chooses them: it
        starts from ``16 * wavelengths``, doubles them when the spectrum's tail
        grows or the step size fails, and at the steady state checks the result
        against the travelling ripple of the same modes and of twice the modes
        (:func:`saltation.simulation.check_steady`), doubling until the error
        estimate meets ``tol``. The paper's scheme uses ``n_sites // 2``.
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
    tol : float
        Requested relative accuracy of the steady a1 and phase velocity (see
        :func:`saltation.diagnostics.relative_difference`); the result's
        ``error_estimate`` is checked against it.
    max_modes : int, optional
        Most modes of the adaptive resolution (default ``256 * wavelengths``).
    verify : bool
        Check the steady state against the travelling ripple (the error
        estimate, and the adaptive resolution, need it). ``False`` stops at the
        steady-state criterion alone, as saltation 0.1 did: no error estimate.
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
        Blow-up (non-finite state), or a step size below ``dt_min`` at the most modes allowed.
    """
    model = _validate_model(model)
    k = check_positive("k", k)
    wavelengths = check_integer("wavelengths", wavelengths)
    # Which size the caller set, for the memory check's message.
    given = "n_modes" if n_modes is not None else "max_modes" if max_modes is not None else "wavelengths"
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
    tol = check_positive("tol", tol)
    if not isinstance(verify, bool):
        raise TypeError(f"verify must be a bool, got {verify!r}")
    adaptive = n_modes is None and scheme_class.spectral and verify
    if max_modes is None:
        max_modes = DEFAULT_MAX_MODES_PER_WAVELENGTH * wavelengths
    max_modes = check_integer("max_modes", max_modes, minimum=MIN_MODES_PER_WAVELENGTH * wavelengths)
    if n_modes is None:
        if not scheme_class.spectral:
            # A grid scheme: the coefficients its sites hold.
            n_sites = (options or scheme_class.options_class()).n_sites
            n_modes = n_sites // 2
        else:
            n_modes = min(ADAPTIVE_START_MODES_PER_WAVELENGTH * wavelengths, max_modes)
    n_modes = check_integer("n_modes", n_modes, minimum=MIN_MODES_PER_WAVELENGTH * wavelengths)
    length = wavelengths * 2.0 * np.pi / k
    sizes = {"n_modes": n_modes, "max_modes": max_modes, "wavelengths": wavelengths, "max_snapshots": max_snapshots}
    _check_memory(scheme_class, sizes, adaptive=adaptive, verify=verify, options=options, given=given,
                  amplitude=DEFAULT_AMPLITUDE.get(str(init), 0.1) if amplitude is None else amplitude,
                  length=length)  # fmt: skip
    c0 = initial_coefficients(init, n_modes, wavelengths, amplitude, seed)
    with np.errstate(under="ignore"):  # kappa^2 of an unresolvably long domain underflows to 0: harmless
        scheme = scheme_class(model, length, n_modes, options, fundamental=wavelengths)
    scheme.start(c0)

    parameters: dict[str, Any] = {
        "model": model.name,
        "law_parameters": dict(getattr(model, "parameter_values", {})),
        "J": model.J,
        "k": k,
        "wavelengths": wavelengths,
        "n_modes": n_modes,
        "adaptive": adaptive,
        "verify": verify,
        "tol": tol,
        "max_modes": max_modes,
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
    run = _Runner(
        model=model,
        scheme=scheme,
        criterion=criterion,
        length=length,
        wavelengths=wavelengths,
        tol=tol,
        adaptive=adaptive,
        max_modes=max_modes,
        max_snapshots=max_snapshots,
        snapshot_interval=snapshot_interval,
        verify=verify,
    )
    return run.run(t_stop, parameters, progress=progress)


def _check_memory(
    scheme_class: Any,
    sizes: dict[str, int],
    *,
    adaptive: bool,
    verify: bool,
    options: Any,
    given: str,
    amplitude: float,
    length: float,
) -> None:
    """Refuse, before any allocation, a run whose peak memory (saltation.limits) exceeds what is available."""
    n_modes, max_modes, wavelengths, max_snapshots = (sizes[key] for key in sizes)
    if not scheme_class.spectral:
        n_sites = (options or scheme_class.options_class()).n_sites
        need = paper_memory(n_sites, amplitude=float(amplitude), length=length / wavelengths, snapshots=max_snapshots)
        check_memory(need, label="n_sites", value=n_sites, what="the paper's scheme")
        return
    # The run may double its modes up to max_modes; its steady check solves one wavelength at twice the modes.
    top = max(n_modes, max_modes) if adaptive else n_modes
    check = 2 * max(top // wavelengths, 1) if verify else None
    need = spectral_memory(top, snapshots=max_snapshots, check_modes=check)
    check_memory(need, label=given, value=sizes[given], what=f"the spectral simulation ({top} modes)")


class _Runner:
    """The time loop of :func:`simulate`: sampling, steady-state checks, mode doubling, snapshots."""

    def __init__(
        self,
        *,
        model: SaltationModel,
        scheme: Scheme,
        criterion: SteadyStateCriterion,
        length: float,
        wavelengths: int,
        tol: float,
        adaptive: bool,
        max_modes: int,
        max_snapshots: int,
        snapshot_interval: float | None,
        verify: bool = True,
    ) -> None:
        self.model = model
        self.verify_steady = verify
        self.scheme = scheme
        self.criterion = criterion
        self.length = length
        self.wavelengths = wavelengths
        self.tol = tol
        self.adaptive = adaptive
        self.max_modes = max_modes
        self.max_snapshots = max_snapshots
        self.snap_dt = snapshot_interval
        self.detector = SteadyStateDetector(criterion, 2.0 * np.pi * wavelengths / length)
        # Output series persist across detector resets (mode doubling, a new fundamental).
        self.times: list[float] = []
        self.amplitudes: list[float] = []
        self.phases: list[float] = []
        self.velocities: list[float] = []
        self.means: list[float] = []
        self.snap_t: list[float] = []
        self.snaps: list[np.ndarray] = []
        self.stride = 1
        self.n_checks = 0
        self.min_slope = math.inf
        self.steps_before = 0
        self.evaluations_before = 0
        self.notes: list[str] = []
        self.error_estimate = math.nan
        self._time_error = math.inf
        self.bar: Any = None
        self.t_stop = math.inf
        #: (coefficients, time, ripples) of a run finished on one ripple (:meth:`refine_one_ripple`).
        self.final: tuple[np.ndarray, float, int] | None = None

    @property
    def n_quad(self) -> int | None:
        return getattr(self.scheme.options, "n_quad", None)

    @property
    def steps(self) -> int:
        return self.steps_before + self.scheme.steps

    # ---------------------------------------------------------------- samples
    def sample(self) -> None:
        scheme = self.scheme
        c = scheme.coefficients()
        dominant = dominant_mode(c)
        if dominant != scheme.fundamental and abs(c[dominant]) > FUNDAMENTAL_SWITCH_RATIO * abs(c[scheme.fundamental]):
            # Another wave number has taken over (a pattern from noise selects its own): follow it.
            scheme.track_mode(dominant)
            self.detector = SteadyStateDetector(self.criterion, 2.0 * np.pi * dominant / self.length)
        shape = ripple_shape(c, wavelengths=scheme.fundamental, n_harmonics=1)
        self.detector.add(scheme.t, shape.a1, scheme.phase)
        self.times.append(scheme.t)
        self.amplitudes.append(shape.a1)
        self.phases.append(scheme.phase)
        self.velocities.append(self.detector.phase_velocity)
        self.means.append(shape.mean_height)
        if self.snap_dt is None and self.n_checks % self.stride == 0:
            self._store(scheme.t, c)
        self.n_checks += 1
        self.min_slope = min(self.min_slope, self.model.min_landing_slope(c, self.length, self.n_quad))

    def _store(self, t: float, c: np.ndarray) -> None:
        self.snap_t.append(t)
        self.snaps.append(c)
        if len(self.snaps) > self.max_snapshots:
            del self.snap_t[1::2], self.snaps[1::2]
            if self.snap_dt is None:
                self.stride *= 2
            else:
                self.snap_dt *= 2.0

    def next_snapshot(self) -> float:
        return math.inf if self.snap_dt is None else len(self.snap_t) * self.snap_dt

    def snapshot_if_due(self) -> None:
        # Evenly spaced profiles (snapshot_interval): the step was capped to land on the time.
        if self.snap_dt is None or self.scheme.t < self.next_snapshot() * (1.0 - 1e-12):
            return
        self._store(self.scheme.t, self.scheme.coefficients())

    def flat(self) -> bool:
        c = self.scheme.coefficients()
        return bool(2.0 * float(np.max(np.abs(c[1:]), initial=0.0)) < self.criterion.flat_tol)

    # ------------------------------------------------------------- resolution
    def double_modes(self, why: str) -> bool:
        """Continue on twice the modes from the current state; False at ``max_modes``."""
        old = self.scheme
        n = 2 * old.n_modes
        if n > self.max_modes:
            return False
        c = np.zeros(n, dtype=complex)
        c[: old.n_modes] = old.coefficients()
        new = type(old)(self.model, self.length, n, old.options, fundamental=old.fundamental)
        new.restart(c, old.t, phase=old.phase, dt=old.dt)
        self.steps_before += old.steps
        self.evaluations_before += old.evaluations
        self.scheme = new
        self.detector = SteadyStateDetector(self.criterion, self.detector.k)
        self._time_error = math.inf
        self.notes.append(f"modes {old.n_modes} -> {n} at t = {old.t:.4g} ({why})")
        return True

    def verify(self) -> tuple[SimulationStatus, str] | None:
        """At a steady state by the criterion: the verdict, or None to keep integrating."""
        scheme = self.scheme
        if not self.verify_steady:
            return SimulationStatus.STEADY, (
                f"steady ripple: a1 and phase velocity stationary to {self.criterion.steady_tol:g} (not verified)"
            )
        check = check_steady(
            self.model,
            scheme.coefficients(),
            self.length,
            self.detector.phase_velocity,
            n_quad=self.n_quad,
            tol=self.tol,
            resolved_reference=not scheme.spectral,
        )
        if not scheme.spectral:
            # The paper's scheme: its whole error, measured against the resolved ripple.
            self.error_estimate = check.error_estimate
            return SimulationStatus.STEADY, (
                f"steady ripple; differs from the travelling ripple resolved to {self.tol:g} by "
                f"{check.time_error:.2g} (relative, a1 and v)"
            )
        if check.ripple is None and check.reason.startswith("modes off"):
            self.detector.reset()
            return None
        if check.ripple is None:
            self.error_estimate = math.nan
            return SimulationStatus.UNRESOLVED, (
                f"a1 and v stationary, but the error could not be estimated: {check.reason}; "
                "try more modes (--modes) or a smaller step (--dt-max)"
            )
        previous, self._time_error = self._time_error, check.time_error
        if check.time_error > TIME_ERROR_FRACTION * self.tol and check.time_error < STAGNATION * previous:
            # Still approaching the fixed point (exponentially, however slowly): integrate on.
            self.detector.reset()
            return None
        self.error_estimate = check.error_estimate
        if check.error_estimate <= self.tol:
            return SimulationStatus.STEADY, (
                f"steady ripple, verified: the travelling ripple of the same {scheme.n_modes} modes is "
                f"{check.time_error:.1e} away, estimated error {check.error_estimate:.1e} (relative, a1 and v)"
            )
        if check.truncation_error > check.time_error and self.adaptive:
            if check.fundamental > 1 and 2 * scheme.n_modes <= self.max_modes:
                return self.refine_one_ripple(check)
            if self.double_modes(f"error estimate {check.error_estimate:.1e} > tol"):
                return None
        if not self.adaptive:
            # The modes were forced: the run did reach its steady state; say how accurate it is.
            return SimulationStatus.STEADY, (
                f"steady ripple with the {scheme.n_modes} modes asked for; estimated error "
                f"{check.error_estimate:.1e} > tol = {self.tol:g} (relative, a1 and v): leave the modes "
                "to the adaptive resolution (no --modes) to meet it"
            )
        if check.truncation_error > check.time_error:
            return SimulationStatus.UNRESOLVED, (
                f"steady ripple, but NOT resolved to tol = {self.tol:g}: estimated error "
                f"{check.error_estimate:.1e} with {scheme.n_modes} modes (the landing map "
                f"{'folds' if self.min_slope < 0 else 'is steep'}, min dT/dxi = {self.min_slope:.3g}); "
                "raise --max-modes or --modes, or loosen --tol"
            )
        return SimulationStatus.UNRESOLVED, (
            f"steady ripple, but NOT resolved to tol = {self.tol:g}: the time integration settles "
            f"{check.time_error:.1e} from the fixed point of its {scheme.n_modes} modes (estimated error "
            f"{check.error_estimate:.1e}); lower --rtol or --dt-max, or loosen --tol"
        )

    def refine_one_ripple(self, check: SteadyCheck) -> tuple[SimulationStatus, str]:
        """Go on with one wavelength of the selected ripple, at twice the modes.

        The state is ``check.fundamental`` identical ripples (verified: the other
        modes are below ``tol``), and that subspace is invariant, so the rest of
        the run (more modes until the error estimate meets ``tol``) is the same
        on one period ``L / m`` at a fraction of the cost; its samples continue
        this run's and its final state is spread back over the domain.
        """
        m = check.fundamental
        old = self.scheme
        reduced = old.coefficients()[::m]
        c = np.zeros(2 * reduced.size, dtype=complex)
        c[: reduced.size] = reduced
        sub_scheme = type(old)(self.model, self.length / m, c.size, old.options, fundamental=1)
        sub_scheme.restart(c, old.t, phase=old.phase, dt=old.dt)
        sub = _Runner(
            model=self.model,
            scheme=sub_scheme,
            criterion=self.criterion,
            length=self.length / m,
            wavelengths=1,
            tol=self.tol,
            adaptive=True,
            max_modes=max(self.max_modes // m, c.size),
            max_snapshots=self.max_snapshots,
            snapshot_interval=self.snap_dt,
            verify=True,
        )
        self.notes.append(
            f"{m} identical ripples from t = {old.t:.4g}: refined on one of them ({reduced.size} -> {c.size} modes)"
        )
        try:
            return sub.loop(self.t_stop)
        finally:
            # Also after Ctrl-C: what the sub-run computed is this run's.
            skip = 1 if sub.times and self.times and sub.times[0] <= self.times[-1] else 0
            self.steps_before += old.steps + sub.steps
            self.evaluations_before += old.evaluations + sub.evaluations_before + sub.scheme.evaluations
            self.min_slope = min(self.min_slope, sub.min_slope)
            self.times += sub.times[skip:]
            self.amplitudes += sub.amplitudes[skip:]
            self.phases += sub.phases[skip:]
            self.velocities += sub.velocities[skip:]
            self.means += sub.means[skip:]
            for t, snap in zip(sub.snap_t, sub.snaps, strict=True):
                if not self.snap_t or t > self.snap_t[-1]:
                    self.snap_t.append(t)
                    self.snaps.append(_spread(snap, m))
            self.notes += sub.notes
            self.error_estimate = sub.error_estimate
            self.final = (_spread(sub.scheme.coefficients(), m), sub.scheme.t, m)

    # ------------------------------------------------------------------- loop
    def advance(self, t_limit: float) -> None:
        try:
            self.scheme.advance(t_limit)
        except StepSizeError:
            if not (self.adaptive and self.double_modes("the step size fell to its floor")):
                raise

    def run(self, t_stop: float, parameters: dict[str, Any], *, progress: bool) -> SimulationResult:
        start = time.perf_counter()
        status, message = SimulationStatus.T_END, ""
        parameters["resolvable"] = bool(self.length <= UNRESOLVABLE_LENGTH)
        if not parameters["resolvable"]:
            status = SimulationStatus.UNRESOLVED
            message = (
                f"k = {parameters['k']:.3g} cannot be resolved: a period of {self.length:.3g} L0 leaves the "
                "flight length below the round-off of x; choose k > "
                f"{2.0 * np.pi * self.wavelengths / UNRESOLVABLE_LENGTH:.3g}"
            )
            with np.errstate(under="ignore"):
                self.sample()
            return self.result(status, message, parameters, start)
        bar = None
        if progress:
            from tqdm.auto import tqdm

            m = self.model
            bar = tqdm(total=t_stop, unit="t", desc=f"simulate {m.name} J={m.J:g} k={parameters['k']:g}", leave=False)
        self.bar = bar
        try:
            status, message = self.loop(t_stop)
        except KeyboardInterrupt:
            status = SimulationStatus.INTERRUPTED
            message = f"interrupted at t = {self.scheme.t:.6g}; the data up to then are kept"
            if self.final is None and (not self.times or self.times[-1] < self.scheme.t):
                try:
                    self.sample()
                except KeyboardInterrupt:  # pragma: no cover - a second Ctrl-C
                    pass
        finally:
            if bar is not None:
                bar.close()
        return self.result(status, message, parameters, start)

    def loop(self, t_stop: float) -> tuple[SimulationStatus, str]:
        """Integrate until a stopping rule holds; the status and message."""
        self.t_stop = t_stop
        bar = self.bar
        status, message = SimulationStatus.T_END, ""
        self.sample()
        self.snapshot_if_due()
        while True:
            if self.flat():
                status = SimulationStatus.FLAT
                message = f"decayed to the flat bed (amplitude < {self.criterion.flat_tol:g})"
                break
            if self.detector.steady:
                verdict = self.verify()
                if verdict is not None:
                    status, message = verdict
                    break
            if self.scheme.t >= t_stop:
                status = SimulationStatus.T_END
                message = f"reached t = {self.scheme.t:.6g} before a steady state"
                break
            if self.steps >= self.criterion.max_steps:
                status = SimulationStatus.MAX_STEPS
                message = (
                    f"reached max_steps = {self.criterion.max_steps} at t = {self.scheme.t:.6g} before a steady state"
                )
                break
            t_before = self.scheme.t
            self.advance(min(t_stop, self.next_snapshot()))
            self.snapshot_if_due()
            if bar is not None:
                bar.update(self.scheme.t - t_before)
            if self.detector.due(self.scheme.t) or self.scheme.t >= t_stop:
                self.sample()
        return status, message

    def result(
        self, status: SimulationStatus, message: str, parameters: dict[str, Any], start: float
    ) -> SimulationResult:
        scheme = self.scheme
        final, t_final, fundamental = scheme.coefficients(), scheme.t, scheme.fundamental
        if self.final is not None:
            final, t_final, fundamental = self.final
        if not self.snap_t or self.snap_t[-1] < t_final:
            self.snap_t.append(t_final)
            self.snaps.append(final)
        if self.min_slope < 0:
            message += (
                f"; the landing map folded (min dT/dxi = {self.min_slope:.3g}): several takeoff points land at "
                "one point, the gain is still exact but convergence in the modes is algebraic, not spectral"
            )
        if self.notes:
            message += "; " + "; ".join(self.notes)
        n = final.size
        snapshots = np.zeros((len(self.snaps), n), dtype=complex)
        for i, c in enumerate(self.snaps):
            snapshots[i, : c.size] = c
        parameters = dict(parameters, n_modes_final=n)
        return SimulationResult(
            status=status,
            message=message,
            parameters=parameters,
            length=self.length,
            wavelengths=self.wavelengths,
            times=np.asarray(self.times),
            a1=np.asarray(self.amplitudes),
            phase=np.asarray(self.phases),
            phase_velocity=np.asarray(self.velocities),
            mean_height=np.asarray(self.means),
            snapshot_times=np.asarray(self.snap_t),
            snapshots=snapshots,
            final_coefficients=final,
            t_end=t_final,
            steps=self.steps,
            evaluations=self.evaluations_before + scheme.evaluations,
            min_landing_slope=float(self.min_slope) if math.isfinite(self.min_slope) else math.nan,
            wall_time=time.perf_counter() - start,
            error_estimate=self.error_estimate,
            fundamental=fundamental,
        )


def _spread(reduced: np.ndarray, m: int) -> np.ndarray:
    """Coefficients of one ripple repeated ``m`` times over the domain (c_{m j} = reduced_j)."""
    out = np.zeros(m * (reduced.size - 1) + 1, dtype=complex)
    out[::m] = reduced
    return out
