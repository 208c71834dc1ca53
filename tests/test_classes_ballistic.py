"""The ball on a vibrating table through the ballistic chain (unfold -> ballistic action-angle
-> slow phase) and the averaging engine at orders 1-3.

References, all independent of the code under test:
* the flight variables against the textbook flight u = V tau - g tau^2/2 and the chain rule on
  V = sqrt(u'^2 + 2 g u), p = (pi/2)(1 - u'/V) (sympy, here);
* the first-order average against sympy.integrate of the first-order term written here;
* the exact transformed system against finite differences along a flight integrated by scipy's
  DOP853 at rtol 1e-13 (the variables computed here from (u, u'));
* its eps-expansion against the exact system at scaled parameters (remainder O(mu**(N+1)));
* the stationary points against the closed-form period-n orbits (Holmes 1982; V = g n T/2,
  a Omega^2 cos(theta) = (1 - R) pi g n/(1 + R)) and their multipliers from the impact map
  linearized by sympy here, with 1 - R and a scaled together: fitted slopes at least those of
  the resonance-zone theory (V as eps**((N+1)/2), the phase as eps**(N/2), the multipliers as
  eps**((N+1)/2));
* the simulator: it repeats the closed-form orbit, its finite-difference impact map has the
  closed-form multipliers, and its approach to the orbit is the averaged transient's.
"""

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import vibroimpact as vi
from vibroimpact.analysis.ballistic_flow import (
    BallisticSlowFlow,
    ballistic_stationary,
    ballistic_transient,
)
from vibroimpact.errors import ResponseError, TransformError, TransformInputError
from vibroimpact.forms import chi_sym
from vibroimpact.transform.ballistic import (
    V_sym,
    ballistic_flight,
    ballistic_form,
    p_sym,
)
from vibroimpact.transform.forced_clearance import phi_sym, xi_sym

BALL = Path(__file__).resolve().parents[1] / "examples" / "bouncing_ball.toml"
G, W = 1.0, 1.0


def a_n(R, n=1):
    """The existence amplitude of the period-n orbits (closed form)."""
    return (1 - R) * math.pi * G * n / ((1 + R) * W**2)


def model(eps, ratio=2.0, n=1):
    """1 - R = eps and a = ratio * a_n (both O(eps)): the resonance zone of the theory."""
    R = 1 - eps
    return vi.load_model(BALL).with_params(a=ratio * a_n(R, n), R=R, g=G, Omega=W)


def closed_orbit(m, n=1, branch=+1):
    """(theta, relative take-off speed, multipliers) of the period-n orbit: an impact every
    n T at the table phase theta returns the ball to the same table height, so the absolute
    take-off speed is V = g n T/2 and the arrival -V; V - w = -R(-V - w), w = a W cos(theta).
    The multipliers: the impact map (t, V) -> (t + tau, V') with the next-impact condition
    V tau - g tau^2/2 = a sin W(t + tau) - a sin W t, linearized by implicit differentiation."""
    g, a, Om, R = (m.values[k] for k in ("g", "a", "Omega", "R"))
    an = (1 - R) * math.pi * g * n / ((1 + R) * Om**2)
    th = branch * math.acos(an / a) % (2 * math.pi)
    V = g * n * math.pi / Om
    t, Vs, tau = sp.symbols("t V tau", real=True)
    Gc = Vs * tau - g * tau**2 / 2 - a * sp.sin(Om * (t + tau)) + a * sp.sin(Om * t)
    w = a * Om * sp.cos(Om * (t + tau))
    Vp = -R * (Vs - g * tau - w) + w
    dtau = {x: -sp.diff(Gc, x) / sp.diff(Gc, tau) for x in (t, Vs)}
    J = sp.Matrix([[sp.diff(t + tau, x) + dtau[x] for x in (t, Vs)],
                   [sp.diff(Vp, x) + sp.diff(Vp, tau) * dtau[x] for x in (t, Vs)]])
    Jn = np.array(J.subs({t: th / Om, Vs: V, tau: 2 * math.pi * n / Om}).evalf(), dtype=float)
    return th, V - a * Om * math.cos(th), np.linalg.eigvals(Jn)


