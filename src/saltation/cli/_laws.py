"""``saltation laws``: every registered saltation law, its equation or source and its parameters."""

from __future__ import annotations

import click

from ..models import LAWS, describe_laws
from ..models._registry import law_load_failure
from ._common import emit_json, json_option


@click.command()
@json_option
def laws(as_json: bool) -> None:
    """List the saltation laws (--law NAME) with their label, equation or source, and parameters.

    An installed package's law that cannot be loaded is left out, with one
    warning line on stderr naming the package, its entry point and why.
    """
    table = describe_laws()
    for name in LAWS.errors:
        click.echo(f"saltation: warning: {law_load_failure(name)}", err=True)
    if as_json:
        emit_json(table)
        return
    for name, entry in table.items():
        package = entry.get("package", "")
        click.echo(f"{name}: {entry['label']}" + (f"  (package {package})" if package not in ("", "saltation") else ""))
        click.echo(f"    {entry['equation']}")
        if entry.get("implements"):
            click.echo(f"    implements: {', '.join(entry['implements'])}")
        for key, p in entry["parameters"].items():
            click.echo(
                f"    --param {key}=VALUE   default {p['default']:g}, range [{p['min']:g}, {p['max']:g}] {p['units']}"
            )
