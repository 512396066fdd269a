"""The registry of laws by name, :data:`LAWS`: filled from the entry points on its first look."""

from __future__ import annotations

import warnings
from collections.abc import Iterator, MutableMapping
from typing import TypeVar

from ._base import SaltationModel
from ._builtin import is_builtin_law
from ._plugins import LawPluginWarning, discover, failure_line

__all__ = ["LAWS", "builtin_law_names", "discover_laws", "law_load_failure", "register_law"]


class _LawRegistry(MutableMapping[str, type[SaltationModel]]):
    """The laws by name; the first look discovers the entry points of :data:`ENTRY_POINT_GROUP`."""

    def __init__(self) -> None:
        self._laws: dict[str, type[SaltationModel]] = {}
        self._discovered = False
        #: Entry points that could not be registered: name -> why.
        self.errors: dict[str, str] = {}
        #: Where each of those comes from: name -> (package, the entry point as ``name = module:attr``).
        self.error_sources: dict[str, tuple[str, str]] = {}
        #: The distribution each law came from ("" for one registered at run time).
        self.sources: dict[str, str] = {}

    def _ensure(self) -> None:
        # Quietly: a broken plug-in is named only where a law is listed or asked for (law_load_failure).
        if not self._discovered:
            self._discovered = True
            discover(self)

    def add_law(self, cls: type[SaltationModel], source: str) -> None:
        """Register ``cls`` under its ``name``, from the distribution ``source`` ("" at run time)."""
        name = getattr(cls, "name", "")
        if not name:
            raise TypeError(f"register_law: {cls.__name__} has no name")
        taken = self._laws.get(name)
        if taken is not None and taken is not cls:
            raise ValueError(f"register_law: the name {name!r} is taken by {taken.__module__}.{taken.__qualname__}")
        self._laws[name] = cls
        self.sources.setdefault(name, source)

    def builtin_rank(self, name: str, cls: type) -> tuple[int, int]:
        """The sort key that puts saltation's own laws first, in their definition order."""
        if self.sources.get(name) == "saltation" and is_builtin_law(cls):
            return 0, int(getattr(cls, "_definition_index", 0))
        return 1, 0

    def __getitem__(self, name: str) -> type[SaltationModel]:
        self._ensure()
        return self._laws[name]

    def __setitem__(self, name: str, cls: type[SaltationModel]) -> None:
        self._laws[name] = cls

    def __delitem__(self, name: str) -> None:
        self._ensure()
        del self._laws[name]
        self.sources.pop(name, None)

    def __iter__(self) -> Iterator[str]:
        self._ensure()
        return iter(list(self._laws))

    def __len__(self) -> int:
        self._ensure()
        return len(self._laws)

    def __contains__(self, name: object) -> bool:
        self._ensure()
        return name in self._laws

    def __repr__(self) -> str:
        return f"LAWS({', '.join(self)})"


#: Every registered saltation law by name, the two paper relations included: the laws of the
#: entry-point group :data:`ENTRY_POINT_GROUP` (saltation's own and those of any installed package),
#: discovered on first use, and any registered at run time by :func:`register_law`.
LAWS: _LawRegistry = _LawRegistry()

_C = TypeVar("_C", bound=type[SaltationModel])


def register_law(cls: _C) -> _C:
    """Register a law class under its ``name`` at run time (a law of an installed package needs none:
    its entry point registers it, see :data:`ENTRY_POINT_GROUP`)."""
    LAWS._ensure()
    LAWS.add_law(cls, "")
    return cls


def builtin_law_names() -> tuple[str, ...]:
    """The names of saltation's own laws, in the order of its entry-point table (the paper's relations first).

    The report's sections use these and no others, so that their numbers do not
    depend on the packages installed beside saltation.
    """
    ranks = {name: LAWS.builtin_rank(name, cls) for name, cls in LAWS.items()}
    return tuple(sorted((name for name, rank in ranks.items() if rank[0] == 0), key=ranks.__getitem__))


def law_load_failure(name: str) -> str | None:
    """One line saying why the entry point ``name`` of :data:`ENTRY_POINT_GROUP` is left out, or None.

    It names the package and the entry point (``laws`` prints it as a warning,
    ``--law NAME`` as the error). Discovers the laws if that has not happened yet.
    """
    LAWS._ensure()
    return failure_line(LAWS, name)


def discover_laws() -> dict[str, str]:
    """Register the laws of the entry-point group :data:`ENTRY_POINT_GROUP`; returns those that failed.

    saltation's own laws first, then those of other packages, each by name. An
    entry point that cannot be loaded (whatever its module raises on import,
    ``SystemExit`` included; only the user's own Ctrl-C goes through), is no
    :class:`SaltationModel` class, registers under another name than its
    class's ``name``, or takes a name already taken, is left out with a
    :class:`LawPluginWarning` naming its package and entry point;
    ``LAWS.errors`` keeps why. The first use of :data:`LAWS` discovers the laws
    quietly (a command names a broken one only where it lists the laws or is
    asked for that law, :func:`law_load_failure`); call this again after
    installing a package at run time.
    """
    failed = discover(LAWS)
    for name in failed:
        warnings.warn(law_load_failure(name) or name, LawPluginWarning, stacklevel=2)
    return failed
