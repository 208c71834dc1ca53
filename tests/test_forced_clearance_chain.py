"""The forced clearance through the transformation chain (clearance -> action-angle -> slow
phase) and the averaging engine at orders 1-3.

References, all independent of the code under test:
* the exact transformed system against finite differences of a flight integrated by scipy's
  DOP853 at rtol 1e-13 (the angle variables computed here from (s, s'));
* its eps-expansion against the exact system at scaled parameters (the remainder of order N
  is O(mu**(N+1)));
* the stationary solutions against the exact symmetric periodic orbits (closed-form flights,
  :func:`vibroimpact.analysis.orbits.clearance_orbits`), with all small parameters scaled
  together: fitted slopes at least those the resonance-zone theory implies, eps**((N+1)/2)
  for the arc half-angle at the stops.
"""

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import vibroimpact as vi
from vibroimpact.analysis.newton import newton
from vibroimpact.analysis.orbits import clearance_orbits
from vibroimpact.averaging.core import average
from vibroimpact.cli import main
from vibroimpact.errors import TransformError
from vibroimpact.forms import chi_sym
from vibroimpact.transform.forced_clearance import (
    alpha_sym,
    clearance_standard_form,
    phi_sym,
    r_sym,
    xi_sym,
)

W = 1.5                       # forcing frequency of the tests: Omega = 1.5 > n = 1
ALPHA_R = math.pi / (2 * W)   # resonance manifold alpha_r = n pi/(2 Omega)


def model(scale=1.0):
    return vi.model("forced-clearance", beta=0.02 * scale, q=0.1 * scale, R=1 - 0.1 * scale,
                    Omega=W, Delta=1.0)


def angles(s, v, t):
    """(alpha, phi, chi) of a state on the upward arc, computed here from their definitions."""
    a = np.hypot(s, v)
    al = np.arcsin(1.0 / a)
    phi = 0.5 * math.pi * (np.arctan2(s, v) / al + 1)
    return al, phi, phi - W * t


def test_chain_and_standard_form():
    tr = vi.transform(model(), n=1, order=1)
    assert tr.chain == ("clearance", "action-angle", "slow-phase")
    sf = tr.standard_form
    assert sf.x == (xi_sym, chi_sym) and sf.phi == phi_sym
    # first order: the detuning of the resonance zone, dchi/dphi = -(2 Omega/pi) xi (from
    # n - Omega/omega(alpha), omega = pi/(2 alpha)), and the jump of alpha: cot alpha+ =
    # R cot alpha- gives alpha+ - alpha- = (1 - R) sin(alpha) cos(alpha) + O((1 - R)^2)
    P = tr.details["omega"]
    assert sp.simplify(sf.f[0][1] + 2 * P * xi_sym / sp.pi) == 0
    g1 = float(sf.g[0][0].xreplace({r_sym: 1, P: W}))
    assert g1 == pytest.approx(math.sin(ALPHA_R) * math.cos(ALPHA_R), rel=1e-14)


def test_exact_system_matches_the_flight():
    """dalpha/dphi, dchi/dphi of the transformation against finite differences along a flight
    of s'' + 2 beta s' + s = q cos(Omega t) integrated by scipy."""
    m = model()
    tr = vi.transform(m, n=1, order=1)
    rhs = tr.numeric_rhs()
    beta, q = m.values["beta"], m.values["q"]

    def flight(t, y):
        return [y[1], -2 * beta * y[1] + q * math.cos(W * t) - y[0]]

    sol = solve_ivp(flight, (0.0, 1.6), [-1.0, 0.6], method="DOP853", rtol=1e-13, atol=1e-13,
                    dense_output=True)
    h = 1e-4
    for t in (0.3, 0.8, 1.2, 1.5):
        (al0, p0, c0), (al1, p1, c1), (al, p, c) = (angles(*sol.sol(tt), tt)
                                                   for tt in (t - h, t + h, t))
        x, phi = tr.from_original(t, *sol.sol(t))
        assert phi == pytest.approx(p, abs=1e-12) and x[0] == pytest.approx(al - ALPHA_R)
        got = rhs(phi, x)
        assert got[0] == pytest.approx((al1 - al0) / (p1 - p0), rel=1e-6, abs=1e-9)
        assert got[1] == pytest.approx((c1 - c0) / (p1 - p0), rel=1e-6, abs=1e-9)


def first_piece(e):
    """The term on (0, pi) of a piecewise component (or the component itself)."""
    return e.args[0][0] if isinstance(e, sp.Piecewise) else e


