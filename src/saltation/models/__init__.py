"""Saltation models: the one abstraction that theory and solvers consume."""

from __future__ import annotations

from .._validation import check_choice
from ._base import LandingPointError, Profile, SaltationModel, landing_density, quadrature_size
from ._nishimori_ouchi import NishimoriOuchi
from ._symmetric import Symmetric
from ._units import FlatBedRescaling, PhysicalParameters, flat_bed_rescaling

#: Registry of saltation relations by CLI name.
MODELS: dict[str, type[SaltationModel]] = {
    NishimoriOuchi.name: NishimoriOuchi,
    Symmetric.name: Symmetric,
}


def get_model(model: str | type[SaltationModel] | SaltationModel, J: float | None = None) -> SaltationModel:
    """A model instance from a registry name, a class or an instance.

    Parameters
    ----------
    model : str, SaltationModel subclass or instance
        ``"no"`` (Nishimori–Ouchi) or ``"symmetric"``, a model class, or a model.
    J : float, optional
        Flux; required unless ``model`` is an instance (then it replaces its J).
    """
    if isinstance(model, SaltationModel):
        return model if J is None else model.with_flux(J)
    if isinstance(model, type) and issubclass(model, SaltationModel):
        cls = model
    else:
        cls = MODELS[check_choice("model", model, tuple(MODELS))]
    if J is None:
        raise TypeError("J is required when model is given by name or class")
    return cls(J=J)


__all__ = [
    "MODELS",
    "FlatBedRescaling",
    "LandingPointError",
    "NishimoriOuchi",
    "PhysicalParameters",
    "Profile",
    "SaltationModel",
    "Symmetric",
    "flat_bed_rescaling",
    "get_model",
    "landing_density",
    "quadrature_size",
]
