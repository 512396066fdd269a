"""Command-line interface: parses arguments and calls the public API, nothing more.

Every subcommand lives in its own module ``_<name>.py``, listed in
:data:`COMMAND_TABLE` and imported when the command runs, so that ``saltation
--help`` starts at once. Exit status: 0 success; 2 bad input (one line on
stderr, nothing written); 1 a numerical failure, an unreachable Dask scheduler
or a failed write (one line); 130 after Ctrl-C (what was computed is kept), in
text and ``--json`` mode alike. Shared options and output rules: :mod:`._common`.

Standard output is part of the result. A closed stdout (``>&-``) is refused
before any work, and one that cannot be written (``> /dev/full``, a file-size
limit, a descriptor open for reading) is a failed write: exit status 1, one
line on stderr, as ``cat`` does. A reader that goes away (``| head -1``) ends
the command quietly with status 141, the status a shell reports for a program
stopped by SIGPIPE (SIGPIPE itself stays ignored: the Dask connections are
sockets, and a broken one is an error, not a reason to die).
"""

from __future__ import annotations

import contextlib
import errno
import functools
import importlib
import io
import os
import re
import signal
import sys
from collections.abc import Iterator, MutableMapping
from typing import IO, Any

import click

from .._errors import SaltationError
from ._domains import apply_domains, option_names

# The entry point; the command group itself, ``app``, is documented as the command line.
__all__ = ["main"]

#: Every command, in the order of the documentation: name -> (module, attribute, summary). The
#: module loads when the command runs (or its help is asked for); ``saltation --help`` lists the
#: commands with the summary, the first sentence of the command's help (tests/test_startup.py
#: checks that each summary is what click would print), so that listing loads no command.
COMMAND_TABLE: dict[str, tuple[str, str, str]] = {
    "linear": ("._linear", "linear", "Linear stability of the flat bed: critical point, bands, velocities."),
    "theory": (
        "._theory",
        "theory",
        "Weakly nonlinear coefficients [KBH eqs 37-42, 48-53], or the predicted ripple at (J, k).",
    ),
    "eckhaus": (
        "._theory",
        "eckhaus",
        "Eckhaus boundary: the Appendix as printed (the paper's relations) and the program's own sideband analysis.",
    ),
    "reproduce": (
        "._reproduce",
        "reproduce",
        "Rerun the paper's numerical study: sweeps, theory, Figures 2–6, report.",
    ),
    "simulate": ("._simulate", "simulate_command", "Simulate h_t = h_xx + J(dxi/dx - 1) until the ripple is steady."),
    "travelling": (
        "._travelling",
        "travelling",
        "Solve for the travelling ripple H(x - vt) at (J, k) by Newton's method.",
    ),
    "branch": (
        "._travelling",
        "branch",
        "Follow a ripple family by pseudo-arclength continuation in k, J or a law parameter.",
    ),
    "stability": ("._travelling", "stability", "Floquet–Bloch stability of the travelling ripple at (J, k)."),
    "lattice": ("._lattice", "lattice", "Run the Nishimori–Ouchi lattice model and measure its ripples."),
    "laws": (
        "._laws",
        "laws",
        "List the saltation laws (--law NAME) with their label, equation or source, and parameters.",
    ),
    "drift": (
        "._drift",
        "drift",
        "Continue the ripple of wave number k (default: fastest-growing) in a law parameter; locate drift reversal.",
    ),
    "eckhaus-test": (
        "._dynamics",
        "eckhaus_test_command",
        "A uniform train at k plus noise: does it slip, how fast do its sidebands grow, where does k end?",
    ),
    "wavelength-selection": (
        "._dynamics",
        "wavelength_selection_command",
        "Beds from noise: final k of every law (mean +- spread over seeds) against its fastest mode and band.",
    ),
}


