"""Resolution changes of a running simulation: twice the modes, or one of several identical ripples."""

from __future__ import annotations

import numpy as np

from ..models import SaltationModel
from ._schemes import Scheme

__all__ = ["doubled", "one_ripple"]


def doubled(old: Scheme, model: SaltationModel, length: float) -> Scheme:
    """A scheme on twice the modes that continues ``old`` from its state, phase and step size."""
    n = 2 * old.n_modes
    c = np.zeros(n, dtype=complex)
    c[: old.n_modes] = old.coefficients()
    new = type(old)(model, length, n, old.options, fundamental=old.fundamental)
    new.restart(c, old.t, phase=old.phase, dt=old.dt)
    return new


def one_ripple(old: Scheme, model: SaltationModel, length: float, m: int) -> Scheme:
    """A scheme on one of the ``m`` identical ripples of ``old`` (period ``length / m``), at twice the modes.

    The state is ``m`` identical ripples (the other modes are below the
    tolerance), and that subspace is invariant, so the rest of the run is the
    same on one period at a fraction of the cost.
    """
    reduced = old.coefficients()[::m]
    c = np.zeros(2 * reduced.size, dtype=complex)
    c[: reduced.size] = reduced
    new = type(old)(model, length / m, c.size, old.options, fundamental=1)
    new.restart(c, old.t, phase=old.phase, dt=old.dt)
    return new
