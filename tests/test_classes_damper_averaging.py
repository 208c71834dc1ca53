"""The impact damper averaged by the engine: the forced free mass in a moving clearance
(chain clearance -> velocity -> slow phase) and the light-mass limit of the damper.

References, all independent of the code under test:
* the exact transformed system against a simulation of the moving clearance
  (``vi.simulate`` at rtol 1e-12), compared at every impact;
* its mu-expansion against the exact system at scaled parameters (remainder O(mu**(N+1)));
* the first-order average against sympy integrals written here;
* the stationary bouncing against the closed-form symmetric two-impact orbit of a free mass in
  a harmonically moving clearance, derived here with sympy (flight u'' = a cos(Omega t), one
  impact on each stop per forcing period, the second state the negative of the first);
* the multipliers against the exact ones of the damper's symmetric motion
  (:func:`~vibroimpact.simulate.multibody_orbits.symmetric_orbits`, checked there against a
  finite-difference period map of the simulator) with a mass ratio of 1e-9;
* the light-mass limit against ``simulate_multibody`` of the damper with mu = 1e-12.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import vibroimpact as vi
from vibroimpact.analysis import fit_order
from vibroimpact.analysis.free_clearance_flow import FreeClearanceSlowFlow, free_clearance_index
from vibroimpact.analysis.stationary import stability
from vibroimpact.catalog.multibody import MultibodyOscillator
from vibroimpact.errors import TransformError
from vibroimpact.forms import chi_sym
from vibroimpact.model import ImpactOscillator, Parameter, Stop
from vibroimpact.simulate.multibody import simulate_multibody
from vibroimpact.simulate.multibody_orbits import symmetric_orbits
from vibroimpact.transform.free_clearance import free_clearance_standard_form, xi_sym
from vibroimpact.transform.unfold import z_sym

DAMPER = Path(__file__).resolve().parents[1] / "examples" / "impact_damper.toml"
W, DV = 1.2, 1.0              # forcing frequency and half clearance of the tests
OM = sp.Symbol("Omega", real=True)


def moving_clearance(X=0.04, R=0.98):
    """A free mass between stops at -D + X cos(Omega t) and D + X cos(Omega t)."""
    P = [Parameter("X", X, small=True), Parameter("Omega", W, 0, low_open=True),
         Parameter("D", DV, 0, low_open=True), Parameter("R", R, 0, 1, low_open=True)]
    return ImpactOscillator.with_moving_stops(
        "moving-clearance", sp.Integer(0), [Stop("-D + X*cos(Omega*t)", "lower", "R"),
                                            Stop("D + X*cos(Omega*t)", "upper", "R")],
        P, forcing_frequency=OM)


def exact_speeds(X, R):
    """Impact speeds V of the symmetric orbits of u'' = a cos(W t), a = X W**2, |u| <= D
    (impact on the upper stop at t0, on the lower at t0 + pi/W), and their sin(W t0):
    solved with sympy from the flight and the antisymmetry u'(t0 + pi/W-) = -V."""
    V, th, t, a, Ws, D, Rs, c, s = sp.symbols("V theta t a W D R c s", real=True)
    up = -Rs * V + (a / Ws) * (sp.sin(th + Ws * t) - sp.sin(th))
    u = D - Rs * V * t + (a / Ws) * (-(sp.cos(th + Ws * t) - sp.cos(th)) / Ws - sp.sin(th) * t)
    eqs = [sp.expand(sp.expand_trig(e)).subs({sp.cos(th): c, sp.sin(th): s})
           for e in (up.subs(t, sp.pi / Ws) + V, u.subs(t, sp.pi / Ws) + D)]
    sol = sp.solve(eqs, [c, s], dict=True)[0]
    quad = sp.numer(sp.together(sol[c] ** 2 + sol[s] ** 2 - 1))
    at = {a: X * W**2, Ws: W, D: DV, Rs: R}
    roots = sorted(float(r) for r in sp.solve(quad.subs(at), V) if r.is_real and r > 0)
    return [(r, float(sol[c].subs(at).subs(V, r))) for r in roots]


