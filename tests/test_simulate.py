"""The simulator against independent truths: closed forms, the exact elastic solution (Eq. 2),
a bouncing ball's chatter sum, scipy's solve_ivp, and invariants (energy at R = 1, no
penetration, grazing impacts found)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

import vibroimpact as vi
from vibroimpact.model import ImpactOscillator, Parameter, Stop, s_sym, t_sym, v_sym

# P1 of the benchmark: s'' + 0.02 s' + s = 0 for s > -0.01, R = 0.99, (s0, v0) = (0.5, 0.5)
P1 = dict(beta=0.01, R=0.99, Delta=0.01)


def damped_free(s0, v0, beta, t):
    """Closed form of s'' + 2 beta s' + s = 0 (under-damped), written independently here."""
    wd = math.sqrt(1 - beta**2)
    e = np.exp(-beta * t)
    s = e * (s0 * np.cos(wd * t) + (v0 + beta * s0) / wd * np.sin(wd * t))
    v = e * (v0 * np.cos(wd * t) - (s0 + beta * v0) / wd * np.sin(wd * t))
    return s, v


@pytest.mark.parametrize("method", ["stitch", "dopri5"])
def test_flight_matches_closed_form_damped_oscillator(method):
    # stop far away: no impact, the motion is the closed-form damped oscillator
    m = vi.model("oscillator-stop", beta=0.05, R=0.9, Delta=10.0)
    tr = vi.simulate(m, 0.3, -0.7, 40.0, method=method, rtol=1e-10)
    assert len(tr.impacts) == 0 and tr.status == "done"
    tq = np.linspace(0, 40, 2001)
    s, v = tr(tq)
    se, ve = damped_free(0.3, -0.7, 0.05, tq)
    tol = 1e-12 if method == "stitch" else 1e-7  # dopri5: global error ~ rtol x t
    assert np.max(np.abs(s - se)) < tol and np.max(np.abs(v - ve)) < tol


@pytest.mark.parametrize("method", ["stitch", "dopri5"])
def test_elastic_folded_sine_eq2(method):
    # Eq. (2): s'' + s = 0 for s > 0, R = 1 -> s = A |sin(t + theta)|; impacts at j*pi - theta
    A, theta = 0.8, 0.3
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    tr = vi.simulate(m, A * math.sin(theta), A * math.cos(theta), 60.0, method=method)
    tq = np.linspace(0, 60, 5001)
    s, v = tr(tq)
    assert np.max(np.abs(s - A * np.abs(np.sin(tq + theta)))) < 1e-8
    j = np.arange(1, len(tr.impacts) + 1)
    assert len(tr.impacts) == int((60 + theta) // math.pi)
    assert np.max(np.abs(tr.impacts.t - (j * math.pi - theta))) < 1e-8
    assert np.allclose(tr.impacts.v_minus, -A, atol=1e-8)
    assert np.allclose(tr.impacts.v_plus, A, atol=1e-8)


def test_stitching_against_independent_high_accuracy_solve_ivp():
    # an independent reference: scipy DOP853 at rtol 1e-13 with its own event handling
    m = vi.model("oscillator-stop", **P1)
    ex = vi.simulate(m, 0.5, 0.5, 200.0, method="stitch")
    ref = vi.simulate(m, 0.5, 0.5, 200.0, method="scipy", scipy_method="DOP853", rtol=1e-13,
                      atol=1e-13)
    assert len(ex.impacts) == len(ref.impacts) == 61  # P1 on [0, 200]
    assert np.max(np.abs(ex.impacts.t - ref.impacts.t)) < 1e-8


def test_p1_near_grazing_impacts_found_at_loose_tolerance():
    # P1 to t = 320: 89 impacts until t ~ 317, the last ones near grazing; every scipy method
    # misses the last one at rtol 1e-6, the dopri5 kernel must not.
    m = vi.model("oscillator-stop", **P1)
    ex = vi.simulate(m, 0.5, 0.5, 320.0, method="stitch")
    assert len(ex.impacts) == 89
    for method in ("dopri5", "dop853"):
        for rtol in (1e-6, 1e-8, 1e-10):
            tr = vi.simulate(m, 0.5, 0.5, 320.0, method=method, rtol=rtol)
            assert len(tr.impacts) == 89, (method, rtol)
    sc = vi.simulate(m, 0.5, 0.5, 320.0, method="scipy", rtol=1e-6)
    assert len(sc.impacts) < 89  # documents the baseline's miss (not a property we rely on)


@pytest.mark.parametrize("method, rtols", [("dopri5", (1e-7, 1e-9, 1e-11)),
                                           ("dop853", (1e-9, 1e-11, 1e-13))])
def test_integrators_converge_to_stitching(method, rtols):
    m = vi.model("oscillator-stop", **P1)
    ex = vi.simulate(m, 0.5, 0.5, 200.0, method="stitch")
    errs = []
    for rtol in rtols:
        tr = vi.simulate(m, 0.5, 0.5, 200.0, method=method, rtol=rtol)
        errs.append(np.max(np.abs(tr.impacts.t - ex.impacts.t)))
    # global error proportional to the tolerance: two decades per two decades of rtol
    assert errs[0] / errs[1] > 30 and errs[1] / errs[2] > 30


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
def test_numba_and_scipy_agree_on_friction_stop(method):
    # P2 of the benchmark, shortened; scipy DOP853 at a tight tolerance is the independent check
    m = vi.model("friction-stop")
    a = vi.simulate(m, 0.0, 0.1, 400.0, method=method, rtol=1e-11)
    b = vi.simulate(m, 0.0, 0.1, 400.0, method="scipy", scipy_method="DOP853", rtol=1e-12,
                    atol=1e-12)
    assert len(a.impacts) == len(b.impacts) > 50
    assert np.max(np.abs(a.impacts.t - b.impacts.t)) < 1e-6
    assert np.max(np.abs(a.impacts.v_minus - b.impacts.v_minus)) < 1e-7


@pytest.mark.slow
@pytest.mark.ci
def test_p2_impact_count():
    # P2 of the benchmark: 913 impacts on [0, 3000]
    tr = vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 3000.0)
    assert tr.method == "dop853" and len(tr.impacts) == 913 and tr.status == "done"
    assert len(vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 3000.0, method="dopri5",
                           rtol=1e-6).impacts) == 913


