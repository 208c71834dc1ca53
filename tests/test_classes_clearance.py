"""Asymmetric clearances: the exact shift to the centre, the gear-rattle boundary.

References: the shift u = s - c is checked symbolically (F(u + c)) and by simulating both
models from the same state; the rattle boundary is derived in closed form below (the linear
steady response must stay inside the backlash) and checked against the simulator; averaged
predictions are checked against simulation (fitted error order in eps, as in test_predict).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from vibroimpact.analysis import compare, fit_order, predict
from vibroimpact.model import ImpactOscillator, Parameter, s_sym, t_sym, v_sym

GEAR = Path(__file__).resolve().parents[1] / "examples" / "gear_rattle.toml"


def _offset_clearance():
    """s'' = -2 beta s' - s, stops at -Delta and Delta + 2 d (centre d, half width Delta + d)."""
    P = [Parameter("beta", 0.01, 0, small=True), Parameter("R", 0.95, 0, 1, low_open=True),
         Parameter("d", 0.02, small=True), Parameter("Delta", 1.0, 0, low_open=True)]
    return ImpactOscillator.from_strings("offset-clearance", "-2*beta*v - s",
                                         [("-Delta", "lower", "R"), ("Delta + 2*d", "upper", "R")],
                                         P)


def test_centred_is_the_exact_shift():
    m = vi.load_model(GEAR)
    mc = m.centred()
    sy = m.symbols
    c = (sy["D2"] - sy["D1"]) / 2
    assert sp.simplify(mc.F - m.F.subs(s_sym, s_sym + c)) == 0
    assert sp.simplify(mc.origin - c) == 0
    D = (sy["D1"] + sy["D2"]) / 2
    lo, hi = sorted(mc.stops, key=lambda st: st.side)
    assert sp.simplify(lo.position + D) == 0 and sp.simplify(hi.position - D) == 0
    # a linear restoring force gains the constant -k c: the equilibrium f0 - c in u
    assert sp.simplify(mc.F.subs({s_sym: 0, v_sym: 0, t_sym: 0})
                       - m.F.subs({s_sym: 0, v_sym: 0, t_sym: 0}) + c) == 0
    assert mc.centred() is mc  # already symmetric


def test_centred_and_original_simulate_the_same_motion():
    m = vi.load_model(GEAR).with_params(q=0.5, Omega=1.0)
    mc = m.centred()
    c = (m.values["D2"] - m.values["D1"]) / 2
    a = vi.simulate(m, 0.3, 0.8, 40.0)
    b = vi.simulate(mc, 0.3 - c, 0.8, 40.0)
    assert len(a.impacts) == len(b.impacts) >= 5
    np.testing.assert_allclose(a.impacts.t, b.impacts.t, atol=1e-7)
    t = np.linspace(0, 40, 801)
    s_abs, v_abs = mc.absolute(t, b(t)[0], b(t)[1])
    np.testing.assert_allclose(s_abs, a(t)[0], atol=1e-7)


def test_asymmetric_clearance_is_transformed_in_the_exact_shift():
    m = _offset_clearance()
    tr, tc = vi.transform(m), vi.transform(m.centred())
    assert tr.standard_form == tc.standard_form and str(tr.details["centre"]) == "d"
    assert sp.simplify(tr.inverse["s"] - tc.inverse["s"] - m.symbols["d"]) == 0


def test_centred_equilibrium_at_the_centre_transforms_as_symmetric():
    # stops at c0 -/+ Delta and the spring's equilibrium at c0: after the shift exactly the
    # symmetric clearance s'' = -2 beta s' - s, |s| <= Delta
    P = [Parameter("beta", 0.01, 0, small=True), Parameter("R", 0.95, 0, 1, low_open=True),
         Parameter("c0", 0.7), Parameter("Delta", 1.0, 0, low_open=True)]
    m = ImpactOscillator.from_strings("shifted", "-2*beta*v - (s - c0)",
                                      [("c0 - Delta", "lower", "R"), ("c0 + Delta", "upper", "R")],
                                      P)
    sym = ImpactOscillator.from_strings("symmetric", "-2*beta*v - s",
                                        [("-Delta", "lower", "R"), ("Delta", "upper", "R")], P)
    a, b = vi.transform(m.centred()), vi.transform(sym)
    assert a.chain == b.chain == ("clearance", "energy")
    for fa, fb in zip(a.standard_form.f + a.standard_form.g, b.standard_form.f + b.standard_form.g,
                      strict=True):
        for x, y in zip(fa, fb, strict=True):
            assert sp.simplify(sp.sympify(x) - sp.sympify(y)) == 0


def test_offset_equilibrium_of_order_one_gives_alternating_jumps():
    # gear rattle, f0 and the backlash O(1): the potential about the centre is not symmetric,
    # the energy jumps at the two stops differ (tests/test_clearance_alternating.py)
    P = [Parameter("beta", 0.02, 0, small=True), Parameter("R", 0.9, 0, 1, low_open=True),
         Parameter("f0", 0.5), Parameter("D1", 1.0, 0, low_open=True),
         Parameter("D2", 1.5, 0, low_open=True)]
    m = ImpactOscillator.from_strings("rattle-free", "-2*beta*v - s + f0",
                                      [("-D1", "lower", "R"), ("D2", "upper", "R")], P)
    tr = vi.transform(m.centred())
    assert tr.chain == ("clearance", "energy") and tr.standard_form.alternating
    lo, hi = (float(v.subs({sp.Symbol(n, real=True): m.values[n] for n in m.values}))
              for v in tr.details["V_stops"])
    # u = s - c, c = (D2 - D1)/2, half width D = (D1 + D2)/2, equilibrium u_e = f0 - c; with
    # u = k z, k = 2 D/pi: V(z) = z**2/2 - (u_e/k) z at z = -pi/2 (lower) and pi/2 (upper)
    c, D = 0.25, 1.25
    k, ue = 2 * D / np.pi, 0.5 - c
    assert lo == pytest.approx(np.pi**2 / 8 + np.pi / 2 * ue / k, rel=1e-12)
    assert hi == pytest.approx(np.pi**2 / 8 - np.pi / 2 * ue / k, rel=1e-12)


