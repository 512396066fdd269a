"""Frozen, validated option sets of the simulator.

:func:`~saltation.simulation.simulate` takes a few arguments (the model, the wave
number, the domain, the start, the end time, the scheme) and one option object
per concern, each checked when it is made:

* :class:`InitialBed`: the named initial profile, its amplitude and seed;
* :class:`Resolution`: forced or adaptive modes, the accuracy and whether the
  steady state is verified;
* :class:`SteadyStateCriterion`: when the run counts as steady, flat or done;
* :class:`Output`: stored profiles and the progress bar;
* :class:`SpectralOptions` (from :mod:`saltation.integrate`) or
  :class:`PaperOptions`: the options of the time-stepping scheme.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .._validation import check_choice, check_integer, check_positive
from ..diagnostics import DEFAULT_ACCURACY
from ..integrate import SpectralOptions
from ..integrate._options import VARIANTS
from ..limits import check_domain

__all__ = [
    "DEFAULT_AMPLITUDE",
    "DEFAULT_MAX_SNAPSHOTS",
    "INITS",
    "InitialBed",
    "Output",
    "PaperOptions",
    "Resolution",
    "SpectralOptions",
    "SteadyStateCriterion",
    "VARIANTS",
    "simulate_arguments",
]

#: Initial conditions by name (or pass an array).
INITS = ("sine", "noise")
#: Default amplitudes a1 of the initial conditions (units of L0/b).
DEFAULT_AMPLITUDE = {"sine": 0.1, "noise": 1e-3}
#: Most stored profile snapshots; older ones are thinned by half when exceeded.
DEFAULT_MAX_SNAPSHOTS = 400


def _check_bool(name: str, value: object) -> bool:
    if not isinstance(value, bool):
        raise TypeError(f"{name} must be a bool, got {value!r}")
    return value


@dataclass(frozen=True)
class InitialBed:
    """A named initial profile (an array of coefficients or heights is passed as ``init`` itself).

    Parameters
    ----------
    kind : {"sine", "noise"}
        ``"sine"``: ``h = A cos(k x)``, centred on ``h = 0`` (the paper's start);
        ``"noise"``: seeded random coefficients in every mode ``m >= 1`` with
        r.m.s. height ``A / sqrt 2`` (that of a sinusoid of amplitude ``A``).
    amplitude : float, optional
        ``A`` (units of L0/b), > 0; default :data:`DEFAULT_AMPLITUDE` of the kind.
    seed : int, optional
        Seed (>= 0) of ``numpy.random.default_rng`` for ``"noise"``.
    """

    kind: str = "sine"
    amplitude: float | None = None
    seed: int | None = None

    def __post_init__(self) -> None:
        check_choice("init", self.kind, INITS)
        if self.amplitude is not None:
            object.__setattr__(self, "amplitude", check_domain("amplitude", self.amplitude))
        if self.seed is not None:
            object.__setattr__(self, "seed", check_integer("seed", self.seed, minimum=0))

    @property
    def a1(self) -> float:
        """The amplitude used: the given one or the kind's default."""
        return DEFAULT_AMPLITUDE[self.kind] if self.amplitude is None else float(self.amplitude)


@dataclass(frozen=True)
class Resolution:
    """How many Fourier modes a run uses, how accurate its steady state must be, and whether it is checked.

    Parameters
    ----------
    n_modes : int, optional
        Force this many coefficients ``c_0..c_{n_modes-1}`` (at least ``4`` per
        wavelength of the domain). By default the spectral scheme chooses them:
        it starts from 32 per wavelength, doubles them when the step size fails,
        and at the steady state checks the result against the travelling ripple
        of the same modes and of twice the modes
        (:func:`saltation.simulation.check_steady`), doubling until the error
        estimate meets ``tol``. The paper's scheme uses ``n_sites // 2``.
    max_modes : int, optional
        Most modes of the adaptive resolution (default 256 per wavelength).
    tol : float
        Requested relative accuracy of the steady a1 and phase velocity (see
        :func:`saltation.diagnostics.relative_difference`); the result's
        ``error_estimate`` is checked against it.
    verify : bool
        Check the steady state against the travelling ripple (the error
        estimate, and the adaptive resolution, need it). ``False`` stops at the
        steady-state criterion alone: no error estimate.
    """

    n_modes: int | None = None
    max_modes: int | None = None
    tol: float = DEFAULT_ACCURACY
    verify: bool = True

    def __post_init__(self) -> None:
        for name in ("n_modes", "max_modes"):
            if getattr(self, name) is not None:
                object.__setattr__(self, name, check_integer(name, getattr(self, name)))
        object.__setattr__(self, "tol", check_positive("tol", self.tol))
        _check_bool("verify", self.verify)


@dataclass(frozen=True)
class Output:
    """What a run keeps besides its samples, and whether it shows its progress.

    Parameters
    ----------
    max_snapshots : int
        Most profile snapshots kept (>= 2; thinned evenly when exceeded).
    snapshot_interval : float, optional
        Store profiles at exactly t = 0, dt, 2 dt, ... (units of L0^2/D), each
        computed by a separate step from the last accepted state, so that the
        run's own steps, and its answer, are the same whatever is stored. When
        more than ``max_snapshots`` accrue, every other one is dropped and the
        interval doubled (still evenly spaced). Default: a profile at every
        steady-state check.
    progress : bool
        Show a tqdm progress bar (on stderr) over simulated time.
    time_error : bool
        Estimate the time-discretisation error of a run that stops at ``t_end``
        before a steady state, by a companion run at 16 times tighter step
        tolerances (it costs one to several times the run itself). False leaves
        ``time_error`` NaN, for runs whose accuracy the caller checks otherwise.
    """

    max_snapshots: int = DEFAULT_MAX_SNAPSHOTS
    snapshot_interval: float | None = None
    progress: bool = False
    time_error: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "max_snapshots", check_integer("max_snapshots", self.max_snapshots, minimum=2))
        if self.snapshot_interval is not None:
            object.__setattr__(self, "snapshot_interval", check_positive("snapshot_interval", self.snapshot_interval))
        _check_bool("progress", self.progress)
        _check_bool("time_error", self.time_error)