def test_series_remainder_shrinks_with_its_order():
    """The mu-expansion of order 3 against the exact system: the remainder is O(mu**4)."""
    N = 3
    cf = clearance_standard_form(model(), 1, order=N)
    sf = cf.standard_form
    m = cf.model
    sym = {p.name: p.symbol for p in m.parameters}
    a_ = alpha_sym
    xi, chi, phi = 0.3, 1.1, 0.7
    errs, jerrs = [], []
    for mu in (0.2, 0.1, 0.05):
        vals = {sym["beta"]: 0.2 * mu**2, sym["q"]: mu**2, sym["Delta"]: 1.0, sym["Omega"]: W,
                sym["R"]: 1 - 0.5 * mu**2}
        at = {a_: ALPHA_R + mu * xi, chi_sym: chi, phi_sym: phi}
        exact = [float(cf.rhs[0][0].xreplace(vals).xreplace(at)) / mu,
                 float(cf.rhs[1][0].xreplace(vals).xreplace(at))]
        sv = {sym["beta"]: 0.2, sym["q"]: 1.0, sym["Delta"]: 1.0, sym["Omega"]: W, r_sym: 0.5,
              xi_sym: xi, chi_sym: chi, phi_sym: phi}
        approx = [sum(mu ** (k + 1) * float(first_piece(sf.f[k][i]).xreplace(sv))
                      for k in range(N)) for i in range(2)]
        errs.append(max(abs(a - b) for a, b in zip(exact, approx, strict=True)))
        jex = float(cf.jump[0].xreplace({sym["R"]: 1 - 0.5 * mu**2, a_: ALPHA_R + mu * xi})) / mu
        jap = sum(mu ** (k + 1) * float(sf.g[k][0].xreplace(sv)) for k in range(N))
        jerrs.append(abs(jex - jap))
    for e in (errs, jerrs):
        rates = [math.log2(e[i] / e[i + 1]) for i in range(2)]
        assert min(rates) > 3.6, rates          # O(mu**4): 4 per halving


@pytest.fixture(scope="module")
def flows():
    out = {}
    for N in (1, 2, 3):
        sl = average(vi.transform(model(), n=1, order=N), N, method="numeric")
        out[N] = (sl, sl.lambdify())
    return out


def test_stationary_errors_shrink_as_theory_says(flows):
    """Stationary points of orders 1-3 against the exact stable orbit as eps -> 0 (beta, q and
    1 - R scaled together at fixed Omega): the arc half-angle after the impact,
    alpha(0+) = atan(Delta/s'+), converges at least as eps**((N+1)/2) and the phase as
    eps**(N/2) (the near-identity terms of order N - 1 included)."""
    scales = [1.0, 0.5, 0.25, 0.125]
    err_a = {N: [] for N in flows}
    err_c = {N: [] for N in flows}
    for e in scales:
        m = model(e)
        orbit = next(o for o in clearance_orbits(m, 1) if o.stable)
        a_exact, c_exact = math.atan(1.0 / orbit.v_plus), -orbit.phase
        for N, (sl, f) in flows.items():
            prm = {s.name: (e * 0.1 if s.name == "r" else m.values[s.name])
                   for s in sl.parameters}
            pv = [prm[s.name] for s in sl.parameters]
            y, ok = newton(lambda y, pv=pv, f=f: f(0.0, y, 1.0, *pv),
                           np.array([a_exact - ALPHA_R, c_exact]))
            assert ok
            x = sl.to_x(y, 1e-12, params=prm) if N > 1 else y
            err_a[N].append(abs(ALPHA_R + x[0] - a_exact))
            err_c[N].append(abs(math.remainder(x[1] - c_exact, 2 * math.pi)))
    for N in flows:
        slope_a = np.polyfit(np.log(scales), np.log(err_a[N]), 1)[0]
        slope_c = np.polyfit(np.log(scales), np.log(err_c[N]), 1)[0]
        assert slope_a > (N + 1) / 2 - 0.1, (N, slope_a, err_a[N])
        assert slope_c > N / 2 - 0.1, (N, slope_c, err_c[N])
    # and the third order is the most accurate at the smallest eps
    assert err_a[3][-1] < 0.25 * err_a[1][-1] and err_c[3][-1] < 0.1 * err_c[1][-1]


def test_stationary_api_orders_2_and_3():
    """``stationary(model, order=N)``: the impact speed |s'-| = s'+/R of the exact stable orbit,
    nearer at orders 2 and 3 than at first order."""
    m = model(0.5)
    orbit = next(o for o in clearance_orbits(m, 1) if o.stable)
    exact = orbit.v_plus / m.values["R"]
    err = {}
    for N in (1, 2, 3):
        st = vi.stationary(m, order=N)
        stable = [s for s in st.solutions if s.stable]
        assert len(stable) == 1, st.message
        err[N] = abs(stable[0].impact_speed - exact)
    assert err[2] < 0.1 * err[1] and err[3] < 0.1 * err[1], err