class _Commands(MutableMapping[str, click.Command]):
    """The commands of :data:`app` by name; a command's module is imported when it is first looked up.

    Listing the names (``sorted(app.commands)``, ``name in app.commands``) imports nothing;
    looking one up (``app.commands["simulate"]``, ``.values()``) imports its module and checks
    every number option against its domain (cli/_domains.py).
    """

    def __init__(self, table: dict[str, tuple[str, str, str]]) -> None:
        self._table = table
        self._loaded: dict[str, click.Command] = {}

    def __getitem__(self, name: str) -> click.Command:
        if name not in self._loaded:
            if name not in self._table:
                raise KeyError(name)
            module, attribute, _summary = self._table[name]
            command = getattr(importlib.import_module(module, __name__), attribute)
            apply_domains(command)
            self._loaded[name] = command
        return self._loaded[name]

    def __setitem__(self, name: str, command: click.Command) -> None:
        self._loaded[name] = command

    def __delitem__(self, name: str) -> None:
        if name not in self:
            raise KeyError(name)
        self._loaded.pop(name, None)
        self._table = {key: value for key, value in self._table.items() if key != name}

    def __contains__(self, name: object) -> bool:
        return name in self._table or name in self._loaded

    def __iter__(self) -> Iterator[str]:
        return iter(dict.fromkeys([*self._table, *self._loaded]))

    def __len__(self) -> int:
        return len(dict.fromkeys([*self._table, *self._loaded]))

    def loaded(self, name: str) -> click.Command | None:
        """The command if its module is loaded already, else None (nothing is imported)."""
        return self._loaded.get(name)

    def summary(self, name: str) -> str:
        """The first sentence of the command's help, from the table (nothing is imported)."""
        return self._table[name][2]


class _LazyGroup(click.Group):
    """A click group whose commands load on demand (:class:`_Commands`).

    Only the listing of ``--help`` differs from click's: it reads each summary from
    :data:`COMMAND_TABLE` rather than loading every command for its first sentence.
    """

    commands: _Commands

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = []
        for name in self.list_commands(ctx):
            # A stand-in with the summary as its help: click shortens it as it would the command's help.
            command = self.commands.loaded(name) or click.Command(name, help=self.commands.summary(name))
            if not command.hidden:
                rows.append((name, command))
        if rows:
            # click's own layout: three times the default spacing.
            limit = formatter.width - 6 - max(len(name) for name, _command in rows)
            with formatter.section("Commands"):
                formatter.write_dl([(name, command.get_short_help_str(limit)) for name, command in rows])


@click.group(
    cls=_LazyGroup, commands=_Commands(COMMAND_TABLE), context_settings={"help_option_names": ["-h", "--help"]}
)
@click.version_option(package_name="saltation")
def app() -> None:
    """saltation: windblown-sand ripples after Kurtze, Both & Hong."""


def load_commands() -> dict[str, click.Command]:
    """Every command of :data:`app` by name, each module imported (for documentation and checks)."""
    return {name: app.commands[name] for name in app.commands}


#: The attributes this module had when it imported every command: they load on first use.
_COMMAND_ATTRIBUTES = {attribute: name for name, (_module, attribute, _summary) in COMMAND_TABLE.items()}


def __getattr__(name: str) -> Any:
    if name == "COMMANDS":
        return list(load_commands().values())
    if name == "planform_command":
        from ._planform import planform_command

        return planform_command
    if name in _COMMAND_ATTRIBUTES:
        return app.commands[_COMMAND_ATTRIBUTES[name]]
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


@functools.cache
def _option_names() -> dict[str, str]:
    """API argument -> CLI option, for the messages of the checks that run in the API (memory)."""
    from ._planform import planform_command

    return {**option_names(planform_command), **option_names(app)}


def _memory_refusal(exc: BaseException) -> bool:
    """Whether ``exc`` is a refusal of :mod:`saltation.limits` for lack of memory.

    Looked up in ``sys.modules`` so that the command line starts without NumPy: no such
    error can exist before a command has imported :mod:`saltation.limits`.
    """
    limits = sys.modules.get("saltation.limits")
    return limits is not None and isinstance(exc, limits.InsufficientMemoryError)


def _one_line(message: str) -> str:
    """The message on one line, the API arguments it names (```t_end```) as the options that set them."""
    text = " ".join(str(message).split())
    if "`" in text:
        options = _option_names()
        text = re.sub(r"`([A-Za-z_]\w*)`", lambda m: options.get(m.group(1), f"{m.group(1)} (API)"), text)
    return text


#: Exit status after the reader of stdout went away: 128 + SIGPIPE, as a shell reports for ``cat``.
BROKEN_PIPE_STATUS = 141
#: The name a failed write to standard output carries (``emit_json`` names it too).
STDOUT_NAME = "<standard output>"


