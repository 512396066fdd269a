"""``simulate``: integrate the ripple equation to a steady state [KBH eq. 8, Sec. V].

The time loop (:class:`_Runner`) advances the scheme and asks the pieces of the
run what to do: the samples and profiles it keeps (``_snapshots``), the
steady-state test (``_steady``), the verdict at a steady state (``_verdict``,
from the Newton check of ``_verify``), the resolution changes (``_modes``) and
the result (``_assemble``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any, TypeVar

import numpy as np

from .._errors import SaltationError
from .._fourier import from_grid
from .._status import Outcome
from .._threads import one_blas_thread
from .._validation import check_integer, check_positive
from ..diagnostics import ripple_shape
from ..limits import check_memory, paper_memory, spectral_memory
from ..models import SaltationModel
from ._assemble import assemble, run_parameters
from ._modes import doubled, one_ripple
from ._options import DEFAULT_AMPLITUDE, INITS, InitialBed, Output, Resolution, SteadyStateCriterion
from ._result import SimulationResult
from ._schemes import Scheme, StepSizeError, get_method
from ._snapshots import Series, Snapshots, spread
from ._steady import SteadyStateDetector
from ._verdict import judge
from ._verify import check_steady, dominant_mode

__all__ = ["simulate", "initial_coefficients", "INITS", "DEFAULT_MODES_PER_WAVELENGTH"]

#: Default Fourier coefficients per ripple wavelength in the domain (c_0 included
#: once): harmonics up to about 30 k, far below round-off for the paper's ripples.
DEFAULT_MODES_PER_WAVELENGTH = 32
#: Coefficients per wavelength the adaptive resolution starts from (it doubles them
#: as needed): the resolution that meets 1e-8 over the paper's range (J <= 4.8).
ADAPTIVE_START_MODES_PER_WAVELENGTH = 32
#: Default cap of the adaptive resolution, per wavelength.
DEFAULT_MAX_MODES_PER_WAVELENGTH = 256
#: Another mode becomes the tracked fundamental when it exceeds the current one by this factor.
FUNDAMENTAL_SWITCH_RATIO = 1.5
#: Longest period (L0) on which a flight of length 1 is resolved: the round-off of x
#: must stay below 1e-3 of it.
UNRESOLVABLE_LENGTH = 1e-3 / float(np.finfo(float).eps)
#: The companion run that estimates the time error of a run stopped at t_end takes
#: tolerances this many times tighter (:meth:`_Runner.time_error`).
TIME_ERROR_TIGHTENING = 16.0
#: Fewest coefficients per wavelength: the fundamental and two harmonics must be
#: resolved for the diagnostics.
MIN_MODES_PER_WAVELENGTH = 4

_O = TypeVar("_O")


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
        bed = InitialBed(init, amplitude)
        A = bed.a1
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


def _largest_difference(a: np.ndarray, b: np.ndarray) -> float:
    """``max_m |a_m - b_m|`` over the modes ``m >= 1``, the shorter array zero-padded."""
    n = max(a.size, b.size)
    diff = np.zeros(n, dtype=complex)
    diff[: a.size] += a
    diff[: b.size] -= b
    return float(np.max(np.abs(diff[1:]), initial=0.0))


def _validate_model(model: Any) -> SaltationModel:
    if not isinstance(model, SaltationModel):
        raise TypeError(f"model must be a SaltationModel instance (e.g. saltation.get_model('no', J)), got {model!r}")
    return model


def _option(name: str, value: _O | None, cls: type[_O]) -> _O:
    """The option object, its defaults for None; anything else is a TypeError naming the argument."""
    if value is None:
        return cls()
    if not isinstance(value, cls):
        raise TypeError(f"{name} must be a {cls.__name__} (saltation.simulation.{cls.__name__}), got {value!r}")
    return value


def simulate(
    model: SaltationModel,
    k: float,
    *,
    wavelengths: int = 1,
    init: str | np.ndarray | InitialBed = "sine",
    t_end: float | None = None,
    method: str | type[Scheme] = "spectral",
    options: Any = None,
    resolution: Resolution | None = None,
    steady: SteadyStateCriterion | None = None,
    output: Output | None = None,
) -> SimulationResult:
    """Integrate :math:`h_t = h_{xx} + J(d\\xi/dx - 1)` [KBH eq. 8] on a periodic domain.

    The domain holds ``wavelengths`` ripples of wave number ``k`` (length
    ``wavelengths * 2 pi / k``, in units of L0). The run ends at a steady ripple
    (see :class:`SteadyStateCriterion`), at the flat bed, at ``t_end`` (or
    ``steady.max_time``), at ``steady.max_steps``, or on Ctrl-C (status
    ``INTERRUPTED``, the data so far kept).

    Parameters
    ----------
    model : SaltationModel
        The saltation relation and flux, e.g. ``get_model("no", 4.7)``.
    k : float
        Wave number of the initial ripple (1/L0), > 0.
    wavelengths : int
        Ripples per period.
    init : {"sine", "noise"}, InitialBed or array
        Initial condition: a name (its default amplitude), an :class:`InitialBed`
        (name, amplitude, seed), or an array of coefficients or heights (see
        :func:`initial_coefficients`).
    t_end : float, optional
        Latest time (units of L0^2/D); default ``steady.max_time``.
    method : {"spectral", "paper"} or Scheme subclass
        See :data:`saltation.simulation.METHODS`.
    options : SpectralOptions or PaperOptions, optional
        Options of the scheme (the exponential integrator's variant and
        tolerances, or the paper scheme's grid).
    resolution : Resolution, optional
        Forced or adaptive modes, the requested accuracy ``tol`` of the steady
        a1 and phase velocity, and whether the steady state is verified
        against the travelling ripple (default: adaptive, ``tol = 1e-8``, verified).
    steady : SteadyStateCriterion, optional
        When the run counts as steady or flat, its longest time and most steps.
    output : Output, optional
        Stored profiles (``max_snapshots``, ``snapshot_interval``) and the progress bar.

    Returns
    -------
    SimulationResult

    Raises
    ------
    ValueError, TypeError
        Bad input, naming the argument.
    SaltationError
        Blow-up (non-finite state), or a step size below ``dt_min`` at the most modes allowed.

    Examples
    --------
    >>> from saltation.simulation import InitialBed, Output, Resolution, simulate
    >>> run = simulate(get_model("no", 4.7), 4.49, init=InitialBed("noise", amplitude=1e-3, seed=1),
    ...                resolution=Resolution(n_modes=32), output=Output(snapshot_interval=0.5))  # doctest: +SKIP
    """
    model = _validate_model(model)
    k = check_positive("k", k)
    wavelengths = check_integer("wavelengths", wavelengths)
    resolution = _option("resolution", resolution, Resolution)
    criterion = _option("steady", steady, SteadyStateCriterion)
    output = _option("output", output, Output)
    if isinstance(init, str):
        init = InitialBed(init)
    scheme_class = get_method(method)
    t_stop = criterion.max_time if t_end is None else check_positive("t_end", t_end)
    n_modes, max_modes, verify = resolution.n_modes, resolution.max_modes, resolution.verify
    # Which size the caller set, for the memory check's message.
    given = "n_modes" if n_modes is not None else "max_modes" if max_modes is not None else "wavelengths"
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
    bed = init if isinstance(init, InitialBed) else None
    sizes = {
        "n_modes": n_modes,
        "max_modes": max_modes,
        "wavelengths": wavelengths,
        "max_snapshots": output.max_snapshots,
    }
    _check_memory(
        scheme_class, sizes, adaptive=adaptive, verify=verify, options=options, given=given,
        companion=output.time_error and t_end is not None,
        amplitude=bed.a1 if bed is not None else DEFAULT_AMPLITUDE["sine"], length=length,
    )  # fmt: skip
    if bed is not None:
        c0 = initial_coefficients(bed.kind, n_modes, wavelengths, bed.amplitude, bed.seed)
    else:
        c0 = initial_coefficients(init, n_modes, wavelengths)  # type: ignore[arg-type]
    with np.errstate(under="ignore"):  # kappa^2 of an unresolvably long domain underflows to 0: harmless
        scheme = scheme_class(model, length, n_modes, options, fundamental=wavelengths)
    scheme.start(c0)
    parameters = run_parameters(
        model, k, wavelengths=wavelengths, n_modes=n_modes, adaptive=adaptive, resolution=resolution,
        max_modes=max_modes, scheme=scheme, init=init, t_end=t_end, criterion=criterion,
    )  # fmt: skip
    run = _Runner(
        model=model,
        scheme=scheme,
        criterion=criterion,
        length=length,
        wavelengths=wavelengths,
        tol=resolution.tol,
        adaptive=adaptive,
        max_modes=max_modes,
        snapshots=Snapshots(output.max_snapshots, output.snapshot_interval),
        verify=verify,
    )
    run.initial = c0 if output.time_error else None
    return run.run(t_stop, parameters, progress=output.progress)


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
    companion: bool = False,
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
    # A run stopped at t_end also holds the companion run of its time-error estimate.
    need = spectral_memory(top, snapshots=max_snapshots, check_modes=check, companion=companion)
    check_memory(need, label=given, value=sizes[given], what=f"the spectral simulation ({top} modes)")


class _Runner:
    """The time loop of :func:`simulate`: advance, sample, test for a steady state, act on the verdict."""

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
        snapshots: Snapshots,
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
        self.detector = SteadyStateDetector(criterion, 2.0 * np.pi * wavelengths / length)
        # Output series persist across detector resets (mode doubling, a new fundamental).
        self.series = Series()
        self.snapshots = snapshots
        self.steps_before = 0
        self.evaluations_before = 0
        self.notes: list[str] = []
        self.error_estimate = math.nan
        self._time_error = math.inf
        self.bar: Any = None
        self.t_stop = math.inf
        #: (coefficients, time, ripples) of a run finished on one ripple (:meth:`refine_one_ripple`).
        self.final: tuple[np.ndarray, float, int] | None = None
        #: The initial coefficients, for the companion run of :meth:`time_error`.
        self.initial: np.ndarray | None = None
        #: (modes, whether some mode of the domain grows on the flat bed), for :meth:`flat`.
        self._grows: tuple[int, bool] | None = None

    @property
    def n_quad(self) -> int | None:
        return getattr(self.scheme.options, "n_quad", None)

    @property
    def steps(self) -> int:
        return self.steps_before + self.scheme.steps

    @property
    def evaluations(self) -> int:
        return self.evaluations_before + self.scheme.evaluations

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
        slope = self.model.min_landing_slope(c, self.length, self.n_quad)
        self.series.add(scheme.t, shape.a1, scheme.phase, self.detector.phase_velocity, shape.mean_height, slope)
        self.snapshots.at_sample(scheme.t, c)

    def flat(self) -> bool:
        """Whether the bed has gone flat for good: below ``flat_tol`` where every mode of the domain
        decays, or exactly flat (a fixed point). Where some mode grows, a bed below ``flat_tol``
        (a small start) is no end state: it grows."""
        c = self.scheme.coefficients()
        amplitude = 2.0 * float(np.max(np.abs(c[1:]), initial=0.0))
        if not amplitude < self.criterion.flat_tol:
            return False
        return amplitude == 0.0 or not self.domain_grows(c.size)

    def domain_grows(self, n_modes: int) -> bool:
        """Whether some mode of the domain (wave numbers 2 pi m / length, 1 <= m < n_modes) grows
        on the flat bed: the real part of the law's linear symbol [KBH eq. 20] is positive."""
        if self._grows is None or self._grows[0] != n_modes:
            kappa = 2.0 * np.pi * np.arange(1, max(n_modes, 2)) / self.length
            with np.errstate(all="ignore"):
                sigma = np.asarray(self.model.linear_symbol(kappa)).real
            self._grows = (n_modes, bool(np.any(sigma > 0.0)))
        return self._grows[1]

    # ------------------------------------------------------------- resolution
    def double_modes(self, why: str) -> bool:
        """Continue on twice the modes from the current state; False at ``max_modes``."""
        old = self.scheme
        if 2 * old.n_modes > self.max_modes:
            return False
        self.steps_before += old.steps
        self.evaluations_before += old.evaluations
        self.scheme = doubled(old, self.model, self.length)
        self.detector = SteadyStateDetector(self.criterion, self.detector.k)
        self._time_error = math.inf
        self.notes.append(f"modes {old.n_modes} -> {self.scheme.n_modes} at t = {old.t:.4g} ({why})")
        return True

    def verify(self) -> tuple[Outcome, str] | None:
        """At a steady state by the criterion: the verdict, or None to keep integrating."""
        scheme = self.scheme
        if not self.verify_steady:
            return Outcome.STEADY, (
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
        verdict = judge(
            check,
            spectral=scheme.spectral,
            tol=self.tol,
            adaptive=self.adaptive,
            n_modes=scheme.n_modes,
            max_modes=self.max_modes,
            previous_time_error=self._time_error,
            min_slope=self.series.min_slope,
        )
        if scheme.spectral and check.ripple is not None:
            self._time_error = check.time_error
        if verdict.error_estimate is not None:
            self.error_estimate = verdict.error_estimate
        if verdict.action == "stop":
            assert verdict.status is not None
            return verdict.status, verdict.message
        if verdict.action == "one-ripple":
            return self.refine_one_ripple(check.fundamental)
        if verdict.action == "double":
            self.double_modes(verdict.message)
            return None
        self.detector.reset()  # "wait"
        return None

    def refine_one_ripple(self, m: int) -> tuple[Outcome, str]:
        """Go on with one wavelength of the selected ripple, at twice the modes.

        The state is ``m`` identical ripples (verified: the other modes are below
        ``tol``), and that subspace is invariant, so the rest of the run (more
        modes until the error estimate meets ``tol``) is the same on one period
        ``L / m`` at a fraction of the cost; its samples continue this run's and
        its final state is spread back over the domain.
        """
        old = self.scheme
        sub_scheme = one_ripple(old, self.model, self.length, m)
        sub = _Runner(
            model=self.model,
            scheme=sub_scheme,
            criterion=self.criterion,
            length=self.length / m,
            wavelengths=1,
            tol=self.tol,
            adaptive=True,
            max_modes=max(self.max_modes // m, sub_scheme.n_modes),
            # The same store, spread back over the m ripples: the times stay on this run's schedule.
            snapshots=self.snapshots,
            verify=True,
        )
        self.snapshots.ripples *= m
        self.notes.append(
            f"{m} identical ripples from t = {old.t:.4g}: refined on one of them "
            f"({sub_scheme.n_modes // 2} -> {sub_scheme.n_modes} modes)"
        )
        try:
            return sub.loop(self.t_stop)
        finally:
            # Also after Ctrl-C: what the sub-run computed is this run's.
            self.steps_before += old.steps + sub.steps
            self.evaluations_before += old.evaluations + sub.evaluations
            self.series.extend(sub.series)
            self.snapshots.ripples //= m
            self.notes += sub.notes
            self.error_estimate = sub.error_estimate
            self.final = (spread(sub.scheme.coefficients(), m), sub.scheme.t, m)

    # ------------------------------------------------------------------- loop
    def advance(self, t_limit: float, output_time: float) -> None:
        try:
            if math.isfinite(output_time):
                self.scheme.advance(t_limit, output_time=output_time)
            else:  # (a scheme written for the one-argument advance runs without an interval)
                self.scheme.advance(t_limit)
        except StepSizeError:
            if not (self.adaptive and self.double_modes("the step size fell to its floor")):
                raise

    @one_blas_thread  # the samples between steps evaluate landing sums too (saltation._threads)
    def run(self, t_stop: float, parameters: dict[str, Any], *, progress: bool) -> SimulationResult:
        start = time.perf_counter()
        status, message = Outcome.NOT_STEADY, ""
        parameters["resolvable"] = bool(self.length <= UNRESOLVABLE_LENGTH)
        if not parameters["resolvable"]:
            status = Outcome.UNRESOLVED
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
            status = Outcome.INTERRUPTED
            message = f"interrupted at t = {self.scheme.t:.6g}; the data up to then are kept"
            if self.final is None and (not self.series.times or self.series.times[-1] < self.scheme.t):
                try:
                    self.sample()
                except KeyboardInterrupt:  # pragma: no cover - a second Ctrl-C
                    pass
        finally:
            if bar is not None:
                bar.close()
        return self.result(status, message, parameters, start)

    def loop(self, t_stop: float) -> tuple[Outcome, str]:
        """Integrate until a stopping rule holds; the status and message."""
        self.t_stop = t_stop
        bar = self.bar
        status, message = Outcome.NOT_STEADY, ""
        self.sample()
        self.snapshots.store_due(self.scheme.t, self.scheme.land)
        while True:
            if self.flat():
                status = Outcome.FLAT
                if self.domain_grows(self.scheme.coefficients().size):
                    message = "the bed is exactly flat: a fixed point, with no perturbation to grow"
                else:
                    message = f"decayed to the flat bed (amplitude < {self.criterion.flat_tol:g})"
                break
            if self.detector.steady:
                verdict = self.verify()
                if verdict is not None:
                    status, message = verdict
                    break
            if self.scheme.t >= t_stop:
                status = Outcome.NOT_STEADY
                message = f"reached t = {self.scheme.t:.6g} before a steady state"
                break
            if self.steps >= self.criterion.max_steps:
                status = Outcome.MAX_STEPS
                message = (
                    f"reached max_steps = {self.criterion.max_steps} at t = {self.scheme.t:.6g} before a steady state"
                )
                break
            t_before = self.scheme.t
            # Output times are landed on from the last accepted step, never stepped to: the run's
            # steps (and so its answer) are the same whatever is stored.
            self.advance(t_stop, self.snapshots.next_time())
            self.snapshots.store_due(self.scheme.t, self.scheme.land)
            if bar is not None:
                bar.update(self.scheme.t - t_before)
            if self.detector.due(self.scheme.t) or self.scheme.t >= t_stop:
                self.sample()
        return status, message

    def time_error(self, final: np.ndarray, t_final: float) -> float:
        """Estimated time-discretisation error of the run, relative to the largest mode of its final state.

        Twice the largest difference (over the modes ``m >= 1``, at the final state and
        at the stored profiles) from a companion run
        of the same scheme from the same start to the same time at a
        :data:`TIME_ERROR_TIGHTENING` times tighter step tolerance. The sums of the
        steps' local error estimates were no substitute: the schemes lose order on
        this stiff problem (their doubling estimate fell 7x short) while the ripple's
        relaxation damps most local errors (the sum overshot 500x); the companion run
        came within 0.6-7x of the error measured against a 1e-10 run on transients of
        the Nishimori-Ouchi model (tests/test_transients.py). NaN where the scheme has no
        step control (the paper's), or where the companion cannot run.
        """
        scheme, c0 = self.scheme, self.initial
        size = float(np.max(np.abs(final[1:]), initial=0.0))
        if not scheme.adaptive_step or c0 is None or size == 0.0:
            return math.nan
        opts = scheme.options
        tight = dataclasses.replace(
            opts, change_tol=opts.change_tol / TIME_ERROR_TIGHTENING, rtol=opts.rtol / TIME_ERROR_TIGHTENING
        )
        budget = TIME_ERROR_TIGHTENING * max(self.steps, 1) + 100
        # The stored profiles before t_final, compared where the companion lands on their times.
        stored = [(t, c) for t, c in zip(self.snapshots.times, self.snapshots.profiles, strict=True) if t < t_final]
        worst = 0.0
        try:
            with np.errstate(under="ignore"):
                twin = type(scheme)(self.model, self.length, c0.size, tight, fundamental=self.wavelengths)
                twin.start(c0)
                while twin.t < t_final and twin.steps < budget:
                    twin.advance(t_final)
                    while stored and stored[0][0] <= twin.t:
                        t, c = stored.pop(0)
                        worst = max(worst, _largest_difference(c, twin.land(t)))
        except (SaltationError, KeyboardInterrupt, ValueError):
            return math.nan  # no estimate: the run's own result stands
        if twin.t < t_final:
            return math.nan
        worst = max(worst, _largest_difference(final, twin.coefficients()))
        return 2.0 * worst / size

    def result(self, status: Outcome, message: str, parameters: dict[str, Any], start: float) -> SimulationResult:
        scheme = self.scheme
        final = self.final or (scheme.coefficients(), scheme.t, scheme.fundamental)
        time_error = math.nan
        if status is Outcome.NOT_STEADY and self.final is None:
            # Stopped before a steady state (whose error the Newton check measures): the error of
            # the transient is that of its steps.
            if self.series.min_slope < 0:
                # A folded landing map makes the remainder non-smooth in time: a companion run
                # fell 30x short there, so no number is given.
                time_error = math.nan
                message += "; no estimate of the time-discretisation error (the landing map folded)"
            elif math.isfinite(time_error := self.time_error(final[0], final[1])):
                message += (
                    f"; estimated time-discretisation error {time_error:.2g} (relative to the largest mode; "
                    "a smaller `rtol` lowers it)"
                )
        return assemble(
            status,
            message,
            parameters,
            length=self.length,
            wavelengths=self.wavelengths,
            series=self.series,
            snapshots=self.snapshots,
            final=final,
            steps=self.steps,
            evaluations=self.evaluations,
            notes=self.notes,
            error_estimate=self.error_estimate,
            time_error=time_error,
            wall_time=time.perf_counter() - start,
        )
