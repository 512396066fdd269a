"""The one rule for progress bars: stderr is a terminal and the run is not ``--quiet``."""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress_enabled"]


def progress_enabled(quiet: bool = False, stream: Any = None) -> bool:
    """Whether to draw a progress bar: not ``quiet`` and ``stream`` (stderr) is a terminal."""
    stream = sys.stderr if stream is None else stream
    try:
        return not quiet and bool(stream.isatty())
    except (AttributeError, ValueError):  # a closed or odd stream
        return False
