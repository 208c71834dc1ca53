"""The catalogue of the paper's systems: ``model(name, **params)``, ``models()``, ``entry(name)``.

Each catalogue module's docstring gives the equations and the paper reference; its models are
:class:`~vibroimpact.catalog.entry.Entry` data (equation and stops as text, the parameter
table), so that the catalogue can be listed without building a model (or importing sympy).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..errors import ModelError
from . import forced, friction, mass_clearance, oscillator_stop
from .entry import Entry

if TYPE_CHECKING:
    from ..model import ImpactOscillator

__all__ = ["Entry", "entry", "is_model_name", "model", "models", "names"]


_REGISTRY: dict[str, Entry] = {e.name: e for e in (
    oscillator_stop.ENTRY,
    mass_clearance.ENTRY,
    friction.STOP,
    friction.CLEARANCE,
    forced.STOP,
    forced.CLEARANCE,
)}


def names() -> tuple[str, ...]:
    """The names of the catalogue models, in the order of the paper."""
    return tuple(_REGISTRY)


def is_model_name(name: object) -> bool:
    """Whether ``name`` is the name of a catalogue model (anything else is ``False``)."""
    return isinstance(name, str) and name in _REGISTRY


def entry(name: str) -> Entry:
    """The data of a catalogue model (``.to_dict()``, ``.build()``), without building it.

    Raises :class:`ModelError` for an unknown name, listing the catalogue.
    """
    try:
        return _REGISTRY[name]
    except (KeyError, TypeError):
        raise ModelError(f"unknown model {name!r}; the catalogue has: "
                         f"{', '.join(_REGISTRY)}") from None


def models() -> dict[str, str]:
    """Names of the catalogue models, each with its one-line description."""
    return {name: e.description for name, e in _REGISTRY.items()}


def model(name: str, **params: float) -> ImpactOscillator:
    """A catalogue model with its parameters set, e.g. ``model("oscillator-stop", beta=0.01)``.

    Raises :class:`ModelError` for an unknown name or parameter, or a value out of range.
    """
    m = entry(name).build()
    return m.with_params(**params) if params else m

