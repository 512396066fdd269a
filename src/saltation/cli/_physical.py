"""``--physical PRESET`` and the one way a command writes its NetCDF file (``--out``).

Every command that writes a NetCDF file in the model's units (``simulate`` in
1D and 2D, ``travelling``, ``branch``, ``drift``) writes it with
:func:`write_output`: the dataset of its result, with the command line as its
``source`` and ``history``, converted to SI units with a sand preset of
:mod:`saltation.field` if ``--physical`` is given. ``lattice`` measures in
cells and steps, not in the model's units L0, b, D, so it has no ``--physical``.
"""

from __future__ import annotations

import shlex
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any, TypeVar

import click

F = TypeVar("F", bound=Callable[..., Any])

__all__ = ["command_line", "physical_option", "write_output"]


def _preset_names() -> list[str]:
    # The presets' own module (saltation.field re-exports them): a command's --help needs no physics.
    from .._sand import SAND_PRESETS

    return sorted(SAND_PRESETS)


def physical_option(help: str = "Write --out in SI units (m, s, m s-1) with this sand preset.") -> Callable[[F], F]:
    """``--physical [PRESET]``: a sand preset of :data:`saltation.field.SAND_PRESETS` (alone: ``fine_sand``)."""
    names = _preset_names()
    return click.option(
        "--physical",
        "physical",
        type=click.Choice(names),
        is_flag=False,
        flag_value="fine_sand",
        default=None,
        metavar="PRESET",
        help=f"{help} Presets: {', '.join(names)} (saltation.field; the default when no name follows).",
    )


def command_line() -> str:
    """The command line that runs now, as ``saltation <arguments>`` (quoted for a shell)."""
    ctx = click.get_current_context(silent=True)
    root = ctx.find_root() if ctx is not None else None
    argv = root.obj.get("argv") if root is not None and isinstance(root.obj, dict) else None
    if argv is None:
        argv = sys.argv[1:]
    return " ".join(["saltation", *(shlex.quote(str(a)) for a in argv)])


def write_output(result: Any, out: str, *, physical: str | None, overwrite: bool) -> Path:
    """Write ``result.to_dataset()`` (or a dataset) to ``out``, with the command line as provenance.

    ``physical``: a preset name, converts to SI units first (:func:`saltation.io.to_physical`).
    """
    import xarray as xr

    from .._output import provenance_attributes
    from ..io import to_netcdf, to_physical

    ds = result if isinstance(result, xr.Dataset) else result.to_dataset()
    prov = provenance_attributes(command_line())
    ds.attrs.update(source=prov["source"], history=prov["history"])
    if physical is not None:
        ds = to_physical(ds, physical)
    return to_netcdf(ds, out, overwrite=overwrite)


def require_out(physical: str | None, out: str | None) -> None:
    """``--physical`` converts the ``--out`` file: without ``--out`` it is a usage error (exit 2)."""
    if physical is not None and out is None:
        raise click.UsageError("--physical converts the --out file: give --out FILE too")
