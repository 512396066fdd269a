"""Options and output helpers shared by the subcommands.

Conventions every command that writes files follows (``simulate``, ``branch``,
``reproduce``, and new ones such as ``lattice`` or the 2D commands):

* decorate with :data:`overwrite_option` and :data:`quiet_option`;
* before any work, call :func:`check_outputs` (or
  :func:`saltation._output.check_output_path` per file) with the command's kind;
* draw progress bars only if :func:`show_progress` says so (stderr is a
  terminal and not ``--quiet``), print "wrote ..." lines with :func:`note`;
* after Ctrl-C, write what was computed, then ``raise click.exceptions.Exit(130)``
  (also in ``--json`` mode, after printing the JSON).

Standard output that cannot be written (redirected to a full disk, or past a
file-size limit) is an OSError like any failed write (exit status 1, one
line): :func:`emit_json` writes its object whole or raises, and at exit a
stdout that failed is pointed at ``os.devnull``, so that the interpreter's own
last flush does not print a second error and change the exit status to 120.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import io
import json
import math
import os
import re
import sys
from collections.abc import Callable
from typing import Any, TypeVar

import click
import numpy as np

from ..models import MODELS, SaltationModel, get_law
from ._domains import option_names

F = TypeVar("F", bound=Callable[..., Any])

_paper_model_option = click.option(
    "--model",
    "model",
    type=click.Choice(sorted(MODELS)),
    default="no",
    show_default=True,
    help="Saltation relation: 'no' (Nishimori–Ouchi, x = xi + 1 + h(xi)) or 'symmetric'.",
)


class LawName(click.ParamType):
    """A registered law's name, checked when the command runs (laws of installed packages included).

    The registry is read at run time, not when the command is defined, so a law
    that an installed package declares in the entry-point group ``saltation.laws``
    is a valid ``--law`` as soon as the package is installed. A bad name is one
    usage error (exit status 2) listing the valid names; the name of an
    installed package's law that cannot be loaded is one usage error naming the
    package, its entry point and why. The registry (and so every installed
    plug-in) is loaded only here, when a command is given a law, never for
    ``--help`` or a command without ``--law``.
    """

    name = "law"

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str:
        return "NAME"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        from ..models import LAWS
        from ..models._registry import law_load_failure

        if isinstance(value, str) and value in LAWS:
            return value
        names = ", ".join(LAWS)
        failure = law_load_failure(value) if isinstance(value, str) else None
        if failure is not None:
            self.fail(f"{failure}; the registered laws are {names}", param, ctx)
        self.fail(f"{value!r} is not one of the registered laws: {names} (see `saltation laws`)", param, ctx)


#: The ``--law`` option's type: a registered law's name, checked at run time.
LAW_NAME = LawName()


def _parse_params(params: tuple[str, ...]) -> dict[str, float]:
    out: dict[str, float] = {}
    for item in params:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise click.BadParameter(f"expected KEY=VALUE, got {item!r}", param_hint="--param")
        try:
            out[key.strip()] = float(value)
        except ValueError:
            raise click.BadParameter(f"{key.strip()} must be a number, got {value!r}", param_hint="--param") from None
    return out


def resolve_law(model: str, law: str | None, params: tuple[str, ...]) -> str | SaltationModel:
    """The ``--model`` name as given, or with ``--law``/``--param`` a law instance (at J = 1; commands set J).

    Raises ValueError (exit 2) for a parameter the law does not have or a value out of its range, and
    :class:`~saltation.models.LawOutputError` (exit 2) for a law whose methods return what no solver can use
    (checked here, before any work, on a small ripple).
    """
    if law is None and not params:
        return model
    ctx = click.get_current_context(silent=True)
    explicit_model = ctx is not None and ctx.get_parameter_source("model") == click.core.ParameterSource.COMMANDLINE
    if law is not None and explicit_model and law != model:
        raise click.BadParameter(f"--model {model} and --law {law} disagree; give one", param_hint="--law")
    from ..models._law_output import check_law_output

    instance = get_law(law if law is not None else model, 1.0, **_parse_params(params))
    check_law_output(instance)
    return instance


def model_option(f: F) -> F:
    """``--model no|symmetric``, ``--law NAME`` (any registered law) and ``--param KEY=VALUE`` (repeatable).

    The command receives ``model``: the ``--model`` name, or with ``--law`` or
    ``--param`` the law instance (every API function that takes a model name
    takes it; its J is replaced by the command's).
    """

    @functools.wraps(f)
    def wrapper(*args: Any, model: str, law: str | None, params: tuple[str, ...], **kwargs: Any) -> Any:
        return f(*args, model=resolve_law(model, law, params), **kwargs)

    wrapper = click.option(
        "--param",
        "params",
        multiple=True,
        metavar="KEY=VALUE",
        help="A parameter of the law (repeatable); `saltation laws` lists them with ranges and units.",
    )(wrapper)
    wrapper = click.option(
        "--law",
        "law",
        type=LAW_NAME,
        default=None,
        help="Any registered saltation law (`saltation laws`); 'no' and 'symmetric' are the --model relations.",
    )(wrapper)
    return _paper_model_option(wrapper)  # type: ignore[return-value]


json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")


def flux_option(help: str, *, required: bool = False) -> Callable[[F], F]:
    """``--J``: the flux J; commands differ in whether it is required and what it adds."""
    # No default with required: click would count an explicit default=None as given.
    extra: dict[str, Any] = {} if required else {"default": None}
    return click.option("--J", "J", type=float, required=required, help=help, **extra)


def wavenumber_option(help: str, *, required: bool = False) -> Callable[[F], F]:
    """``--k``: the ripple's wave number (1/L0)."""
    extra: dict[str, Any] = {} if required else {"default": None}
    return click.option("--k", "k", type=float, required=required, help=help, **extra)


def out_option(help: str) -> Callable[[F], F]:
    """``--out``: a data file to write (NetCDF)."""
    # Paths are checked by check_outputs (one message style for every trap), not by click.
    return click.option("--out", "out", type=str, default=None, metavar="FILE", help=help)


def plot_option(help: str) -> Callable[[F], F]:
    """``--plot``: a figure file to write (format from the suffix)."""
    return click.option("--plot", "plot", type=str, default=None, metavar="FILE", help=help)


overwrite_option = click.option(
    "--overwrite",
    "overwrite",
    is_flag=True,
    help="Replace existing output files even if another command or program wrote them.",
)

quiet_option = click.option(
    "--quiet", "-q", "quiet", is_flag=True, help="No progress bar and no notes; only results and errors."
)


def animate_option(help: str) -> Callable[[F], F]:
    """``--animate``: an animation file to write (GIF, or MP4 with ffmpeg)."""
    return click.option("--animate", "animate", type=str, default=None, metavar="FILE", help=help)


def check_outputs(
    *,
    kind: str,
    overwrite: bool,
    out: str | None = None,
    plot: str | None = None,
    animate: str | None = None,
) -> None:
    """Check ``--out`` (NetCDF of ``kind``), ``--plot`` and ``--animate`` before any work.

    Raises a one-line ValueError (exit status 2) for a bad path or an existing
    file of another kind (unless ``overwrite``).
    """
    if out is None and plot is None and animate is None:
        return
    # Imported when a path is given: a command that writes no file starts without it.
    from .._output import ANIMATION_SUFFIXES, FIGURE_SUFFIXES, check_output_path

    if out is not None:
        check_output_path(out, option="--out", suffixes=(".nc",), overwrite=overwrite, kind=kind)
    if plot is not None:
        check_output_path(plot, option="--plot", suffixes=FIGURE_SUFFIXES, overwrite=overwrite)
    if animate is not None:
        check_output_path(animate, option="--animate", suffixes=ANIMATION_SUFFIXES, overwrite=overwrite)
        if animate.lower().endswith(".mp4"):
            from .._output import ffmpeg_path

            if ffmpeg_path() is None:
                raise ValueError("--animate .mp4 needs ffmpeg (pip install imageio-ffmpeg); give a .gif instead")


def show_progress(quiet: bool, requested: bool | None = None) -> bool:
    """Progress bar: as ``requested`` (``--progress/--no-progress``), else when stderr is a terminal; never if quiet."""
    if quiet:
        return False
    from .._output import progress_enabled

    return progress_enabled() if requested is None else bool(requested)


def note(message: str, quiet: bool, *, err: bool = False) -> None:
    """Print an informational line unless ``--quiet``."""
    if not quiet:
        click.echo(message, err=err)


#: An API argument named in a library message: ```t_end```.
_ARGUMENT = re.compile(r"`([A-Za-z_][A-Za-z0-9_]*)`")


def cli_text(message: str, command: click.Command | None = None) -> str:
    """A library message as the command line says it: each ```argument``` becomes the command's option.

    The library's messages (a result's ``message``, an outcome's) name the API's
    arguments in backquotes; here each becomes the option of ``command`` (the running
    one by default) that sets it (``n_modes`` -> ``--modes``), and an argument the
    command has no option for reads ``name (API)``.
    """
    if "`" not in message:
        return message
    if command is None:
        ctx = click.get_current_context(silent=True)
        command = ctx.command if ctx is not None else None
    options = option_names(command) if command is not None else {}

    def option(match: re.Match[str]) -> str:
        name = match.group(1)
        return options.get(name, f"{name} (API)")

    return _ARGUMENT.sub(option, message)


def _plain(value: Any) -> Any:
    if isinstance(value, str):
        return cli_text(value)
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, SaltationModel):
        return value.name  # a law given by --law: its registry name
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def emit_json(obj: dict) -> None:
    """Print ``obj`` as one JSON object (non-finite floats become null).

    Raises OSError (naming standard output) if it cannot be written whole.
    """
    text = json.dumps(_plain(obj), sort_keys=True) + "\n"
    stream = sys.stdout
    raw = getattr(stream, "buffer", None)
    try:
        if isinstance(raw, io.RawIOBase):
            # Unbuffered stdout (python -u, PYTHONUNBUFFERED): its text layer drops the rest of a
            # short write without an error, so write the bytes until all are out or one fails.
            stream.flush()
            data = memoryview(text.encode(stream.encoding or "utf-8", "replace"))
            while data:
                n = raw.write(data)
                data = data[n or 0 :]
        else:
            click.echo(text, nl=False)
    except OSError as exc:
        if exc.errno is None:
            raise
        raise OSError(exc.errno, os.strerror(exc.errno), "<standard output>") from exc


