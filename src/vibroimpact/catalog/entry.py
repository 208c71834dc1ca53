"""A catalogue model written as data: its equation and stops as text, its parameters as a table.

Listing the catalogue (``vibroimpact models``) reads this data and needs no sympy; the model
itself is built, from the same text and by the same safe parser as a user's model, when it is
first asked for (:meth:`Entry.build`).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, replace
from functools import cached_property
from typing import TYPE_CHECKING, Any

from ..errors import format_interval

if TYPE_CHECKING:
    from ..model import ImpactOscillator


@dataclass(frozen=True)
class Entry:
    """One catalogue model: ``s'' = equation`` between impacts, ``stops``, ``parameters``.

    Attributes
    ----------
    name, description, reference : str
    equation : str
        The right-hand side F of ``s'' = F(s, v, t; p)``, in the syntax of
        :func:`vibroimpact.expressions.parse_expression`.
    stops : tuple of (position, side, R)
        Each stop's position and restitution as text, side ``"lower"`` or ``"upper"``.
    parameters : tuple of mapping
        The keyword arguments of each :class:`~vibroimpact.model.Parameter` (``name``,
        ``default``, optional ``low``, ``high``, ``low_open``, ``high_open``, ``description``,
        ``small``).
    v_limit, forcing_frequency : str or None
        As in :class:`~vibroimpact.model.ImpactOscillator`, as text.
    """

    name: str
    description: str
    reference: str
    equation: str
    stops: tuple[tuple[str, str, str], ...]
    parameters: tuple[Mapping[str, Any], ...]
    v_limit: str | None = None
    forcing_frequency: str | None = None

    def build(self) -> ImpactOscillator:
        """A new model with the default parameter values.

        New at each call, as the simulator memoises its compiled kernels on a model instance
        (which then cannot be pickled); the text is parsed once.
        """
        return replace(self._template)

    @cached_property
    def _template(self) -> ImpactOscillator:
        # sympy is imported here, when a model is first built, not to list the catalogue
        from ..model import ImpactOscillator, Parameter

        return ImpactOscillator.from_strings(
            self.name, self.equation, self.stops, [Parameter(**p) for p in self.parameters],
            v_limit=self.v_limit, reference=self.reference, description=self.description,
            forcing_frequency=self.forcing_frequency)

    def to_dict(self) -> dict:
        """Plain data: description, reference, equation, stops, parameters with their ranges."""
        return {
            "description": self.description,
            "reference": self.reference,
            "equation": f"s'' = {self.equation}",
            "stops": [{"side": side, "position": pos, "R": R} for pos, side, R in self.stops],
            "parameters": [{"name": p["name"], "default": p["default"],
                            "range": format_interval(p.get("low"), p.get("high"),
                                                     p.get("low_open", False),
                                                     p.get("high_open", False)),
                            "description": p.get("description", "")}
                           for p in self.parameters],
        }