@dataclass(frozen=True)
class PaperOptions:
    """Options of the paper's explicit scheme (``method="paper"``) [KBH Sec. V].

    Parameters
    ----------
    n_sites : int
        Grid sites per period (the paper: 2^9).
    dt_factor : float
        ``dt = dt_factor * dx**2``. The paper prints ``(dx)^2/dt = 1/4``
        (``dt = 4 dx^2``), which forward Euler cannot run stably (diffusion
        alone needs ``dt <= dx^2/2``); ``1/4`` is the reading that runs
        (docs/simulation.md, errata).
    batch_steps : int
        Time steps per call of the scheme between progress updates and checks.
    """

    n_sites: int = 2**9
    dt_factor: float = 0.25
    batch_steps: int = 2000

    def __post_init__(self) -> None:
        object.__setattr__(self, "n_sites", check_integer("n_sites", self.n_sites, minimum=8))
        object.__setattr__(self, "dt_factor", check_positive("dt_factor", self.dt_factor))
        object.__setattr__(self, "batch_steps", check_integer("batch_steps", self.batch_steps))


@dataclass(frozen=True)
class SteadyStateCriterion:
    """When a run has reached a steady ripple (or the flat bed).

    The fundamental amplitude ``a1`` and phase ``phi`` are sampled every
    ``check_interval`` (or at the first step after it). Over each window between
    samples the amplitude's relative rate ``|ln(a1_i / a1_{i-1})| / dt`` and the
    drift velocity ``v_i = (phi_i - phi_{i-1}) / (k dt)`` (phase unwrapped) are
    formed; the run is steady when, for ``windows`` consecutive windows, the rate
    is below ``steady_tol`` and ``|v_i - v_{i-1}| <= steady_tol * max(1, |v_i|)``.
    The amplitude then still differs from its limit by about
    ``steady_tol / (2 sigma)`` relatively, with ``sigma`` the linear growth rate.

    Parameters
    ----------
    steady_tol : float
        Tolerance (units of D/L0^2 for the rate, relative for the velocity).
    check_interval : float
        Shortest window between samples (units of L0^2/D).
    windows : int
        Consecutive windows that must satisfy the tolerance.
    flat_tol : float
        The run ends as "flat" when ``a1`` falls below this (units of L0/b).
    max_time : float
        Longest simulated time when no ``t_end`` is given.
    max_steps : int
        Most time steps of any scheme.
    """

    steady_tol: float = 1e-8
    check_interval: float = 1.0
    windows: int = 2
    flat_tol: float = 1e-10
    max_time: float = 1e4
    max_steps: int = 10**8

    def __post_init__(self) -> None:
        object.__setattr__(self, "steady_tol", check_positive("steady_tol", self.steady_tol))
        object.__setattr__(self, "check_interval", check_positive("check_interval", self.check_interval))
        object.__setattr__(self, "windows", check_integer("windows", self.windows))
        object.__setattr__(self, "flat_tol", check_positive("flat_tol", self.flat_tol, allow_zero=True))
        object.__setattr__(self, "max_time", check_positive("max_time", self.max_time))
        object.__setattr__(self, "max_steps", check_integer("max_steps", self.max_steps))