def _settle_stdout() -> None:
    """At exit: if stdout cannot take what is left in its buffer, send that to os.devnull."""
    stream = sys.stdout
    if stream is None:
        return
    try:
        stream.flush()
    except (OSError, ValueError):
        with contextlib.suppress(OSError, ValueError, AttributeError):
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, stream.fileno())
            os.close(devnull)


# Runs before the interpreter's last flush of the standard streams.
atexit.register(_settle_stdout)


# ------------------------------------------------------------ numerics options
#: ``--modes``: force the number of Fourier coefficients (one name in every command).
modes_option = click.option(
    "--modes",
    "n_modes",
    type=click.IntRange(min=3),
    default=None,
    help="Force this many Fourier coefficients (default: chosen to meet --tol).",
)
#: ``--tol``: requested relative accuracy of a1 and v.
tol_option = click.option(
    "--tol",
    "tol",
    type=click.FloatRange(min=0.0, min_open=True),
    default=1e-8,
    show_default=True,
    help="Requested relative accuracy of a1 and the phase velocity (adaptive resolution).",
)


def max_modes_option(default: int | None, help: str) -> Callable[[F], F]:
    """``--max-modes``: the cap of the adaptive resolution."""
    return click.option(
        "--max-modes",
        "max_modes",
        type=click.IntRange(min=3),
        default=default,
        show_default=default is not None,
        help=help,
    )