@pytest.mark.slow
@pytest.mark.ci
def test_energy_kept_at_R1_over_1e5_impacts_nonlinear_dop853():
    # s'' = -s - s^3/10 above a stop at -0.01, R = 1: E = v^2/2 + s^2/2 + s^4/40 is invariant.
    # No closed form: the dop853 integrator at its tightest tolerance (dopri5 drifts ~1e-7 here)
    m = ImpactOscillator("duffing-stop", -s_sym - s_sym**3 / 10, (Stop(-0.01, "lower", 1),))
    tr = vi.simulate(m, 0.5, 0.5, 1.01e5 * math.pi, method="dop853", rtol=1e-14)
    assert len(tr.impacts) >= 100_000
    E = 0.5 * tr.v**2 + 0.5 * tr.s**2 + tr.s**4 / 40
    assert np.max(np.abs(E / E[0] - 1)) < 1e-9


@pytest.mark.slow
@pytest.mark.ci
def test_energy_kept_at_R1_over_1e5_impacts():
    # beta = 0, R = 1: E = (s^2 + v^2)/2 is invariant; the default method (exact stitching)
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.01)
    tr = vi.simulate(m, 0.5, 0.5, 1.01e5 * math.pi)
    assert tr.method == "stitch" and len(tr.impacts) >= 100_000
    E = 0.5 * (tr.s**2 + tr.v**2)
    assert np.max(np.abs(E / E[0] - 1)) < 1e-9


def test_bouncing_ball_chatter_accumulates_in_closed_form():
    # s'' = -1 above a floor, R = 0.8, dropped from s = 1: first impact at t1 = sqrt(2), speed
    # sqrt(2); the flights sum to t_inf = t1 + 2 R sqrt(2) / (1 - R) (geometric series)
    ball = ImpactOscillator("ball", sp.Integer(-1), (Stop(0, "lower", 0.8),))
    t_inf = math.sqrt(2) + 2 * 0.8 * math.sqrt(2) / 0.2
    for method in ("stitch", "dopri5", "dop853"):
        tr = vi.simulate(ball, 1.0, 0.0, 20.0, method=method)
        assert tr.status == "sticking"
        assert tr.sticking[0][0] == pytest.approx(t_inf, rel=1e-9)
        assert tr.sticking[0][1] == 20.0
        assert len(tr.impacts) < 200
        s, v = tr(np.linspace(t_inf + 1e-9, 20, 50))
        assert np.all(s == 0.0) and np.all(v == 0.0)