# ---------------------------------------------------------------------------------- A
def test_transform_takes_the_forced_free_mass():
    m = moving_clearance()
    tr = vi.transform(m, n=1, order=1)
    assert tr.chain == ("clearance", "velocity", "slow-phase") and tr.status == "ok"
    sf = tr.standard_form
    assert sf.x == (xi_sym, chi_sym) and sf.phi == z_sym
    assert sp.simplify(sf.jump_phase + sp.pi / 2) == 0
    X, D, R = (sp.Symbol(k, real=True) for k in ("X", "D", "R"))
    # the moving frame: s'' = -e'' = X Omega**2 cos(Omega t); z'' = M(z) s''/k, k = 2D/pi, over
    # mu w at w = Omega, Omega t = z - chi
    f1 = sp.pi * X * OM * sp.cos(z_sym - chi_sym) / (2 * D)
    pieces = sf.f[0][0].args
    assert sp.simplify(pieces[0][0] - f1) == 0 and sp.simplify(pieces[1][0] + f1) == 0
    assert sp.simplify(sf.f[0][1] - xi_sym / OM) == 0
    assert sp.simplify(sf.g[0][0] + (1 - R) * OM) == 0
    # the first-order average, integrated here: (1/2pi)(int f1 over (-pi/2, pi/2) - over
    # (pi/2, 3pi/2)) + two jumps per period
    avg = (sp.integrate(f1, (z_sym, -sp.pi / 2, sp.pi / 2))
           - sp.integrate(f1, (z_sym, sp.pi / 2, 3 * sp.pi / 2))) / (2 * sp.pi)
    E1 = vi.average(tr, 1).E[0]
    assert sp.simplify(E1[0] - (avg - (1 - R) * OM / sp.pi)) == 0
    assert sp.simplify(E1[1] - xi_sym / OM) == 0


def test_exact_system_against_a_simulation():
    """The exact (xi, chi) system integrated in z from impact to impact, against the impacts of
    the simulated moving clearance: xi- = |s'-|/k - Omega, chi = z - Omega t at z = pi/2 + j pi."""
    m = moving_clearance(X=0.05, R=0.95)
    tr = vi.transform(m, n=1, order=1)
    rhs, jump = tr.numeric_rhs(), tr.numeric_jump()
    k = 2 * DV / math.pi
    v0 = k * (W + 0.05)
    sim = vi.simulate(m, 0.0, v0, 20.0, rtol=1e-12)
    x, _ = tr.from_original(0.0, 0.0, v0)
    np.testing.assert_allclose(x, [0.05, 0.0], atol=1e-14)
    z0, got = 0.0, []
    for j in range(len(sim.impacts)):
        z1 = math.pi / 2 + j * math.pi
        sol = solve_ivp(rhs, (z0, z1), x, method="DOP853", rtol=1e-12, atol=1e-13)
        x = sol.y[:, -1]
        got.append(x.copy())
        x = x + jump(x)
        z0 = z1
    got = np.array(got)
    zs = math.pi / 2 + np.arange(len(sim.impacts)) * math.pi
    assert len(sim.impacts) >= 8
    np.testing.assert_allclose(got[:, 0], np.abs(sim.impacts.v_minus) / k - W, atol=1e-9)
    np.testing.assert_allclose(got[:, 1], zs - W * sim.impacts.t, atol=1e-9)


