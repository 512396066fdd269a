"""Provenance: the CF global attributes of every file, and attribute values UTF-8 can encode.

:func:`provenance_attributes` gives Conventions, history and source (with the package
version), the file kind (:data:`~._formats.KIND_ATTRIBUTE`) and every run parameter;
:func:`text_value` makes any name the system gave (bytes that are not UTF-8) writable.
"""

from __future__ import annotations

import datetime as _dt
import json
import sys
from typing import Any

import numpy as np

from ._formats import KIND_ATTRIBUTE

__all__ = ["CF_CONVENTIONS", "PAPER_REFERENCE", "text_value", "attribute_value", "provenance_attributes"]

#: The CF version whose conventions the files follow.
CF_CONVENTIONS = "CF-1.10"
#: The paper every file's numbers refer to [KBH].
PAPER_REFERENCE = (
    "D. A. Kurtze, J. A. Both and D. C. Hong, Surface instability in windblown sand, Phys. Rev. E 61, 6750 (2000)"
)


def text_value(text: str) -> str:
    """``text`` as a string that UTF-8 can encode (a NetCDF attribute, a JSON file, a terminal line).

    A file name the system gave in bytes that are not UTF-8 (``$'\\xff.nc'``, or any
    non-ASCII name under a C locale) reaches Python with surrogates
    (``surrogateescape``): its bytes are decoded again as UTF-8, and the bytes that
    are not UTF-8 are written as ``\\xff``, so the name stays readable and the write
    does not fail.
    """
    if text.isascii():
        return text
    return text.encode("utf-8", "surrogateescape").decode("utf-8", "backslashreplace")


def attribute_value(value: Any) -> Any:
    """A NetCDF attribute value: numbers and strings as they are, the rest as JSON."""
    if value is None:
        return "none"
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, str):
        return text_value(value)
    if isinstance(value, int | float | np.integer | np.floating):
        return value
    return text_value(json.dumps(value, default=str))


def package_version() -> str:
    """The installed version of saltation, read from its metadata (not from the package, which sits above)."""
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version("saltation")
    except PackageNotFoundError:  # pragma: no cover - running from a source tree
        return "0+unknown"


def provenance_attributes(
    command: str, parameters: dict[str, Any] | None = None, *, kind: str | None = None
) -> dict[str, Any]:
    """CF global attributes for a file written by ``command``, with every run parameter.

    Parameters
    ----------
    command : str
        What produced the file (the CLI command line or the API function); ``source``
        names it with the package version, ``history`` with the time as well.
    parameters : dict, optional
        Run parameters, stored as attributes (non-scalars as JSON).
    kind : str, optional
        The file kind (``saltation_file_kind``), checked by :func:`check_output_path`
        before the file is overwritten.
    """
    __version__ = package_version()
    command = text_value(command)
    now = _dt.datetime.now(_dt.UTC).strftime("%Y-%m-%dT%H:%M:%SZ")
    attrs: dict[str, Any] = {
        "Conventions": CF_CONVENTIONS,
        "title": f"saltation: {command}",
        "history": f"{now} {command} (saltation {__version__}, Python {sys.version.split()[0]})",
        "source": f"saltation {__version__}: {command}",
        "saltation_version": __version__,
        "institution": "saltation (open-source toolkit)",
        "references": PAPER_REFERENCE,
    }
    if kind is not None:
        attrs[KIND_ATTRIBUTE] = kind
    for key, value in (parameters or {}).items():
        attrs.setdefault(str(key), attribute_value(value))
    return attrs
