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
from vibroimpact.analysis.newton import newton
from vibroimpact.analysis.rattle import rattle_boundary
from vibroimpact.analysis.shooting import Shooting
from vibroimpact.averaging.core import average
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


# ------------------------------------------------------------------ against exact orbits
WS = 1.8                      # Omega of the stationary tests: the branch clear of grazing
ALPHA_RS = math.pi / (2 * WS)


def scaled(e):
    """beta, q and 1 - R scaled together by e at fixed Omega = 1.8, f0 = 0."""
    return gear(beta=0.02 * e, q=0.15 * e, R=1 - 0.03 * e, Omega=WS)


def mean_angle(a, d1=D1 + F0, d2=D2 - F0):
    return 0.5 * (math.asin(d1 / a) + math.asin(d2 / a))


def exact_orbit(m, a, chi):
    """The (2, 1) orbit (lower stop, upper stop, one forcing period) by multiple shooting on
    the closed-form flights, started from an averaged estimate (a, chi); returns
    (t at the lower stop, rebound speed there, speed before the upper impact, stable)."""
    R, T = m.values["R"], 2 * math.pi / WS
    d1, d2 = D1 + F0, D2 - F0
    sh = Shooting(m, np.array([0, 1]), 1, 1e-12)
    y0 = np.array([(-chi / WS) % T, R * math.sqrt(a * a - d1 * d1),
                   R * math.sqrt(a * a - d2 * d2), T / 2, T / 2])
    y, ok = sh.solve(y0, maxit=40)
    assert ok
    o = sh.orbit(y, ok, None)
    assert o.admissible and list(o.stop) == [0, 1]
    return o


@pytest.fixture(scope="module")
def exact_orbits():
    out = {}
    for e in (1.0, 0.5, 0.25, 0.125):
        m = scaled(e)
        (s,) = [s for s in vi.stationary(m).solutions if s.stable]
        out[e] = (m, exact_orbit(m, s.x["A"], s.x["chi"]))
    return out


def _errors(N, exact_orbits):
    """|alpha - alpha_exact| and |chi - chi_exact| at phi = 0+ (just after the lower impact)
    of the stationary point of the order-N flow, per scale."""
    tr = vi.transform(scaled(1.0).centred(), n=1, order=N)
    assert tr.standard_form.alternating
    sl = average(tr.standard_form, N, method="numeric")
    f = sl.lambdify()
    ea, ec = [], []
    for e, (m, o) in exact_orbits.items():
        a_ex = mean_angle(math.hypot(D1 + F0, o.v_plus[0]))
        c_ex = -WS * o.t[0]
        mc = m.centred()
        prm = {p.name: (0.03 * e if p.name == "r" else mc.values[p.name]) for p in sl.parameters}
        pv = [prm[p.name] for p in sl.parameters]
        y, ok = newton(lambda y, pv=pv: f(0.0, y, 1.0, *pv), np.array([a_ex - ALPHA_RS, c_ex]))
        assert ok
        x = sl.to_x(y, 1e-12, params=prm) if N > 1 else y
        ea.append(abs(ALPHA_RS + x[0] - a_ex))
        ec.append(abs(math.remainder(x[1] - c_ex, 2 * math.pi)))
    return ea, ec


def _slopes(ea, ec):
    lg = np.log(list((1.0, 0.5, 0.25, 0.125)))
    return np.polyfit(lg, np.log(ea), 1)[0], np.polyfit(lg, np.log(ec), 1)[0]


@pytest.mark.parametrize("N", [1, 2])
def test_stationary_errors_shrink_as_theory_says(N, exact_orbits):
    """The resonance-zone theory (small parameter mu = sqrt(eps)): the mean arc angle at
    phi = 0+ converges at least as eps**((N+1)/2), the phase as eps**(N/2)."""
    ea, ec = _errors(N, exact_orbits)
    sa, sc = _slopes(ea, ec)
    assert sa > (N + 1) / 2 - 0.1, (sa, ea)
    assert sc > N / 2 - 0.1, (sc, ec)


@pytest.mark.slow
@pytest.mark.ci
def test_stationary_errors_order_3(exact_orbits):
    """Order 3 (~20 s of averaging): slopes 2 and 1.5, and far nearer than order 1."""
    ea, ec = _errors(3, exact_orbits)
    sa, sc = _slopes(ea, ec)
    assert sa > 2 - 0.1 and sc > 1.5 - 0.1, (sa, sc, ea, ec)
    e1 = _errors(1, exact_orbits)
    assert ea[-1] < 0.05 * e1[0][-1] and ec[-1] < 0.05 * e1[1][-1]


def lower_speed(sol):
    """|s'-| at the lower stop (``impact_speed_lower`` off-centre; one speed when centred)."""
    return sol.impact_speed if sol.impact_speed_lower is None else sol.impact_speed_lower


