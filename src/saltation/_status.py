"""One status convention for every result: an integer enum whose members carry a message.

As diffrax's ``RESULTS`` (an enumeration whose members are messages, the
successful one first), every result class of saltation has a ``status``, a
member of an enum derived from :class:`Status`, and a ``message``. A member is
still an ``int`` (files store it, with ``flag_values``/``flag_meanings``, and
existing code compares it with integers), ``str()`` gives its name, and it
carries

* ``message``: what it means and, for a failure, what to change (naming a CLI
  option that exists; ``tests/test_robustness.py`` checks every ``--option``);
* ``success``: whether the computation delivered what was asked.

A result's own ``message`` defaults to its status's message and may say more
(the residual, the step, the parameter value). Derive a new status enum as::

    class MyStatus(Status):
        DONE = 0, "computed", True
        FAILED = 1, "did not converge: raise --modes", False
"""

from __future__ import annotations

import enum
from typing import Any

import numpy as np

__all__ = ["Outcome", "StabilityStatus", "Status"]


class Status(enum.IntEnum):
    """Base of every result status: ``int(status)``, ``status.name``, ``status.message``, ``status.success``."""

    message: str
    success: bool

    def __new__(cls, value: int, message: str = "", success: bool = True) -> Status:
        obj = int.__new__(cls, value)
        obj._value_ = value
        obj.message = message
        obj.success = bool(success)
        return obj

    def __str__(self) -> str:
        return self.name

    @classmethod
    def flag_attributes(cls, long_name: str) -> dict[str, Any]:
        """CF attributes of an integer variable holding a member: ``flag_values``, ``flag_meanings``."""
        members = list(cls)
        return {
            "long_name": long_name,
            "units": "1",
            "flag_values": np.array([int(s) for s in members], dtype=np.int8),
            "flag_meanings": " ".join(s.name.lower() for s in members),
        }

    def variable(self, long_name: str) -> tuple[tuple[()], np.int8, dict[str, Any]]:
        """An xarray variable ``(dims, value, attrs)`` holding this member (see :meth:`flag_attributes`)."""
        return ((), np.int8(int(self)), type(self).flag_attributes(long_name))


class Outcome(Status):
    """Status of a result that is computed in closed form or by a bracketed root: it cannot fail."""

    COMPUTED = 0, "computed", True


class StabilityStatus(Status):
    """Floquet–Bloch (or linear) stability of a state."""

    STABLE = 0, "stable: no perturbation grows", True
    UNSTABLE = 1, "unstable: some perturbation grows", True
