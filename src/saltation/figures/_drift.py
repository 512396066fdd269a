"""Figure of the drift against a law parameter (:func:`saltation.travelling.drift_reversal`)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.axes import Axes

from ._common import axes_or_new

__all__ = ["plot_drift"]


@dataclass(frozen=True)
class _Scale:
    """Multiplication by ``factor`` (or division, ``inverse``): a secondary axis's functions that pickle.

    A figure with local functions cannot be pickled, so a report would draw and
    write it in its own process instead of handing it to a worker.
    """

    factor: float
    inverse: bool = False

    def __call__(self, v: Any) -> Any:
        return np.asarray(v) / self.factor if self.inverse else np.asarray(v) * self.factor


def _parameter_label(result) -> str:
    """The varied law parameter with its units (those its law declares; a pure number is marked so)."""
    from ..models import LAWS

    spec = getattr(LAWS.get(result.law), "parameters", {}).get(result.parameter)
    units = getattr(spec, "units", "1")
    return f"{result.parameter}  [{units}]" if units not in ("1", "") else f"{result.parameter} (dimensionless)"


def plot_drift(
    result, ax: Axes | None = None, *, velocity_unit: float | None = None, unit_label: str = "cm/min"
) -> Axes:
    """Phase velocity (units D/L0, > 0 downwind) against the law parameter.

    Points: travelling ripples of finite amplitude on the continued branch;
    line: linear phase velocity of the fastest-growing mode (onset theory,
    [KBH eq. 14]); vertical lines: the reversals located by the branch and by
    the linear theory. With ``velocity_unit`` (the physical value of D/L0, e.g.
    ``saltation.field.FINE_SAND.velocity_unit`` in cm/min) a right-hand axis
    gives the speed in physical units (``unit_label``).
    """
    ax = axes_or_new(ax)
    if velocity_unit is not None:
        scale = float(velocity_unit)
        right = ax.secondary_yaxis("right", functions=(_Scale(scale), _Scale(scale, inverse=True)))
        right.set_ylabel(f"speed  [{unit_label}]  (> 0 downwind)")
    x = np.array([p.value for p in result.points])
    ax.axhline(0.0, color="0.6", lw=0.8)
    ax.plot(x, [p.linear_phase_velocity for p in result.points], "-", color="C1", label="onset (linear, fastest mode)")
    ax.plot(
        x, [p.phase_velocity for p in result.points], "o", color="C0", label=f"travelling ripple, k = {result.k:.4g}"
    )
    if result.reversal is not None:
        ax.axvline(result.reversal, color="C0", ls="--", lw=0.8, label=f"reversal {result.reversal:.6g}")
    if result.linear_reversal is not None:
        ax.axvline(
            result.linear_reversal, color="C1", ls=":", lw=0.8, label=f"linear reversal {result.linear_reversal:.6g}"
        )
    ax.set_xlabel(_parameter_label(result))
    ax.set_ylabel("phase velocity v  [D/L0]  (> 0 downwind)")
    ax.set_title(f"{result.law}, J = {result.J:g}")
    ax.legend(fontsize="small")
    return ax
