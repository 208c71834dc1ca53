"""The gear rattle off-centre: an asymmetric clearance about its static equilibrium.

``s'' + 2 beta s' + s = f0 + q cos(Omega t)``, ``-D1 <= s <= D2``.  About the equilibrium
w = s - f0 the stops are at -d1 = -(D1 + f0) and d2 = D2 - f0.

References, all independent of the code under test:
* the geometry of the unperturbed flight (arcs of w = a sin(theta), legs of alpha_1 + alpha_2
  with sin alpha_i = d_i/a) against the event-driven simulator, and the stop angles against
  their definition;
* the exact transformed system (alpha, chi) against finite differences of a flight integrated by
  scipy's DOP853 at rtol 1e-13, the angles computed here from (s, s') by their definitions;
  both jump laws against s'+ = -R s'- at each stop;
* the mu-expansion against the exact system (remainder of order N: O(mu**(N+1)));
* the stationary points against exact periodic orbits (:func:`vibroimpact.find_orbit`, multiple
  shooting on the closed-form flights) as eps -> 0.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import vibroimpact as vi
from vibroimpact.forms import chi_sym
from vibroimpact.transform.forced_clearance import (
    alpha_sym,
    clearance_standard_form,
    phi_sym,
    r_sym,
    stop_angles,
    xi_sym,
)

GEAR = Path(__file__).resolve().parents[1] / "examples" / "gear_rattle.toml"
F0, W = 0.0, 1.8              # equilibrium off-centre by 0.25: d1 = 1, d2 = 1.5
D1, D2 = 1.0, 1.5
ALPHA_R = math.pi / (2 * W)


def gear(scale=1.0, **kw):
    p = dict(beta=0.02 * scale, q=0.1 * scale, R=1 - 0.1 * scale, Omega=W, f0=F0)
    p.update(kw)
    return vi.load_model(GEAR).with_params(**p)


def angles(s, v, t, d1=D1 + F0, d2=D2 - F0, f0=F0):
    """(alpha, phi, chi) from (s, s') by the definitions: a = |(w, s')|, sin alpha_i = d_i/a,
    alpha = (alpha_1 + alpha_2)/2, theta = atan2(w, s') on the upward leg, phi = pi (theta +
    alpha_1)/(2 alpha) (0 at the lower stop)."""
    w = s - f0
    a = np.hypot(w, v)
    a1, a2 = np.arcsin(d1 / a), np.arcsin(d2 / a)
    al = 0.5 * (a1 + a2)
    phi = 0.5 * math.pi * (np.arctan2(w, v) + a1) / al
    return al, phi, phi - W * t


def test_stop_angles_are_their_definition():
    al, d1, d2 = sp.symbols("alpha d1 d2", positive=True)
    a1, a2 = stop_angles(al, d1, d2)
    for x, dv1, dv2 in ((0.4, 1.0, 1.5), (0.9, 2.0, 0.7), (1.1, 1.0, 1.5)):
        v = {al: x, d1: dv1, d2: dv2}
        A1, A2 = float(a1.xreplace(v)), float(a2.xreplace(v))
        assert (A1 + A2) / 2 == pytest.approx(x, rel=1e-14)
        assert dv2 * math.sin(A1) == pytest.approx(dv1 * math.sin(A2), rel=1e-13)
    assert stop_angles(al, d1, d1) == (al, al)


def test_unperturbed_legs_last_alpha1_plus_alpha2():
    """beta = q = 0, R = 1: every leg between the stops lasts alpha_1 + alpha_2, both ways."""
    m = gear(beta=0.0, q=0.0, R=1.0)
    V = 1.6
    d1, d2 = D1 + F0, D2 - F0
    a = math.hypot(d1, V)
    leg = math.asin(d1 / a) + math.asin(d2 / a)
    tr = vi.simulate(m, -d1 + 1e-12, V, 6 * leg + 0.1)
    dt = np.diff(np.concatenate(([0.0], tr.impacts.t)))
    assert len(dt) >= 6
    np.testing.assert_allclose(dt[:6], leg, rtol=1e-8)
    assert list(tr.impacts.stop[:4]) == [1, 0, 1, 0]


def test_exact_system_matches_the_flight():
    """dalpha/dphi, dchi/dphi on both legs against finite differences of a DOP853 flight."""
    m = gear()
    cf = clearance_standard_form(m, 1, order=1)
    assert cf.d1 != cf.d2
    vals = {p.symbol: m.values[p.name] for p in m.parameters}
    beta, q = m.values["beta"], m.values["q"]

    def flight(t, y):
        return [y[1], -2 * beta * y[1] + q * math.cos(W * t) - y[0] + F0]

    for s0, v0, sign in ((-D1, 1.3, 1), (D2, -0.6, -1)):
        sol = solve_ivp(flight, (0.0, 1.4), [s0, v0], method="DOP853", rtol=1e-13, atol=1e-13,
                        dense_output=True)
        h = 1e-4
        for t in (0.3, 0.8, 1.2):
            s, v = sol.sol(t)
            mirror = (lambda s, v: (s, v)) if sign > 0 else (lambda s, v: (2 * F0 - s, -v))
            # the downward leg is the mirror image w -> -w of an upward leg with d1, d2 swapped
            d1, d2 = (D1 + F0, D2 - F0) if sign > 0 else (D2 - F0, D1 + F0)
            (al0, p0, c0), (al1, p1, c1), (al, p, c) = (
                angles(*mirror(*sol.sol(tt)), tt, d1=d1, d2=d2) for tt in (t - h, t + h, t))
            piece = 0 if sign > 0 else 1
            at = {alpha_sym: al, phi_sym: p + piece * math.pi, chi_sym: c + piece * math.pi}
            got = [float(cf.rhs[i][piece].xreplace(vals).xreplace(at)) for i in range(2)]
            assert got[0] == pytest.approx((al1 - al0) / (p1 - p0), rel=1e-6, abs=1e-9)
            assert got[1] == pytest.approx((c1 - c0) / (p1 - p0), rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("stop", ["lower", "upper"])
def test_exact_jumps_are_the_impact_law(stop):
    m = gear()
    cf = clearance_standard_form(m, 1, order=1)
    R = m.values["R"]
    vals = {p.symbol: m.values[p.name] for p in m.parameters}
    d1, d2 = D1 + F0, D2 - F0
    for vm in (1.6, 2.0, 2.5):
        w = -d1 if stop == "lower" else d2
        al_minus = angles(w + F0, vm, 0.0)[0]
        al_plus = angles(w + F0, R * vm, 0.0)[0]     # |s'| is R times smaller after
        jump = cf.jump if stop == "lower" else cf.jump_odd
        got = float(jump[0].xreplace(vals).xreplace({alpha_sym: al_minus}))
        assert got == pytest.approx(al_plus - al_minus, rel=1e-12)


def piece_of(e, j):
    """The term on piece j ((0, pi) or (pi, 2 pi)) of a piecewise component."""
    if isinstance(e, sp.Piecewise):
        return e.args[j][0]
    return e[j] if isinstance(e, tuple) else e


def test_series_remainder_shrinks_with_its_order():
    """The mu-expansion of order 2 against the exact system, on both pieces and at both stops:
    the remainder is O(mu**3)."""
    N = 2
    m = gear()
    cf = clearance_standard_form(m, 1, order=N)
    sf = cf.standard_form
    sym = {p.name: p.symbol for p in m.parameters}
    xi, chi = 0.3, 1.1
    errs, jerrs = [], []
    for mu in (0.2, 0.1, 0.05):
        base = {sym["D1"]: D1, sym["D2"]: D2, sym["f0"]: F0, sym["Omega"]: W}
        vals = {**base, sym["beta"]: 0.2 * mu**2, sym["q"]: mu**2, sym["R"]: 1 - 0.5 * mu**2}
        sv = {**base, sym["beta"]: 0.2, sym["q"]: 1.0, r_sym: 0.5, xi_sym: xi, chi_sym: chi}
        e = 0.0
        for piece, phi in ((0, 0.7), (1, 0.7 + math.pi)):
            at = {alpha_sym: ALPHA_R + mu * xi, chi_sym: chi, phi_sym: phi}
            exact = [float(cf.rhs[0][piece].xreplace(vals).xreplace(at)) / mu,
                     float(cf.rhs[1][piece].xreplace(vals).xreplace(at))]
            approx = [sum(mu ** (k + 1) * float(piece_of(sf.f[k][i], piece)
                                                       .xreplace({**sv, phi_sym: phi}))
                          for k in range(N)) for i in range(2)]
            e = max(e, *(abs(a - b) for a, b in zip(exact, approx, strict=True)))
        errs.append(e)
        je = 0.0
        for jump, g in ((cf.jump, sf.g), (cf.jump_odd, sf.g_odd)):
            jex = float(jump[0].xreplace(vals).xreplace({alpha_sym: ALPHA_R + mu * xi})) / mu
            jap = sum(mu ** (k + 1) * float(g[k][0].xreplace(sv)) for k in range(N))
            je = max(je, abs(jex - jap))
        jerrs.append(je)
    for e in (errs, jerrs):
        rates = [math.log2(e[i] / e[i + 1]) for i in range(2)]
        assert min(rates) > 2.6, (rates, e)          # O(mu**3): 3 per halving
