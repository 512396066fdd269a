"""Event location: folds and sign changes of observables between two points of a curve, extrapolated in the modes.

Every event is located on the curve between its two points by Brent's method
in the arclength along the first point's tangent, at the resolutions N, 2N and
4N, and extrapolated in N (:func:`richardson`); with an adaptive resolution
further doublings follow while the estimate exceeds ``tol`` (times
``max(1, abs(p))``) and the modes allow.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import optimize

from .._errors import SaltationError
from ._richardson import richardson
from ._tracer import Tracer
from ._types import FOLD, CurveEvent, CurvePoint

__all__ = ["locate_events"]

#: Relative tolerance in arclength of the located events (Brent's method).
EVENT_XTOL = 1e-12
#: Floor of a located parameter's error estimate, relative to max(1, |p|): the root finder and round-off.
EVENT_FLOOR = 1e-11
#: Fewest modes of an event's first resolution.
EVENT_MIN_MODES = 8


def _sign(x: float) -> int:
    return 1 if x > 0 else -1 if x < 0 else 0


def locate_events(tracer: Tracer, points: list[CurvePoint], locate: Sequence[str], name: str) -> list[CurveEvent]:
    """The events ``locate`` between successive points, in the order of the points, each located."""
    out: list[CurveEvent] = []
    for i in range(len(points) - 1):
        a, b = points[i], points[i + 1]
        for kind in locate:
            if kind == FOLD:
                if a.tangent is None or b.tangent is None:
                    continue
                fa, fb = float(a.tangent[-1]), float(b.tangent[-1])
            else:
                fa, fb = a.observables.get(kind, math.nan), b.observables.get(kind, math.nan)
            if not (math.isfinite(fa) and math.isfinite(fb)) or _sign(fa) * _sign(fb) >= 0:
                continue
            out.append(_locate(tracer, kind, i, a, b, _sign(fb), name))
    return out


def _event_levels(tracer: Tracer, a: CurvePoint, b: CurvePoint) -> list[int]:
    """The first three resolutions of an event between a and b: N, 2N, 4N within max_modes."""
    n = max(a.n_modes, b.n_modes)
    if tracer.adaptive:
        while 4 * n > tracer.max_modes and n // 2 >= EVENT_MIN_MODES:
            n //= 2
    return [n, 2 * n, 4 * n]


class _Locator:
    """The curve between two points at one resolution, parametrised by the arclength s along a's tangent."""

    def __init__(self, tracer: Tracer, kind: str, a: CurvePoint, b: CurvePoint, n_modes: int) -> None:
        assert a.tangent is not None
        self.tracer = tracer
        self.kind = kind
        self.solver = tracer.solver(n_modes)
        self.n = n_modes
        self.t = tracer.transfer_t(a.tangent, a.n_modes, n_modes)
        ua = tracer.transfer_u(a.u, a.n_modes, n_modes)
        ub = tracer.transfer_u(b.u, b.n_modes, n_modes)
        ca = self.solver.correct(ua, self.t)
        cb = self.solver.correct(ub, self.t, fresh=False)
        if ca is None or cb is None:
            raise _NotFound(f"the bracketing points do not converge at {n_modes} modes")
        self.ua, self.ub = ca.u, cb.u
        self.sb = float(self.t @ (self.ub - self.ua))
        self._points: dict[float, CurvePoint] = {}

    def point(self, s: float) -> CurvePoint:
        got = self._points.get(s)
        if got is not None:
            return got
        u_pred = self.ua + s * self.t
        w = s / self.sb if self.sb != 0.0 else 0.0
        start = (1 - w) * self.ua + w * self.ub
        start = start - self.t * float(self.t @ (start - u_pred))
        # the chord: every point of the segment with one Jacobian (one normal), refreshed where it stalls
        c = self.solver.correct(u_pred, self.t, start, fresh=False)
        if c is None:
            # far along a long bracket the chord may not contract: Newton from a Jacobian at the start
            c = self.solver.correct(u_pred, self.t, start, fresh=True)
        if c is None:
            raise _NotFound(f"the corrector failed at s = {s:.3g} along the bracket ({self.n} modes)")
        pt = self.tracer.make_point(self.solver, c, only=self.kind)
        if self.kind == FOLD:
            # the tangent of the point itself: a Jacobian there
            self.solver.refresh(c.u)
            pt.tangent = self.solver.tangent(c.u, self.t, 1.0)
        self._points[s] = pt
        return pt

    def value(self, s: float) -> float:
        pt = self.point(s)
        if self.kind == FOLD:
            assert pt.tangent is not None
            return float(pt.tangent[-1])
        return float(pt.observables[self.kind])

    def root(self, guess: float | None, width: float | None) -> CurvePoint:
        """The point where the event's function vanishes, bracketed around ``guess`` (default: the segment)."""
        lo, hi = 0.0, self.sb
        if guess is None or width is None or not width > 0:
            guess, width = 0.5 * self.sb, 0.5 * abs(self.sb)
        # At another resolution the event may have moved out of the segment: widen around the guess.
        w = width
        while w <= 8.0 * abs(self.sb):
            a, b = guess - w, guess + w
            try:
                if _sign(self.value(a)) * _sign(self.value(b)) < 0:
                    lo, hi = a, b
                    break
            except _NotFound:
                break  # the curve bends away from the line: no farther
            w *= 2.0
        fa, fb = self.value(lo), self.value(hi)
        if _sign(fa) * _sign(fb) > 0:
            raise _NotFound(f"no sign change of {self.kind} on the bracket at {self.n} modes")
        if fa == 0.0:
            return self.point(lo)
        if fb == 0.0:
            return self.point(hi)
        xtol = EVENT_XTOL * max(1.0, abs(self.sb))
        s = float(optimize.brentq(self.value, lo, hi, xtol=xtol))
        return self.point(s)


