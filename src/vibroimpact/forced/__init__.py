"""Resonantly forced oscillators with stops: slow phase, frequency responses, exact orbits.

``forced_standard_form`` (transform.py), ``resonances``, ``frequency_response`` ->
``FrequencyResponse`` (response.py), ``periodic_orbits`` (periodic.py).  See docs/forced.md.
"""

from __future__ import annotations

from ..model import forcing_frequency
from .periodic import LinearForcedFlight, PeriodicOrbit, periodic_orbits
from .response import Branch, Fold, FrequencyResponse, exact_errors, frequency_response, sweep
from .transform import (
    ForcedForm,
    Resonance,
    forced_standard_form,
    resonances,
    slow_flow,
)

__all__ = ["forced_standard_form", "slow_flow", "ForcedForm", "forcing_frequency", "resonances",
           "Resonance",
           "frequency_response", "FrequencyResponse", "Branch", "Fold", "sweep", "exact_errors",
           "periodic_orbits", "PeriodicOrbit", "LinearForcedFlight"]