def test_sticking_released_when_contact_force_changes_sign():
    # s'' = -1 + 2 sin t, starting at rest on the floor: the force presses it down until
    # sin t = 1/2, i.e. t = pi/6, when it lifts off
    m = ImpactOscillator("forced-ball", -1 + 2 * sp.sin(t_sym), (Stop(0, "lower", 0.5),))
    tr = vi.simulate(m, 0.0, 0.0, 20.0)
    assert tr.status == "done"
    assert tr.sticking[0][0] == 0.0
    assert tr.sticking[0][1] == pytest.approx(math.pi / 6, abs=1e-12)
    s, _ = tr(np.linspace(0, 20, 20001))
    assert s.min() >= -1e-12


def test_slip_limit_ends_friction_simulation():
    m = vi.model("friction-stop", v_b=0.3)
    tr = vi.simulate(m, 0.0, 0.1, 3000.0)
    assert tr.status == "slip_limit"
    assert "v_b" in tr.message and tr.v[-1] == pytest.approx(0.3, abs=1e-9)
    assert tr.t[-1] < 3000.0


def test_initial_state_on_stop_moving_into_it_is_an_impact():
    m = vi.model("oscillator-stop", beta=0.0, R=0.5, Delta=0.1)
    tr = vi.simulate(m, -0.1, -1.0, 1.0)
    assert tr.impacts.t[0] == 0.0 and tr.impacts.v_plus[0] == pytest.approx(0.5)


@pytest.mark.parametrize("bad, match", [
    (dict(R=1.5), r"R = 1\.5 is outside the valid range \(0, 1\]"),
    (dict(R=0.0), r"R = 0 is outside the valid range \(0, 1\]"),
    (dict(beta=-0.1), r"beta = -0\.1 is outside the valid range \[0, inf\)"),
    (dict(gamma=1.0), r"no parameter 'gamma'"),
    (dict(beta=float("nan")), r"beta = nan is not finite"),
])
def test_bad_parameters(bad, match):
    with pytest.raises(vi.ModelError, match=match):
        vi.model("oscillator-stop", **bad)


def test_unknown_model():
    with pytest.raises(vi.ModelError, match="unknown model 'nope'.*oscillator-stop"):
        vi.model("nope")


@pytest.mark.parametrize("args, kwargs, match", [
    ((-0.5, 0.0, 10.0), {}, r"s0 = -0\.5 violates stop 0.*s >= -0\.01"),
    ((0.5, 0.0, 0.0), {}, r"t_end = 0 must be greater than t0 = 0"),
    ((0.5, 0.0, -1.0), {}, r"t_end = -1 must be greater"),
    ((float("inf"), 0.0, 1.0), {}, r"s0 = inf is not finite"),
    ((0.5, float("nan"), 1.0), {}, r"v0 = nan is not finite"),
    ((0.5, 0.0, 1.0), {"rtol": 0.5}, r"rtol = 0\.5 is outside"),
    ((0.5, 0.0, 1.0), {"method": "euler"}, r"method = 'euler' is not one of"),
])
def test_bad_simulation_input(args, kwargs, match):
    m = vi.model("oscillator-stop", **P1)
    with pytest.raises(vi.SimulationError, match=match):
        vi.simulate(m, *args, **kwargs)


def test_stitch_refused_for_nonlinear_flights():
    with pytest.raises(vi.SimulationError, match="method 'stitch' needs flights linear"):
        vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 10.0, method="stitch")


def test_auto_chooses_stitching_for_linear_models():
    assert vi.simulate(vi.model("oscillator-stop"), 0.5, 0.0, 5.0).method == "stitch"
    assert vi.simulate(vi.model("mass-clearance"), 0.0, 1.0, 5.0).method == "stitch"
    lin = vi.model("friction-clearance", h2=0.0, h3=0.0)
    assert vi.simulate(lin, 0.0, 1.0, 5.0).method == "stitch"
    assert vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 5.0).method == "dop853"
    assert vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 5.0, rtol=1e-6).method == "dopri5"


