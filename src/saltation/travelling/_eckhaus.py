"""The exact Eckhaus boundary: edges of the band of Bloch-stable ripples at one flux.

The paper finds the band of stable ripples only to leading order near onset
[KBH Appendix, eqs. A-12 to A-16]. Here each edge is a root in k of the scaled
growth rate :attr:`BlochStability.max_scaled_growth` of the full model's ripple (its
mu -> 0 end the exact long-wave coefficient Re lambda2, :mod:`._long_wave`),
bracketed by a scan across the unstable band and polished by Brent's method
(:func:`saltation.continuation._band_edges.band_edges`, which every band edge of the
program goes through). An edge's error is Brent's final bracket plus the criterion's
change on doubling the ripple's and the Bloch operator's modes, over its slope in k.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

import numpy as np

from .. import linear as lin
from .._results import NetCDFResult, plain, scalar_dataset, status_fields
from .._ripple import TravellingRipple, TravellingRippleError
from .._status import Outcome
from .._validation import check_integer, check_positive
from ..continuation._band_edges import band_edges
from ..limits import check_count, check_domain
from ..models import SaltationModel, get_model
from ._bloch import N_MU, bloch_stability, max_scaled_growth, scaled_growth_sign
from ._solve import travelling_ripple

__all__ = ["EDGE_MARGIN", "N_SCAN", "EckhausEdges", "eckhaus_boundary", "eckhaus_curve"]

#: Scan points across the unstable band used to bracket the edges.
N_SCAN = 24
#: The scan stays this fraction of the band away from the neutral curve (a1 -> 0 there).
EDGE_MARGIN = 0.01
#: Default absolute tolerance on the edges (1/L0).
K_XTOL = 1e-9
#: Step in k of the criterion's slope at an edge, which turns its truncation error into the edge's.
TRUNCATION_STEP = 1e-5


class _Deadline(Exception):
    """max_time has passed: the scan or the root finding stops."""


@dataclass(frozen=True)
class EckhausEdges(NetCDFResult):
    """Edges of the stable band ``k_low < k < k_high`` (NaN where there is none).

    Unpacks as ``k_low, k_high = eckhaus_boundary(...)``.

    Attributes
    ----------
    k_low, k_high : float
        Edges (1/L0).
    status : Outcome
    message : str
        Where there is no band, how unstable the least unstable ripple of the scan is.
    max_scaled_growth : float
        Smallest, over the scan, of the ripples' :attr:`BlochStability.max_scaled_growth`
        (negative inside a band).
    k_low_error, k_high_error : float
        Bounds on each edge's error: Brent's final bracket (``xtol`` plus a few ulps)
        plus the root's shift when the ripple's and the Bloch operator's modes are
        doubled (the criterion's change over its slope in k), or, where the band
        reaches the scan's end, the distance from the last scanned ripple to the
        existence band's edge. NaN where there is no band.
    """

    k_low: float
    k_high: float
    status: Outcome = Outcome.BAND
    message: str = ""
    max_scaled_growth: float = float("nan")
    k_low_error: float = float("nan")
    k_high_error: float = float("nan")

    def __post_init__(self) -> None:
        if not self.message:
            object.__setattr__(self, "message", self.status.message)

    def __iter__(self) -> Iterator[float]:
        return iter((self.k_low, self.k_high))

    @property
    def stable_band(self) -> bool:
        return self.status == Outcome.BAND

    def to_dict(self) -> dict[str, Any]:
        return plain(
            {
                "k_low": self.k_low,
                "k_high": self.k_high,
                "k_low_error": self.k_low_error,
                "k_high_error": self.k_high_error,
                "max_scaled_growth": self.max_scaled_growth,
                **status_fields(self.status, self.message),
            }
        )

    def to_dataset(self, command: str = "eckhaus_boundary"):
        record = {
            "k_low": self.k_low,
            "k_high": self.k_high,
            "k_low_error": self.k_low_error,
            "k_high_error": self.k_high_error,
            "max_scaled_growth": self.max_scaled_growth,
        }
        metadata = {
            "k_low": ("lower edge of the Bloch-stable band", "1"),
            "k_high": ("upper edge of the Bloch-stable band", "1"),
            "k_low_error": ("bound on the lower edge's error as a root", "1"),
            "k_high_error": ("bound on the upper edge's error as a root", "1"),
            "max_scaled_growth": ("least scaled sideband growth over the scan, growth / mu^2", "1"),
        }
        return scalar_dataset(
            record,
            metadata,
            command=command,
            kind="eckhaus_edges",
            status=self.status,
            message=self.message or self.status.message,
        )


def _interpolated_guess(ripples: list[TravellingRipple], k: float) -> tuple[np.ndarray, float]:
    ks = np.array([r.k for r in ripples])
    i = int(np.clip(np.searchsorted(ks, k), 1, ks.size - 1))
    a, b = ripples[i - 1], ripples[i]
    w = (k - a.k) / (b.k - a.k)
    return (1 - w) * a.coefficients + w * b.coefficients, (1 - w) * a.phase_velocity + w * b.phase_velocity


def eckhaus_boundary(
    model: str | SaltationModel,
    J: float | None = None,
    *,
    n_modes: int = 16,
    n_mu: int = N_MU,
    n_scan: int = N_SCAN,
    xtol: float = K_XTOL,
    max_time: float | None = None,
    progress: bool = False,
) -> EckhausEdges:
    """The band of Bloch-stable ripples at flux ``J`` for the full model.

    Parameters
    ----------
    model : SaltationModel or name
        Saltation relation (its J is used unless ``J`` is given).
    J : float, optional
        Flux, > J_c.
    n_modes : int
        Fourier coefficients per ripple (raise it far from onset).
    n_mu : int
        Bloch wave numbers on [0, k/2].
    n_scan : int
        Ripples across the unstable band used to bracket the edges.
    xtol : float
        Absolute tolerance on each edge (1/L0).
    max_time : float, optional
        Seconds of wall-clock time after which the scan or the root finding stops, between
        two ripples (each takes ~0.01-1 s, more far above onset): the edges are then NaN and
        the status ``STOPPED`` says how far it got. Default: no limit.
    progress : bool
        Show a tqdm progress bar of the ripples solved.

    Returns
    -------
    EckhausEdges
        ``(k_low, k_high)``; both NaN, with status ``NO_BAND`` and a message
        giving the least unstable ripple's growth, if no scanned ripple is stable.

    Raises
    ------
    ValueError
        If J <= J_c (no ripples).
    TravellingRippleError
        If a ripple of the scan cannot be solved (e.g. too few modes).
    """
    if not isinstance(model, SaltationModel):
        if J is None:
            raise TypeError("J is required when model is given by name")
        model = get_model(model, J)
    elif J is not None:
        model = model.with_flux(check_positive("J", J))
    n_modes = check_integer("n_modes", n_modes, minimum=3)
    n_mu = check_count("n_mu", n_mu)
    n_scan = check_count("n_scan", n_scan)
    xtol = check_positive("xtol", xtol)
    limit = None if max_time is None else check_domain("max_time", max_time)
    bar = None
    if progress:
        from tqdm.auto import tqdm

        bar = tqdm(total=None, desc=f"Eckhaus edges at J = {model.J:.4g}", unit="ripple", leave=False)
    start = time.monotonic()
    solved_count = [0]

    def tick() -> None:
        # between two ripples: the progress bar, and the wall
        solved_count[0] += 1
        if bar is not None:
            bar.update(1)
        if limit is not None and time.monotonic() - start > limit:
            raise _Deadline

    try:
        return _boundary(model, n_modes, n_mu, n_scan, xtol, tick)
    except _Deadline:
        elapsed = time.monotonic() - start
        return EckhausEdges(
            float("nan"),
            float("nan"),
            Outcome.TIME_LIMIT,
            f"stopped after {elapsed:.3g} s (max_time = {limit:g} s) with {solved_count[0]} ripples solved of the "
            f"{n_scan} of the scan and the edges' root finding at J = {model.J:.6g}: raise max_time, or lower "
            "n_scan, n_modes or xtol",
        )
    finally:
        if bar is not None:
            bar.close()


def _boundary(model: SaltationModel, n_modes: int, n_mu: int, n_scan: int, xtol: float, tick) -> EckhausEdges:
    bands = lin.unstable_bands(model)
    if not bands:
        raise ValueError(f"J = {model.J} must exceed J_c = {lin.critical_point(model).J_c:.6g}: no ripples exist")
    band = bands[0]
    width = band.k_high - band.k_low
    ks = band.k_low + width * np.linspace(EDGE_MARGIN, 1.0 - EDGE_MARGIN, n_scan)
    # Solve from the most unstable wave number outwards, each from its neighbour.
    i0 = int(np.argmin(np.abs(ks - band.k_max)))
    ripples: dict[int, TravellingRipple] = {i0: travelling_ripple(model, ks[i0], n_modes=n_modes)}
    tick()
    for order in (range(i0 + 1, n_scan), range(i0 - 1, -1, -1)):
        prev = ripples[i0]
        for i in order:
            try:
                prev = ripples[i] = travelling_ripple(model, ks[i], n_modes=n_modes, guess=prev)
            except TravellingRippleError:
                prev = ripples[i] = travelling_ripple(model, ks[i], n_modes=n_modes)
            tick()
    solved = [ripples[i] for i in range(n_scan)]

    def scaled(r: TravellingRipple) -> float:
        return max_scaled_growth(r, n_mu=n_mu)

    # The scan needs the sign only, and the edges' values the full function: a ripple with a growing
    # sideband on the grid is unstable whatever the refinement finds, so only the others get it.
    f = np.array([scaled_growth_sign(r, n_mu=n_mu) for r in solved])
    if not np.any(f < 0):  # the least unstable ripple is reported: its full value
        f = np.array([scaled(r) for r in solved])
    stable = np.flatnonzero(f < 0)
    if stable.size == 0:
        i = int(np.argmin(f))
        worst = bloch_stability(solved[i], n_mu=n_mu)
        return EckhausEdges(
            float("nan"),
            float("nan"),
            Outcome.NO_BAND,
            f"no ripple of the {n_scan} scanned across the band at J = {model.J:.6g} is Bloch-stable: the least "
            f"unstable, k = {solved[i].k:.6g}, grows at {worst.max_growth:.3g} at Bloch wave number "
            f"mu = {worst.mu_max:.3g} ({Outcome.NO_BAND.message})",
            float(f[i]),
        )

    def f_at(k: float) -> float:
        guess = _interpolated_guess(solved, k)
        value = scaled(travelling_ripple(model, k, n_modes=n_modes, guess=guess))
        tick()
        return value

    # Stable right up to the scan's end: the edge is at the existence band.
    edges = band_edges(f_at, ks, f, xtol=xtol, limits=(band.k_low, band.k_high))
    assert edges is not None  # the scan has a stable ripple

    def truncation(k: float, bracket: float) -> float:
        # The root moves by the criterion's change on doubling the ripple's and the Bloch modes
        # over its slope in k; an edge at the existence band (the scan's end) keeps its bound.
        if not (np.isfinite(k) and band.k_low < k < band.k_high) or bracket > TRUNCATION_STEP:
            return bracket
        ripple = travelling_ripple(model, k, n_modes=n_modes, guess=_interpolated_guess(solved, k))
        fine = travelling_ripple(model, k, n_modes=2 * n_modes, guess=ripple)
        slope = (f_at(k + TRUNCATION_STEP) - f_at(k - TRUNCATION_STEP)) / (2 * TRUNCATION_STEP)
        shift = abs(max_scaled_growth(fine, n_mu=n_mu) - scaled(ripple)) / max(abs(slope), 1e-300)
        return bracket + shift

    return EckhausEdges(
        edges.k_low,
        edges.k_high,
        max_scaled_growth=float(f.min()),
        k_low_error=truncation(edges.k_low, edges.k_low_error),
        k_high_error=truncation(edges.k_high, edges.k_high_error),
    )


def eckhaus_curve(
    model: str | SaltationModel,
    J_values: np.ndarray,
    *,
    n_modes: int = 16,
    n_mu: int = N_MU,
    n_scan: int = N_SCAN,
    progress: bool = False,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """:func:`eckhaus_boundary` at each flux: arrays ``(J, k_low, k_high)``.

    A flux where a ripple cannot be solved gives NaN edges; Ctrl-C stops and
    returns the fluxes done so far.
    """
    J_values = np.atleast_1d(np.asarray(J_values, dtype=float))
    check_count("J_values", J_values.size, domain="n_points")  # each flux is a whole eckhaus_boundary
    base = model if isinstance(model, SaltationModel) else get_model(model, float(J_values[0]))
    lows: list[float] = []
    highs: list[float] = []
    iterator = J_values
    if progress:
        from tqdm.auto import tqdm

        iterator = tqdm(J_values, desc="Eckhaus boundary")
    try:
        for J in iterator:
            try:
                lo, hi = eckhaus_boundary(base, float(J), n_modes=n_modes, n_mu=n_mu, n_scan=n_scan)
            except TravellingRippleError:
                lo = hi = float("nan")
            lows.append(lo)
            highs.append(hi)
    except KeyboardInterrupt:
        pass
    n = len(lows)
    return J_values[:n], np.array(lows), np.array(highs)