def test_symmetric_limit_of_the_asymmetric_derivation():
    """The off-centre derivation (stops at -D1, D2 as symbols, alpha_1,2 = alpha +-
    atan(k tan alpha)) with D2 -> D1 afterwards gives the symmetric form's expressions (first
    order), and both jumps equal: the symmetric case is its limit, not a separate theory."""
    pars = [vi.Parameter("beta", 0.02, small=True), vi.Parameter("q", 0.1, small=True),
            vi.Parameter("Omega", W), vi.Parameter("R", 0.9, 0, 1),
            vi.Parameter("D1", 1.0, 0, low_open=True), vi.Parameter("D2", 1.2, 0, low_open=True)]
    eq = "-2*beta*v - s + q*cos(Omega*t)"
    asym = vi.ImpactOscillator.from_strings("a", eq, [("-D1", "lower", "R"), ("D2", "upper", "R")],
                                            pars)
    sym = model()
    a = clearance_standard_form(asym, 1, order=1).standard_form
    b = clearance_standard_form(sym, 1, order=1).standard_form
    assert a.alternating and not b.alternating
    S = {p.symbol.name: p.symbol for p in asym.parameters}
    D = next(p.symbol for p in sym.parameters if p.name == "Delta")
    lim = {S["D1"]: D, S["D2"]: D}

    def same(x, y):
        return sp.simplify(sp.sympify(x).xreplace(lim) - sp.sympify(y)) == 0

    for fa, fb in zip(a.f[0], b.f[0], strict=True):
        assert same(fa, fb)
    for ga, go, gb in zip(a.g[0], a.g_odd[0], b.g[0], strict=True):
        assert same(ga, gb) and same(go, gb)


def test_refusals():
    m = model()
    with pytest.raises(TransformError, match="Delta"):
        vi.transform(m, n=1, small=["beta", "q", "R", "Delta"])
    pars = [vi.Parameter("beta", 0.01, small=True), vi.Parameter("q", 0.05, small=True),
            vi.Parameter("Omega", 1.5), vi.Parameter("R", 0.95)]
    asym = vi.ImpactOscillator.from_strings(
        "asym", "-s - 2*beta*v + q*cos(Omega*t)", [("-1", "lower", "R"), ("2", "upper", "R")],
        pars)
    # stops at -1 and 2 about the equilibrium 0: not refused once centred, but transformed with
    # alternating jumps (the two stops' laws differ); test_classes_gear_rattle checks them
    assert vi.transform(asym.centred(), n=1).standard_form.alternating
    with pytest.raises(vi.errors.VibroImpactError, match="Omega > n|Omega = 0.9"):
        vi.stationary(vi.model("forced-clearance", Omega=0.9), order=2)


def test_cli_average_order_3(capsys):
    assert main(["average", "forced-clearance", "--order", "3"]) == 0
    out = capsys.readouterr().out
    assert "action-angle" in out and "E3[xi] = E3_xi(" in out and "E3[chi]" in out
    assert main(["average", "forced-clearance", "--order", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["resonance_index"] == 1 and data["slow_flow"]["order"] == 2


def test_response_order_2_continues_the_stationary_points():
    """``frequency_response(order=2)`` of the clearance passes through the order-2 stationary
    points of ``stationary`` at each Omega (the same flow, continued in Omega; their accuracy
    against the exact orbits is the test above)."""
    m = model(0.5)
    fr = vi.frequency_response(m, omega=(1.48, 1.52), order=2)
    assert fr.status == "ok" and fr.order == 2
    stable = [b for b in fr.branches if b.stable]
    assert stable
    b = max(stable, key=lambda b: len(b.omega))
    i = int(np.argmin(np.abs(b.omega - W)))
    st = vi.stationary(m.with_params(Omega=float(b.omega[i])), order=2)
    (s,) = [s for s in st.solutions if s.stable]
    assert s.x["A"] == pytest.approx(b.A[i], rel=1e-7)
    assert math.remainder(s.x["chi"] - b.chi[i], 2 * math.pi) == pytest.approx(0, abs=1e-6)


def test_no_forcing_and_per_model_provenance():
    """q = 0: no resonance, said in one line everywhere; a cached form does not carry the
    provenance of the model it was first built for."""
    m0 = vi.model("forced-clearance", q=0.0)
    with pytest.raises(vi.errors.ResponseError, match="averaged forcing .* vanishes"):
        vi.stationary(m0, order=2)
    assert vi.frequency_response(m0, (1.3, 1.6), order=2).status == "non_resonant"
    assert main(["average", "forced-clearance", "--set", "q=0"]) == 1
    tr1 = vi.transform(model(), n=1)
    tr2 = vi.transform(model().with_params(Delta=2.0), n=1)
    assert tr1.provenance.parameters["Delta"] == 1.0 and tr2.provenance.parameters["Delta"] == 2.0
    warn = vi.transform(model(), n=2)           # Omega = 1.5 < n: outside the theory
    assert warn.status == "warning" and "Omega = 1.5 <= n = 2" in warn.message
    with pytest.raises(TransformError, match="order must be an integer in 1..6"):
        clearance_standard_form(model(), 1, order=20)