def test_mass_clearance_exact():
    # free flight between stops at -1, 1, R = 0.9, from 0 moving right with speed 1: impact k
    # (k = 0, 1, ...) arrives with speed 0.9^k and the flight after it lasts 2 / 0.9^(k+1)
    tr = vi.simulate(vi.model("mass-clearance", R=0.9, Delta=1.0), 0.0, 1.0, 100.0)
    speeds = 0.9 ** np.arange(len(tr.impacts))
    times = 1.0 + np.concatenate([[0.0], np.cumsum(2.0 / (0.9 * speeds[:-1]))])
    assert np.allclose(tr.impacts.t, times, rtol=0, atol=1e-12)
    assert np.allclose(np.abs(tr.impacts.v_minus), speeds, rtol=1e-14)
    for method in ("dopri5", "scipy"):
        tr2 = vi.simulate(vi.model("mass-clearance", R=0.9, Delta=1.0), 0.0, 1.0, 100.0,
                          method=method)
        assert np.allclose(tr2.impacts.t, times, atol=1e-8)


def test_trajectory_exports(tmp_path):
    tr = vi.simulate(vi.model("oscillator-stop", **P1), 0.5, 0.5, 30.0, method="dopri5")
    df = tr.to_frame()
    assert list(df.columns) == ["t", "s", "v", "a", "impact", "stop"]
    assert (df["impact"] == 1).sum() == len(tr.impacts) == (df["impact"] == 2).sum()
    path = tmp_path / "traj.csv"
    tr.to_csv(path)
    data = np.loadtxt(path, delimiter=",", skiprows=2)
    assert data.shape == (len(tr.t), 6)
    assert tr.counters["impacts"] == len(tr.impacts) and tr.counters["steps"] > 0
    assert tr.provenance.model == "oscillator-stop"
    assert tr.provenance.parameters == P1
    assert tr.to_dict()["status"] == "done"
    ax = tr.plot()
    assert ax.get_xlabel() == "time t"


def test_dense_output_at_impacts_is_right_continuous():
    tr = vi.simulate(vi.model("oscillator-stop", **P1), 0.5, 0.5, 30.0, method="dopri5")
    s, v = tr(tr.impacts.t)
    assert np.allclose(v, tr.impacts.v_plus) and np.allclose(s, -0.01)


def test_user_model_with_cubic_stiffness_and_two_backends():
    k3 = Parameter("k3", 0.1)
    m = ImpactOscillator("duffing-stop", -s_sym - k3.symbol * s_sym**3 - 0.02 * v_sym,
                         (Stop(-0.05, "lower", 0.95),), (k3,))
    a = vi.simulate(m, 0.5, 0.0, 100.0, rtol=1e-11)
    b = vi.simulate(m, 0.5, 0.0, 100.0, method="scipy", scipy_method="DOP853", rtol=1e-12,
                    atol=1e-12)
    assert len(a.impacts) == len(b.impacts) > 10
    assert np.max(np.abs(a.impacts.t - b.impacts.t)) < 1e-7


# ---------------------------------------------------------------- properties (hypothesis)
@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(beta=st.floats(0.0, 0.1), R=st.floats(0.5, 1.0), Delta=st.floats(-0.2, 0.3),
       A=st.floats(0.05, 2.0), th=st.floats(0, 2 * math.pi))
def test_no_sample_beyond_the_stop(beta, R, Delta, A, th):
    m = vi.model("oscillator-stop", beta=beta, R=R, Delta=Delta)
    s0 = max(A * math.sin(th), -Delta)
    tr = vi.simulate(m, s0, A * math.cos(th), 30.0, method="dopri5", rtol=1e-8)
    s, _ = tr(np.linspace(0, tr.t[-1], 3001))
    assert np.all(tr.s >= -Delta - 1e-12)
    assert s.min() >= -Delta - 1e-7


@settings(max_examples=60, deadline=None)
@given(A=st.floats(0.05, 1.0), factor=st.floats(0.0, 1.0), rtol=st.sampled_from([1e-6, 1e-8]),
       method=st.sampled_from(["dopri5", "dop853"]))
