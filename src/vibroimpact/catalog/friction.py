"""Self-excited friction oscillators ('mass on moving belt') with stops (paper Sec. 4.3, 4.4)::

    s'' + s = -h(s'),  h(s') = h1 s' + h2 s'^2 + h3 s'^3,    while s' < v_b (pure slip),

with an upper stop at s = Delta (``friction-stop``, Eq. 33) or two stops at s = +-Delta
(``friction-clearance``, Eq. 43), and ``s'+ = -R s'-`` at impact. The law holds only while the
mass slips (s' < v_b); the simulator stops with status ``"slip_limit"`` when s' reaches v_b.

From the cubic Stribeck law below Eq. (33), h2 = -3 k3 v_b and h3 = k3, so v_b = -h2/(3 h3);
the default v_b = 2/3 is that value for the defaults h2 = -0.1, h3 = 0.05.
Defaults: ``friction-stop`` Fig. 9 (h1, h2, h3, R, Delta) = (-0.02, -0.1, 0.05, 0.99, 0.05);
``friction-clearance`` Fig. 11 (Delta = 1, R = 0.95, h2 = h3 = 0, h1 = -0.05; v_b = 10).
"""

from __future__ import annotations

from ..model import ImpactOscillator, Parameter, Stop, s_sym, v_sym


def _parameters(h1, h2, h3, R, Delta, v_b, delta_low):
    return (
        Parameter("h1", h1, description="linear friction slope (negative: energy input)",
                  small=True),
        Parameter("h2", h2, description="quadratic friction coefficient", small=True),
        Parameter("h3", h3, description="cubic friction coefficient", small=True),
        Parameter("R", R, 0.0, 1.0, low_open=True, description="coefficient of restitution"),
        Parameter("Delta", Delta, delta_low, None, low_open=delta_low is not None,
                  description="equilibrium-to-stop distance", small=delta_low is None),
        Parameter("v_b", v_b, 0.0, None, low_open=True, description="belt speed"),
    )


def _F(params):
    h1, h2, h3 = (p.symbol for p in params[:3])
    return -s_sym - (h1 * v_sym + h2 * v_sym**2 + h3 * v_sym**3)


def build_stop() -> ImpactOscillator:
    """``friction-stop``: one stop at s = Delta (Sec. 4.3, Eq. 33)."""
    params = _parameters(-0.02, -0.1, 0.05, 0.99, 0.05, 2.0 / 3.0, None)
    R, Delta, v_b = (p.symbol for p in params[3:])
    return ImpactOscillator(
        "friction-stop", _F(params), (Stop(Delta, "upper", R),), params, v_limit=v_b,
        reference="Thomsen & Fidlin 2008, Sec. 4.3, Eq. (33)",
        description="friction oscillator on a moving belt, one stop at s = Delta "
                    "(Sec. 4.3, Eq. 33)")


def build_clearance() -> ImpactOscillator:
    """``friction-clearance``: two stops at s = -Delta, Delta (Sec. 4.4, Eq. 43)."""
    params = _parameters(-0.05, 0.0, 0.0, 0.95, 1.0, 10.0, 0.0)
    R, Delta, v_b = (p.symbol for p in params[3:])
    return ImpactOscillator(
        "friction-clearance", _F(params), (Stop(-Delta, "lower", R), Stop(Delta, "upper", R)),
        params, v_limit=v_b, reference="Thomsen & Fidlin 2008, Sec. 4.4, Eq. (43)",
        description="friction oscillator on a moving belt in a clearance |s| <= Delta "
                    "(Sec. 4.4, Eq. 43)")
