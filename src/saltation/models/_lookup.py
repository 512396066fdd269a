"""Laws by name, class or instance: the lookups every API function starts from."""

from __future__ import annotations

import dataclasses

from .._validation import check_choice
from ._base import SaltationModel
from ._parameters import LawParameter
from ._registry import LAWS, law_load_failure


def law_parameters(law: str | type[SaltationModel] | SaltationModel) -> dict[str, LawParameter]:
    """The physical parameters of a law (none for the paper's relations)."""
    return dict(_law_class(law).parameters)


def describe_laws() -> dict[str, dict]:
    """Every registered law: label, equation or source, parameters ``{name: {default, min, max, units}}``,
    what it implements beyond the Nishimori–Ouchi law, and the package it comes from."""
    out = {}
    for name, cls in LAWS.items():
        out[name] = {
            "label": cls.label,
            "equation": cls.equation,
            "parameters": {key: p.to_dict() for key, p in law_parameters(cls).items()},
            "implements": sorted(cls.implements),
            "package": LAWS.sources.get(name, ""),
        }
    return out


def _law_class(law: str | type[SaltationModel] | SaltationModel) -> type[SaltationModel]:
    if isinstance(law, SaltationModel):
        return type(law)
    if isinstance(law, type) and issubclass(law, SaltationModel):
        return law
    if not isinstance(law, str):
        raise TypeError(
            f"law must be a law's name, a SaltationModel class or instance; got {law!r} ({type(law).__name__})"
        )
    return LAWS[_law_name("law", law)]


def _law_name(argument: str, name: str) -> str:
    """``name`` if it is a registered law; a ValueError naming ``argument`` otherwise, saying why an
    installed package's law of that name is left out if one is."""
    if name not in LAWS:
        failure = law_load_failure(name)
        if failure is not None:
            raise ValueError(f"{argument} {name!r} cannot be used: {failure}")
    return check_choice(argument, name, tuple(LAWS))


def get_law(law: str | type[SaltationModel] | SaltationModel, J: float, **params: float) -> SaltationModel:
    """A law instance by registry name (any registered law), class or instance, with parameters.

    Parameters
    ----------
    law : str, class or instance
        A name of :data:`LAWS` (``saltation laws`` lists them), a class, or an instance.
    J : float
        Flux.
    **params : float
        The law's parameters (see :func:`law_parameters`); unknown names raise ValueError.
    """
    cls = _law_class(law)
    base = law if isinstance(law, SaltationModel) else None
    allowed = law_parameters(cls)
    unknown = sorted(set(params) - set(allowed))
    if unknown:
        raise ValueError(
            f"param {unknown[0]!r} is not a parameter of the {cls.name!r} law; allowed: {', '.join(allowed) or 'none'}"
        )
    if base is not None:
        return dataclasses.replace(base, J=J, **params)
    return cls(J=J, **params)


def parse_law_spec(spec: str) -> tuple[str, dict[str, float]]:
    """A law spec ``"name"`` or ``"name:key=value,key=value"`` (the sweep grid's model entries) as (name, params)."""
    name, _, rest = str(spec).partition(":")
    params: dict[str, float] = {}
    for item in filter(None, (part.strip() for part in rest.split(","))):
        key, sep, value = item.partition("=")
        try:
            params[key.strip()] = float(value) if sep else float("nan")
        except ValueError:
            raise ValueError(f"model spec {spec!r}: {key.strip()} must be a number, got {value!r}") from None
        if not sep:
            raise ValueError(f"model spec {spec!r}: expected KEY=VALUE after the colon, got {item!r}")
    return name, params


def get_model(model: str | type[SaltationModel] | SaltationModel, J: float | None = None) -> SaltationModel:
    """A model instance from a registry name, a class or an instance.

    Parameters
    ----------
    model : str, SaltationModel subclass or instance
        ``"no"`` (Nishimori–Ouchi), ``"symmetric"`` or any other registered law
        (:data:`LAWS`), optionally with parameters as ``"name:key=value,..."``
        (:func:`parse_law_spec`), a model class, or a model.
    J : float, optional
        Flux; required unless ``model`` is an instance (then it replaces its J).
    """
    if isinstance(model, SaltationModel):
        return model if J is None else model.with_flux(J)
    params: dict[str, float] = {}
    if isinstance(model, type) and issubclass(model, SaltationModel):
        cls = model
    elif isinstance(model, str):
        name, params = parse_law_spec(model)
        cls = LAWS[_law_name("model", name)]
    else:
        raise TypeError(
            f"model must be a law's name ({', '.join(map(repr, LAWS))}), a SaltationModel class or instance; "
            f"got {model!r} ({type(model).__name__})"
        )
    if J is None:
        raise TypeError("J is required when model is given by name or class")
    return get_law(cls, J, **params) if params else cls(J=J)


def model_at(model: str | type[SaltationModel] | SaltationModel, J: float | None = None) -> SaltationModel:
    """The model an API function works on: an instance (at ``J`` if given), or a law by name or class at ``J``.

    Raises TypeError naming ``J`` when a name or class comes without it, and
    naming ``model`` for anything that is no model (see :func:`get_model`).
    """
    named = isinstance(model, str) or (isinstance(model, type) and issubclass(model, SaltationModel))
    if named and J is None:
        raise TypeError(f"J is required when model is a law's name or class, got model={model!r} and no J")
    return get_model(model, J)
