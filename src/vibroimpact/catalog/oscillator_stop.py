"""Harmonic oscillator with viscous damping and a near-elastic stop (paper Sec. 4.1, Eq. 11)::

    s'' + 2 beta s' + s = 0        for s > -Delta,
    s'+ = -R s'-                   at s = -Delta.

Delta > 0: a unilateral clearance; Delta < 0: the mass is pre-compressed against the stop.
Small parameters (Eq. 12): beta, 1 - R, |Delta| (compared with the amplitude).
Defaults: Fig. 3(a), (Delta, 1 - R, beta) = (0.01, 0.01, 0.01).
"""

from __future__ import annotations

from .entry import Entry

ENTRY = Entry(
    name="oscillator-stop",
    description="damped harmonic oscillator with one stop at s = -Delta (Sec. 4.1, Eq. 11)",
    reference="Thomsen & Fidlin 2008, Sec. 4.1, Eq. (11)",
    equation="-2*beta*v - s",
    stops=(("-Delta", "lower", "R"),),
    parameters=(
        {"name": "beta", "default": 0.01, "low": 0.0, "description": "viscous damping ratio",
         "small": True},
        {"name": "R", "default": 0.99, "low": 0.0, "high": 1.0, "low_open": True,
         "description": "coefficient of restitution"},
        {"name": "Delta", "default": 0.01,
         "description": "equilibrium-to-stop distance (stop at s = -Delta)", "small": True},
    ),
)
