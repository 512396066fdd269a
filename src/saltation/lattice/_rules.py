"""Jump-rule codes shared by the lattice's parameters and its compiled kernels.

Kept in a module of their own, without numba, so that the parameters (``_model``) and the
kernels (``_kernels``) both import them and neither imports the other at module level.
"""

from __future__ import annotations

__all__ = ["FLOOR", "ROUND", "SPLIT"]

#: Jump-rule codes of the compiled kernels.
FLOOR, ROUND, SPLIT = 0, 1, 2