class _StandardOutput(io.FileIO):
    """fd 1, left open when this object goes; a failed write names standard output and is kept.

    The text layer above it may lose or keep a failed write's bytes, so whether
    an error came from stdout is recorded here, where it happens, rather than
    guessed afterwards.
    """

    error: OSError | None = None

    def write(self, b: Any) -> int:  # type: ignore[override]  # FileIO's own signature, errors named
        try:
            return super().write(b)
        except OSError as exc:
            self.error = OSError(exc.errno, exc.strerror, STDOUT_NAME)
            raise self.error from None


class _StdoutFailure(Exception):
    """Standard output could not take the result (not an OSError, so no other handler takes it)."""

    def __init__(self, error: OSError, status: int = 0) -> None:
        super().__init__(str(error))
        self.error = error
        #: The command's own exit status, kept when it already failed.
        self.status = status


def _say(line: str) -> None:
    """One line on stderr if stderr can take it; a closed or full stderr loses the line, nothing else."""
    with contextlib.suppress(OSError, ValueError):
        click.echo(line, err=True)


def _flush(stream: IO[Any] | None) -> OSError | None:
    """Flush ``stream``; the error if it cannot take what it holds (a closed file is EBADF)."""
    if stream is None:
        return None
    try:
        stream.flush()
    except OSError as exc:
        return exc
    except ValueError:  # flush of a closed file object
        return OSError(errno.EBADF, os.strerror(errno.EBADF), STDOUT_NAME)
    return None


def _discard_stdout() -> None:
    """Point fd 1 at os.devnull, so the buffered rest and the interpreter's last flush go nowhere quietly."""
    with contextlib.suppress(OSError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, 1)
        os.close(devnull)


@contextlib.contextmanager
def _watched_stdout() -> Iterator[_StandardOutput | None]:
    """While a command runs, the process's stdout writes through :class:`_StandardOutput`.

    Only the interpreter's own stdout on fd 1 is replaced (an embedding program's
    or a test's capture is left alone); its encoding, error handler and
    buffering are kept, and it is put back afterwards.
    """
    original: Any = sys.stdout
    try:
        ours = original is not None and original.fileno() == 1 and original is sys.__stdout__
    except (OSError, ValueError, AttributeError):
        ours = False
    if not ours:
        yield None
        return
    original.flush()
    raw = _StandardOutput(1, "w", closefd=False)
    # python -u: no buffer between text and fd, as the interpreter sets it up (emit_json relies on it).
    unbuffered = isinstance(getattr(original, "buffer", None), io.RawIOBase)
    layer: Any = raw if unbuffered else io.BufferedWriter(raw)
    stream = io.TextIOWrapper(
        layer,
        encoding=original.encoding,
        errors=original.errors,
        newline="\n",
        line_buffering=bool(original.line_buffering),
        write_through=unbuffered or bool(getattr(original, "write_through", False)),
    )
    sys.stdout = stream
    try:
        yield raw
    finally:
        if _flush(stream) is not None:
            _discard_stdout()
            _flush(stream)
        sys.stdout = original
        with contextlib.suppress(OSError, ValueError):
            stream.detach()  # the text layer goes without closing fd 1


def _is_stdout_error(exc: OSError, raw: _StandardOutput | None) -> bool:
    """Whether ``exc`` came from standard output rather than a file or a connection."""
    return exc.filename == STDOUT_NAME or (raw is not None and raw.error is not None)


