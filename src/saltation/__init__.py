"""saltation: windblown-sand ripples after Kurtze, Both & Hong.

The models of the paper (Nishimori–Ouchi and symmetric saltation relations) as
one abstraction, :class:`SaltationModel`, that linear theory, the weakly
nonlinear theory, the simulator and the travelling-ripple solver all consume.

Every name and subpackage loads on first use (scientific-Python SPEC 1, with
lazy_loader): ``import saltation`` costs little more than NumPy, and
``saltation.simulation`` or ``saltation.critical_point`` imports what it needs
when it is first touched. The names are listed in ``__init__.pyi``, which mypy
and the API docs read.

References
----------
[KBH] D. A. Kurtze, J. A. Both and D. C. Hong, *Surface instability in windblown
sand*. Equation numbers in docstrings refer to this paper.
"""

from __future__ import annotations

from typing import Any

import lazy_loader as _lazy_loader

_lazy_getattr, _lazy_dir, _names = _lazy_loader.attach_stub(__name__, __file__)

#: The subpackages also load on first use (``saltation.simulation``), but stay out of ``__all__``:
#: a star import binds the functions, without loading every subpackage or shadowing ``io``.
_SUBMODULES = frozenset(
    {
        "continuation",
        "diagnostics",
        "dynamics",
        "field",
        "figures",
        "integrate",
        "io",
        "lattice",
        "limits",
        "linear",
        "models",
        "planform",
        "report",
        "reproduce",
        "simulation",
        "sweeps",
        "travelling",
        "weakly_nonlinear",
    }
)

__all__ = [name for name in _names if name not in _SUBMODULES] + ["__version__"]


def __getattr__(name: str) -> Any:
    if name == "__version__":
        # The installed metadata is read when first asked for (importlib.metadata costs ~50 ms).
        from importlib.metadata import PackageNotFoundError, version

        try:
            value = version("saltation")
        except PackageNotFoundError:  # pragma: no cover - running from a source tree
            value = "0+unknown"
        globals()["__version__"] = value
        return value
    if name in _names:
        return _lazy_getattr(name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted({*_lazy_dir(), "__version__"})