def mult_error(got, ref):
    got = np.asarray(got, complex)
    return max(min(abs(g - r) for g in got) for r in ref)


# ------------------------------------------------------------------------- the transformation
def test_flight_variables_are_the_ballistic_flight():
    fl = ballistic_flight()
    g, h = sp.Symbol("G", positive=True), sp.Symbol("h", real=True)
    tau, u, w = sp.symbols("tau u w", real=True)
    # the textbook flight at tau = (2V/g) p/pi
    on = {tau: 2 * V_sym * p_sym / (sp.pi * g)}
    assert sp.simplify(fl["u"] - (V_sym * tau - g * tau**2 / 2).xreplace(on)) == 0
    assert sp.simplify(fl["w"] - (V_sym - g * tau).xreplace(on)) == 0
    assert sp.simplify(fl["duration"] - 2 * V_sym / g) == 0
    # the chain rule on V(u, w), p(u, w) with u' = w, w' = -g + h
    Vx = sp.sqrt(w**2 + 2 * g * u)
    px = sp.pi / 2 * (1 - w / Vx)
    state = {u: fl["u"], w: fl["w"]}
    val = {V_sym: 1.7, p_sym: 0.9, g: 1.3, h: 0.21}
    for expr, ref in ((fl["Vdot"], Vx), (fl["pdot"], px)):
        rate = (sp.diff(ref, u) * w + sp.diff(ref, w) * (-g + h)).xreplace(state)
        assert float(expr.subs(val)) == pytest.approx(float(rate.subs(val)), rel=1e-12)


def test_chain_standard_form_and_first_average():
    m = model(0.02)
    tr = vi.transform(m, n=1, order=2)
    assert tr.chain == ("unfold-lower", "ballistic", "slow-phase") and tr.status == "ok"
    sf = tr.standard_form
    sy = m.symbols
    g, a, Om, R = sy["g"], sy["a"], sy["Omega"], sy["R"]
    Vr = sp.pi * g / Om
    # dchi/dphi = 2n - Omega/phi' with phi' = pi g/(2V), V = V_r + xi: -(2 Omega/(pi g)) xi
    assert sp.simplify(sf.f[0][1] + 2 * Om * xi_sym / (sp.pi * g)) == 0
    # V+ = R V-: the jump of xi, -(1 - R)(V_r + xi), in two orders
    assert sp.simplify(sf.g[0][0] + (1 - R) * Vr) == 0
    assert sp.simplify(sf.g[1][0] + (1 - R) * xi_sym) == 0
    # first order: V' = (1 - 2p/pi) h divided by phi' = pi g/(2 V_r), h = a Om^2 sin(Om t),
    # Om t = 2 phi - chi; averaged over one flight with the jump/pi
    ph = sp.Symbol("ph", real=True)
    f1 = 2 * Vr / (sp.pi * g) * (1 - 2 * ph / sp.pi) * a * Om**2 * sp.sin(2 * ph - chi_sym)
    E1 = sp.integrate(f1, (ph, 0, sp.pi)) / sp.pi - (1 - R) * Vr / sp.pi
    sl = vi.average(tr, 1)
    assert sl.method == "structured"
    assert sp.simplify(sl.E[0][0] - E1) == 0
    assert sp.simplify(sl.E[0][1] + 2 * Om * xi_sym / (sp.pi * g)) == 0