def test_small_offset_averaged_against_simulation():
    # centre offset d = O(eps): the shift leaves the small constant force -d, averaged with the
    # rest; on a fixed horizon (z is the independent variable of the clearance forms) the
    # first-order error is O(eps)
    mc = _offset_clearance().centred()
    eps = (0.04, 0.02, 0.01)
    err = []
    for e in eps:
        m = mc.with_params(beta=0.5 * e, R=1 - e, d=e)
        t = np.linspace(0.0, 10.0, 2001)
        err.append(compare(predict(m, 0.0, 2.0, t, order=1), vi.simulate(m, 0.0, 2.0, 10.0))
                   .s_max_error)
    assert fit_order(eps, err) > 0.9, err
    assert err[-1] < 3 * eps[-1]


# ----------------------------------------------------------------------------- gear rattle
def rattle_threshold(f0, beta, Omega, D1, D2):
    """Smallest q with impacts: the linear steady response s = f0 + X cos(Omega t - phi),
    X = q/|H|, |H| = sqrt((1 - Omega^2)^2 + (2 beta Omega)^2), stays in [-D1, D2] iff
    X <= min(D2 - f0, D1 + f0)."""
    return min(D2 - f0, D1 + f0) * np.hypot(1 - Omega**2, 2 * beta * Omega)


@pytest.mark.parametrize("f0", [-0.5, 0.25, 1.0])
def test_rattle_boundary_against_simulation(f0):
    m = vi.load_model(GEAR)
    b, W, D1, D2 = (m.values[k] for k in ("beta", "Omega", "D1", "D2"))
    qs = rattle_threshold(f0, b, W, D1, D2)
    H = np.hypot(1 - W**2, 2 * b * W)
    lag = np.arctan2(2 * b * W, 1 - W**2)
    ts = (np.pi / 2 + lag) / W  # the steady response passes s = f0 downwards at ts
    for fac, rattles in ((0.97, False), (1.03, True)):
        X = fac * qs / H
        tr = vi.simulate(m.with_params(f0=f0, q=fac * qs), f0, -X * W, ts + 300.0, t0=ts)
        late = tr.impacts.t > ts + 200.0
        if rattles:
            # no impact-free motion exists: it would converge to the inadmissible linear one
            assert late.sum() > 10
            hit = {0} if f0 < (D2 - D1) / 2 else {1}   # the nearer stop is hit
            assert set(np.unique(tr.impacts.stop[late])) >= hit
        else:
            assert len(tr.impacts) == 0


def test_gear_frequency_response_where_the_clearance_form_applies():
    m = vi.load_model(GEAR).centred()
    c = (m.values["D2"] - m.values["D1"]) / 2
    # static equilibrium at the centre: the centred model is the symmetric forced clearance
    fr = vi.frequency_response(m.with_params(f0=c), omega=(1.1, 1.8))
    ref = vi.frequency_response(vi.model("forced-clearance", Delta=m.values["D1"] / 2
                                         + m.values["D2"] / 2, beta=m.values["beta"],
                                         q=m.values["q"], R=m.values["R"]), omega=(1.1, 1.8))
    a, b = fr.to_frame(), ref.to_frame()
    assert fr.status == "ok" and len(a) == len(b) > 10
    np.testing.assert_allclose(a["A"], b["A"], rtol=1e-9)


def test_gear_frequency_response_off_centre_is_mirror_symmetric():
    # w -> -w maps the equilibrium c + d onto c - d with the stop distances swapped: the
    # amplitudes a = |(w, s')| of the two responses agree (an independent symmetry of the
    # model; the asymmetric flow is checked against exact orbits in test_classes_gear_rattle)
    m = vi.load_model(GEAR).with_params(R=0.97)
    c = (m.values["D2"] - m.values["D1"]) / 2
    up, down = (vi.frequency_response(m.with_params(f0=c + d), omega=(1.5, 2.2))
                for d in (0.3, -0.3))
    assert up.status == down.status == "ok"
    a, b = up.to_frame(), down.to_frame()
    assert len(a) == len(b) > 10
    np.testing.assert_allclose(np.sort(a["A"]), np.sort(b["A"]), rtol=1e-9)
    # and it is not the centred one: the backbone moves with the asymmetry
    ref = vi.frequency_response(m.with_params(f0=c), omega=(1.5, 2.2)).to_frame()
    assert abs(np.max(a["A"]) - np.max(ref["A"])) > 1e-3


def test_centre_clearance_centres_only_asymmetric_clearances():
    from vibroimpact.transform.unfold import centre_clearance

    m = _offset_clearance()
    c = centre_clearance(m)
    assert c.name == "offset-clearance-centred" and str(c.origin) == "d"
    assert centre_clearance(c) is c
    sym = vi.model("mass-clearance")
    assert centre_clearance(sym) is sym
    one = vi.model("oscillator-stop")
    assert centre_clearance(one) is one
    # the centred model transforms (the hook for transform(model) of an asymmetric clearance)
    assert vi.transform(c).chain == ("clearance", "energy")


def test_centred_needs_a_clearance():
    with pytest.raises(vi.ModelError, match="centring needs a clearance"):
        vi.model("oscillator-stop").centred()
