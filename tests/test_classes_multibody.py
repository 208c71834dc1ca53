"""Two degrees of freedom with one contact: the impact damper.

References: an independent event-driven solve_ivp run (absolute coordinates, the impact law
written out by hand); the 1-DOF simulator on the same flights (a one-coordinate model); the
closed-form symmetric two-impact motion (simulate/multibody_orbits.py, derived there) and its
multipliers against a finite-difference period map of the simulator.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import solve_ivp

import vibroimpact as vi
from vibroimpact.catalog.multibody import MultibodyOscillator
from vibroimpact.model import Parameter
from vibroimpact.simulate.multibody import simulate_multibody
from vibroimpact.simulate.multibody_orbits import symmetric_orbits

DAMPER = Path(__file__).resolve().parents[1] / "examples" / "impact_damper.toml"


def _reference(m, q0, qd0, t_end):
    """Impact times by solve_ivp: x'' = f cos(W t) - 2 zeta x' - x, y'' = 0, events at
    y - x = +-d/2, then x' += (1 + R) r' mu/(1 + mu), y' -= (1 + R) r'/(1 + mu)."""
    mu, z, f, W, d, R = (m.values[k] for k in ("mu", "zeta", "f", "Omega", "d", "R"))

    def up(t, y):
        return d / 2 - (y[1] - y[0])

    def lo(t, y):
        return y[1] - y[0] + d / 2
    up.terminal = lo.terminal = True
    up.direction = lo.direction = -1
    t, y, out = 0.0, np.array([*q0, *qd0], dtype=float), []
    while True:
        s = solve_ivp(lambda t, y: [y[2], y[3], f * np.cos(W * t) - 2 * z * y[2] - y[0], 0.0],
                      (t, t_end), y, events=[lo, up], rtol=1e-12, atol=1e-12, method="DOP853")
        if s.status == 0:
            return np.array(out)
        k = 0 if s.t_events[0].size else 1
        t, y = s.t_events[k][0], s.y_events[k][0].copy()
        r = y[3] - y[2]
        y[2] += (1 + R) * r * mu / (1 + mu)
        y[3] -= (1 + R) * r / (1 + mu)
        out.append(t)
        t += 1e-12


def test_impact_damper_against_an_independent_reference():
    m = vi.load_model(DAMPER)
    tr = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 25.0)
    ref = _reference(m, [0.0, 0.5], [0.0, 0.0], 25.0)
    assert len(ref) == len(tr.impacts) >= 12
    np.testing.assert_allclose(tr.impacts.t, ref, atol=1e-7)


def test_impact_law_keeps_momentum_and_reverses_the_relative_velocity():
    m = vi.load_model(DAMPER)
    mu, R = m.values["mu"], m.values["R"]
    tr = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 100.0)
    np.testing.assert_allclose(tr.impacts.v_plus, -R * tr.impacts.v_minus, rtol=1e-12)
    # momentum x' + mu y' just after each impact equals the one just before
    before = tr.qd_impact[:, 0] + mu * tr.qd_impact[:, 1]
    r_plus = tr.qd_impact[:, 1] - tr.qd_impact[:, 0]
    np.testing.assert_allclose(r_plus, tr.impacts.v_plus, rtol=1e-12)
    x_minus = tr.qd_impact[:, 0] - (1 + R) * tr.impacts.v_minus * mu / (1 + mu)
    y_minus = tr.qd_impact[:, 1] + (1 + R) * tr.impacts.v_minus / (1 + mu)
    np.testing.assert_allclose(x_minus + mu * y_minus, before, rtol=1e-12, atol=1e-12)
    # never beyond the clearance (records and impacts)
    r = tr.q[:, 1] - tr.q[:, 0]
    assert np.all(np.abs(r) <= m.values["d"] / 2 + 1e-9)


def test_one_coordinate_model_matches_the_one_dof_simulator():
    P = [Parameter("beta", 0.05, 0), Parameter("q", 0.5), Parameter("Omega", 1.5, 0),
         Parameter("R", 0.8, 0, 1, low_open=True), Parameter("Delta", 1.0, 0)]
    one = MultibodyOscillator.from_strings(
        "forced-clearance-1", ["s"], mass=[["1"]], damping=[["2*beta"]], stiffness=[["1"]],
        forcing=["q*cos(Omega*t)"], contact="s", lower="-Delta", upper="Delta", R="R",
        parameters=P, forcing_frequency="Omega")
    a = simulate_multibody(one, [0.0], [1.5], 200.0)
    b = vi.simulate(vi.model("forced-clearance", beta=0.05, q=0.5, Omega=1.5, R=0.8,
                             Delta=1.0), 0.0, 1.5, 200.0, rtol=1e-12)
    assert len(a.impacts) == len(b.impacts) > 50
    np.testing.assert_allclose(a.impacts.t, b.impacts.t, atol=1e-8)
    np.testing.assert_allclose(a.impacts.v_minus, b.impacts.v_minus, atol=1e-8)


@pytest.fixture(scope="module")
def stable_orbit():
    m = vi.load_model(DAMPER).with_params(Omega=1.2, d=6.0)
    orbits = [o for o in symmetric_orbits(m) if o.admissible]
    (o,) = [o for o in orbits if o.stable]
    return m, o


def test_symmetric_motion_is_reproduced_by_the_simulator(stable_orbit):
    m, o = stable_orbit
    W = m.values["Omega"]
    tr = simulate_multibody(m, o.q, o.qd_plus, o.t0 + 40.5 * np.pi / W, t0=o.t0)
    k = np.arange(1, len(tr.impacts) + 1)
    assert len(tr.impacts) == 40
    np.testing.assert_allclose(tr.impacts.t, o.t0 + k * np.pi / W, atol=1e-9)
    np.testing.assert_allclose(np.abs(tr.impacts.v_minus), o.relative_speed, rtol=1e-9)
    assert list(tr.impacts.stop[:4]) == [0, 1, 0, 1]
    # antisymmetric: the state after the lower impact is minus the one after the upper impact
    np.testing.assert_allclose(tr.q_impact[0], -o.q, atol=1e-9)
    np.testing.assert_allclose(tr.qd_impact[0], -o.qd_plus, atol=1e-9)


def _period_map(m, t0, q, qd):
    tr = simulate_multibody(m, q, qd, t0 + 2 * np.pi / m.values["Omega"], t0=t0)
    return np.concatenate([tr.q[-1], tr.qd[-1]])


def test_multipliers_against_a_finite_difference_period_map(stable_orbit):
    # start half-way through a flight (away from the impacts), perturb each state component
    m, o = stable_orbit
    W = m.values["Omega"]
    t_mid = o.t0 + np.pi / (2 * W)
    mid = simulate_multibody(m, o.q, o.qd_plus, t_mid, t0=o.t0)
    x0 = np.concatenate([mid.q[-1], mid.qd[-1]])
    base = _period_map(m, t_mid, x0[:2], x0[2:])
    np.testing.assert_allclose(base, x0, atol=1e-9)   # periodic
    h = 1e-6
    J = np.empty((4, 4))
    for j in range(4):
        dx = np.zeros(4)
        dx[j] = h
        J[:, j] = (_period_map(m, t_mid, *np.split(x0 + dx, 2))
                   - _period_map(m, t_mid, *np.split(x0 - dx, 2))) / (2 * h)
    fd = np.sort(np.abs(np.linalg.eigvals(J)))
    np.testing.assert_allclose(fd, np.sort(np.abs(o.multipliers)), atol=1e-5)


def test_stability_decides_the_fate_of_a_perturbed_start(stable_orbit):
    m, o = stable_orbit
    W = m.values["Omega"]
    tr = simulate_multibody(m, o.q, o.qd_plus + [0.0, 1e-3], o.t0 + 200 * np.pi / W, t0=o.t0)
    np.testing.assert_allclose(np.abs(tr.impacts.v_minus[-5:]), o.relative_speed, rtol=1e-6)
    mm = m.with_params(Omega=1.2, d=3.0)
    (u,) = [x for x in symmetric_orbits(mm) if x.admissible]
    assert not u.stable
    tr = simulate_multibody(mm, u.q, u.qd_plus + [0.0, 1e-6], u.t0 + 60 * np.pi / W, t0=u.t0)
    assert np.max(np.abs(np.abs(tr.impacts.v_minus) - u.relative_speed)) > 1e-2


def test_chatter_ends_in_a_constrained_motion_and_releases():
    # a vertical damper: gravity g pulls the free mass onto the lower stop; weak forcing lets
    # it chatter and ride on the primary, a strong one throws it off again
    P = [Parameter("mu", 0.2, 0), Parameter("g", 1.0), Parameter("f", 1.5), Parameter("W", 2.0),
         Parameter("R", 0.5, 0, 1, low_open=True)]
    m = MultibodyOscillator.from_strings(
        "vertical-damper", ["x", "y"], mass=[["1", "0"], ["0", "mu"]],
        damping=[["0.1", "0"], ["0", "0"]], stiffness=[["1", "0"], ["0", "0"]],
        forcing=["f*cos(W*t) - g", "-mu*g"], contact="y - x", lower="0", upper="1", R="R",
        parameters=P, forcing_frequency="W")
    tr = simulate_multibody(m, [-1.0, -0.9], [0.0, 0.0], 60.0)
    assert tr.status == "done" and tr.counters["stickings"] > 0
    r = tr.q[:, 1] - tr.q[:, 0]
    assert np.all(r >= -1e-9) and np.all(r <= 1 + 1e-9)
    # released after sticking: impacts continue after the first sticking
    first = np.nonzero(tr.impacts.v_plus == 0.0)[0][0]
    assert len(tr.impacts) > first + 1


def test_bad_models_and_states_are_refused(tmp_path):
    with pytest.raises(vi.ModelError, match="symmetric positive definite"):
        MultibodyOscillator.from_strings("x", ["a"], mass=[["-1"]], stiffness=[["1"]],
                                         contact="a", lower="-1", upper="1")
    with pytest.raises(vi.ModelError, match="linear and homogeneous"):
        MultibodyOscillator.from_strings("x", ["a"], mass=[["1"]], stiffness=[["1"]],
                                         contact="a**2", lower="-1", upper="1")
    m = vi.load_model(DAMPER)
    with pytest.raises(vi.SimulationError, match="violates the contact"):
        simulate_multibody(m, [0.0, 2.0], [0.0, 0.0], 1.0)
    with pytest.raises(vi.SimulationError, match="qd0 must be 2"):
        simulate_multibody(m, [0.0, 0.0], [0.0], 1.0)
    bad = tmp_path / "bad.toml"
    bad.write_text(DAMPER.read_text().replace('R = "R"', 'R = "R"\nwall = 1'))
    with pytest.raises(vi.ModelError, match=r"bad.toml: line \d+: key 'contact.wall'"):
        vi.load_model(bad)
    with pytest.raises(vi.TransformError, match="resonance index n"):
        vi.transform(m)


def test_dense_state_is_the_exact_flight():
    m = vi.load_model(DAMPER)
    tr = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 12.0)
    q, qd = tr(tr.t)
    np.testing.assert_allclose(q, tr.q, atol=1e-12)
    # between impacts the free mass flies at constant speed, the primary is the forced
    # oscillator: compare with solve_ivp from the state after the first impact
    t1, t2 = tr.impacts.t[0], tr.impacts.t[1]
    ts = np.linspace(t1, t2, 50)[1:-1]
    mu, z, f, W = (m.values[k] for k in ("mu", "zeta", "f", "Omega"))
    y0 = [*tr.q_impact[0], *tr.qd_impact[0]]
    ref = solve_ivp(lambda t, y: [y[2], y[3], f * np.cos(W * t) - 2 * z * y[2] - y[0], 0.0],
                    (t1, t2), y0, t_eval=ts, rtol=1e-12, atol=1e-12, method="DOP853")
    np.testing.assert_allclose(tr(ts)[0], ref.y[:2].T, atol=1e-9)
    short = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 1.0, record_steps=False)
    with pytest.raises(vi.SimulationError, match="record_steps=False"):
        short(0.5)


def test_energy_is_kept_by_an_elastic_contact_without_damping_and_forcing():
    m = vi.load_model(DAMPER).with_params(zeta=0.0, f=0.0, R=1.0, d=1.0)
    mu = m.values["mu"]
    tr = simulate_multibody(m, [1.0, 0.8], [0.0, 0.3], 300.0)
    assert len(tr.impacts) > 100
    q, qd = tr.q_impact, tr.qd_impact
    energy = q[:, 0] ** 2 / 2 + qd[:, 0] ** 2 / 2 + mu * qd[:, 1] ** 2 / 2
    e0 = 0.5 + 0.0 + mu * 0.3**2 / 2
    np.testing.assert_allclose(energy, e0, rtol=1e-10)


def test_grazing_contacts_are_found():
    # one coordinate, s'' + s = 0 in |s| <= D: the amplitude-D circle touches both stops at
    # zero speed; a hair larger, it must hit them every half period (a dip of 1e-10 deep)
    P = [Parameter("D", 1.0, 0)]
    for amp, hits in ((1.0 - 1e-9, False), (1.0 + 1e-10, True)):
        one = MultibodyOscillator.from_strings("circle", ["s"], mass=[["1"]],
                                               stiffness=[["1"]], contact="s", lower="-D",
                                               upper="D", R="1", parameters=P)
        tr = simulate_multibody(one, [0.0], [amp], 20.0)
        assert (len(tr.impacts) >= 6) == hits


def test_bounds_of_a_run_end_it_with_their_status():
    m = vi.load_model(DAMPER)
    full = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 50.0)
    tr = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 50.0, max_impacts=5)
    assert tr.status == "max_impacts" and len(tr.impacts) == 5
    np.testing.assert_array_equal(tr.impacts.t, full.impacts.t[:5])
    tr = simulate_multibody(m, [0.0, 0.5], [0.0, 0.0], 50.0, max_records=10)
    assert tr.status == "max_records" and len(tr.t) == 11   # the start and 10 records
    assert "record_steps=False" in tr.message