class _NotFound(Exception):
    pass


def _locate(
    tracer: Tracer, kind: str, index: int, a: CurvePoint, b: CurvePoint, direction: int, name: str
) -> CurveEvent:
    label = "fold" if kind == FOLD else f"sign change of {kind}"
    levels = _event_levels(tracer, a, b)
    found: list[tuple[int, float, float]] = []  # (modes, p, s)
    first_point: CurvePoint | None = None
    reason = ""
    guess: float | None = None
    width: float | None = None
    n = levels[0]
    branch_modes = max(a.n_modes, b.n_modes)
    while True:
        try:
            loc = _Locator(tracer, kind, a, b, n)
            pt = loc.root(guess, width)
        except (_NotFound, SaltationError, ArithmeticError, ValueError, np.linalg.LinAlgError) as exc:
            if not found and n < branch_modes:
                # below the branch's own resolution the event may lie elsewhere: start higher
                reason = f" (not at {n} modes: {exc})"
                n *= 2
                continue
            reason = f" (at {n} modes: {exc})"
            break
        s = float(loc.t @ (pt.u - loc.ua))
        if first_point is None:
            first_point = pt
        found.append((n, pt.p, s))
        if len(found) >= 2:
            width = 4.0 * abs(found[-1][2] - found[-2][2]) + 1e-9 * max(1.0, abs(loc.sb))
        else:
            width = 1e-3 * abs(loc.sb)
        guess = s
        if len(found) >= 3:
            ext = richardson([f[0] for f in found], [f[1] for f in found], _floor(found[-1][1]))
            good = tracer.tol is not None and ext.error_estimate <= tracer.tol * max(1.0, abs(ext.value))
            if good or not tracer.adaptive:
                break
        if tracer.adaptive and 2 * n > tracer.max_modes:
            break
        n *= 2
    if not found:
        return CurveEvent(kind, index, None, direction, None, False, f"{label} between {name} = {a.p:.6g} and "
                          f"{b.p:.6g}: not located{reason}")  # fmt: skip
    ext = richardson([f[0] for f in found], [f[1] for f in found], _floor(found[-1][1]))
    resolved = tracer.tol is not None and ext.error_estimate <= tracer.tol * max(1.0, abs(ext.value))
    message = f"{label} at {name} = {ext.message}{reason}"
    return CurveEvent(kind, index, ext, direction, first_point, resolved, message)


def _floor(p: float) -> float:
    return EVENT_FLOOR * max(1.0, abs(p))
