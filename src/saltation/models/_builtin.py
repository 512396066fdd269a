"""Which law classes are saltation's own (a module of its own: the registry and the first-use check ask it)."""

from __future__ import annotations

_PACKAGE = __name__.partition(".")[0]


def is_builtin_law(cls: type) -> bool:
    """True for saltation's own law classes: the model classes defined in the saltation package.

    A subclass of a built-in law defined elsewhere, or a class of another package
    under a built-in law's name, is not built-in. A model class is one with a
    right-hand side (``rhs``), as every :class:`~saltation.models.SaltationModel` has.
    """
    module = str(getattr(cls, "__module__", "") or "")
    return isinstance(cls, type) and callable(getattr(cls, "rhs", None)) and module.partition(".")[0] == _PACKAGE