def test_series_remainder_shrinks_with_its_order():
    """The mu-expansion of order 3 against the exact system at X -> mu**2 X, 1 - R ->
    mu**2 (1 - R), xi -> mu xi: the remainder of dxi/dz (divided by mu) and of the jump is
    O(mu**4)."""
    N = 3
    ff = free_clearance_standard_form(moving_clearance(), 1, order=N)
    sf = ff.standard_form
    X, D, R = (sp.Symbol(k, real=True) for k in ("X", "D", "R"))
    xi, chi, z = 0.3, 1.1, 0.7
    errs, jerrs = [], []
    for mu in (0.2, 0.1, 0.05):
        vals = {X: 0.5 * mu**2, OM: W, D: DV, R: 1 - 0.4 * mu**2}
        at = {xi_sym: mu * xi, chi_sym: chi, z_sym: z}
        exact = [float(ff.rhs[0].xreplace(vals).xreplace(at)) / mu,
                 float(ff.rhs[1].xreplace(vals).xreplace(at))]
        sv = {X: 0.5, OM: W, D: DV, R: 0.6, xi_sym: xi, chi_sym: chi, z_sym: z}
        approx = [sum(mu ** (q + 1) * float(sp.sympify(sf.f[q][i]).xreplace(sv))
                      for q in range(N)) for i in range(2)]
        errs.append(max(abs(a - b) for a, b in zip(exact, approx, strict=True)))
        jex = float(ff.jump[0].xreplace(vals).xreplace(at)) / mu
        jerrs.append(abs(jex - sum(mu ** (q + 1) * float(g[0].xreplace(sv))
                                   for q, g in enumerate(sf.g))))
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(rates) > 3.6, rates            # O(mu**4): 4 per halving
    assert max(jerrs) < 1e-14                 # the jump is exactly linear in xi


@pytest.fixture(scope="module")
def errors():
    """Stationary bouncing of orders 1-3 against the closed form, X = 2 eps D, 1 - R = eps."""
    eps = (0.02, 0.01, 0.005, 0.0025)
    speed = {N: [] for N in (1, 2, 3)}
    phase = {N: [] for N in (1, 2, 3)}
    for e in eps:
        m = moving_clearance(X=2 * e * DV, R=1 - e)
        exact = exact_speeds(2 * e * DV, 1 - e)
        assert len(exact) == 2
        for N in (1, 2, 3):
            fl = FreeClearanceSlowFlow(m, 1, N)
            pts = fl.points(W)
            assert len(pts) == 2
            for a, chi in pts:
                v, _ = fl.observables(a, chi, W)
                # the exact orbit with the same sign of sin chi = cos(W t0) (z = pi/2 at the
                # upper impact: chi = pi/2 - W t0)
                ref = next(r for r in exact if np.sign(r[1]) == np.sign(math.sin(chi)))
                speed[N].append(abs(v - ref[0]))
                phase[N].append(abs(math.cos(chi) - math.sqrt(1 - ref[1] ** 2)))
    return np.repeat(eps, 2), speed, phase


def test_stationary_bouncing_converges_as_the_theory_says(errors):
    """The relative impact speed: order 1 as eps (the hand-derived flow of the damper's
    docs measured this), orders 2 and 3 as eps**2: the system is even in mu = sqrt(eps) under
    (mu, xi) -> (-mu, -xi), so the order-2 error O(mu**3) vanishes and the next, O(mu**4), is
    that of order 3 as well (order 4 would give eps**3)."""
    eps, speed, phase = errors
    assert fit_order(eps, speed[1]) == pytest.approx(1.0, abs=0.1), speed[1]
    for N in (2, 3):
        assert fit_order(eps, speed[N]) == pytest.approx(2.0, abs=0.1), (N, speed[N])
        assert max(speed[N][-2:]) < 0.005 * min(speed[1][-2:])
    # the phase of the first order is already O(eps)
    assert fit_order(eps, phase[1]) > 0.9 and max(phase[1]) < 0.02


