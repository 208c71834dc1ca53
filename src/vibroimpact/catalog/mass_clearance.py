"""Free mass in a clearance 2 Delta (paper Sec. 4.2, Eq. 23)::

    s'' = 0                        for |s| < Delta,
    s'+ = -R s'-                   at |s| = Delta.

Small parameter: 1 - R; Delta may be large. Defaults: Fig. 6, R = 0.9, Delta = 1.
"""

from __future__ import annotations

import sympy as sp

from ..model import ImpactOscillator, Parameter, Stop

PARAMETERS = (
    Parameter("R", 0.9, 0.0, 1.0, low_open=True, description="coefficient of restitution"),
    Parameter("Delta", 1.0, 0.0, None, low_open=True, description="half clearance"),
)


def build() -> ImpactOscillator:
    R, Delta = (p.symbol for p in PARAMETERS)
    return ImpactOscillator(
        "mass-clearance", sp.Integer(0), (Stop(-Delta, "lower", R), Stop(Delta, "upper", R)),
        PARAMETERS, reference="Thomsen & Fidlin 2008, Sec. 4.2, Eq. (23)",
        description="free mass in a clearance |s| <= Delta (Sec. 4.2, Eq. 23)")
