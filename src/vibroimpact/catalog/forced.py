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

import sympy as sp

from ..model import ImpactOscillator, Parameter, Stop, s_sym, t_sym, v_sym


def _parameters(q, Omega, R, Delta, clearance):
    return (
        Parameter("beta", 0.01, 0.0, None, description="viscous damping ratio", small=True),
        Parameter("q", q, description="forcing amplitude", small=True),
        Parameter("Omega", Omega, 0.0, None, low_open=True, description="forcing frequency"),
        Parameter("R", R, 0.0, 1.0, low_open=True, description="coefficient of restitution"),
        Parameter("Delta", Delta, 0.0 if clearance else None, None, low_open=clearance,
                  description="half clearance" if clearance else
                  "equilibrium-to-stop distance (stop at s = -Delta)", small=not clearance),
    )


def _F(params):
    beta, q, Omega = (p.symbol for p in params[:3])
    return -2 * beta * v_sym - s_sym + q * sp.cos(Omega * t_sym)


def build_stop() -> ImpactOscillator:
    """``forced-stop``: one stop at s = -Delta."""
    params = _parameters(0.01, 2.0, 0.99, 0.01, False)
    R, Delta = params[3].symbol, params[4].symbol
    return ImpactOscillator(
        "forced-stop", _F(params), (Stop(-Delta, "lower", R),), params,
        reference="Thomsen & Fidlin 2008, refs. [2, 3]; forced version of Eq. (11)",
        description="harmonically forced damped oscillator with one stop at s = -Delta",
        forcing_frequency=params[2].symbol)


def build_clearance() -> ImpactOscillator:
    """``forced-clearance``: two stops at s = -Delta, Delta."""
    params = _parameters(0.05, 1.5, 0.95, 1.0, True)
    R, Delta = params[3].symbol, params[4].symbol
    return ImpactOscillator(
        "forced-clearance", _F(params), (Stop(-Delta, "lower", R), Stop(Delta, "upper", R)),
        params, reference="Thomsen & Fidlin 2008, refs. [2, 3]; forced version of Eq. (43)",
        description="harmonically forced damped oscillator in a clearance |s| <= Delta",
        forcing_frequency=params[2].symbol)