def test_stability_against_the_exact_multipliers():
    """The multipliers exp(2 pi lambda) of the averaged Jacobian (order 2: its trace is zero at
    first order) against the free-mass multipliers of the damper's exact symmetric motion with
    mu = 1e-9 (the primary's own pair exp((-zeta +- i sqrt(1 - zeta**2)) 2 pi/W) set aside)."""
    zeta = 0.05
    H = np.hypot(1 - W**2, 2 * zeta * W)
    primary = np.exp((-zeta + 1j * math.sqrt(1 - zeta**2)) * 2 * math.pi / W)
    base = vi.load_model(DAMPER)
    err = {True: [], False: []}
    eps = (0.02, 0.01, 0.005)
    for e in eps:
        X = 2 * e * DV
        dm = base.with_params(mu=1e-9, zeta=zeta, f=X * H, Omega=W, d=2 * DV, R=1 - e)
        exact = [o for o in symmetric_orbits(dm) if o.admissible]
        fl = FreeClearanceSlowFlow(moving_clearance(X=X, R=1 - e), 1, 2)
        pts = fl.points(W)
        for o in exact:
            a, chi = next(p for p in pts if (math.sin(p[1]) > 0) == o.stable)
            _, stable, _, _ = stability(fl.jacobian(a, chi, W))
            assert stable == o.stable
            free = np.sort_complex(np.array([x for x in o.multipliers if min(
                abs(x - primary), abs(x - primary.conjugate())) > 1e-3]))
            assert len(free) == 2
            err[o.stable].append(np.max(np.abs(free - np.sort_complex(
                fl.multipliers(a, chi, W)))))
    for stable in (True, False):
        assert fit_order(eps, err[stable]) > 1.2, err
        assert err[stable][-1] < 2e-3, err


def test_refusals_say_what_the_engine_cannot_transform():
    P = [Parameter("X", 0.04), Parameter("Omega", W, 0, low_open=True),
         Parameter("R", 0.95, 0, 1, low_open=True)]
    # the forcing amplitude not declared small: an O(1) force on the free flight
    big = ImpactOscillator.from_strings("big", "X*cos(Omega*t)",
                                        [("-1", "lower", "R"), ("1", "upper", "R")], P)
    with pytest.raises(TransformError, match="O\\(1\\) force.*declare the forcing amplitude"):
        vi.transform(big, n=1)
    # declared small, it transforms
    assert vi.transform(big, n=1, small=["X", "R"]).chain[1] == "velocity"
    # not polynomial in s
    rat = ImpactOscillator.from_strings("rat", "X*cos(Omega*t)/(1 + s**2)",
                                        [("-1", "lower", "R"), ("1", "upper", "R")], P)
    with pytest.raises(TransformError, match="not polynomial in s and s'"):
        vi.transform(rat, n=1, small=["X", "R"])
    # an asymmetric clearance is centred exactly (a free flight is unchanged by the shift)
    asym = ImpactOscillator.from_strings("asym", "X*cos(Omega*t)",
                                         [("-1", "lower", "R"), ("2", "upper", "R")], P)
    tr = vi.transform(asym, n=1, small=["X", "R"])
    assert tr.details["centre"] == sp.Rational(1, 2)
    assert tr.standard_form == vi.transform(asym.centred(), n=1, small=["X", "R"]).standard_form
    # a wrong chain, a bad n
    m = moving_clearance()
    with pytest.raises(TransformError, match="its chain is"):
        vi.transform(m, n=1, chain=("clearance", "action-angle", "slow-phase"))
    with pytest.raises(vi.errors.TransformInputError, match="n must be an integer"):
        vi.transform(m, n=0)
    # an even n has no first-order forcing (M(z) has odd harmonics only)
    n, found, reason = free_clearance_index(m, 2)
    assert found == (1, 3, 5, 7) and "not a first-order resonance" in reason


