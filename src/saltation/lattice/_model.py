"""The Nishimori–Ouchi lattice model: parameters and the pure stepping function.

One step of the lattice model of Nishimori & Ouchi (PRL 71, 197 (1993); refs.
[3, 11] of KBH) on a periodic bed of heights ``h`` (1D, or 2D indexed
``[y, x]``; the wind blows along +x, the last axis):

1. **saltation**: every site loses ``q``, which lands a distance
   :math:`L = \\max(L_0 + b\\,h, 0)` downwind (the lattice form of the
   Nishimori–Ouchi relation, KBH eq. 3). The jump rule decides where:
   ``"floor"`` (cell ``x + floor(L)``), ``"round"`` (cell ``x + floor(L + 1/2)``)
   or ``"split"`` (``q (1 - f)`` to ``x + n`` and ``q f`` to ``x + n + 1``,
   ``L = n + f``), which is continuous in ``h`` and has a continuum limit;
2. **creep**: :math:`h \\leftarrow h + D[(h_{i-1} + h_{i+1})/2 - h]` in 1D and
   :math:`h \\leftarrow h + D[\\tfrac16\\sum_{\\rm nearest} + \\tfrac1{12}\\sum_{\\rm diagonal} - h]`
   in 2D (a weighted mean for ``0 <= D <= 1``, so creep never overshoots).

Update orders: ``"parallel"`` (every flight length from the bed before the
step) and ``"sequential"`` (random-sequential Monte Carlo: ``h.size`` events
at sites drawn with replacement, each from the bed as it is then; creep stays
a parallel step because a one-site creep move would not conserve mass).
Both conserve the total height up to floating-point round-off.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from .._validation import check_choice, check_integer, check_positive
from ..limits import check_domain
from ._rules import FLOOR, ROUND, SPLIT

# The kernels are imported on the first step, so that importing the package does not load numba.

__all__ = ["JUMPS", "UPDATES", "LatticeParameters", "advance", "bed_steps", "check_bed", "make_rng"]

#: Jump rules: where the grains of a site land.
JUMPS: dict[str, int] = {"floor": FLOOR, "round": ROUND, "split": SPLIT}
#: Update orders of the saltation step.
UPDATES = ("parallel", "sequential")
#: Fewest cells along each axis (the creep stencil needs distinct neighbours).
MIN_CELLS = 3


@dataclass(frozen=True)
class LatticeParameters:
    """Parameters of the lattice model, validated at construction.

    Parameters
    ----------
    L0 : float
        Flight length from a bed at h = 0, in cells, > 0.
    b : float
        Growth of the flight length with takeoff height (cells per height
        unit), >= 0.
    q : float
        Height each site sends into saltation per step, > 0.
    D : float
        Creep strength per step, 0 <= D <= 1.
    jump : {"floor", "round", "split"}
        Landing rule (see the module docstring).
    update : {"parallel", "sequential"}
        Update order of the saltation step.
    """

    L0: float
    b: float
    q: float
    D: float
    jump: str = "split"
    update: str = "parallel"

    def __post_init__(self) -> None:
        # Domains (saltation.limits): a landing cell x + floor(L0 + b h) must stay an exact integer.
        object.__setattr__(self, "L0", check_domain("L0", self.L0, domain="lattice_L0"))
        object.__setattr__(self, "b", check_domain("b", self.b, domain="lattice_b"))
        object.__setattr__(self, "q", check_domain("q", self.q, domain="lattice_q"))
        D = check_positive("D", self.D, allow_zero=True)
        if D > 1.0:
            raise ValueError(f"D must be in [0, 1] (creep is a weighted mean of neighbours), got {D!r}")
        object.__setattr__(self, "D", D)
        check_choice("jump", self.jump, tuple(JUMPS))
        check_choice("update", self.update, UPDATES)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def check_bed(h: object, name: str = "h") -> np.ndarray:
    """``h`` as a C-contiguous float64 copy, or raise unless it is a finite 1-D or 2-D array."""
    try:
        arr = np.array(h, dtype=np.float64, order="C", copy=True)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a real array of heights, got {type(h).__name__}") from exc
    if arr.ndim not in (1, 2):
        raise ValueError(f"{name} must be 1-D or 2-D ([y, x], wind along x), got shape {arr.shape}")
    if min(arr.shape) < MIN_CELLS:
        raise ValueError(f"{name} must have >= {MIN_CELLS} cells along each axis, got shape {arr.shape}")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite everywhere")
    return arr


def make_rng(seed: int | np.random.Generator | None) -> np.random.Generator:
    """``numpy.random.default_rng(seed)``; a Generator is used as it is."""
    if isinstance(seed, np.random.Generator):
        return seed
    if seed is not None:
        seed = check_integer("seed", seed, minimum=0)
    return np.random.default_rng(seed)


def advance(
    h: np.ndarray,
    steps: int,
    *,
    L0: float,
    b: float,
    q: float,
    D: float,
    jump: str = "split",
    update: str = "parallel",
    seed: int | np.random.Generator | None = None,
) -> np.ndarray:
    """Advance a bed by ``steps`` lattice steps (saltation, then creep); return the new bed.

    A pure function: ``h`` is not modified. See the module docstring for the
    rules, and :class:`LatticeParameters` for the parameters.

    Parameters
    ----------
    h : array, shape (nx,) or (ny, nx)
        Heights, periodic; indexed ``[y, x]`` in 2D with the wind along +x.
    steps : int
        Steps to take, >= 0.
    L0, b, q, D, jump, update
        See :class:`LatticeParameters`.
    seed : int or numpy.random.Generator, optional
        Randomness of ``update="sequential"`` (one ``rng.integers(0, h.size,
        h.size)`` draw of sites per step); unused by parallel updates. None
        draws fresh entropy (not reproducible).

    Returns
    -------
    numpy.ndarray
        The bed after ``steps`` steps, float64, the shape of ``h``.
    """
    arr = check_bed(h)
    steps = check_integer("steps", steps, minimum=0)
    p = LatticeParameters(L0=L0, b=b, q=q, D=D, jump=jump, update=update)
    return _advance(arr, steps, p, make_rng(seed) if p.update == "sequential" else None)


def _advance(arr: np.ndarray, steps: int, p: LatticeParameters, rng: np.random.Generator | None) -> np.ndarray:
    # Validated input; 1-D beds run as one row.
    if steps == 0:
        return arr.copy()
    from ._kernels import parallel_steps, sequential_steps

    rows = arr.reshape(1, -1) if arr.ndim == 1 else arr
    if p.update == "parallel":
        out = parallel_steps(rows, steps, p.L0, p.b, p.q, p.D, JUMPS[p.jump])
    else:
        assert rng is not None
        out = sequential_steps(rows, steps, p.L0, p.b, p.q, p.D, JUMPS[p.jump], rng)
    return out.reshape(arr.shape)


def bed_steps(arr: np.ndarray, steps: int, p: LatticeParameters, rng: np.random.Generator | None) -> np.ndarray:
    """:func:`advance` for a bed already validated by :func:`check_bed` (used by the run loop)."""
    return _advance(arr, steps, p, rng)
