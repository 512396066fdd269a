"""What every result class shares: plain ``to_dict`` values and CF ``to_dataset`` assembly.

Every result of saltation (simulation, travelling ripple, branch, Bloch,
drift, planform, lattice, linear, weakly nonlinear, law check, sweep) has a
``status`` (a :class:`saltation.Outcome` member), a ``message``, ``to_dict()``
(JSON-serialisable: numpy scalars and arrays become Python numbers and lists,
enums their names, laws their registry names) and ``to_dataset()`` (an
:class:`xarray.Dataset` whose every variable has ``long_name`` and UDUNITS
``units``, via :func:`saltation._metadata.annotate`, and whose attributes carry
the provenance of :func:`saltation._output.provenance_attributes`), and
``to_netcdf(path)`` from :class:`NetCDFResult` (:func:`saltation.io.to_netcdf`).
The CLI prints the one and writes the other; it assembles nothing by hand.
"""

from __future__ import annotations

import dataclasses
import enum
import os
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from ._status import Outcome

if TYPE_CHECKING:
    import xarray as xr

__all__ = [
    "NetCDFResult",
    "build_dataset",
    "default_message",
    "law_fields",
    "plain",
    "scalar_dataset",
    "status_fields",
]


class NetCDFResult:
    """What every result class inherits: :meth:`to_netcdf` from its ``to_dataset()``.

    A class that has ``to_dataset()`` derives from this (it adds no field and
    no state, so frozen dataclasses derive from it as they are).
    """

    __slots__ = ()

    def to_netcdf(self, path: str | os.PathLike[str], *, physical: Any = None, overwrite: bool = False) -> Path:
        """Write :meth:`to_dataset` to ``path`` as CF NetCDF-4, atomically (:func:`saltation.io.to_netcdf`).

        Parameters
        ----------
        path : str or path-like
            A ``.nc`` file in an existing folder.
        physical : str or SandPreset, optional
            Convert to SI units with this sand preset first (:func:`saltation.io.to_physical`).
        overwrite : bool
            Replace a file that another program or command wrote.
        """
        from .io import to_netcdf

        return to_netcdf(self, path, physical=physical, overwrite=overwrite)


def plain(value: Any) -> Any:
    """``value`` as JSON-serialisable Python values (NaN stays a float; the CLI prints it as null).

    Mappings, sequences and arrays recursively; numpy scalars as Python numbers;
    complex numbers as ``[re, im]``; enums by name; a saltation law by its
    registry name; paths as strings; a result with ``to_dict`` by its dict.
    """
    if isinstance(value, dict):
        return {str(k): plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return plain(value.tolist())
    if isinstance(value, enum.Enum):
        return value.name
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, bool | int | float | str) or value is None:
        return value
    if isinstance(value, complex):
        return [value.real, value.imag]
    if isinstance(value, Path):
        return str(value)
    name = getattr(value, "name", None)
    if hasattr(value, "landing_points") and isinstance(name, str):
        return name  # a saltation law
    if hasattr(value, "to_dict"):
        return plain(value.to_dict())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return plain({f.name: getattr(value, f.name) for f in dataclasses.fields(value)})
    return str(value)


def law_fields(model: Any) -> dict[str, Any]:
    """``{"model": name, "law_parameters": {...}}`` of a saltation law (or of a law's name)."""
    if isinstance(model, str):
        return {"model": model, "law_parameters": {}}
    values = getattr(model, "parameter_values", None) or {}
    return {"model": str(model.name), "law_parameters": {k: float(v) for k, v in values.items()}}


def status_fields(status: Outcome, message: str | None) -> dict[str, Any]:
    """``{"status": NAME, "success": bool, "message": ...}``; the message defaults to the status's."""
    return {"status": status.name, "success": bool(status.success), "message": message or status.message}


def build_dataset(
    data_vars: dict[str, Any],
    coords: dict[str, Any] | None = None,
    *,
    command: str,
    kind: str,
    status: Outcome,
    message: str,
    parameters: dict[str, Any] | None = None,
    title: str | None = None,
) -> xr.Dataset:
    """A CF dataset: ``data_vars``, a ``status`` flag variable, provenance, ``status``/``message`` attributes.

    Variables named in :data:`saltation._metadata.QUANTITIES` get their
    attributes from :func:`~saltation._metadata.annotate`; any other variable
    must bring ``long_name`` and ``units`` itself (ValueError otherwise: every
    variable of every file is described).
    """
    import xarray as xr

    from ._metadata import annotate
    from ._output import provenance_attributes

    ds = xr.Dataset(data_vars, coords=coords or {})
    ds["status"] = status.variable("outcome of the computation")
    annotate(ds)
    missing = [str(n) for n in ds.variables if not {"long_name", "units"} <= set(ds[n].attrs)]
    if missing:
        raise ValueError(f"{command}: variables without long_name/units: {', '.join(missing)}")
    attrs = provenance_attributes(command, plain(parameters or {}), kind=kind)
    attrs.update(status=status.name.lower(), message=message or status.message)
    if title is not None:
        attrs["title"] = title
    ds.attrs.update(attrs)
    return ds


def scalar_dataset(
    record: dict[str, Any],
    metadata: dict[str, tuple[Any, ...]],
    *,
    command: str,
    kind: str,
    status: Outcome,
    message: str,
    title: str | None = None,
) -> xr.Dataset:
    """A result made of scalars as a dataset: each number of ``record`` named in ``metadata`` a 0-d variable.

    ``metadata`` maps a key to ``(long_name, units)`` or ``(long_name, units,
    scale)`` (UDUNITS; "1" with the scale for the model's dimensionless
    quantities, see :mod:`saltation._metadata`); keys
    of :data:`saltation._metadata.QUANTITIES` need no entry. The other entries
    of ``record`` (strings, lists, numbers without metadata) are global attributes.
    """
    from ._metadata import describe

    data: dict[str, Any] = {}
    rest: dict[str, Any] = {}
    for key, value in record.items():
        number = isinstance(value, int | float | np.integer | np.floating) and not isinstance(value, bool)
        known = describe(key) if key not in metadata else None
        if number and key in metadata:
            long_name, units, *scale = metadata[key]
            attrs = {"long_name": long_name, "units": units}
            if scale and scale[0]:
                attrs["scale"] = scale[0]
            data[key] = ((), float(value), attrs)
        elif number and known is not None and "flag_meanings" not in known:
            data[key] = ((), float(value), known)
        elif key not in ("status", "message", "success"):
            rest[key] = value
    return build_dataset(data, command=command, kind=kind, status=status, message=message, parameters=rest, title=title)


def default_message(result: Any) -> None:
    """Give a frozen result with an empty ``message`` its status's message (call in ``__post_init__``)."""
    if not result.message:
        object.__setattr__(result, "message", result.status.message)