def test_exact_system_matches_the_flight():
    """dxi/dphi, dchi/dphi of the transformation against finite differences along a flight of
    u'' = -g + a Omega^2 sin(Omega t) integrated by scipy, the variables computed here."""
    m = vi.load_model(BALL).with_params(a=0.1, R=0.9)
    tr = vi.transform(m, n=1, order=1)
    rhs = tr.numeric_rhs()
    a = m.values["a"]
    Vr = math.pi * G / W

    def flight(t, y):
        return [y[1], -G + a * W**2 * math.sin(W * t)]

    sol = solve_ivp(flight, (0.3, 5.5), [0.0, 3.0], method="DOP853", rtol=1e-13, atol=1e-13,
                    dense_output=True)

    def variables(t):
        u, w = sol.sol(t)
        V = math.sqrt(w * w + 2 * G * u)
        p = 0.5 * math.pi * (1 - w / V)
        return V - Vr, 2 * p - W * t, p

    h = 1e-4
    for t in (0.8, 2.0, 3.5, 5.0):
        (x0, c0, p0), (x1, c1, p1), (x, c, p) = (variables(tt) for tt in (t - h, t + h, t))
        xs, phi = tr.from_original(t, *sol.sol(t))
        assert phi == pytest.approx(p, abs=1e-12) and xs[0] == pytest.approx(x, abs=1e-12)
        assert xs[1] == pytest.approx(c, abs=1e-12)
        got = rhs(phi, xs)
        assert got[0] == pytest.approx((x1 - x0) / (p1 - p0), rel=1e-6, abs=1e-9)
        assert got[1] == pytest.approx((c1 - c0) / (p1 - p0), rel=1e-6, abs=1e-9)
        # and back: (t, s, s') from (x, phi)
        tt, s, v = tr.to_original(xs.reshape(2, 1), np.array([phi]))
        np.testing.assert_allclose([tt[0], s[0], v[0]], [t, *sol.sol(t)], atol=1e-11)


def first_piece(e):
    return e.args[0][0] if isinstance(e, sp.Piecewise) else e


def test_series_remainder_shrinks_with_its_order():
    """The mu-expansion of order 3 against the exact system: the remainder is O(mu**4)."""
    N = 3
    bf = ballistic_form(vi.load_model(BALL), 1, order=N)
    sf, slow = bf.standard_form, bf.slow_form
    sy = bf.model.symbols
    xi, chi, phi = 0.3, 1.1, 0.7
    errs, jerrs = [], []
    for mu in (0.2, 0.1, 0.05):
        vals = {sy["a"]: 0.5 * mu**2, sy["g"]: G, sy["Omega"]: W, sy["R"]: 1 - 0.3 * mu**2}
        at = {xi_sym: mu * xi, chi_sym: chi, phi_sym: phi}
        exact = [float(slow.rhs[0].xreplace(vals).xreplace(at)) / mu,
                 float(slow.rhs[1].xreplace(vals).xreplace(at))]
        sv = {sy["a"]: 0.5, sy["g"]: G, sy["Omega"]: W, sy["R"]: 1 - 0.3, xi_sym: xi,
              chi_sym: chi, phi_sym: phi}
        approx = [sum(mu ** (k + 1) * float(first_piece(sf.f[k][i]).xreplace(sv))
                      for k in range(N)) for i in range(2)]
        errs.append(max(abs(u - v) for u, v in zip(exact, approx, strict=True)))
        jex = float(slow.jump[0].xreplace(vals).xreplace(at)) / mu
        jap = sum(mu ** (k + 1) * float(sp.sympify(sf.g_k(k + 1)[0]).xreplace(sv))
                  for k in range(N))
        jerrs.append(abs(jex - jap))
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(rates) > 3.6, rates          # O(mu**4): 4 per halving
    assert max(jerrs) < 1e-13, jerrs         # the jump is exactly two terms


def test_upper_stop_is_the_mirror_image():
    P = [vi.Parameter("g", 1.0, 0, low_open=True), vi.Parameter("a", 0.05, small=True),
         vi.Parameter("Omega", 1.0, 0, low_open=True), vi.Parameter("R", 0.95)]
    # s -> -s: gravity up towards a ceiling moving at -a sin(Omega t)
    up = vi.ImpactOscillator.from_strings("ceiling", "g", [("-a*sin(Omega*t)", "upper", "R")],
                                          P)
    lo = vi.load_model(BALL).with_params(a=0.05, R=0.95)
    tu, tl = vi.transform(up, n=1, order=2), vi.transform(lo, n=1, order=2)
    assert tu.chain == ("unfold-upper", "ballistic", "slow-phase")
    assert tu.standard_form.f == tl.standard_form.f and tu.standard_form.g == tl.standard_form.g
    xu, pu = tu.from_original(1.0, -0.7, -1.2)
    xl, pl = tl.from_original(1.0, 0.7, 1.2)
    np.testing.assert_allclose(xu, xl, atol=1e-14)
    assert pu == pytest.approx(pl, abs=1e-14)