# ---------------------------------------------------------------------------------- B
def test_light_mass_limit_is_the_damper_with_a_vanishing_mass():
    """The reduced 1-DOF model (relative coordinate s = y - x) against the damper itself with
    mu = 1e-12, from the same state: the same impacts."""
    m = vi.load_model(DAMPER).with_params(mu=1e-12, zeta=0.05, f=0.1, Omega=W, d=2 * DV,
                                          R=0.9)
    lim = m.light_mass_limit()
    assert lim.free == 1 and lim.mass_ratio == pytest.approx(1e-12)
    one = lim.model
    # the primary's steady motion x = A cos(W t) + B sin(W t), here from its transfer function
    D2 = (1 - W**2) ** 2 + (2 * 0.05 * W) ** 2
    A, B = 0.1 * (1 - W**2) / D2, 0.1 * 2 * 0.05 * W / D2
    assert lim.amplitude == pytest.approx(math.hypot(A, B), rel=1e-12)
    a = simulate_multibody(m, [A, A + 0.3], [B * W, B * W + 0.7], 40.0)
    b = vi.simulate(one, 0.3, 0.7, 40.0, rtol=1e-12)
    assert len(a.impacts) == len(b.impacts) > 10
    np.testing.assert_allclose(a.impacts.t, b.impacts.t, atol=1e-7)
    np.testing.assert_allclose(a.impacts.v_minus, b.impacts.v_minus, atol=1e-7)


def test_transform_of_the_damper_reports_its_conditions():
    base = vi.load_model(DAMPER).with_params(mu=1e-4, zeta=0.05, f=0.05, Omega=W, d=2.0,
                                             R=0.95)
    tr = vi.transform(base, n=1)
    assert tr.status == "ok" and "light-mass limit" in tr.message
    assert tr.chain == ("clearance", "velocity", "slow-phase")
    assert tr.details["light_mass_limit"].holds
    sl = vi.average(tr, 2)
    assert sl.method == "structured"
    cases = {"mass ratio": {"mu": 0.5}, "near-elastic": {"R": 0.7},
             "not small against the half clearance": {"f": 1.0},
             "undamped": {"zeta": 0.0}, "locked 1:1": {"f": 0.001},
             "change the primary's motion": {"mu": 0.05, "f": 0.01},
             "against the impact losses": {"mu": 5e-3}}
    for text, change in cases.items():
        tr = vi.transform(base.with_params(**change), n=1)
        assert tr.status == "warning" and text in tr.message, (text, tr.message)


def test_damper_refusals():
    with pytest.raises(TransformError, match="resonance index n"):
        vi.transform(vi.load_model(DAMPER))
    P = [Parameter("D", 1.0, 0, low_open=True), Parameter("q", 0.1), Parameter("W", 1.2, 0)]
    two = MultibodyOscillator.from_strings(
        "two-springs", ["x", "y"], mass=[["1", "0"], ["0", "1"]],
        stiffness=[["2", "-1"], ["-1", "2"]], forcing=["q*cos(W*t)", "0"], contact="y - x",
        lower="-D", upper="D", parameters=P, forcing_frequency="W")
    with pytest.raises(TransformError, match="exactly one free coordinate.*cannot transform"):
        vi.transform(two, n=1)
    one_sided = MultibodyOscillator.from_strings(
        "one-sided", ["x", "y"], mass=[["1", "0"], ["0", "0.01"]],
        stiffness=[["1", "0"], ["0", "0"]], damping=[["0.1", "0"], ["0", "0"]],
        forcing=["q*cos(W*t)", "0"], contact="y - x", upper="D", parameters=P,
        forcing_frequency="W")
    with pytest.raises(TransformError, match="needs a clearance"):
        vi.transform(one_sided, n=1)


def test_damper_bouncing_through_the_engine_against_its_symmetric_motion():
    """The damper (mu = 1e-8) through its light-mass limit, transformed and averaged to order
    2: the relative impact speed of both symmetric motions against the closed form of the
    damper (symmetric_orbits) converges as eps**2, the stable one is the stable one."""
    zeta = 0.05
    H = np.hypot(1 - W**2, 2 * zeta * W)
    base = vi.load_model(DAMPER)
    eps, err = (0.02, 0.01, 0.005), []
    for e in eps:
        dm = base.with_params(mu=1e-8, zeta=zeta, f=2 * e * DV * H, Omega=W, d=2 * DV, R=1 - e)
        tr = vi.transform(dm, n=1, order=2)
        assert tr.status == "ok", tr.message
        fl = FreeClearanceSlowFlow(tr.model, 1, 2)
        pts = fl.points(W)
        exact = [o for o in symmetric_orbits(dm) if o.admissible]
        assert len(pts) == len(exact) == 2
        for o in exact:
            a, chi = next(p for p in pts if stability(fl.jacobian(*p, W))[1] == o.stable)
            err.append(abs(fl.observables(a, chi, W)[0] - o.relative_speed))
    assert fit_order(np.repeat(eps, 2), err) == pytest.approx(2.0, abs=0.15), err


