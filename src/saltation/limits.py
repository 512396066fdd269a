"""Domains of validity of the physical and numerical parameters, and memory estimates of the solvers.

One place answers "is this input meaningful, and will the run fit?" before any
work starts:

* :data:`DOMAINS` declares, for every physical parameter (flux, wave number,
  lengths, times, amplitudes) and every tolerance, the interval in which the
  package's methods are valid, with the reason; :func:`check_domain` checks a
  value against it with a message naming the argument (or CLI option), the
  value and the interval. The laws' own parameters carry their intervals in
  :class:`saltation.models.LawParameter`.
* :func:`available_memory` reads the memory the system can still give (Linux
  ``MemAvailable``, else ``sysconf``, else psutil where installed), the
  ``*_memory`` functions estimate a run's peak from its sizes, and
  :func:`check_memory` refuses a run that would not fit
  (:class:`InsufficientMemoryError`, a ValueError: the CLI's exit status 2).

The weakly nonlinear expansion in :math:`\\epsilon = \\sqrt{(J - J_c)/J_c}` is
used only for :math:`\\epsilon \\le` :data:`EXPANSION_EPS_MAX`
(:func:`expansion_epsilon`).

Memory factors (bytes per mode, per site or per mode squared) were derived by
counting each solver's working arrays and checked against the peak resident
set measured in a fresh process (``benchmarks/bench_memory.py``; the table
there, and ``tests/test_limits.py`` against the traced peak).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass

import numpy as np

__all__ = [
    "DOMAINS",
    "Domain",
    "InsufficientMemoryError",
    "available_memory",
    "check_domain",
    "check_memory",
]

_EPS = float(np.finfo(float).eps)

#: Smallest relative accuracy that may be asked of a1 and v (tol): 100 machine
#: epsilons. An error estimate is the difference of two solutions (N and 2N modes),
#: each known only to its own round-off: the NUFFTs' and Newton's residual make
#: that ~1e-14 relative at best, so a smaller tol is never met; the adaptive
#: resolution would double the modes to its cap and report the tol missed.
TOL_MIN = 100.0 * _EPS
#: Largest flux: the linear band scan costs ~J (J / 2 pi bands below k ~ J, each
#: refined by root finding; 1 s at J = 1e4, 13 s at 1e5) and the ripples of the
#: nonlinear solvers need modes ~J. The paper's ripples live at J ~ 4.6-4.8.
J_MAX = 1e4
#: Largest wave number (1/L0): above max(J, 2 pi) + 2 pi no mode of the paper's
#: relations grows (at most 1.0007e4 for J <= J_MAX); 1e6 leaves room for the laws
#: and keeps the creep rate (k m)^2 of every mode that fits in memory finite.
K_MAX = 1e6
#: Largest domain length (L0): a period of 1e6 flight lengths keeps the
#: takeoff points' round-off (1e6 eps ~ 2e-10) far below a flight.
LENGTH_MAX = 1e6
#: Largest time (L0^2/D): 1e9 is 1e5 times the default max_time; the slowest
#: rates that matter (near onset, ~1e-4 D/L0^2) have long settled by then.
TIME_MAX = 1e9
#: Largest ripple amplitude a1 (L0/b): steady ripples of the paper have a1 < 1;
#: at 10 the slope k a1 ~ 45 folds the landing map over many periods.
AMPLITUDE_MAX = 10.0
#: Smallest initial amplitude of a bed (L0/b): the heights enter the landing points
#: x = xi + 1 + h(xi), whose round-off is 1e-16 of the hop length, so a bed of 1e-12 starts
#: with a relative error of 1e-4 in its saltation term and a smaller one with none of its own
#: (measured: 1e-16 gives a time-error estimate of 1.2, 1e-200 a non-finite stage).
AMPLITUDE_MIN = 1e-12
#: Largest weakly nonlinear expansion parameter eps = sqrt((J - J_c)/J_c): the
#: next order corrects the leading-order amplitude and band by O(eps^2), 25% here;
#: beyond it the leading-order band is no prediction (it reaches k < 0 at large J).
EXPANSION_EPS_MAX = 0.5
#: Most Bloch wave numbers of one stability analysis: 4096 resolve growth rates that vary on
#: 1e-3 of the zone; each costs one eigenvalue problem of the (2N+1)^2 Bloch matrix.
N_MU_MAX = 4096
#: Most points of a branch, a table along one, or a continuation: each is a Newton solve
#: (and its error estimate), ~0.01-1 s, so 1e5 points is a day's work at most.
N_POINTS_MAX = 100_000
#: Most points of a coarse scan of the linear symbol: 1e7 points take ~3 s and ~2 GB
#: (SCAN_BYTES_PER_POINT); a band narrower than 1e-7 of the range is found by the refinement.
SCAN_POINTS_MAX = 10_000_000
#: Most ripples of an Eckhaus scan across the band: each is a Newton solve and a Bloch analysis.
N_SCAN_MAX = 1000
#: Most modes of check_law's random bed: the symbol check takes one rhs per mode (~n^2 log n);
#: 1024 modes take ~10 s (4096: 150 s) and resolve any law's symbol far beyond its flight length.
CHECK_MODES_MAX = 1024
#: Most Newton iterations of one solve: a solve that needs more than 1000 has stalled.
ITERATIONS_MAX = 1000
#: Largest lattice flight length and gain per unit height (cells): 1e6 keeps the
#: flight of a height up to 1e9 below 2^53, where cell offsets stop being exact.
LATTICE_LENGTH_MAX = 1e6


@dataclass(frozen=True)
class Domain:
    """An interval ``(low, high)`` of a parameter, open or closed at each end, and why."""

    low: float
    high: float
    low_open: bool = True
    high_open: bool = False
    why: str = ""

    def contains(self, value: float) -> bool:
        above = value > self.low if self.low_open else value >= self.low
        below = value < self.high if self.high_open else value <= self.high
        return bool(above and below)

    def __str__(self) -> str:
        left = "(" if self.low_open else "["
        right = ")" if self.high_open else "]"
        return f"{left}{self.low:g}, {self.high:g}{right}"


#: Domain of validity of each physical and numerical parameter, by its API name.
DOMAINS: dict[str, Domain] = {
    "J": Domain(0.0, J_MAX, why="the flux J of the model; larger J needs modes and band scans ~J"),
    "k": Domain(0.0, K_MAX, why="a wave number in 1/L0"),
    "length": Domain(0.0, LENGTH_MAX, why="a domain length in L0"),
    "time": Domain(0.0, TIME_MAX, why="a time in L0^2/D"),
    "amplitude": Domain(
        AMPLITUDE_MIN, AMPLITUDE_MAX, low_open=False, why="an amplitude in L0/b; below 1e-12 heights drown in round-off"
    ),
    "mean_height": Domain(-1e6, 1e6, low_open=False, why="a height in L0/b"),
    "tol": Domain(TOL_MIN, 0.1, low_open=False, why="a relative accuracy: 100 eps is round-off, 0.1 no accuracy"),
    "rtol": Domain(0.0, 0.1, why="a local error tolerance per step"),
    "steady_tol": Domain(0.0, 1.0, high_open=True, why="a relative steady-state tolerance"),
    # forward Euler of the diffusion h_t = h_xx is stable only for dt <= dx^2 / 2
    "dt_factor": Domain(0.0, 0.5, why="dt / dx^2 of the explicit scheme (stable up to 1/2)"),
    "dt_max": Domain(0.0, TIME_MAX, why="a time step in L0^2/D"),
    "nufft_eps": Domain(0.0, 1e-3, why="the relative accuracy asked of the landing sums' non-uniform FFT"),
    "scheduler_timeout": Domain(0.0, 3600.0, why="seconds to wait for a Dask scheduler to answer"),
    # The lattice's flight L0 + b h (cells) becomes an integer cell offset: it must stay far
    # inside the exactly representable integers (2^53) for any height the run reaches.
    "lattice_L0": Domain(0.0, LATTICE_LENGTH_MAX, why="a flight length in cells"),
    "lattice_b": Domain(0.0, LATTICE_LENGTH_MAX, low_open=False, why="cells of flight gained per unit height"),
    "lattice_q": Domain(0.0, 1e3, why="height sent into saltation per step"),
    # Counts: integers, checked by check_count (the sizes in modes are answered by the memory estimates).
    "n_mu": Domain(3, N_MU_MAX, low_open=False, why="Bloch wave numbers, one eigenvalue problem each"),
    "n_points": Domain(2, N_POINTS_MAX, low_open=False, why="points of a branch or table, one Newton solve each"),
    "scan_points": Domain(16, SCAN_POINTS_MAX, low_open=False, why="points of a scan of the linear symbol"),
    "n_scan": Domain(4, N_SCAN_MAX, low_open=False, why="ripples across the band, a solve and a Bloch analysis each"),
    "check_modes": Domain(3, CHECK_MODES_MAX, low_open=False, why="modes of the test bed, one rhs each"),
    "max_iterations": Domain(1, ITERATIONS_MAX, low_open=False, why="Newton iterations of one solve"),
    "max_time": Domain(0.0, TIME_MAX, why="seconds of wall-clock time a computation may take"),
    "sideband_points": Domain(10, N_POINTS_MAX, low_open=False, why="points of a sideband scan"),
    "sideband_wavelengths": Domain(2, N_POINTS_MAX, low_open=False, why="wavelengths N of the domain, mu = k/N"),
    "series_nodes": Domain(4, 64, low_open=False, why="Chebyshev nodes per direction, one harmonic solve each"),
    "n_phase": Domain(2, 4096, low_open=False, why="phases per amplitude on the Cauchy circle"),
}


def check_domain(name: str, value: object, *, domain: str | None = None, label: str | None = None) -> float:
    """Return ``value`` as a float, or raise naming ``label`` (default ``name``) and the domain.

    Parameters
    ----------
    name : str
        The argument's name.
    value : real number
    domain : str, optional
        Key of :data:`DOMAINS` (default ``name``).
    label : str, optional
        How the message names the argument (a CLI option such as ``--J``).
    """
    from ._validation import check_finite

    spec = DOMAINS[domain or name]
    label = label or name
    value = check_finite(label, value, f"finite, in {spec}")
    if not spec.contains(value):
        raise ValueError(f"{label} must lie in {spec} ({spec.why}), got {value!r}")
    return value


def check_count(name: str, value: object, *, domain: str | None = None, label: str | None = None) -> int:
    """Return ``value`` as an int, or raise naming ``label`` (default ``name``) and the domain.

    A count (Bloch wave numbers, points, iterations) has a closed integer domain in
    :data:`DOMAINS`; a bool or a float is no count (TypeError).
    """
    from numbers import Integral

    spec = DOMAINS[domain or name]
    label = label or name
    if isinstance(value, bool) or not isinstance(value, Integral | np.integer):
        raise TypeError(f"{label} must be an integer in {spec}, got {value!r} ({type(value).__name__})")
    value = int(value)
    if not spec.contains(value):
        raise ValueError(f"{label} must be an integer in {spec} ({spec.why}), got {value}")
    return value


def expansion_epsilon(J: float, J_c: float) -> float:
    """:math:`\\epsilon = \\sqrt{(J - J_c)/J_c}` of the weakly nonlinear expansion (0 at or below onset)."""
    return math.sqrt(max(J - J_c, 0.0) / J_c)


# ------------------------------------------------------------------ memory
class InsufficientMemoryError(ValueError):
    """A run whose estimated peak memory exceeds what the system has available.

    ``argument`` is the size argument that sets the need (the CLI names its option instead).
    """

    def __init__(self, message: str, argument: str = "") -> None:
        super().__init__(message)
        self.argument = argument


#: Fraction of the available memory a run may plan to use: the estimates are
#: within a factor ~1.5 of the measured peak, and the rest of the system needs some.
MEMORY_FRACTION = 0.8


def available_memory() -> int | None:
    """Bytes of memory the system can still give a process, or None where it cannot tell.

    Linux's ``MemAvailable`` (page cache that can be dropped included), else
    ``os.sysconf`` available (or, failing that, physical) pages, else psutil if
    it is installed.
    """
    try:
        with open("/proc/meminfo", encoding="ascii") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    for pages in ("SC_AVPHYS_PAGES", "SC_PHYS_PAGES"):
        try:
            n, size = os.sysconf(pages), os.sysconf("SC_PAGE_SIZE")
        except (ValueError, OSError, AttributeError):
            continue
        if n > 0 and size > 0:
            return int(n) * int(size)
    try:
        import psutil  # type: ignore[import-untyped]
    except ImportError:
        return None
    return int(psutil.virtual_memory().available)


def format_bytes(n: float) -> str:
    """``n`` bytes as ``"3.2 GiB"`` (``"inf"`` beyond any machine)."""
    if not math.isfinite(n):
        return "inf"
    for unit in ("B", "KiB", "MiB", "GiB", "TiB", "PiB", "EiB"):
        if abs(n) < 1024.0 or unit == "EiB":
            return f"{n:.3g} {unit}" if unit != "B" else f"{n:.0f} B"
        n /= 1024.0
    return f"{n:.3g} EiB"  # pragma: no cover - unreachable


def check_memory(need: float, *, label: str, value: object, what: str) -> None:
    """Raise :class:`InsufficientMemoryError` if ``need`` bytes exceed the memory available.

    Parameters
    ----------
    need : float
        Estimated peak bytes (one of the ``*_memory`` functions).
    label : str
        The size argument or CLI option that sets ``need`` (``--modes``).
    value : object
        Its value, for the message.
    what : str
        What needs the memory ("the travelling-ripple solver").
    """
    available = available_memory()
    if available is None:
        return
    if not need <= MEMORY_FRACTION * available:
        raise InsufficientMemoryError(
            f"{label} {value}: {what} needs about {format_bytes(need)} of memory, "
            f"{format_bytes(available)} is available; lower {label}",
            argument=label,
        )


#: Bytes per n^2 of the travelling-ripple Newton solve at n modes (4n quadrature
#: points): the phase matrices e^{-i kappa xi} and e^{-i kappa T} (n x 4n complex,
#: 64 n^2 each), the real directions at takeoff and landing (4n x 2n, 64 n^2 each,
#: with their temporaries), the complex Jacobian (n x 2n) and its real form with
#: LU (2n x 2n): ~13 arrays of 64 n^2. Measured 830-840 B n^2 (peak RSS, 128 and 256 modes).
TRAVELLING_BYTES_PER_MODE2 = 900.0
#: Bytes per mode of the spectral scheme's time loop (ETDRK4 coefficients and
#: stages, 4 quadrature points per mode, the NUFFT's oversampled grids: ~50
#: complex arrays of n). Measured 780-850 B per mode (65536 and 262144 modes).
SPECTRAL_BYTES_PER_MODE = 900.0
#: Further bytes per mode while the companion run of a time-error estimate runs beside the
#: finished run (its own scheme at the tighter tolerance, with the coefficients of its
#: smaller steps): measured 1790 B per mode (16384 and 65536 modes, 2540 in all).
SPECTRAL_COMPANION_BYTES_PER_MODE = 2000.0
#: Bytes per element of the paper scheme's search window (sites x window): the
#: int64 index, the float G and its gathered temporary, two boolean masks.
#: Measured 23.5-24 B (2048-8192 sites).
PAPER_BYTES_PER_WINDOW_ELEMENT = 26.0
#: Bytes per x mode x row of the 2D scheme (2D ETDRK4 arrays, the 2D NUFFT's
#: oversampled grid, 4 quadrature points per x mode, the stored snapshots):
#: measured 3.3-3.4 kB (128^2 and 256^2 modes), 4.4 kB at 64^2: the largest is taken.
PLANFORM_BYTES_PER_MODE = 4500.0
#: Float arrays of the bed a lattice run holds besides its stored beds (the bed, the
#: saltation and creep buffers, landing cells and fractions, the measurement's FFTs):
#: with a bed per stored profile and per measurement sample, measured 4850 B per cell
#: (200 snapshots, 400 samples: 606 beds) at 2e5 cells.
LATTICE_ARRAYS = 20.0


#: Bytes per point of a scan of the linear symbol (the wave numbers, the symbol and its
#: temporaries): measured 104 B (the paper's relations) and 152 B (slope-ejection, shadowing).
SCAN_BYTES_PER_POINT = 200.0
#: Bytes per element of the Bloch matrices (n_mu x (2N+1)^2): the matrices, the sums they are
#: built from and LAPACK's copy; measured 51-53 B (63 modes per sign), 93 B at 31 (the fixed
#: parts weigh more there), so the fixed part is counted apart (travelling_memory).
BLOCH_BYTES_PER_ELEMENT = 80.0
#: Bytes per element of the long-wave limit's fit (its 24 Bloch matrices about mu = 0, the
#: Chebyshev fit's Vandermonde solve over all their elements and its copies): measured 1720 B at
#: 47^2 elements (24 modes), counted as 2400 B.
LONG_WAVE_BYTES_PER_ELEMENT = 2400.0


def scan_memory(points: int) -> float:
    """Peak bytes of a scan of the linear symbol at ``points`` wave numbers."""
    return SCAN_BYTES_PER_POINT * float(points)


def bloch_memory(n_mu: int, n_bloch_modes: int, n_modes: int) -> float:
    """Peak bytes of ``n_mu`` Bloch matrices of ``2 n_bloch_modes + 1`` modes at once (or of the
    long-wave limit's fit, whichever is more), and the landing map."""
    size = 2.0 * float(n_bloch_modes) + 1.0
    per_element = max(BLOCH_BYTES_PER_ELEMENT * float(n_mu), LONG_WAVE_BYTES_PER_ELEMENT)
    return per_element * size * size + travelling_memory(n_modes) / 4.0


#: Bytes per (quadrature point x Cauchy phase point) of an interaction coefficient: the
#: takeoff points, the complex heights, the landing points and the gain's summands.
INTERACTION_BYTES_PER_POINT = 100.0


def interaction_memory(n_quad: int, phase_points: int) -> float:
    """Peak bytes of an interaction coefficient: ``n_quad`` quadrature points at each of ``phase_points`` profiles."""
    return INTERACTION_BYTES_PER_POINT * float(n_quad) * float(phase_points)


def travelling_memory(n_modes: int) -> float:
    """Peak bytes of a travelling-ripple solve at ``n_modes`` coefficients (dense Newton)."""
    return TRAVELLING_BYTES_PER_MODE2 * float(n_modes) ** 2


def spectral_memory(n_modes: int, *, snapshots: int, check_modes: int | None = None, companion: bool = False) -> float:
    """Peak bytes of a spectral simulation at ``n_modes``: the time loop, its stored profiles, its steady check.

    Parameters
    ----------
    n_modes : int
        Most coefficients the run holds.
    snapshots : int
        Most stored profiles (16 bytes per mode each).
    check_modes : int, optional
        Modes of the travelling ripple the steady state is checked against (one
        wavelength, twice the modes), None if unchecked.
    companion : bool
        The run may also hold the companion run that estimates its time error
        (a second scheme of the same size beside the first).
    """
    per_mode = SPECTRAL_BYTES_PER_MODE + (SPECTRAL_COMPANION_BYTES_PER_MODE if companion else 0.0)
    need = (per_mode + 16.0 * snapshots) * float(n_modes)
    if check_modes is not None:
        need = max(need, travelling_memory(check_modes))
    return need


def paper_memory(n_sites: int, *, amplitude: float, length: float, snapshots: int) -> float:
    """Peak bytes of the paper's scheme: its takeoff search window and the stored profiles.

    The window spans the range of the takeoff excess and shift in sites,
    ``n_sites * range / length``; the range is taken as ``4 * amplitude`` (the
    heights' range twice, as the symmetric rule reads them at takeoff and landing).
    """
    width = float(n_sites) * 4.0 * float(amplitude) / float(length) + 4.0
    return PAPER_BYTES_PER_WINDOW_ELEMENT * float(n_sites) * width + 8.0 * snapshots * float(n_sites)


def planform_memory(n_modes_x: int, n_rows: int) -> float:
    """Peak bytes of a 2D run with ``n_modes_x`` x Fourier coefficients and ``n_rows`` rows."""
    return PLANFORM_BYTES_PER_MODE * float(n_modes_x) * float(n_rows)


def lattice_memory(cells: int, *, snapshots: int, samples: int = 0) -> float:
    """Peak bytes of a lattice run of ``cells`` sites: its working arrays, stored beds and sampled beds."""
    return 8.0 * (LATTICE_ARRAYS + snapshots + samples) * float(cells)
