"""Command-line interface: parses arguments and calls the public API, nothing more.

Every subcommand lives in its own module ``_<name>.py`` and is listed in
:data:`COMMANDS`. Exit status: 0 success; 2 bad input (one line on stderr,
nothing written); 1 a numerical failure, an unreachable Dask scheduler or a
failed write (one line); 130 after Ctrl-C (what was computed is kept), in text
and ``--json`` mode alike. Shared options and output rules: :mod:`._common`.
"""

from __future__ import annotations

import re

import click

from .._errors import SaltationError
from ..limits import InsufficientMemoryError
from ._domains import apply_domains, option_names
from ._drift import drift
from ._dynamics import eckhaus_test_command, wavelength_selection_command
from ._lattice import lattice
from ._laws import laws
from ._linear import linear
from ._reproduce import reproduce
from ._simulate import simulate_command
from ._theory import eckhaus, theory
from ._travelling import branch, stability, travelling

COMMANDS: list[click.Command] = [linear, theory, eckhaus, reproduce, simulate_command]
COMMANDS += [travelling, branch, stability]
COMMANDS += [lattice]
COMMANDS += [laws, drift]
COMMANDS += [eckhaus_test_command, wavelength_selection_command]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="saltation")
def app() -> None:
    """saltation: windblown-sand ripples after Kurtze, Both & Hong."""


for _command in COMMANDS:
    app.add_command(_command)

# Every number option is checked against its domain of validity when parsed (cli/_domains.py).
from ._planform import planform_command  # noqa: E402

apply_domains(app)
apply_domains(planform_command)
#: API argument -> CLI option, for the messages of the checks that run in the API (memory).
_OPTIONS = {**option_names(planform_command), **option_names(app)}


def _one_line(message: str) -> str:
    return " ".join(str(message).split())


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``saltation`` console script; returns the exit status."""
    try:
        # The arguments travel with the context: files record the command line that wrote them.
        result = app.main(args=argv, prog_name="saltation", standalone_mode=False, obj={"argv": argv})
    except click.exceptions.Exit as exc:
        return int(exc.exit_code)
    except click.Abort:
        click.echo("saltation: interrupted", err=True)
        return 130
    except click.ClickException as exc:
        click.echo(f"saltation: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except InsufficientMemoryError as exc:
        # Refused before any work: the message names the API argument, the user gave its option.
        message = _one_line(str(exc))
        name = exc.argument
        if name in _OPTIONS:
            message = re.sub(rf"(?<![\w-]){re.escape(name)}(?!\w)", _OPTIONS[name], message)
        click.echo(f"saltation: error: {message}", err=True)
        return 2
    except (ValueError, TypeError) as exc:
        click.echo(f"saltation: error: {_one_line(str(exc))}", err=True)
        return 2
    except MemoryError as exc:
        # The estimate let it through (other programs took the memory meanwhile): one line, no traceback.
        detail = _one_line(str(exc)) or "an allocation failed"
        click.echo(f"saltation: out of memory: {detail}; lower the sizes (--modes, --sites, --size)", err=True)
        return 1
    except (SaltationError, ArithmeticError) as exc:
        # ArithmeticError: an overflow or a floating-point error past the domain checks.
        click.echo(f"saltation: numerical failure: {_one_line(str(exc))}", err=True)
        return 1
    except ConnectionError as exc:
        click.echo(f"saltation: connection error: {_one_line(str(exc))}", err=True)
        return 1
    except OSError as exc:
        # A write that failed mid-way (disk full, folder removed): the old file is intact.
        click.echo(f"saltation: error writing output: {_one_line(str(exc))}", err=True)
        return 1
    except KeyboardInterrupt:
        click.echo("saltation: interrupted", err=True)
        return 130
    return result if isinstance(result, int) else 0
