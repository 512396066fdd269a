"""A law's output checked on its first use: shapes, dtypes, finite and real values.

A law of another package is code saltation does not know. Its methods are
called at a few narrow points (:meth:`~saltation.models.SaltationModel.linear_symbol`,
:meth:`~saltation.models.SaltationModel.landing_map`, the rows of a 2D bed, the
flat bed's coefficients, the weakly nonlinear sums, the creep flux); at the first
of these each law instance runs once on two probe beds (the flat bed and a small
ripple), and what its methods return is checked there: one real, finite landing
point per takeoff point, coefficients and rates that broadcast over the takeoff
points, finite symbols and characteristic functions. A law that fails is refused
with one line naming it and its package (:class:`LawOutputError`) before a solver
can turn its output into an index error deep inside, a NaN step-size failure, or
a silently complex answer. saltation's own laws (``is_builtin_law``)
are checked by the test suite instead and skip the probe.

The probe costs a few landing-point evaluations per law instance (about 0.1 ms for an
explicit law); the right-hand sides themselves are never checked, so the time
steppers' and Newton solvers' hot paths are unchanged.
"""

from __future__ import annotations

import threading
import weakref
from typing import Any

import numpy as np

from .._fourier import PeriodicProfile, from_grid, to_grid, wavenumbers

__all__ = ["LawOutputError", "check_law_output", "law_origin"]

#: Takeoff points, Fourier modes, period (L0) and height (L0/b) of the probe ripple: small enough for any
#: law's domain of validity (slopes of 0.01), large enough that a law that reads h or h' sees them.
PROBE_POINTS, PROBE_MODES, PROBE_LENGTH, PROBE_AMPLITUDE = 16, 4, 2.0 * np.pi, 0.01

#: The attribute that marks an instance as checked (set on the instance, never a dataclass field).
_CHECKED = "_saltation_output_checked"
#: Classes whose instances cannot carry the mark (``__slots__``): checked once per class instead.
_CHECKED_CLASSES: weakref.WeakSet[type] = weakref.WeakSet()
#: Built-in or not, per class (is_builtin_law formats two strings; asked once per instance).
_BUILTIN: weakref.WeakKeyDictionary[type, bool] = weakref.WeakKeyDictionary()
#: The instances being probed in this thread: a law whose method calls another checked one is probed once.
_PROBING = threading.local()


class LawOutputError(TypeError):
    """A law's method returns what the solvers cannot use: a wrong shape, complex or non-finite values.

    A fault of the law's code (not of the command's input, nor a numerical failure
    of a solver): a TypeError, so that no solver takes it for a failed step and
    retries; the command line prints it in one line (exit status 2). The message
    names the law, its package and the method.
    """


def law_origin(cls: type) -> str:
    """Where a law class comes from, for messages: ``"package NAME, module.Class"``, or its module and class.

    The class says (:meth:`SaltationModel.origin`): a registered law knows the package that
    registered it, so this module needs no registry.
    """
    origin = getattr(cls, "origin", None)
    return str(origin()) if callable(origin) else f"{cls.__module__}.{cls.__qualname__}"


#: What the probe is evaluating the law on, for the message (set by _probe as it goes).
_WHERE = threading.local()


def _fail(model: Any, method: str, what: str) -> LawOutputError:
    cls = type(model)
    name = getattr(cls, "name", "") or cls.__qualname__
    where = getattr(_WHERE, "text", "")
    return LawOutputError(
        f"the law {name!r} ({law_origin(cls)}) cannot be used: its {method} gives {what}{' ' + where if where else ''}"
    )


def _array(model: Any, method: str, label: str, value: Any, shape: tuple[int, ...], *, real: bool) -> np.ndarray:
    """``value`` as an array that broadcasts to ``shape`` (exactly ``shape`` if ``label`` says so), finite, real."""
    try:
        arr = np.asarray(value)
    except Exception:  # ragged lists and the like
        raise _fail(model, method, f"{label} that is no array ({type(value).__name__})") from None
    if arr.dtype.kind not in "biufc":
        raise _fail(model, method, f"{label} of dtype {arr.dtype} (numbers are needed)")
    try:
        fits = np.broadcast_shapes(arr.shape, shape) == shape
    except ValueError:
        fits = False
    if not fits:
        raise _fail(model, method, f"{label} of shape {arr.shape}, not {shape}")
    if real and arr.dtype.kind == "c":
        # (even with a zero imaginary part: the solvers cast to float, which warns, or fails under -W error)
        size = float(np.max(np.abs(arr.imag))) if arr.size else 0.0
        raise _fail(model, method, f"complex {label} for a real bed ({arr.dtype}, imaginary part up to {size:.3g})")
    with np.errstate(all="ignore"):
        bad = ~np.isfinite(arr)
    if np.any(bad):
        kind = "NaN" if np.any(np.isnan(arr)) else "infinite"
        raise _fail(
            model, method, f"{label} with values that are not finite ({kind} at {int(np.sum(bad))} of {arr.size})"
        )
    return arr


#: What :func:`_call` returns for a method that raises NotImplementedError (not checked further).
_NOT_IMPLEMENTED = object()


