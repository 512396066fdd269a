"""Options and output helpers shared by the subcommands."""

from __future__ import annotations

import json
import math
from typing import Any

import click
import numpy as np

from ..models import MODELS

model_option = click.option(
    "--model",
    "model",
    type=click.Choice(sorted(MODELS)),
    default="no",
    show_default=True,
    help="Saltation relation: 'no' (Nishimori–Ouchi, x = xi + 1 + h(xi)) or 'symmetric'.",
)

json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")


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