# --------------------------------------------------------------- stationary: the closed form
def _stationary_errors(eps, orders, n=1):
    err = {N: {"V": [], "theta": [], "mult": []} for N in orders}
    for e in eps:
        m = model(e, n=n)
        th, v_rel, lam = closed_orbit(m, n)
        for N in orders:
            st = ballistic_stationary(m, n, N)
            assert st.status == ("warning" if N == 1 else "ok"), st.message
            s = min(st.solutions, key=lambda s: abs(math.remainder(s.theta - th, 2 * math.pi)))
            assert s.stability == ("neutral" if N == 1 else "stable")
            err[N]["V"].append(abs(s.take_off_speed - v_rel))
            err[N]["theta"].append(abs(math.remainder(s.theta - th, 2 * math.pi)))
            err[N]["mult"].append(mult_error(s.multipliers, lam))
    return err


def _slope(eps, e):
    return np.polyfit(np.log(eps), np.log(e), 1)[0]


def test_stationary_errors_shrink_as_theory_says():
    """Orders 1-3 against the closed-form stable period-1 orbit, 1 - R = eps, a = 2 a_1: the
    relative take-off speed converges at least as eps**((N+1)/2), the table phase at the
    impact as eps**(N/2), the multipliers as eps**((N+1)/2) (the resonance zone of width
    sqrt(eps))."""
    eps = (0.04, 0.02, 0.01, 0.005)
    err = _stationary_errors(eps, (1, 2, 3))
    for N, e in err.items():
        assert _slope(eps, e["V"]) > (N + 1) / 2 - 0.1, (N, e["V"])
        assert _slope(eps, e["theta"]) > N / 2 - 0.1, (N, e["theta"])
        assert _slope(eps, e["mult"]) > (N + 1) / 2 - 0.1, (N, e["mult"])
    # the third order is the most accurate at the smallest eps
    for k in ("V", "theta", "mult"):
        assert err[3][k][-1] < 0.1 * err[1][k][-1], (k, err[3][k], err[1][k])


def test_period_two_and_the_saddle():
    """n = 2 (V_r = g 2T/2) at order 2, and the other root (sin theta < 0): a saddle with a
    real multiplier > 1, as the closed form."""
    m = model(0.01, n=2)
    th, v_rel, lam = closed_orbit(m, 2)
    st = ballistic_stationary(m, 2, 2)
    assert st.V_r == pytest.approx(2 * math.pi * G / W, rel=1e-14)
    stable = [s for s in st.solutions if s.stable]
    assert len(st.solutions) == 2 and len(stable) == 1
    assert stable[0].take_off_speed == pytest.approx(v_rel, abs=1e-3)
    assert abs(math.remainder(stable[0].theta - th, 2 * math.pi)) < 0.02
    th2, v2, lam2 = closed_orbit(m, 2, branch=-1)
    (saddle,) = [s for s in st.solutions if not s.stable]
    assert saddle.stability == "unstable" and max(lam2.real) > 1
    assert mult_error(saddle.multipliers, lam2) < 1e-2
    assert abs(math.remainder(saddle.theta - th2, 2 * math.pi)) < 0.02


def test_existence_amplitude():
    """The period-1 motions exist for a >= a_1 (closed form). The first-order threshold is
    a = (1 - R) pi g/(2 Omega^2) = a_1 (1 + R)/2, off by O(eps) (here 2 %: a motion at
    0.99 a_1); the third order puts it within 1 %."""
    e = 0.04
    assert (1 + (1 - e)) / 2 < 0.99
    assert ballistic_stationary(model(e, ratio=0.99), 1, 1).solutions
    assert not ballistic_stationary(model(e, ratio=0.99), 1, 3).solutions
    assert len(ballistic_stationary(model(e, ratio=1.01), 1, 3).solutions) == 2


# ------------------------------------------------------------------------------ the simulator
def _impact_map(m, t, v, n=1):
    tr = vi.simulate(m, 0.0, v, t + 3 * n * 2 * math.pi / W, t0=t, max_impacts=1)
    return np.array([tr.impacts.t[0], tr.impacts.v_plus[0]])