#: The flat keywords :func:`simulate_arguments` accepts, by the option object they belong to.
_FLAT_KEYWORDS = {
    "resolution": ("n_modes", "max_modes", "tol", "verify"),
    "steady": ("steady_tol", "check_interval", "flat_tol", "max_time", "max_steps", "windows"),
    "output": ("max_snapshots", "snapshot_interval", "progress"),
    "init": ("amplitude", "seed"),
    "direct": ("wavelengths", "init", "t_end", "method", "options"),
}


def simulate_arguments(**flat: Any) -> dict[str, Any]:
    """The keyword arguments of :func:`~saltation.simulation.simulate` from flat ones.

    For option sets stored flat (a sweep's ``options`` table, a script written
    for the keywords ``n_modes=``, ``amplitude=``, ``steady_tol=``, ...): each
    keyword goes into its option object (:class:`Resolution`,
    :class:`SteadyStateCriterion`, :class:`Output`, :class:`InitialBed`), so that
    ``simulate(model, k, **simulate_arguments(n_modes=16, amplitude=0.05))`` is
    ``simulate(model, k, init=InitialBed("sine", amplitude=0.05),
    resolution=Resolution(n_modes=16))``. An unknown keyword is a TypeError
    naming it.
    """
    known = {name for names in _FLAT_KEYWORDS.values() for name in names}
    unknown = sorted(set(flat) - known)
    if unknown:
        raise TypeError(
            f"unknown simulate option(s) {', '.join(map(repr, unknown))}; known: {', '.join(sorted(known))}"
        )
    out = {name: flat[name] for name in _FLAT_KEYWORDS["direct"] if name in flat}
    groups = {"resolution": Resolution, "steady": SteadyStateCriterion, "output": Output}
    for group, cls in groups.items():
        given = {name: flat[name] for name in _FLAT_KEYWORDS[group] if name in flat}
        if given:
            out[group] = cls(**given)
    bed = {name: flat[name] for name in _FLAT_KEYWORDS["init"] if name in flat}
    if bed:
        kind = out.get("init", "sine")
        if not isinstance(kind, str):
            raise TypeError("amplitude and seed belong to a named init ('sine', 'noise'), not to an array")
        out["init"] = InitialBed(kind, **bed)
    return out
