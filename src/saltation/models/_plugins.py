"""Laws of installed packages: the entry points of ``saltation.laws``, each loaded in isolation.

A plug-in whose module fails on import (whatever it raises, ``SystemExit``
and its own ``KeyboardInterrupt`` included), that gives no law class, or whose
name is wrong or taken, is left out with the reason kept; the other laws and
the command go on. The registry (:data:`~saltation.models.LAWS`) calls
:func:`discover` on its first look; this module knows the registry only
through the argument it is given, so it lies below it.
"""

from __future__ import annotations

import signal
import threading
from typing import TYPE_CHECKING, Any

from ._base import SaltationModel

if TYPE_CHECKING:
    from ._registry import _LawRegistry

__all__ = ["ENTRY_POINT_GROUP", "LawPluginWarning", "discover", "failure_line"]

#: The entry-point group of saltation laws: ``name = "module:Class"``, one per law. A package that
#: declares one in its ``[project.entry-points."saltation.laws"]`` table adds its law to :data:`LAWS`
#: (and to every command's ``--law``) when it is installed; saltation's own laws are declared the same way.
ENTRY_POINT_GROUP = "saltation.laws"


class LawPluginWarning(UserWarning):
    """A law of the entry-point group could not be registered (it is left out; the message says why)."""


def failure_line(registry: _LawRegistry, name: str) -> str | None:
    """One line saying why the entry point ``name`` is left out of ``registry``, or None if it is not."""
    why = registry.errors.get(name)
    if why is None:
        return None
    package, entry = registry.error_sources.get(name, ("", ""))
    if package and entry.endswith(f" = {package}"):
        package = ""  # a distribution without a name: named by its entry point alone
    where = ", ".join(
        part for part in (f"package {package}" if package else "", f"entry point {entry}" if entry else "") if part
    )
    return " ".join(f"saltation law {name!r} left out{f' ({where})' if where else ''}: {why}".split())


def discover(registry: _LawRegistry) -> dict[str, str]:
    """Register the laws of :data:`ENTRY_POINT_GROUP` in ``registry``, without warnings; returns those that failed."""
    from importlib.metadata import entry_points

    registry._discovered = True
    failed: dict[str, str] = {}
    try:
        found = list(entry_points(group=ENTRY_POINT_GROUP))
    except Exception as exc:  # unreadable package metadata: no law can be found
        found = []
        failed[ENTRY_POINT_GROUP] = f"the installed packages' entry points cannot be read ({_describe(exc)})"
    own = sorted((ep for ep in found if _distribution(ep) == "saltation"), key=lambda ep: str(ep.name))
    plugins = sorted((ep for ep in found if _distribution(ep) != "saltation"), key=lambda ep: str(ep.name))
    # saltation's own first: a plug-in cannot take one of their names
    for ep in own:
        _add(registry, str(ep.name), ep.load, "saltation", failed, f"{ep.name} = {ep.value}")
    # The metadata sorts the entry points by name; LAWS lists saltation's own in their table's order
    # (the order the package defines them in), the others after them as they came.
    registry._laws = dict(sorted(registry._laws.items(), key=lambda item: registry.builtin_rank(item[0], item[1])))
    for ep in plugins:
        _add(registry, str(ep.name), ep.load, _distribution(ep) or str(ep.value), failed, f"{ep.name} = {ep.value}")
    registry.errors.update(failed)
    return failed


def _distribution(ep: Any) -> str:
    try:
        dist = getattr(ep, "dist", None)
        return str(getattr(dist, "name", "") or "") if dist is not None else ""
    except Exception:  # a distribution whose metadata cannot be read: named by its entry point instead
        return ""


def _describe(exc: BaseException) -> str:
    """An exception in one line: its type and message (``SystemExit: 3`` for ``sys.exit(3)``)."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


class _CtrlC:
    """While a plug-in loads: tells the user's Ctrl-C from a KeyboardInterrupt the plug-in raises itself.

    Only the main thread receives SIGINT, and only there can its handler be
    swapped; elsewhere (or under a handler of someone else's) every
    KeyboardInterrupt is taken for the user's.
    """

    def __enter__(self) -> _CtrlC:
        self.pressed = False
        self._previous: Any = None
        if threading.current_thread() is threading.main_thread():
            try:
                if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
                    self._previous = signal.signal(signal.SIGINT, self._handler)
            except (ValueError, OSError):  # pragma: no cover - no signals here
                self._previous = None
        return self

    def _handler(self, signum: int, frame: Any) -> None:
        self.pressed = True
        raise KeyboardInterrupt

    def __exit__(self, *exc: object) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)

    def users(self, exc: BaseException) -> bool:
        """True if ``exc`` is the user's Ctrl-C (to be passed on), not the plug-in's own doing."""
        return isinstance(exc, KeyboardInterrupt) and (self.pressed or self._previous is None)


def _add(registry: _LawRegistry, name: str, load: Any, source: str, failed: dict[str, str], entry: str = "") -> None:
    if name in registry._laws and registry.sources.get(name) == source:
        return  # already registered (a second discovery)
    registry.error_sources[name] = (source, entry)
    why = None
    with _CtrlC() as ctrl_c:
        try:
            cls = load()
        # Whatever a plug-in's import does (an ImportError, a SystemExit, a KeyboardInterrupt of its own) must
        # not take the other laws, or the command, down; only the user's own Ctrl-C is passed on.
        except BaseException as exc:
            if ctrl_c.users(exc):
                raise
            why = f"its entry point does not load ({_describe(exc)})"
    if why is None:
        try:
            why = _refusal(registry, name, cls, source)
        except Exception as exc:  # an object that cannot even be inspected
            why = f"its entry point gives an object that cannot be inspected ({_describe(exc)})"
    if why is not None:
        failed[name] = why
    else:
        registry.error_sources.pop(name, None)
        registry.errors.pop(name, None)


def _refusal(registry: _LawRegistry, name: str, cls: Any, source: str) -> str | None:
    """Why the loaded entry point ``name`` cannot be registered (None: it is, now)."""
    if not (isinstance(cls, type) and issubclass(cls, SaltationModel)):
        return f"its entry point gives {cls!r}, not a SaltationModel class"
    if getattr(cls, "name", "") != name:
        return f"its entry point gives {cls.__qualname__}, whose name is {getattr(cls, 'name', '')!r}"
    try:
        registry.add_law(cls, source)
    except (TypeError, ValueError) as exc:
        return str(exc)
    return None