def test_simulator_repeats_the_orbit_with_the_closed_form_multipliers():
    """The reference of the tests above, against the simulator: from the closed-form orbit the
    next impact is one period later with the same take-off speed; the finite-difference impact
    map has the closed-form multipliers."""
    m = model(0.02)
    th, v_rel, lam = closed_orbit(m)
    x = np.array([th / W, v_rel])
    np.testing.assert_allclose(_impact_map(m, *x) - x, [2 * math.pi / W, 0.0], atol=1e-9)
    d = 1e-6
    J = np.column_stack([(_impact_map(m, *(x + d * e)) - _impact_map(m, *(x - d * e))) / (2 * d)
                         for e in np.eye(2)])
    assert mult_error(np.linalg.eigvals(J), lam) < 1e-6
    # and the averaged multipliers of order 3 against the simulator's
    s = next(s for s in ballistic_stationary(m, 1, 3).solutions if s.stable)
    assert mult_error(s.multipliers, np.linalg.eigvals(J)) < 5e-4


def _transient_errors(eps, orders):
    """Max errors of the predicted impact times and take-off speeds over 3/eps flights (the
    approach to the orbit takes ~ 1/(1 - R) flights), starting off the orbit by sqrt(eps)."""
    err = {N: {"t": [], "V": []} for N in orders}
    for e in eps:
        m = model(e)
        th, v_rel, _ = closed_orbit(m)
        v0, t0, K = v_rel * (1 + 0.5 * math.sqrt(e)), th / W, int(3 / e)
        sim = vi.simulate(m, 0.0, v0, t0 + (K + 0.5) * 2 * math.pi / W, t0=t0)
        ts, vs = sim.impacts.t[:K], sim.impacts.v_plus[:K]
        assert len(ts) == K
        # the simulated approach: the take-off speed converges to the orbit's
        assert abs(vs[-1] - v_rel) < 0.1 * abs(v0 - v_rel)
        for N in orders:
            p = ballistic_transient(m, t0, v0, K, order=N)
            assert p.status == "ok", p.message
            err[N]["t"].append(np.max(np.abs(p.t - ts)))
            err[N]["V"].append(np.max(np.abs(p.take_off_speed - vs)))
    return err


def test_transient_approach_against_simulation():
    """Orders 2 and 3 over the approach (phi = O(1/eps) = O(1/mu**2), one order of mu longer
    than the averaging theorem's O(1/mu)): take-off speeds within eps**(N/2) and impact times
    within eps**((N-1)/2) of the simulator, the fitted slopes at least those."""
    eps = (0.04, 0.02, 0.01)
    err = _transient_errors(eps, (2, 3))
    for N, e in err.items():
        assert _slope(eps, e["V"]) > N / 2 - 0.15, (N, e["V"])
        assert _slope(eps, e["t"]) > (N - 1) / 2 - 0.1, (N, e["t"])
    assert err[3]["V"][-1] < 0.2 * err[2]["V"][-1]


def test_first_order_transient_is_conservative():
    m = model(0.02)
    th, v_rel, _ = closed_orbit(m)
    p = ballistic_transient(m, th / W, v_rel * 1.05, 200, order=1)
    assert p.status == "ok" and "conservative" in p.message
    # no approach at first order: the take-off speed keeps oscillating about V_r
    late = p.take_off_speed[100:]
    assert np.ptp(late) > 0.5 * np.ptp(p.take_off_speed[:100])


# -------------------------------------------------------------- bad input, limits of the theory
def _params(**small):
    return [vi.Parameter("g", 1.0, 0, low_open=True, small=small.get("g", False)),
            vi.Parameter("a", 0.05, small=True), vi.Parameter("c", 0.5, small=small.get("c")),
            vi.Parameter("Omega", 1.0, 0, low_open=True), vi.Parameter("R", 0.95)]