@example(A=0.05, factor=0.0, rtol=1e-6, method="dopri5")
@example(A=1.0, factor=0.0, rtol=1e-6, method="dop853")
def test_grazing_impacts_are_found(A, factor, rtol, method):
    # s'' + s = 0 from (0, A): s = A sin t reaches -A at t = 3 pi / 2; a stop at -Delta with
    # Delta = A - d is hit (barely) at t = pi + asin(Delta / A). The penetration d ranges
    # from 3 times the integrator's local tolerance (rtol A + atol, atol = rtol; near 1 times
    # the grazing is not determined by the numerical solution itself) up to 1e-2 A,
    # log-uniformly; factor = 0 (the shallowest) is always among the examples.
    d_min, d_max = 3 * (rtol * A + rtol), 1e-2 * A
    d = d_min * (d_max / d_min) ** factor
    Delta = A - d
    m = vi.model("oscillator-stop", beta=0.0, R=0.9, Delta=Delta)
    tr = vi.simulate(m, 0.0, A, 6.0, method=method, rtol=rtol)
    assert len(tr.impacts) >= 1
    t_exact = math.pi + math.asin(Delta / A)
    # the impact time of a grazing contact is ill-conditioned: dt ~ ds / |v-|
    v_exact = A * math.cos(t_exact)
    assert abs(tr.impacts.t[0] - t_exact) < 30 * rtol * (A + 1) / abs(v_exact)


def test_kernels_are_cached_on_disk_for_a_new_process(tmp_path):
    import os
    import subprocess
    import sys

    code = ("import vibroimpact as vi\n"
            "from vibroimpact.simulate._backends import kernels\n"
            "m = vi.model('friction-stop')\n"
            "vi.simulate(m, 0.0, 0.1, 5.0)\n"
            "used = kernels(m, 8).dispatchers()\n"  # auto at rtol 1e-10: dop853
            "print(min(sum(d.stats.cache_hits.values()) for d in used))\n")
    env = dict(os.environ, VIBROIMPACT_CACHE_DIR=str(tmp_path))
    out = [subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True).stdout.split()[-1] for _ in range(2)]
    assert out[0] == "0" and int(out[1]) >= 1
    assert list((tmp_path / "models").glob("vi_*.py"))


def test_slip_limit_in_exact_stitching_matches_the_integrators():
    # friction-clearance with h2 = h3 = 0 is linear: auto stitches it, and the slip limit
    # s' = v_b must end the run there too (the time agrees with both integrators)
    m = vi.model("friction-clearance", Delta=1.0, v_b=1.2, h1=-0.05, h2=0.0, h3=0.0, R=0.95)
    runs = {meth: vi.simulate(m, 0.0, 1.15, 50.0, method=meth, rtol=1e-12)
            for meth in ("auto", "dopri5", "dop853")}
    assert runs["auto"].method == "stitch"
    for tr in runs.values():
        assert tr.status == "slip_limit" and tr.v[-1] == pytest.approx(1.2, abs=1e-12)
        assert tr.t[-1] == pytest.approx(runs["auto"].t[-1], abs=1e-9)


@pytest.mark.parametrize("method, rtol, tol", [("dopri5", 1e-10, 1e-7), ("dop853", 1e-12, 1e-10)])
def test_dense_output_has_the_accuracy_of_the_steps(method, rtol, tol):
    # traj(t) between records uses the integrator's own interpolant (order 4 / 7), compared with
    # the exact stitched solution away from the impacts (where a timing error of dt gives an
    # O(1) velocity difference)
    m = vi.model("oscillator-stop", **P1)
    ex = vi.simulate(m, 0.5, 0.5, 100.0, method="stitch")
    tr = vi.simulate(m, 0.5, 0.5, 100.0, method=method, rtol=rtol)
    tq = np.linspace(0, 99.9, 20001)
    away = np.min(np.abs(tq[:, None] - ex.impacts.t[None, :]), axis=1) > 1e-3
    (s, v), (se, ve) = tr(tq), ex(tq)
    assert np.max(np.abs(s - se)[away]) < tol and np.max(np.abs(v - ve)[away]) < tol


@pytest.mark.parametrize("method", ["stitch", "dopri5", "dop853"])
def test_at_rest_in_the_equilibrium_on_the_stop_nothing_happens(method):
    # Delta = 0, (s0, v0) = (0, 0): the mass rests where the spring is relaxed, touching the
    # stop with zero contact force: no motion, no impacts (found by review: stitching used to
    # report phantom impacts with v- = -0 every pi/2)
    tr = vi.simulate(vi.model("oscillator-stop", Delta=0.0), 0.0, 0.0, 10.0, method=method)
    assert len(tr.impacts) == 0 and tr.status == "done"
    s, v = tr(np.linspace(0, 10, 11))
    assert np.all(s == 0.0) and np.all(v == 0.0)
