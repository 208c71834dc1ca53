"""The catalogue of the paper's systems: ``model(name, **params)`` and ``models()``.

Each entry is a module with a ``build()`` returning an :class:`~vibroimpact.ImpactOscillator`
with the paper's defaults; its docstring gives the equations and the paper reference.
"""

from __future__ import annotations

from collections.abc import Callable

from ..errors import ModelError
from ..model import ImpactOscillator
from . import forced, friction, mass_clearance, oscillator_stop

_REGISTRY: dict[str, Callable[[], ImpactOscillator]] = {
    "oscillator-stop": oscillator_stop.build,
    "mass-clearance": mass_clearance.build,
    "friction-stop": friction.build_stop,
    "friction-clearance": friction.build_clearance,
    "forced-stop": forced.build_stop,
    "forced-clearance": forced.build_clearance,
}


def models() -> dict[str, str]:
    """Names of the catalogue models, each with its one-line description."""
    return {name: build().description for name, build in _REGISTRY.items()}


def model(name: str, **params: float) -> ImpactOscillator:
    """A catalogue model with its parameters set, e.g. ``model("oscillator-stop", beta=0.01)``.

    Raises :class:`ModelError` for an unknown name or parameter, or a value out of range.
    """
    try:
        build = _REGISTRY[name]
    except KeyError:
        raise ModelError(f"unknown model {name!r}; the catalogue has: "
                         f"{', '.join(_REGISTRY)}") from None
    return build().with_params(**params) if params else build()