def _call(model: Any, method: str, *args: Any) -> Any:
    """``model.method(*args)``; an error of the law's own code becomes one line naming the law."""
    from .._errors import SaltationError

    try:
        return getattr(model, method)(*args)
    except (SaltationError, LawOutputError):
        raise  # a numerical refusal of the law's own, or a check of a law it wraps: as it is
    except NotImplementedError:
        return _NOT_IMPLEMENTED  # a part the law leaves out: a solver that needs it says so itself
    except (Exception, SystemExit) as exc:  # (a law's sys.exit() must not end the program either)
        text = " ".join(str(exc).split())
        raise _fail(model, method, f"an error ({type(exc).__name__}{': ' + text if text else ''})") from exc


def _check(
    model: Any, method: str, args: tuple, label: str | tuple[str, ...], shape: tuple[int, ...], *, real: bool
) -> Any:
    """Call ``model.method(*args)`` and check its value (a tuple of as many arrays as ``label`` names)."""
    value = _call(model, method, *args)
    if value is _NOT_IMPLEMENTED:
        return None
    if isinstance(label, str):
        return _array(model, method, label, value, shape, real=real)
    if not (isinstance(value, tuple | list) and len(value) == len(label)):
        raise _fail(model, method, f"{type(value).__name__}, not the {len(label)} values ({', '.join(label)})")
    return [_array(model, method, part, v, shape, real=real) for part, v in zip(label, value, strict=True)]


def _probe(model: Any) -> None:
    n, length = PROBE_POINTS, PROBE_LENGTH
    xi = np.arange(n) * (length / n)
    kappa = wavenumbers(PROBE_MODES, length)
    shape = (n,)
    # A law of the general kind (SaltationLaw) gives its landing coefficients; a bare model its symbol and
    # sensitivity (asked by the method, so that this module needs nothing of the registry's).
    law = callable(getattr(type(model), "landing_coefficients", None))
    _WHERE.text = f"at the wave numbers 0 to {kappa[-1]:g}"
    _check(model, "creep_symbol", (kappa,), "a creep symbol", kappa.shape, real=False)
    if not law:
        _check(model, "saltation_symbol", (kappa,), "a saltation symbol", kappa.shape, real=False)
    for amplitude in (0.0, PROBE_AMPLITUDE):
        _WHERE.text = f"on a ripple of height {amplitude:g} ({n} takeoff points)" if amplitude else "on the flat bed"
        h = amplitude * (np.cos(xi) + 0.5 * np.sin(2.0 * xi))
        coefficients = from_grid(h, PROBE_MODES)
        profile = PeriodicProfile(coefficients, length)
        h_xi = to_grid(coefficients, n)
        landing = _check(model, "landing_points", (xi, h_xi, profile), "landing points", shape, real=True)
        if landing is None:
            return
        if landing.shape != shape:  # one landing point per takeoff point, not one that broadcasts
            raise _fail(model, "landing_points", f"landing points of shape {landing.shape}, not {shape}")
        landing = landing.real.astype(float)
        if not law:
            args = (xi, landing, profile, np.cos(xi), np.cos(landing))
            _check(model, "landing_sensitivity", args, "landing-point changes", shape, real=True)
            continue
        co = _call(model, "landing_coefficients", xi, landing, profile)
        if co is not _NOT_IMPLEMENTED:
            for part in ("a", "a1", "b", "b1"):
                if not hasattr(co, part):
                    raise _fail(model, "landing_coefficients", f"{type(co).__name__}, not LandingCoefficients")
                _array(model, "landing_coefficients", f"a coefficient {part}", getattr(co, part), shape, real=True)
        _check(model, "takeoff_rate", (xi, h_xi, profile), "takeoff rates", shape, real=True)
        _check(model, "takeoff_coefficients", (xi, h_xi, profile), ("n0", "n1"), shape, real=True)
        hops = (kappa[None, :], (landing - xi)[:, None])
        _check(model, "hop_characteristic", hops, ("chi", "dchi/dL"), (n, kappa.size), real=False)
        if model.nonlinear_creep:
            _check(model, "creep_flux", (h_xi, profile(xi, 1)), ("q", "dq/dh", "dq/dh_x"), shape, real=True)


def check_law_output(model: Any) -> None:
    """Check what ``model``'s methods return, once per instance (see the module docstring).

    Raises
    ------
    LawOutputError
        Naming the law, its package, the method and what is wrong. A failed law is
        checked again at its next use (and fails again).
    """
    cls = type(model)
    if cls in _CHECKED_CLASSES:
        return
    builtin = _BUILTIN.get(cls)
    if builtin is None:
        from ._builtin import is_builtin_law

        builtin = _BUILTIN[cls] = is_builtin_law(cls)
    if not builtin:
        probing: set[int] = _PROBING.__dict__.setdefault("ids", set())
        if id(model) in probing:
            return
        probing.add(id(model))
        try:
            _probe(model)
        finally:
            probing.discard(id(model))
            _WHERE.text = ""
    try:
        object.__setattr__(model, _CHECKED, True)
    except (AttributeError, TypeError):  # __slots__: no room for the mark on the instance
        _CHECKED_CLASSES.add(cls)