def _run(argv: list[str] | None, raw: _StandardOutput | None) -> Any:
    """Run the command and flush stdout, turning a failure of stdout into :class:`_StdoutFailure`.

    Every command path, text and ``--json`` alike, help and version included,
    ends here, so what a command printed is out (or known lost) before the
    exit status is chosen.
    """
    stdout = sys.stdout
    try:
        # The arguments travel with the context: files record the command line that wrote them.
        result = app.main(args=argv, prog_name="saltation", standalone_mode=False, obj={"argv": argv})
    except SystemExit:
        # click meets EPIPE itself: it wraps both streams to pacify their flushes and exits 1.
        if stdout is None or getattr(sys.stdout, "wrapped", None) is not stdout:
            raise
        sys.stdout = stdout
        sys.stderr = getattr(sys.stderr, "wrapped", sys.stderr)
        pipe = BrokenPipeError(errno.EPIPE, os.strerror(errno.EPIPE))
        if raw is not None and raw.error is not None:
            raise _StdoutFailure(raw.error) from None
        raise pipe from None
    except OSError as exc:
        if _is_stdout_error(exc, raw):
            raise _StdoutFailure(raw.error if raw is not None and raw.error else exc) from None
        raise
    status = result if isinstance(result, int) else 0
    failure = _flush(stdout)
    if failure is not None or (raw is not None and raw.error is not None):
        raise _StdoutFailure((raw.error if raw is not None else None) or failure or OSError(), status)
    return result


#: Signals that end a command as Ctrl-C does: what was computed is written, pools are shut down
#: (no leaked semaphores), and the exit status is 128 + the signal's number.
STOP_SIGNALS = (signal.SIGTERM, signal.SIGHUP)


@contextlib.contextmanager
def _stop_signals_interrupt(received: list[int]) -> Iterator[None]:
    """SIGTERM and SIGHUP raise KeyboardInterrupt in this process while a command runs.

    Only where their handler is the default (a program embedding ``main`` keeps its own), and
    only in this process: a forked child that inherits the handler takes the default action.
    """
    owner = os.getpid()

    def handler(signum: int, _frame: Any) -> None:
        if os.getpid() != owner:
            signal.signal(signum, signal.SIG_DFL)
            os.kill(os.getpid(), signum)
            return
        received.append(signum)
        raise KeyboardInterrupt

    saved = {}
    try:
        for sig in STOP_SIGNALS:
            if signal.getsignal(sig) is signal.SIG_DFL:
                saved[sig] = signal.signal(sig, handler)
    except ValueError:  # not the main thread: signals stay as they are
        pass
    try:
        yield
    finally:
        for sig, previous in saved.items():
            signal.signal(sig, previous)


def main(argv: list[str] | None = None) -> int:
    """Entry point of the ``saltation`` console script; returns the exit status."""
    if sys.stdout is None:
        # fd 1 was closed when the interpreter started: the result would go nowhere, so no work.
        _say("saltation: error: standard output is closed; redirect it to a file or to /dev/null")
        return 1
    received: list[int] = []
    with _stop_signals_interrupt(received), _watched_stdout() as raw:
        status = _dispatch(argv, raw)
    if status == 130 and received:
        return 128 + int(received[0])
    return status


def _dispatch(argv: list[str] | None, raw: _StandardOutput | None) -> int:
    """Run the command; each kind of failure is one line on stderr and its exit status."""
    try:
        result = _run(argv, raw)
    except _StdoutFailure as exc:
        _discard_stdout()
        if exc.error.errno == errno.EPIPE:
            # The reader took what it wanted (| head -1): quiet, as a program stopped by SIGPIPE.
            return exc.status or BROKEN_PIPE_STATUS
        reason = exc.error.strerror or _one_line(str(exc.error)) or "write failed"
        _say(f"saltation: error: cannot write standard output: {reason}")
        return exc.status or 1
    except click.exceptions.Exit as exc:
        return _said_if_interrupted(int(exc.exit_code))
    except click.Abort:
        click.echo("saltation: interrupted", err=True)
        return 130
    except click.ClickException as exc:
        click.echo(f"saltation: error: {_one_line(exc.format_message())}", err=True)
        return 2
    except (ValueError, TypeError) as exc:
        if _memory_refusal(exc):
            # Refused before any work: the message names the API argument, the user gave its option.
            message = _one_line(str(exc))
            name = getattr(exc, "argument", "")
            options = _option_names()
            if name in options:
                message = re.sub(rf"(?<![\w-]){re.escape(name)}(?!\w)", options[name], message)
            click.echo(f"saltation: error: {message}", err=True)
            return 2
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
    return _said_if_interrupted(result if isinstance(result, int) else 0)


def _said_if_interrupted(status: int) -> int:
    """A command that stopped on Ctrl-C (status 130) wrote what it had computed and printed its
    result; one line on stderr says why it stopped."""
    if status == 130:
        _say("saltation: interrupted; what was computed up to then is written and printed above")
    return status
