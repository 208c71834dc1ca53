"""Free mass in a clearance 2 Delta (paper Sec. 4.2, Eq. 23)::

    s'' = 0                        for |s| < Delta,
    s'+ = -R s'-                   at |s| = Delta.

Small parameter: 1 - R; Delta may be large. Defaults: Fig. 6, R = 0.9, Delta = 1.
"""

from __future__ import annotations

from .entry import Entry

ENTRY = Entry(
    name="mass-clearance",
    description="free mass in a clearance |s| <= Delta (Sec. 4.2, Eq. 23)",
    reference="Thomsen & Fidlin 2008, Sec. 4.2, Eq. (23)",
    equation="0",
    stops=(("-Delta", "lower", "R"), ("Delta", "upper", "R")),
    parameters=(
        {"name": "R", "default": 0.9, "low": 0.0, "high": 1.0, "low_open": True,
         "description": "coefficient of restitution"},
        {"name": "Delta", "default": 1.0, "low": 0.0, "low_open": True,
         "description": "half clearance"},
    ),
)
