"""Harmonically forced oscillators with stops (the paper's refs. [2, 3])::

    s'' + 2 beta s' + s = q cos(Omega t)      between impacts,
    s'+ = -R s'-                              at an impact,

with one stop at s = -Delta (``forced-stop``; Delta small, as in Sec. 4.1) or two stops at
s = +-Delta (``forced-clearance``; Delta = O(1), as in Sec. 4.4). Small parameters: beta, q,
1 - R (and |Delta| for the one-sided stop). After the unfolding s = |z| - Delta the forcing is
multiplied by sgn z, so the first-order resonances of ``forced-stop`` lie near Omega = 2, 4, ...
Defaults: beta = 0.01, q = 0.01, Omega = 2 (one stop); beta = 0.01, q = 0.05, Omega = 1.5,
R = 0.95, Delta = 1 (clearance).
"""

from __future__ import annotations

from .entry import Entry

#: s'' = -2 beta s' - s + q cos(Omega t) between impacts
EQUATION = "-2*beta*v - s + q*cos(Omega*t)"


def _parameters(q, Omega, R, Delta, clearance):
    return (
        {"name": "beta", "default": 0.01, "low": 0.0, "description": "viscous damping ratio",
         "small": True},
        {"name": "q", "default": q, "description": "forcing amplitude", "small": True},
        {"name": "Omega", "default": Omega, "low": 0.0, "low_open": True,
         "description": "forcing frequency"},
        {"name": "R", "default": R, "low": 0.0, "high": 1.0, "low_open": True,
         "description": "coefficient of restitution"},
        {"name": "Delta", "default": Delta, "low": 0.0 if clearance else None,
         "low_open": clearance,
         "description": "half clearance" if clearance else
                        "equilibrium-to-stop distance (stop at s = -Delta)",
         "small": not clearance},
    )


STOP = Entry(
    name="forced-stop",
    description="harmonically forced damped oscillator with one stop at s = -Delta",
    reference="Thomsen & Fidlin 2008, refs. [2, 3]; forced version of Eq. (11)",
    equation=EQUATION,
    stops=(("-Delta", "lower", "R"),),
    parameters=_parameters(0.01, 2.0, 0.99, 0.01, False),
    forcing_frequency="Omega",
)

CLEARANCE = Entry(
    name="forced-clearance",
    description="harmonically forced damped oscillator in a clearance |s| <= Delta",
    reference="Thomsen & Fidlin 2008, refs. [2, 3]; forced version of Eq. (43)",
    equation=EQUATION,
    stops=(("-Delta", "lower", "R"), ("Delta", "upper", "R")),
    parameters=_parameters(0.05, 1.5, 0.95, 1.0, True),
    forcing_frequency="Omega",
)