def test_the_feedback_condition_marks_where_the_limit_fails():
    """eps = 0.01 (X = 0.02, 1 - R = 0.01), Omega = 1.2: with mu = 1e-5 the limit holds and the
    exact stable motion is the averaged one; with mu = 1e-3 (feedback 0.13 of X, below the
    0.2 of the mass ratio and of the feedback itself, but 2.5e-3 of the bouncing's forcing
    against impact losses 6.4e-3) the condition fails, and indeed the exact symmetric motions
    (symmetric_orbits) are both unstable, unlike the averaged stable one."""
    H = np.hypot(1 - W**2, 2 * 0.05 * W)
    base = vi.load_model(DAMPER).with_params(zeta=0.05, f=0.02 * H, Omega=W, d=2.0, R=0.99)
    for mu, holds in ((1e-5, True), (1e-3, False)):
        dm = base.with_params(mu=mu)
        tr = vi.transform(dm, n=1, order=2)
        assert (tr.status == "ok") == holds, tr.message
        exact = [o.stable for o in symmetric_orbits(dm) if o.admissible]
        assert sorted(exact) == ([False, True] if holds else [False, False])
    assert "against the impact losses" in tr.message


def test_coupled_damper_flow_against_the_symmetric_motion_at_finite_mass_ratio():
    """The four-variable flow (the impulses fed back on the primary) where the light-mass limit
    fails: zeta = s/2, Omega**2 = 1 + s, f = mu = 2 s**3, 1 - R = s**2 (the ordering of
    vibroimpact.transform.impact_damper), feedback about 0.85. Against symmetric_orbits: both
    exact motions are unstable, and so are both averaged ones (the light-mass flow calls one
    stable); the impact speed converges as s**2 (= eps) at order 1 and s**3 at order 2, the
    multiplier moduli exp(2 pi Re lambda) at order 2 as s**2 at least."""
    from vibroimpact.analysis.free_clearance_flow import CoupledDamperSlowFlow

    base = vi.load_model(DAMPER)
    ss = (0.1, 0.05, 0.025)
    err = {1: [], 2: []}
    merr = []
    for s in ss:
        dm = base.with_params(mu=2 * s**3, zeta=0.5 * s, f=2 * s**3, Omega=math.sqrt(1 + s),
                              d=2.0, R=1 - s**2)
        tr = vi.transform(dm, n=1)
        assert tr.status == "warning" and "change the primary's motion" in tr.message
        light = FreeClearanceSlowFlow(tr.model, 1, 2)
        assert sorted(stability(light.jacobian(*p, W=math.sqrt(1 + s)))[1]
                      for p in light.points(math.sqrt(1 + s))) == [False, True]
        exact = sorted((o for o in symmetric_orbits(dm) if o.admissible),
                       key=lambda o: o.relative_speed)
        assert [o.stable for o in exact] == [False, False]
        for N in (1, 2):
            fl = CoupledDamperSlowFlow(dm, N)
            pts = sorted(fl.points(), key=fl.impact_speed)
            assert len(pts) == 2
            err[N].append(max(abs(fl.impact_speed(y) - o.relative_speed)
                              for y, o in zip(pts, exact, strict=True)))
            if N == 2:
                assert not any(fl.stable(y) for y in pts)
                merr.append(max(np.max(np.abs(np.sort(np.abs(np.exp(2 * np.pi * np.linalg.eigvals(
                    fl.jacobian(y))))) - np.sort(np.abs(o.multipliers))))
                    for y, o in zip(pts, exact, strict=True)))
    assert fit_order(ss, err[1]) == pytest.approx(2.0, abs=0.2), err
    assert fit_order(ss, err[2]) > 2.8, err
    assert fit_order(ss, merr) > 2.0 and merr[-1] < 5e-4, merr


