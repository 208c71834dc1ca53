"""Moving stops: the relative coordinate s - e(t), the bouncing ball's period-n orbits.

References: the moving frame is checked symbolically (F(u + e, u' + e', t) - e'') and against an
independent event-driven solve_ivp run in the absolute frame; the bouncing ball's period-n
orbits, their existence and stability are derived below in closed form (Holmes 1982) and matched
by the simulator; the averaged stationary motion of an oscillator at a moving stop is checked
against long simulations (fitted error orders 1 and 2 in eps).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import vibroimpact as vi
from vibroimpact.analysis import fit_order
from vibroimpact.analysis.measure import simulate_to_stationarity
from vibroimpact.model import ImpactOscillator, Parameter, Stop, s_sym, t_sym, v_sym

EX = Path(__file__).resolve().parents[1] / "examples"
BALL = EX / "bouncing_ball.toml"
WALL = EX / "moving_stop.toml"


def test_moving_frame_is_derived_symbolically():
    m = vi.load_model(WALL)
    sy = m.symbols
    e = sy["a"] * sp.cos(sy["Omega"] * t_sym)
    assert sp.simplify(m.origin - e) == 0
    F = -2 * sy["beta"] * v_sym - s_sym
    ref = F.subs({s_sym: s_sym + e, v_sym: v_sym + sp.diff(e, t_sym)}) - sp.diff(e, t_sym, 2)
    assert sp.simplify(m.F - ref) == 0
    assert m.stops[0].position == -sy["Delta"] and m.stops[0].side == "lower"


def test_stops_moving_differently_and_rough_motions_are_refused():
    P = [Parameter("a", 0.1), Parameter("Omega", 1.0, 0, low_open=True), Parameter("R", 0.9)]
    with pytest.raises(vi.ModelError, match="all stops to move together"):
        ImpactOscillator.from_strings("x", "-s", [("-1 + a*sin(Omega*t)", "lower", "R"),
                                                  ("1", "upper", "R")], P)
    with pytest.raises(vi.ModelError, match="not twice differentiable"):
        ImpactOscillator.from_strings("x", "-s", [("-1 + a*Abs(sin(Omega*t))", "lower", "R")], P)
    # a stop in t given directly to the constructor is pointed to with_moving_stops
    with pytest.raises(vi.ModelError, match="with_moving_stops"):
        ImpactOscillator("x", -s_sym, (Stop(sp.sin(t_sym), "lower", 1),), ())
    for stops in ([], ["-1 + a*sin(Omega*t)"]):
        with pytest.raises(vi.ModelError, match="non-empty sequence of Stop"):
            ImpactOscillator.with_moving_stops("x", -s_sym, stops, P)


def _absolute_reference(g, a, W, R, s0, v0, t_end):
    """Impact times of the ball in the absolute frame: solve_ivp between impacts, the event
    s = a sin(W t), the law s'+ - e' = -R (s'- - e')."""
    t, y, out = 0.0, np.array([s0, v0]), []

    def ev(t, y):
        return y[0] - a * np.sin(W * t)
    ev.terminal, ev.direction = True, -1
    while t < t_end:
        sol = solve_ivp(lambda t, y: [y[1], -g], (t + 1e-9, t_end), y, events=ev, rtol=1e-12,
                        atol=1e-12)
        if not sol.t_events[0].size:
            break
        t = sol.t_events[0][0]
        s, v = sol.y_events[0][0]
        w = a * W * np.cos(W * t)
        y = np.array([s, w - R * (v - w)])
        out.append(t)
    return np.array(out)


def test_relative_simulation_matches_the_absolute_frame():
    m = vi.load_model(BALL).with_params(a=0.45)
    g, a, W, R = (m.values[k] for k in ("g", "a", "Omega", "R"))
    tr = vi.simulate(m, 0.0, 2.5, 80.0)   # u0 = 0 at t = 0: on the table, leaving it
    ref = _absolute_reference(g, a, W, R, 0.0, 2.5 + a * W, 80.0)
    n = min(len(ref), len(tr.impacts))
    assert n >= 8
    np.testing.assert_allclose(tr.impacts.t[:n], ref[:n], atol=1e-7)


# ----------------------------------------------------------------------------- bouncing ball
def ball_orbit(g, W, R, a, n, branch=+1):
    """Period-n orbit: impacts every n T (T = 2 pi/W) at table phase theta, absolute
    post-impact speed V = g n T/2 (the flight returns to the same table height), so
    V - w = -R (-V - w) with w = a W cos(theta) gives a W^2 cos(theta) = (1 - R) pi g n/(1 + R).
    Exists for a >= a_n = (1 - R) pi g n/((1 + R) W^2) (and while the flight clears the table)."""
    a_n = (1 - R) * np.pi * g * n / ((1 + R) * W**2)
    theta = branch * np.arccos(a_n / a)
    return theta, g * n * np.pi / W, a_n


def ball_trace(g, W, R, a, theta):
    """Trace of the linearized impact map at the orbit, derived by implicit differentiation of
    the next-impact condition: tr J = 1 + R^2 - (1 + R)^2 a W^2 sin(theta)/g; det J = R^2."""
    t, V, tau, A, Om, gg, RR = sp.symbols("t V tau a Omega g R", real=True)
    G = V * tau - gg * tau**2 / 2 - A * sp.sin(Om * (t + tau)) + A * sp.sin(Om * t)
    w = A * Om * sp.cos(Om * (t + tau))
    Vp = -RR * (V - gg * tau - w) + w
    dtau = {x: -sp.diff(G, x) / sp.diff(G, tau) for x in (t, V)}
    J = sp.Matrix([[sp.diff(t + tau, x) + dtau[x] for x in (t, V)],
                   [sp.diff(Vp, x) + sp.diff(Vp, tau) * dtau[x] for x in (t, V)]])
    n = 1
    sub = {gg: g, Om: W, RR: R, A: a, t: theta / W, V: g * n * np.pi / W, tau: 2 * np.pi * n / W}
    Jn = np.array(J.subs(sub).evalf(), dtype=float)
    return np.trace(Jn), np.linalg.det(Jn)


def test_stability_trace_closed_form():
    g, W, R, a = 1.0, 1.0, 0.8, 0.5
    for branch in (+1, -1):
        th, _, _ = ball_orbit(g, W, R, a, 1, branch)
        tr, det = ball_trace(g, W, R, a, th)
        assert det == pytest.approx(R**2, rel=1e-12)
        assert tr == pytest.approx(1 + R**2 - (1 + R) ** 2 * a * W**2 * np.sin(th) / g,
                                   rel=1e-12)


def _impacts_from_orbit(m, n, theta, V, periods, du=0.0):
    """Simulate from just after an impact of the orbit (u = 0, u' = V - w, table phase theta)."""
    a, W = m.values["a"], m.values["Omega"]
    t0 = theta / W
    tr = vi.simulate(m, 0.0, V - a * W * np.cos(theta) + du, t0 + periods * 2 * np.pi * n / W,
                     t0=t0)
    return tr, t0


@pytest.mark.parametrize("n", [1, 2])
def test_period_n_orbit_is_reproduced_by_the_simulator(n):
    g, W, R = 1.0, 1.0, 0.8
    a = 1.15 * ball_orbit(g, W, R, 1.0, n)[2]     # inside the existence and stable range
    m = vi.load_model(BALL).with_params(a=a)
    th, V, _ = ball_orbit(g, W, R, a, n)
    tr, t0 = _impacts_from_orbit(m, n, th, V, 20)
    T = 2 * np.pi / W
    k = np.arange(1, len(tr.impacts) + 1)
    assert len(tr.impacts) >= 19
    np.testing.assert_allclose(tr.impacts.t, t0 + k * n * T, atol=1e-7)
    # absolute post-impact speed g n T/2
    _, v_abs = m.absolute(tr.impacts.t, 0.0 * k, tr.impacts.v_plus)
    np.testing.assert_allclose(v_abs, g * n * T / 2, atol=1e-7)


def _gap(g, W, R, a, n, branch):
    """Smallest height of the ball above the table over the orbit's flight, relative to
    tau (n T - tau): V tau - g tau^2/2 - a (sin(theta + W tau) - sin theta) vanishes at both
    ends of the flight; a negative value means the table meets the ball in between."""
    T = 2 * np.pi * n / W
    tau = np.linspace(1e-4 * T, T * (1 - 1e-5), 100001)
    th, V, _ = ball_orbit(g, W, R, a, n, branch)
    return np.min((V * tau - g * tau**2 / 2 - a * (np.sin(th + W * tau) - np.sin(th)))
                  / (tau * (T - tau)))


def test_existence_range_of_the_period_one_orbits():
    g, W, R = 1.0, 1.0, 0.8
    _, V, a1 = ball_orbit(g, W, R, 1.0, 1)
    a_pd = np.hypot(a1, 2 * g * (1 + R**2) / ((1 + R) ** 2 * W**2))  # tr J = -(1 + R^2)
    # the root with sin(theta) > 0 clears the table at every amplitude; the other root's flight
    # is cut by the rising table above a_graze
    assert min(_gap(g, W, R, a, 1, +1) for a in (1.001 * a1, a_pd, 10 * a_pd)) > 0
    a_gr = brentq(lambda a: _gap(g, W, R, a, 1, -1), 1.001 * a1, 50 * a1)
    assert a_pd < a_gr
    m = vi.load_model(BALL)
    for a, clear in ((0.98 * a_gr, True), (1.02 * a_gr, False)):
        th, V, _ = ball_orbit(g, W, R, a, 1, branch=-1)
        tr, t0 = _impacts_from_orbit(m.with_params(a=a), 1, th, V, 1.2)
        assert bool(abs(tr.impacts.t[0] - t0 - 2 * np.pi / W) < 1e-7) == clear
    # stable below the period doubling, not above it (perturbed start)
    for a, stable in ((0.9 * a_pd, True), (1.1 * a_pd, False)):
        th, V, _ = ball_orbit(g, W, R, a, 1)
        tr, t0 = _impacts_from_orbit(m.with_params(a=a), 1, th, V, 80, du=1e-3)
        dt = np.diff(tr.impacts.t[-10:])
        assert bool(np.max(np.abs(dt - 2 * np.pi / W)) < 1e-5) == stable
    # the other root (sin theta < 0) has a real multiplier > 1: unstable
    th, V, _ = ball_orbit(g, W, R, 0.9 * a_pd, 1, branch=-1)
    tr, t0 = _impacts_from_orbit(m.with_params(a=0.9 * a_pd), 1, th, V, 40, du=1e-6)
    assert np.max(np.abs(np.diff(tr.impacts.t) - 2 * np.pi / W)) > 1e-2
    # below a_1 no phase solves the impact condition (|cos theta| <= 1 fails)
    with np.errstate(invalid="ignore"):
        assert np.isnan(ball_orbit(g, W, R, 0.99 * a1, 1)[0])


def test_ballistic_flight_takes_the_ballistic_chain():
    tr = vi.transform(vi.load_model(BALL), n=1)
    assert tr.chain == ("unfold-lower", "ballistic", "slow-phase")
    assert tr.status == "warning" and "not small" in tr.message   # a Omega^2/g = 0.4
    # stationary() of a ballistic model: its period-n motions (tests/test_classes_ballistic.py)
    st = vi.stationary(vi.load_model(BALL), n=1, order=2)
    assert type(st).__name__ == "BallisticStationary"


def test_cli_average_of_the_ball(capsys):
    import json

    from vibroimpact.cli import main

    assert main(["average", str(BALL), "--order", "2", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["chain"] == ["unfold-lower", "ballistic", "slow-phase"]
    assert d["resonance_index"] == 1 and d["slow_phase"] == "chi = 2*phi - Omega*t"
    assert len(d["slow_flow"]["E"]) == 2


# ------------------------------------------------------------------- oscillator, moving stop
@pytest.mark.slow
def test_moving_stop_stationary_motion_error_orders():
    _moving_stop_errors((0.04, 0.02, 0.01, 0.005), (1, 2))


def test_moving_stop_stationary_motion_first_order_error():
    _moving_stop_errors((0.02, 0.01, 0.005), (1,))


def _moving_stop_errors(eps, orders):
    # all small parameters scaled with eps, detuning 2 - Omega = 4 eps: the stationary impact
    # speed is O(1); first order O(eps), second order O(eps^2) against simulation
    m = vi.load_model(WALL)
    err = {1: [], 2: []}
    for e in eps:
        mm = m.with_params(beta=e, a=e / 2, Delta=e, R=1 - 2 * e, Omega=2 - 4 * e)
        for order in orders:
            st = vi.stationary(mm, n=2, order=order)
            speed = max(s.impact_speed for s in st.solutions if s.stable)
            _, me = simulate_to_stationarity(mm, -mm.values["Delta"], speed, t_chunk=10 / e,
                                             t_max=30 / e, window=40)
            assert me.stationary
            err[order].append(abs(speed - me.impact_speed))
    assert 0.85 < fit_order(eps, err[1]) < 1.2, err
    if 2 in orders:
        assert 1.8 < fit_order(eps, err[2]) < 2.3, err


def test_model_file_with_stops_moving_differently_names_the_key(tmp_path):
    text = WALL.read_text().replace('R = "R"', 'R = "R"\n\n[[stops]]\nposition = "1"\n'
                                    'side = "upper"\nR = "R"', 1)
    p = tmp_path / "two.toml"
    p.write_text(text)
    with pytest.raises(vi.ModelError, match=r"two.toml: line \d+: key 'stops'.*move together"):
        vi.load_model(p)
