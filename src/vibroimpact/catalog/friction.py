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

from .entry import Entry

#: h(v) = h1 v + h2 v^2 + h3 v^3 of Eq. (33), between impacts
EQUATION = "-s - (h1*v + h2*v**2 + h3*v**3)"


def _parameters(h1, h2, h3, R, Delta, v_b, delta_low):
    clearance = delta_low is not None
    return (
        {"name": "h1", "default": h1, "small": True,
         "description": "linear friction slope (negative: energy input)"},
        {"name": "h2", "default": h2, "description": "quadratic friction coefficient",
         "small": True},
        {"name": "h3", "default": h3, "description": "cubic friction coefficient", "small": True},
        {"name": "R", "default": R, "low": 0.0, "high": 1.0, "low_open": True,
         "description": "coefficient of restitution"},
        {"name": "Delta", "default": Delta, "low": delta_low, "low_open": clearance,
         "description": "equilibrium-to-stop distance", "small": not clearance},
        {"name": "v_b", "default": v_b, "low": 0.0, "low_open": True,
         "description": "belt speed"},
    )


STOP = Entry(
    name="friction-stop",
    description="friction oscillator on a moving belt, one stop at s = Delta (Sec. 4.3, Eq. 33)",
    reference="Thomsen & Fidlin 2008, Sec. 4.3, Eq. (33)",
    equation=EQUATION,
    stops=(("Delta", "upper", "R"),),
    parameters=_parameters(-0.02, -0.1, 0.05, 0.99, 0.05, 2.0 / 3.0, None),
    v_limit="v_b",
)

CLEARANCE = Entry(
    name="friction-clearance",
    description="friction oscillator on a moving belt in a clearance |s| <= Delta "
                "(Sec. 4.4, Eq. 43)",
    reference="Thomsen & Fidlin 2008, Sec. 4.4, Eq. (43)",
    equation=EQUATION,
    stops=(("-Delta", "lower", "R"), ("Delta", "upper", "R")),
    parameters=_parameters(-0.05, 0.0, 0.0, 0.95, 1.0, 10.0, 0.0),
    v_limit="v_b",
)