def test_stationary_api_off_centre(exact_orbits):
    """``stationary(model, order=N)`` of the gear with f0 off-centre: one stable impacting
    motion, and its lower-stop impact speed |s'-| = s'+/R nearer the exact orbit at order 2
    than at order 1 (the first-order speed sqrt(a^2 - d1^2) has no near-identity part)."""
    m, o = exact_orbits[0.25]
    exact = o.v_plus[0] / m.values["R"]
    err = {}
    for N in (1, 2):
        st = vi.stationary(m, order=N)
        assert st.status == "ok", st.message
        (s,) = [s for s in st.solutions if s.stable]
        err[N] = abs(lower_speed(s) - exact)
    assert err[2] < 0.2 * err[1], err
    assert err[1] < 0.05 * exact


def test_simulated_sweep_follows_the_response():
    """A quasi-static sweep of the simulator up in Omega (each step from the previous final
    state, the forcing phase Omega t kept continuous) stays on the stable off-centre branch
    with both stops hit, and its time-mean amplitude |(s - f0, s')| is within eps (= q) of the
    first-order response (the averaging theorem's O(eps))."""
    m = scaled(0.5)
    fr = vi.frequency_response(m, omega=(1.65, 2.15))
    assert fr.status == "ok", fr.message
    (b,) = [b for b in fr.branches if b.stable]
    order = np.argsort(b.omega)
    Ws = (1.7, 1.8, 1.9, 2.0, 2.1)
    (s,) = [s for s in vi.stationary(m.with_params(Omega=Ws[0])).solutions if s.stable]
    t0, s0, v0 = (-s.x["chi"] / Ws[0]) % (2 * math.pi / Ws[0]), -D1, m.values["R"] * lower_speed(s)
    settle = 40 / (0.015 / math.pi + 0.01)         # 40 first-order decay times
    for w in np.arange(1.7, 2.1001, 0.05):
        tr = vi.simulate(m.with_params(Omega=float(w)), s0, v0, t0 + settle, t0=t0)
        te, T = float(tr.t[-1]), 2 * math.pi / w
        late = tr.impacts.t > te - 20 * T
        assert set(tr.impacts.stop[late].tolist()) == {0, 1}
        if np.isclose(w, Ws).any():
            sv = tr(np.linspace(te - 20 * T, te, 4001))
            A_sim = float(np.mean(np.hypot(sv[0] - F0, sv[1])))
            A_pred = float(np.interp(w, b.omega[order], b.A[order]))
            assert abs(A_sim - A_pred) < m.values["q"], (w, A_sim, A_pred)
        t0, s0, v0 = w * te / (w + 0.05), float(tr.s[-1]), float(tr.v[-1])


# ------------------------------------------------------------------ the rattle boundary
def test_rattle_boundary_q_star_is_the_closed_form():
    m = gear(R=0.97)
    f0 = np.array([-0.9, -0.5, 0.0, 0.25, 0.7, 1.4])
    for W in (0.8, 1.2, 2.0):
        rb = rattle_boundary(m, f0, Omega=W)
        b = m.values["beta"]
        ref = np.hypot(1 - W**2, 2 * b * W) * np.minimum(D2 - f0, D1 + f0)
        np.testing.assert_allclose(rb.q_star, ref, rtol=1e-12)
        assert rb.omega == W and rb.to_frame().shape[0] == len(f0)


@pytest.mark.parametrize("f0", [0.0, 0.5])
def test_rattle_fold_against_simulation(f0):
    """Above q_fold a rattling motion (both stops, period 1) persists; 3 % below it the same
    start decays to the no-rattle motion (q_fold << q*: the two coexist above q_fold)."""
    W, e = 2.0, 0.5
    m = gear(beta=0.02 * e, R=1 - 0.03 * e, Omega=W)
    rb = rattle_boundary(m, [f0])
    qf = float(rb.q_fold[0])
    assert rb.status == "ok" and rb.coexistence[0] and qf < 0.1 * rb.q_star[0]
    (s,) = [s for s in vi.stationary(m.with_params(f0=f0, q=1.1 * qf)).solutions if s.stable]
    t0 = (-s.x["chi"] / W) % (2 * math.pi / W)
    rate = 0.03 * e / math.pi + 0.02 * e
    for fac, rattles in ((1.03, True), (0.97, False)):
        mq = m.with_params(f0=f0, q=fac * qf)
        tr = vi.simulate(mq, -D1, mq.values["R"] * lower_speed(s), t0 + 60 / rate, t0=t0)
        late = tr.impacts.stop[tr.impacts.t > t0 + 40 / rate]
        assert (set(late.tolist()) == {0, 1}) if rattles else len(late) == 0