def test_coupled_damper_series_against_its_exact_system():
    """The mu_s-series of order 2 of the four-variable form against its exact system (rates
    and jumps) at zeta, Omega**2 - 1 -> mu_s, 1 - R, a -> mu_s**2, f, mu -> mu_s**3:
    remainders O(mu_s**3) (rates of a and xi divided by mu_s**2 and mu_s, as in the form)."""
    from vibroimpact.transform.impact_damper import DAMPER_SYMBOLS, a_sym, coupled_damper_form
    from vibroimpact.transform.impact_damper import phi_sym as ph

    cf = coupled_damper_form(2)
    sf = cf.standard_form
    mu, zeta, f, Om, Dl, r, dW = DAMPER_SYMBOLS
    a, phv, xi, chi, z = 0.7, 0.4, 0.3, 1.1, 0.6
    hat = {mu: 0.5, zeta: 0.3, f: 0.8, Om: 1.1, Dl: 1.0, r: 0.4, dW: 0.6}
    scale = {mu: 3, zeta: 1, f: 3, Om: 0, Dl: 0, r: 2, dW: 1}
    errs = []
    for m in (0.1, 0.05, 0.025):
        vals = {s: v * m ** scale[s] for s, v in hat.items()}
        at = {a_sym: m**2 * a, ph: phv, xi_sym: m * xi, chi_sym: chi, z_sym: z}
        div = (m**2, 1, m, 1)
        exact = [float(e.xreplace(vals).xreplace(at)) / d for e, d in zip(cf.rhs, div,
                                                                            strict=True)]
        jex = [float(e.xreplace(vals).xreplace({**at, z_sym: math.pi / 2})) / d
               for e, d in zip(cf.jump, div, strict=True)]
        sv = {**hat, a_sym: a, ph: phv, xi_sym: xi, chi_sym: chi, z_sym: z}
        approx = [sum(m ** (q + 1) * float(sp.sympify(sf.f[q][i]).xreplace(sv))
                      for q in range(2)) for i in range(4)]
        japp = [sum(m ** (q + 1) * float(sp.sympify(g[i]).xreplace(sv))
                    for q, g in enumerate(sf.g)) for i in range(4)]
        errs.append(max(max(abs(x - y) for x, y in zip(exact, approx, strict=True)),
                        max(abs(x - y) for x, y in zip(jex, japp, strict=True))))
    rates = [math.log2(errs[i] / errs[i + 1]) for i in range(2)]
    assert min(rates) > 2.7, (rates, errs)       # O(mu_s**3): 3 per halving


def test_stationary_and_the_cli_take_the_damper(capsys):
    # vi.stationary of a damper is that of its light-mass limit, the conditions in the
    # message; the two motions' stability is that of the closed-form symmetric orbits
    import json

    from vibroimpact.cli import main

    m = vi.load_model(DAMPER).with_params(mu=1e-4, f=0.05, Omega=1.2, R=0.95, d=2.0)
    st = vi.stationary(m, 2)
    assert st.message.startswith("light-mass limit of")
    ref = vi.stationary(m.light_mass_limit().model, 2)
    assert [s.impact_speed for s in st.solutions] == [s.impact_speed for s in ref.solutions]
    exact = sorted((o.relative_speed, o.stable) for o in symmetric_orbits(m) if o.admissible)
    pred = sorted((s.impact_speed, s.stable) for s in st.solutions if s.kind == "nontrivial")
    assert [s for _, s in pred] == [s for _, s in exact] == [False, True]
    for (p, _), (e, _) in zip(pred, exact, strict=True):
        # order 2 is O(eps^2), (1 - R)^2 = 2.5e-3 here; 1 % allows four times that
        assert abs(p - e) < 0.01 * e
    assert main(["average", str(DAMPER), "--n", "1", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["chain"] == ["clearance", "velocity", "slow-phase"]
