"""A direct per-site reference implementation of the lattice rules (slow, plain Python).

Written independently of the compiled kernels, one site at a time exactly as
the rules read, so that the tests can check the kernels against it and the
benchmark can measure the speed of the straightforward loop that public
Nishimori–Ouchi codes use.
"""

from __future__ import annotations

import math

import numpy as np

from ._model import LatticeParameters, check_bed, make_rng

__all__ = ["reference_advance"]


def _landing_cells(x: int, L: float, nx: int, jump: str) -> list[tuple[int, float]]:
    # (cell, fraction of q) pairs where the grains from x land.
    if jump == "split":
        n = math.floor(L)
        f = L - n
        return [((x + n) % nx, 1.0 - f), ((x + n + 1) % nx, f)]
    n = math.floor(L) if jump == "floor" else math.floor(L + 0.5)
    return [((x + n) % nx, 1.0)]


def _creep(s: list[list[float]], D: float) -> list[list[float]]:
    ny, nx = len(s), len(s[0])
    out = [[0.0] * nx for _ in range(ny)]
    for y in range(ny):
        for x in range(nx):
            c = s[y][x]
            if ny == 1:
                mean = 0.5 * (s[0][(x - 1) % nx] + s[0][(x + 1) % nx])
            else:
                near = s[(y - 1) % ny][x] + s[(y + 1) % ny][x] + s[y][(x - 1) % nx] + s[y][(x + 1) % nx]
                diag = (
                    s[(y - 1) % ny][(x - 1) % nx]
                    + s[(y - 1) % ny][(x + 1) % nx]
                    + s[(y + 1) % ny][(x - 1) % nx]
                    + s[(y + 1) % ny][(x + 1) % nx]
                )
                mean = near / 6.0 + diag / 12.0
            out[y][x] = c + D * (mean - c)
    return out


def reference_advance(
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
    """The same as :func:`saltation.lattice.advance`, one site at a time in Python.

    Random-sequential updates draw the sites of each step the same way
    (``rng.integers(0, h.size, h.size)``), so with the same seed both
    implementations make the same moves.
    """
    arr = check_bed(h)
    p = LatticeParameters(L0=L0, b=b, q=q, D=D, jump=jump, update=update)
    rng = make_rng(seed) if p.update == "sequential" else None
    rows = arr.reshape(1, -1) if arr.ndim == 1 else arr
    ny, nx = rows.shape
    bed = rows.tolist()
    for _ in range(int(steps)):
        if p.update == "parallel":
            s = [[bed[y][x] - p.q for x in range(nx)] for y in range(ny)]
            for y in range(ny):
                for x in range(nx):
                    L = max(p.L0 + p.b * bed[y][x], 0.0)
                    for cell, share in _landing_cells(x, L, nx, p.jump):
                        s[y][cell] += p.q * share
        else:
            assert rng is not None
            s = [row[:] for row in bed]
            for site in rng.integers(0, ny * nx, ny * nx).tolist():
                y, x = divmod(site, nx)
                L = max(p.L0 + p.b * s[y][x], 0.0)
                s[y][x] -= p.q
                for cell, share in _landing_cells(x, L, nx, p.jump):
                    s[y][cell] += p.q * share
        bed = _creep(s, p.D)
    return np.asarray(bed, dtype=float).reshape(arr.shape)