def test_rattle_boundary_flags_and_bad_input():
    m = gear(R=0.97)
    rb = rattle_boundary(m, Omega=1.2, points=11)
    # at Omega = 1.2 only a nearly centred equilibrium lets an arc reach both stops in
    # resonance (Omega > pi/(2 alpha_g)); elsewhere the fold is not given, and said so
    assert rb.status == "warning" and "no two-sided" in rb.message
    assert np.isnan(rb.q_fold[0]) and "no-two-sided-resonance" in rb.flags[0]
    d = rb.to_dict()
    assert d["q_fold"][0] is None and len(d["q_star"]) == 11
    with pytest.raises(vi.errors.InputError, match="f0 = 1.5 puts the static equilibrium"):
        rattle_boundary(m, [0.0, 1.5])
    with pytest.raises(vi.errors.InputError, match="amplitude = 'Q' is not a parameter"):
        rattle_boundary(m, amplitude="Q")
    with pytest.raises(vi.errors.InputError, match="Omega must be a finite number > 0"):
        rattle_boundary(m, Omega=-1.0)
    with pytest.raises(vi.errors.InputError, match="two stops"):
        rattle_boundary(vi.model("forced-stop"))


def test_equilibrium_outside_the_backlash_is_refused():
    m = gear(f0=1.6)                  # beyond the upper stop D2 = 1.5
    with pytest.raises(vi.errors.ResponseError, match="not inside the clearance"):
        vi.stationary(m)
    fr = vi.frequency_response(m, omega=(1.5, 2.0))
    assert fr.status == "not_applicable" and "not inside the clearance" in fr.message
    # an Omega too low for a two-sided resonance: transform warns with the bound
    # n pi/(2 alpha_g) = 1.3656 (alpha_g = (pi/2 + asin(1/1.5))/2), stationary refuses it
    tr = vi.transform(gear(Omega=1.3).centred(), n=1)
    assert tr.status == "warning" and "Omega = 1.3 <= 1.3656" in tr.message
    with pytest.raises(vi.errors.ResponseError, match="Omega = 1.3 <= 1.36"):
        vi.stationary(gear(Omega=1.3), order=2)


def test_even_resonances_appear_off_centre():
    """Symmetric clearance: v f has only odd harmonics of phi (odd n); off-centre the mirror
    symmetry is broken and the averaged forcing of even n does not vanish."""
    from vibroimpact.analysis.clearance_flow import clearance_resonances

    assert clearance_resonances(gear(f0=0.25), max_index=4) == (1, 3)
    assert clearance_resonances(gear(f0=0.0), max_index=4) == (1, 2, 3, 4)


def test_response_validation_off_centre_against_shooting_and_simulation():
    """frequency_response(exact=, simulate=) off the centre: each predicted point is paired
    with the exact orbit shot from it (one impact per stop and period), and the simulated
    up-sweep with the nearest stable prediction. The first-order errors fall with eps as the
    resonance-zone theory bounds them (A as the arc angle, eps**1; chi as eps**(1/2); the
    same 0.1 margin as above), the stabilities agree, and only the points near grazing (a
    near the farther stop's d2, flagged by the response) have no exact orbit."""
    err = {}
    for e in (1.0, 0.5):
        fr = vi.frequency_response(scaled(e), omega=(1.7, 1.9), exact=3, simulate=3)
        assert fr.status == "ok" and fr.exact and fr.simulated
        paired = [r for r in fr.exact if np.isfinite(r["A_exact"])]
        unpaired = [r for r in fr.exact if not np.isfinite(r["A_exact"])]
        assert len(paired) == 6 and all(r["stable_exact"] == r["stable_pred"] for r in paired)
        assert all(r["A_pred"] < 1.01 * (D2 - F0) for r in unpaired)  # a_min = d2 = 1.5
        assert not unpaired or any("near-grazing" in w for w in fr.warnings)
        up = [r for r in fr.simulated if r["direction"] == "up"]
        assert all(r["impacting"] and r["period1"] for r in up)
        err[e] = (max(r["error_A"] for r in paired), max(r["error_phase"] for r in paired),
                  max(r["error_A"] for r in up))
    (a1, c1, s1), (a2, c2, s2) = err[1.0], err[0.5]
    assert a1 / a2 > 2 ** 0.9 and s1 / s2 > 2 ** 0.9, err
    assert c1 / c2 > 2 ** 0.4, err


def test_stationary_gives_the_speed_at_each_stop():
    # off-centre (f0 = 0.5, the centre at 0.25): the upper stop, nearer the equilibrium at
    # w = d2 = D2 - f0 = 1, is hit at sqrt(a^2 - d2^2), the lower at sqrt(a^2 - d1^2), d1 = 1.5
    m = gear(Omega=1.8, q=0.3, f0=0.5)
    for order in (1, 2):
        (s,) = [s for s in vi.stationary(m, order=order).solutions if s.stable]
        assert s.impact_speed_lower is not None and s.impact_speed > s.impact_speed_lower
        if order == 1:
            a = s.x["A"]
            assert s.impact_speed == pytest.approx(math.sqrt(a * a - 1.0), rel=1e-12)
            assert s.impact_speed_lower == pytest.approx(math.sqrt(a * a - 2.25), rel=1e-12)