def test_refusals_name_the_reason():
    ball = vi.load_model(BALL).with_params(a=0.05, R=0.95)
    up = vi.ImpactOscillator.from_strings("away", "g", [("a*sin(Omega*t)", "lower", "R")],
                                          _params())
    with pytest.raises(TransformError, match="points away from the lower stop"):
        vi.transform(up, n=1)
    # the same structure towards the stop, then away: the cached form is checked each time
    P = [vi.Parameter("G", 1.0), *_params()[1:]]
    free = vi.ImpactOscillator.from_strings("sign", "-G", [("a*sin(Omega*t)", "lower", "R")], P)
    assert vi.transform(free, n=1).status == "ok"
    with pytest.raises(TransformError, match="= 1 points away"):
        vi.transform(free.with_params(G=-1.0), n=1)
    with pytest.raises(TransformError, match="no acceleration towards the stop"):
        vi.transform(ball, n=1, small=["a", "R", "g"])
    with pytest.raises(TransformError, match=r"depends on t \(a forcing"):
        vi.transform(ball, n=1, small=["R"])
    drag = vi.ImpactOscillator.from_strings("drag", "-g - c*v", [("a*sin(Omega*t)", "lower",
                                                                  "R")], _params())
    with pytest.raises(TransformError, match="depends on s'"):
        vi.transform(drag, n=1)
    assert vi.transform(drag.with_params(c=0.01), n=1, small=["a", "c", "R"]).status == "ok"
    for bad in (0, 1.5, True, "1"):
        with pytest.raises(TransformInputError, match="resonance index n"):
            ballistic_form(ball, bad)
    with pytest.raises(TransformInputError, match="order must be an integer in 1..6"):
        vi.transform(ball, n=1, order=7)
    with pytest.raises(TransformError, match="its chain is"):
        vi.transform(ball, n=1, chain=("unfold-lower", "van-der-pol", "slow-phase"))
    with pytest.raises(ResponseError, match="ballistic flight"):
        BallisticSlowFlow(vi.model("forced-stop"), 2)
    for kw in ({"impacts": 0}, {"v0": -1.0}, {"t0": math.nan}):
        args = {"t0": 0.0, "v0": 3.0, "impacts": 10} | kw
        with pytest.raises(ResponseError, match="impacts|v0"):
            ballistic_transient(ball, args["t0"], args["v0"], args["impacts"])


def test_limits_of_the_theory_are_reported():
    tr = vi.transform(vi.load_model(BALL), n=1)     # a = 0.4, R = 0.8: not small
    assert tr.status == "warning"
    assert "max |h|/G = 0.4" in tr.message
    assert "1 - R" not in tr.message
    assert "1 - R = 0.4" in vi.transform(vi.load_model(BALL).with_params(a=0.01, R=0.6),
                                         n=1).message
    # beyond the period doubling a_pd (closed form: trace of the impact map -(1 + R^2)) the
    # averaged motion still looks stable: the status says the theory does not hold there
    R = 0.95
    a_pd = math.hypot(a_n(R), 2 * G * (1 + R**2) / ((1 + R) ** 2 * W**2))
    big = vi.load_model(BALL).with_params(a=1.1 * a_pd, R=R)
    _, _, lam = closed_orbit(big)
    assert max(abs(lam)) > 1
    st = ballistic_stationary(big, 1, 3)
    assert st.status == "warning" and "period-double" in st.message
    ok = vi.transform(model(0.02), n=1)
    Vr = math.pi * G / W
    (msg,) = ok.validity(np.array([0.5 * Vr, 0.0]))
    assert "far from the resonance" in msg
    assert "no flight" in ok.validity(np.array([-1.1 * Vr, 0.0]))[0]
    # below the existence amplitude: no period-1 motion, the ball chatters to rest
    low = model(0.02, ratio=0.8)
    st = ballistic_stationary(low, 1, 2)
    assert st.status == "none" and not st.solutions and "chatters" in st.message
    low = model(0.02, ratio=0.2)
    p = ballistic_transient(low, 0.3, Vr, 1000, order=2)
    assert p.status == "left_resonance_zone" and "chatters" in p.message
    assert len(p.t) < 1000 and p.take_off_speed[-1] > (1 - 0.3) * Vr
    # the simulator: chatter, then the ball at rest on the table
    assert vi.simulate(low, 0.0, Vr, 3000.0, t0=0.3).status == "sticking"
    # and the results serialise
    st2 = ballistic_stationary(model(0.02), 1, 2)
    d = st2.to_dict()
    assert d["n"] == 1 and len(d["solutions"]) == 2 and st2.to_frame().shape[0] == 2
    assert p.to_frame().shape[0] == len(p.t)
