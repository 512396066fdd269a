"""The sweep grid: models x J x k (x swept options), validated before any work starts."""

from __future__ import annotations

import hashlib
import itertools
import json
import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .. import linear as lin
from .._validation import check_choice, check_finite, check_positive
from ..models import LAWS, get_law, get_model, parse_law_spec
from ._tasks import Task, get_task

__all__ = ["SweepGrid", "PointSpec"]


#: A point of the grid as handed to the tasks: plain, picklable data.
PointSpec = dict[str, Any]


def _as_tuple(name: str, values: object, *, unique: bool = True) -> tuple:
    if isinstance(values, str) or not isinstance(values, Sequence | np.ndarray):
        values = (values,)
    out = tuple(v.item() if isinstance(v, np.generic) else v for v in values)
    if not out:
        raise ValueError(f"{name} must not be empty")
    if unique and len(set(out)) != len(out):
        raise ValueError(f"{name} must not repeat values, got {list(out)}")
    return out


def _freeze(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, list | tuple | np.ndarray):
        return tuple(_freeze(v) for v in value)
    return value


@dataclass(frozen=True)
class SweepGrid:
    """A rectangular grid of independent runs, checked at construction.

    The grid's dimensions are ``(model, J, k)`` followed by one dimension per
    swept option (an option given as a list or tuple of values). Every point
    must lie inside an unstable band of its model at its flux: outside, the
    flat bed is stable and no ripple exists [KBH Sec. III].

    Parameters
    ----------
    models : sequence of str
        Saltation laws by registry name (``"no"``, ``"symmetric"``, any law of
        ``saltation laws``), with parameters as ``"shadowing:impact_angle=60"``.
    J : sequence of float
        Fluxes, each > 0.
    k : sequence of float, optional
        Wave numbers (1/L0), shared by all models and fluxes; each must lie in
        an unstable band of every (model, J) of the grid.
    band_fractions : sequence of float, optional
        Instead of ``k``: positions s in (0, 1) across the primary unstable band
        [k_low, k_high] of each (model, J), k = k_low + s (k_high - k_low). The
        grid then spans each band with the same number of points, as the
        paper's study does [KBH Sec. V]. Exactly one of ``k`` and
        ``band_fractions`` is given.
    tasks : sequence of str or Task
        What to compute at each point, by name in :data:`saltation.sweeps.TASKS`
        or as :class:`Task` objects.
    options : mapping
        Options of the tasks. A scalar is used at every point; a list or tuple of
        values becomes a further grid dimension named after the option. Every
        name must be an option of one of the tasks; ``"<task>.<option>"`` sets it
        for that task only.
    """

    models: tuple[str, ...]
    J: tuple[float, ...]
    k: tuple[float, ...] | None = None
    band_fractions: tuple[float, ...] | None = None
    #: Given as names or Task objects; held as Task objects after validation.
    tasks: tuple[Task | str, ...] = ("linear",)
    options: Mapping[str, Any] = field(default_factory=dict)
    #: k of every (model, J, k) point, shape (n_models, n_J, n_k); computed.
    wavenumbers: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        models = _as_tuple("models", self.models)
        for m in models:
            # a paper relation, or any registered law with parameters: "shadowing:impact_angle=60"
            name, params = parse_law_spec(m)
            check_choice("models", name, tuple(LAWS))
            get_law(name, 1.0, **params)
        fluxes = tuple(check_positive("J", j) for j in _as_tuple("J", self.J))
        if (self.k is None) == (self.band_fractions is None):
            raise ValueError("give exactly one of k (wave numbers) and band_fractions (positions in the band)")
        k = fractions = None
        if self.k is not None:
            k = tuple(check_positive("k", v) for v in _as_tuple("k", self.k))
        else:
            fractions = tuple(
                check_finite("band_fractions", v) for v in _as_tuple("band_fractions", self.band_fractions)
            )
            bad = [s for s in fractions if not 0.0 < s < 1.0]
            if bad:
                raise ValueError(f"band_fractions must lie strictly between 0 and 1, got {bad}")
        tasks = tuple(get_task(t) for t in _as_tuple("tasks", self.tasks, unique=False))
        if len({t.name for t in tasks}) != len(tasks):
            raise ValueError(f"tasks must not repeat, got {[t.name for t in tasks]}")
        options = {str(name): _freeze(v) for name, v in dict(self.options).items()}
        known = sorted({o for t in tasks for o in t.options} | {f"{t.name}.{o}" for t in tasks for o in t.options})
        for name, value in options.items():
            if name not in known:
                raise ValueError(
                    f"unknown option {name!r} for tasks {[t.name for t in tasks]}; "
                    f"valid options: {', '.join(known) if known else '(none)'}"
                )
            if isinstance(value, tuple):
                _as_tuple(f"option {name}", value)
            for t in tasks:
                own = name.removeprefix(f"{t.name}.")
                if own in t.options and (own == name or "." not in own):
                    for v in value if isinstance(value, tuple) else (value,):
                        t.check_option(own, v)
        object.__setattr__(self, "models", models)
        object.__setattr__(self, "J", fluxes)
        object.__setattr__(self, "k", k)
        object.__setattr__(self, "band_fractions", fractions)
        object.__setattr__(self, "tasks", tasks)
        object.__setattr__(self, "options", dict(sorted(options.items())))
        object.__setattr__(self, "wavenumbers", self._resolve_wavenumbers())
        self.wavenumbers.setflags(write=False)

    def _resolve_wavenumbers(self) -> np.ndarray:
        n_k = len(self.k) if self.k is not None else len(self.band_fractions or ())
        out = np.empty((len(self.models), len(self.J), n_k))
        outside = []
        for (i, name), (j, flux) in itertools.product(enumerate(self.models), enumerate(self.J)):
            bands = lin.unstable_bands(get_model(name, flux))
            if not bands:
                crit = lin.critical_point(name)
                raise ValueError(
                    f"J = {flux} is below the critical flux J_c = {crit.J_c:.6g} of model {name!r}: "
                    "the flat bed is stable and no ripple exists; choose J > J_c"
                )
            if self.band_fractions is not None:
                band = max(bands, key=lambda b: b.sigma_max)
                out[i, j] = band.k_low + np.asarray(self.band_fractions) * (band.k_high - band.k_low)
                continue
            out[i, j] = self.k
            for kk in self.k or ():
                if not any(b.k_low < kk < b.k_high for b in bands):
                    ranges = ", ".join(f"({b.k_low:.6g}, {b.k_high:.6g})" for b in bands)
                    outside.append(f"k = {kk} for model {name!r} at J = {flux} (unstable band {ranges})")
        if outside:
            raise ValueError(
                f"{len(outside)} grid point(s) lie outside every unstable band, where no ripple exists: "
                + "; ".join(outside[:5])
                + ("; ..." if len(outside) > 5 else "")
            )
        return out

    # ------------------------------------------------------------------ shape
    @property
    def swept_options(self) -> dict[str, tuple]:
        """Options that vary over the grid, with their values."""
        return {n: v for n, v in self.options.items() if isinstance(v, tuple)}

    @property
    def fixed_options(self) -> dict[str, Any]:
        """Options that are the same at every point."""
        return {n: v for n, v in self.options.items() if not isinstance(v, tuple)}

    @property
    def dims(self) -> tuple[str, ...]:
        """Dimension names: ``("model", "J", "k", *swept options)``."""
        return ("model", "J", "k", *self.swept_options)

    @property
    def shape(self) -> tuple[int, ...]:
        return (*self.wavenumbers.shape, *(len(v) for v in self.swept_options.values()))

    @property
    def size(self) -> int:
        return math.prod(self.shape)

    @property
    def k_coordinate(self) -> tuple[float, ...]:
        """Values of the ``k`` dimension: the wave numbers, or the band fractions."""
        return self.k if self.k is not None else self.band_fractions  # type: ignore[return-value]

    @property
    def k_mode(self) -> str:
        """``"wavenumber"`` or ``"band_fraction"``: what the ``k`` dimension holds."""
        return "wavenumber" if self.k is not None else "band_fraction"

    def point(self, index: tuple[int, ...]) -> PointSpec:
        """The specification of the point at ``index`` (an index into :attr:`shape`)."""
        i, j, n = index[:3]
        options = self.fixed_options
        for (name, values), m in zip(self.swept_options.items(), index[3:], strict=True):
            options[name] = values[m]
        return {
            "index": tuple(int(v) for v in index),
            "model": self.models[i],
            "J": self.J[j],
            "k": float(self.wavenumbers[i, j, n]),
            "options": options,
        }

    def points(self) -> Iterator[PointSpec]:
        """Every point, in C order of :attr:`shape`."""
        for index in np.ndindex(*self.shape):
            yield self.point(index)

    # --------------------------------------------------------------- identity
    def spec(self) -> dict[str, Any]:
        """A JSON-able description that identifies the grid."""
        return {
            "models": list(self.models),
            "J": list(self.J),
            "k": None if self.k is None else list(self.k),
            "band_fractions": None if self.band_fractions is None else list(self.band_fractions),
            "tasks": [t.name for t in self.task_objects],
            "options": {n: list(v) if isinstance(v, tuple) else v for n, v in self.options.items()},
        }

    @property
    def grid_id(self) -> str:
        """Hash of :meth:`spec`: a store holds results of one grid only."""
        text = json.dumps(self.spec(), sort_keys=True, default=repr)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def variables(self) -> tuple[str, ...]:
        """Names of the diagnostic variables: ``<task>_<key>`` for every task and key."""
        return tuple(f"{t.name}_{key}" for t in self.task_objects for key in t.keys)

    @property
    def task_objects(self) -> tuple[Task, ...]:
        """The tasks as :class:`Task` objects."""
        return tuple(get_task(t) for t in self.tasks)
