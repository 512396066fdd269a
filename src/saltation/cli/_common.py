"""Options and output helpers shared by the subcommands."""

from __future__ import annotations

import json
import math
from collections.abc import Callable
from typing import Any, TypeVar

import click
import numpy as np

from ..models import MODELS

F = TypeVar("F", bound=Callable[..., Any])

model_option = click.option(
    "--model",
    "model",
    type=click.Choice(sorted(MODELS)),
    default="no",
    show_default=True,
    help="Saltation relation: 'no' (Nishimori–Ouchi, x = xi + 1 + h(xi)) or 'symmetric'.",
)

json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")


def flux_option(help: str, *, required: bool = False) -> Callable[[F], F]:
    """``--J``: the flux J; commands differ in whether it is required and what it adds."""
    return click.option("--J", "J", type=float, required=required, default=None, help=help)


def wavenumber_option(help: str, *, required: bool = False) -> Callable[[F], F]:
    """``--k``: the ripple's wave number (1/L0)."""
    return click.option("--k", "k", type=float, required=required, default=None, help=help)


def out_option(help: str) -> Callable[[F], F]:
    """``--out``: a data file to write (NetCDF)."""
    return click.option("--out", "out", type=click.Path(dir_okay=False), default=None, help=help)


def plot_option(help: str) -> Callable[[F], F]:
    """``--plot``: a figure file to write (format from the suffix)."""
    return click.option("--plot", "plot", type=click.Path(dir_okay=False), default=None, help=help)


def _plain(value: Any) -> Any:
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def emit_json(obj: dict) -> None:
    """Print ``obj`` as one JSON object (non-finite floats become null)."""
    click.echo(json.dumps(_plain(obj), sort_keys=True))
