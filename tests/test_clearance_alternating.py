"""A clearance whose potential differs at its two stops: the energy form with alternating jumps.

Model: s'' + s = f0 - h1 s' in |s| <= Delta (a self-excited oscillator, as Sec. 4.4, with a
static force f0 = O(1) that moves the equilibrium off the centre of the clearance).  With
s = (2 Delta/pi) Pi(z) the flight is z'' = -z + f0/k + ..., k = 2 Delta/pi, so the potential is
V(z) = z**2/2 - (f0/k) z and E jumps by -(1 - R**2)(E - V(z_j)) at each stop z_j = -+pi/2
(Eq. 53 at each stop; derived here by hand from the flight, independently of the engine).

References: the exact periodic orbit with one impact on each stop (``find_orbit``, closed-form
flights and Newton on the impact map), and the simulator.  Theory (Sec. 3.3, 5.1): the order-N
stationary point is O(eps**N) accurate; s(t) of the order-2 prediction is O(eps) on t = O(1/eps)
(order 1 carries an O(1) phase error there, in the symmetric clearance as in this one).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from test_averaging_support import fitted_slope
from vibroimpact.model import ImpactOscillator, Parameter

EPS = (0.04, 0.02, 0.01)
F0 = 0.3


@functools.cache
def model(e, f0=F0):
    """h1 = -eps, 1 - R = eps (both small), f0 and Delta = 1 of order one."""
    P = [Parameter("f0", f0), Parameter("h1", -e, small=True),
         Parameter("R", 1 - e, 0, 1, low_open=True), Parameter("Delta", 1.0, 0, low_open=True)]
    return ImpactOscillator.from_strings("off-centre", "-s + f0 - h1*v",
                                         [("-Delta", "lower", "R"), ("Delta", "upper", "R")], P)


def test_the_jumps_alternate_with_the_potential_at_each_stop():
    tr = vi.transform(model(0.02))
    sf = tr.standard_form
    assert tr.chain == ("clearance", "energy") and sf.alternating
    sym = {p.name: p for p in sf.parameters} | {x.name: x for x in sf.x}
    E, R, f0, D = (sym[n] for n in ("E", "R", "f0", "Delta"))
    k = 2 * D / sp.pi

    def V(z):
        return z**2 / 2 - f0 / k * z

    # jump_phase -pi/2 (the lower stop) at 2 j pi, the upper stop pi/2 at (2 j + 1) pi
    assert sp.simplify(sf.g_k(1)[0] + (1 - R**2) * (E - V(-sp.pi / 2))) == 0
    assert sp.simplify(sf.g_odd_k(1)[0] + (1 - R**2) * (E - V(sp.pi / 2))) == 0
    assert sf.jump_phase == -sp.pi / 2
    # the exact jumps of the transformed system, both parities, at a numeric state
    x = np.array([3.0])
    vals = {"R": 0.98, "f0": F0, "Delta": 1.0}
    kv = 2 / np.pi
    for odd, zj in ((False, -np.pi / 2), (True, np.pi / 2)):
        Vj = zj**2 / 2 - F0 / kv * zj
        assert tr.numeric_jump(odd)(x)[0] == pytest.approx(-(1 - vals["R"] ** 2) * (3.0 - Vj),
                                                           rel=1e-12)


def test_a_symmetric_potential_keeps_equal_jumps():
    P = [Parameter("h1", -0.02, small=True), Parameter("R", 0.98, 0, 1, low_open=True),
         Parameter("Delta", 1.0, 0, low_open=True)]
    m = ImpactOscillator.from_strings("centred", "-s - h1*v",
                                      [("-Delta", "lower", "R"), ("Delta", "upper", "R")], P)
    tr = vi.transform(m)
    assert not tr.standard_form.alternating and tr.jump_odd is None


@functools.cache
def _errors():
    err = {(o, w): [] for o in (1, 2) for w in ("upper", "lower", "frequency")}
    for e in EPS:
        m = model(e)
        orbit = vi.find_orbit(m, s0=0.0, v0=2.0, transient=200 / e)
        assert orbit.status == "ok", orbit.message
        imp = orbit.to_frame()
        upper = float(np.abs(imp.v_minus[imp.stop == 1]).iloc[0])
        lower = float(np.abs(imp.v_minus[imp.stop == 0]).iloc[0])
        assert upper > lower  # the equilibrium f0 > 0 is nearer the upper stop
        omega = 2 * np.pi / orbit.period
        for order in (1, 2):
            st = vi.stationary(m, order=order)
            (sol,) = [s for s in st.solutions if s.kind == "nontrivial"]
            assert sol.stable and sol.valid
            err[order, "upper"].append(abs(sol.impact_speed - upper))
            err[order, "lower"].append(abs(sol.impact_speed_lower - lower))
            err[order, "frequency"].append(abs(sol.frequency - omega))
    return err


@pytest.mark.parametrize("which", ["upper", "lower", "frequency"])
def test_stationary_motion_against_the_exact_orbit(which):
    err = _errors()
    s1, s2 = fitted_slope(EPS, err[1, which]), fitted_slope(EPS, err[2, which])
    assert 0.9 <= s1 <= 1.2, err[1, which]
    assert s2 >= 1.8, err[2, which]
    assert err[2, which][-1] < 0.05 * err[1, which][-1]


def test_prediction_against_the_simulator():
    errs = []
    for e in EPS:
        m = model(e)
        t = np.linspace(0.0, 1.0 / e, 400)
        exact = vi.simulate(m, 0.0, 2.5, t[-1], rtol=1e-12)(t)[0]
        p = vi.predict(m, 0.0, 2.5, t, order=2)
        errs.append(np.max(np.abs(p.s - exact)))
    assert 0.9 <= fitted_slope(EPS, errs) <= 1.2, errs
