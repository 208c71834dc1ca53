"""Harmonic oscillator with viscous damping and a near-elastic stop (paper Sec. 4.1, Eq. 11)::

    s'' + 2 beta s' + s = 0        for s > -Delta,
    s'+ = -R s'-                   at s = -Delta.

Delta > 0: a unilateral clearance; Delta < 0: the mass is pre-compressed against the stop.
Small parameters (Eq. 12): beta, 1 - R, |Delta| (compared with the amplitude).
Defaults: Fig. 3(a), (Delta, 1 - R, beta) = (0.01, 0.01, 0.01).
"""

from __future__ import annotations

from ..model import ImpactOscillator, Parameter, Stop, s_sym, v_sym

PARAMETERS = (
    Parameter("beta", 0.01, 0.0, None, description="viscous damping ratio", small=True),
    Parameter("R", 0.99, 0.0, 1.0, low_open=True, description="coefficient of restitution"),
    Parameter("Delta", 0.01, description="equilibrium-to-stop distance (stop at s = -Delta)",
              small=True),
)


def build() -> ImpactOscillator:
    beta, R, Delta = (p.symbol for p in PARAMETERS)
    return ImpactOscillator(
        "oscillator-stop", -2 * beta * v_sym - s_sym, (Stop(-Delta, "lower", R),), PARAMETERS,
        reference="Thomsen & Fidlin 2008, Sec. 4.1, Eq. (11)",
        description="damped harmonic oscillator with one stop at s = -Delta (Sec. 4.1, Eq. 11)")
