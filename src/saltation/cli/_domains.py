"""Every number option of every command checked against its domain of validity at parsing.

:func:`apply_domains` walks the command tree once and wraps each option's type,
so a value outside :data:`saltation.limits.DOMAINS` (or any non-finite float)
is a one-line usage error (exit status 2) naming the option, before any work:
``--J inf``, ``--size 10 nan``, ``--tol 1e-300``, ``--n-mu -3``.
"""

from __future__ import annotations

import math
from typing import Any

import click

__all__ = ["INTEGER_BOUNDS", "OPTION_DOMAINS", "apply_domains", "option_names"]

#: Domain key of :data:`saltation.limits.DOMAINS` by option destination (every other float is only finite).
OPTION_DOMAINS: dict[str, str] = {
    "J": "J",
    "k": "k",
    "k_range": "k",
    "size": "length",
    "t_end": "time",
    "sample_interval": "time",
    "amplitude": "amplitude",
    "mean_height": "mean_height",
    "tol": "tol",
    "rtol": "rtol",
    "steady_tol": "steady_tol",
    "dt_factor": "dt_factor",
    "dt_max": "dt_max",
    "nufft_eps": "nufft_eps",
    "scheduler_timeout": "scheduler_timeout",
    "L0": "lattice_L0",
    "b": "lattice_b",
    "q": "lattice_q",
}

#: Least and most value of integer options by destination (None: no bound). The
#: sizes (modes, sites, cells) have no upper bound here: the memory check answers them.
INTEGER_BOUNDS: dict[str, tuple[int | None, int | None]] = {
    "wavelengths": (1, None),
    "n_mu": (1, 4096),
    "n_points": (2, 100_000),
    "threads": (1, 4096),
    "steps": (1, None),
    "samples": (1, None),
    "snapshots": (2, None),
    "size": (1, None),
    "size_across": (1, None),
    "modes": (2, None),
}


class _Checked(click.ParamType):
    """A float or int type whose values are checked against a domain with the option's name."""

    def __init__(self, inner: click.ParamType, dest: str, kind: str) -> None:
        self.inner = inner
        self.dest = dest
        self.kind = kind
        self.name = inner.name

    def get_metavar(self, param: click.Parameter, ctx: click.Context | None = None) -> str | None:
        try:
            return self.inner.get_metavar(param, ctx)  # type: ignore[arg-type, call-arg, unused-ignore]
        except TypeError:  # click < 8.2 takes no context
            return self.inner.get_metavar(param)  # type: ignore[call-arg, unused-ignore]

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        # Imported here, when a value is parsed: listing the commands needs no NumPy.
        from ..limits import check_domain

        # The domain speaks first (one message style); a FloatRange/IntRange then still applies.
        plain = click.FLOAT if self.kind == "float" else click.INT
        value = plain.convert(value, param, ctx)
        label = _label(param, self.dest)
        if self.kind == "float":
            key = OPTION_DOMAINS.get(self.dest)
            try:
                if key is not None:
                    check_domain(self.dest, value, domain=key, label=label)
                elif not math.isfinite(value):
                    raise ValueError(f"{label} must be finite, got {value!r}")
            except ValueError as exc:
                message = str(exc).removeprefix(f"{label} ")
                raise click.BadParameter(message, ctx, param, param_hint=f"'{label}'") from None
        else:
            low, high = INTEGER_BOUNDS.get(self.dest, (None, None))
            if (low is not None and value < low) or (high is not None and value > high):
                bounds = f"[{low}, {high if high is not None else 'inf'}]"
                raise click.BadParameter(f"must be an integer in {bounds}, got {value}", ctx, param, f"'{label}'")
        return self.inner.convert(value, param, ctx)


#: Labels of parameters that are no option of their own (``lattice --size NX NY``: NY is an argument).
_LABELS = {"size_across": "--size"}


def _label(param: click.Parameter | None, dest: str) -> str:
    if dest in _LABELS:
        return _LABELS[dest]
    opts = [o for o in getattr(param, "opts", None) or [] if o.startswith("-")]
    return opts[0] if opts else dest


def _wrap(param: click.Parameter) -> None:
    dest = param.name or ""
    t = param.type
    if isinstance(t, click.Tuple):
        t.types = [_wrap_type(sub, dest) for sub in t.types]
        return
    param.type = _wrap_type(t, dest)


def _wrap_type(t: click.ParamType, dest: str) -> click.ParamType:
    if isinstance(t, _Checked):
        return t
    if isinstance(t, click.types.FloatParamType):  # FLOAT and FloatRange
        return _Checked(t, dest, "float")
    if isinstance(t, click.types.IntParamType) and dest in INTEGER_BOUNDS:
        return _Checked(t, dest, "int")
    return t


def apply_domains(command: click.Command) -> None:
    """Wrap the type of every number option of ``command`` and its subcommands (idempotent)."""
    for param in command.params:
        _wrap(param)
    for sub in getattr(command, "commands", {}).values():
        apply_domains(sub)


def option_names(command: click.Command) -> dict[str, str]:
    """``{destination: first option string}`` over the command tree (``n_modes`` -> ``--modes``)."""
    out: dict[str, str] = {}
    for param in command.params:
        opts = getattr(param, "opts", None)
        if param.name and opts and opts[0].startswith("--"):
            out.setdefault(param.name, opts[0])
    for sub in getattr(command, "commands", {}).values():
        for key, value in option_names(sub).items():
            out.setdefault(key, value)
    return out
