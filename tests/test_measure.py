"""Measurement of simulated motions against independent truths: the free mass in a clearance
(exact geometric decay of the impact speed, flight times 2 Delta / v), the elastic oscillator
with a stop at its equilibrium (Eq. 2: s = A |sin(t + theta)|), and the friction oscillator of
Fig. 9 against the first-order stationary amplitude (Eq. 38/40) and frequency (Eq. 42)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vibroimpact as vi
from vibroimpact.analysis import Measurement, measure, simulate_to_stationarity


# --------------------------------------------------------------------------- mass in a clearance
def clearance_impacts(v0, R, Delta, n):
    """Closed form for s'' = 0 in |s| <= Delta from (0, v0): impact k (0-based) at speed
    v0 R^k; the first after Delta / v0, then flights of 2 Delta / (v0 R^k), k = 1, 2, ..."""
    k = np.arange(n)
    speed = v0 * R**k
    t = Delta / v0 + np.concatenate([[0.0], np.cumsum(2 * Delta / speed[1:])])
    return t, speed


def test_mass_clearance_elastic_constant_speed_and_frequency():
    # R = 1: every impact at the initial speed, flight 2 Delta / v, so omega = pi v / (2 Delta)
    v0, Delta = 0.7, 0.5
    m = vi.model("mass-clearance", R=1.0, Delta=Delta)
    tr = vi.simulate(m, 0.0, v0, 100.0)
    me = measure(tr, window=40)
    assert me.status == "stationary" and me.stationary
    assert me.n_impacts == 40
    assert me.impact_speed == pytest.approx(v0, rel=1e-13)
    assert me.frequency == pytest.approx(math.pi * v0 / (2 * Delta), rel=1e-12)
    assert abs(me.drift) < 1e-13
    # the distance from the nearer stop is largest at the centre: half the clearance
    assert me.peak_distance == pytest.approx(Delta, rel=1e-12)


def test_mass_clearance_geometric_decay_exact():
    v0, R, Delta, n, window = 1.0, 0.99, 0.5, 60, 50
    t_imp, speed = clearance_impacts(v0, R, Delta, n + 1)
    # end half-way through the flight after impact n - 1: exactly n impacts
    t_end = 0.5 * (t_imp[n - 1] + t_imp[n])
    tr = vi.simulate(vi.model("mass-clearance", R=R, Delta=Delta), 0.0, v0, t_end)
    assert len(tr.impacts) == n
    np.testing.assert_allclose(tr.impacts.t, t_imp[:n], rtol=1e-12)
    me = measure(tr, window=window)
    last = speed[n - window:n]
    assert me.impact_speed == pytest.approx(np.mean(last), rel=1e-12)
    # window of 50 impacts = 49 intervals 2 Delta / (v0 R^k), k = n - window + 1 .. n - 1
    k = np.arange(n - window + 1, n)
    assert me.frequency == pytest.approx(math.pi / np.mean(2 * Delta / (v0 * R**k)), rel=1e-12)
    # drift: halves of 24 impacts (even with two stops): ratio R^(window - 24) of their means
    h = 24
    expected = (np.mean(last[-h:]) - np.mean(last[:h])) / np.mean(last)
    assert expected == pytest.approx((R ** (window - h) - 1) * np.mean(last[:h]) / np.mean(last))
    assert me.drift == pytest.approx(expected, rel=1e-10)
    assert not me.stationary and me.status == "not_stationary"
    assert f"{abs(expected) * 100:.2g}%" in me.message and "decaying" in me.message


# ------------------------------------------------------------ elastic oscillator, stop at s = 0
@pytest.mark.parametrize("method", ["stitch", "dopri5"])
def test_elastic_oscillator_stop_speed_frequency_peak(method):
    # Eq. (2): s'' + s = 0 for s > 0, R = 1: s = A |sin(t + theta)|, impacts at speed A,
    # one per period pi (omega = 1), peak A at t + theta = pi/2 + j pi
    A, theta = 0.8, 0.3
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    tr = vi.simulate(m, A * math.sin(theta), A * math.cos(theta), 200.0, method=method)
    me = measure(tr)
    tol = 1e-12 if method == "stitch" else 1e-8
    assert me.status == "stationary" and me.n_impacts == 50
    assert me.impact_speed == pytest.approx(A, abs=tol)
    assert me.frequency == pytest.approx(1.0, abs=tol)
    assert me.peak_distance == pytest.approx(A, abs=tol)
    assert abs(me.drift) < 10 * tol


@settings(max_examples=15, deadline=None)
@given(A=st.floats(0.05, 5.0), theta=st.floats(0.05, 3.0))
def test_elastic_oscillator_any_amplitude(A, theta):
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    tr = vi.simulate(m, A * math.sin(theta), A * math.cos(theta), 40.0)
    me = measure(tr, window=10)
    assert me.impact_speed == pytest.approx(A, rel=1e-10)
    assert me.peak_distance == pytest.approx(A, rel=1e-10)
    assert me.frequency == pytest.approx(1.0, rel=1e-10)


# ------------------------------------------------------------------- friction oscillator, Fig. 9
FIG9 = dict(h1=-0.02, h2=-0.1, h3=0.05, R=0.99, Delta=0.05)


def test_friction_stop_fig9_converges_to_first_order_prediction():
    m = vi.model("friction-stop", **FIG9)
    tr, me = simulate_to_stationarity(m, 0.0, 0.1, t_chunk=500.0, t_max=10_000.0)
    assert me.stationary and me.status == "stationary", me.message
    # Eq. (38): beta_hat = h1/2 + (1 - R)/pi; Eq. (40): A1inf = sqrt(-8 beta_hat / (3 h3));
    # the paper quotes beta_hat = -0.0068 and A1inf = 0.60 for these parameters (Sec. 4.3)
    beta_hat = FIG9["h1"] / 2 + (1 - FIG9["R"]) / math.pi
    A1 = math.sqrt(-8 * beta_hat / (3 * FIG9["h3"]))
    assert beta_hat == pytest.approx(-0.0068, abs=5e-5) and A1 == pytest.approx(0.60, abs=5e-3)
    # first-order theory: error O(eps), eps = the largest small parameter of Eq. (34) (0.1)
    assert abs(me.impact_speed / A1 - 1) < 0.05
    # Eq. (42): omega = 1 - 2 / (pi A1) (Delta + h2 A1^2 / 3)
    omega = 1 - 2 / (math.pi * A1) * (FIG9["Delta"] + FIG9["h2"] * A1**2 / 3)
    assert abs(me.frequency / omega - 1) < 0.01
    # really stationary: a much longer run measures the same within a few tol
    long = measure(vi.simulate(m, 0.0, 0.1, 4000.0))
    assert me.impact_speed == pytest.approx(long.impact_speed, rel=3 * me.tol)
    # the joined trajectory is one motion: impacts in time order, dense output continuous
    assert np.all(np.diff(tr.impacts.t) > 0) and tr.provenance.options["chunks"] >= 2
    assert tr.t[-1] == pytest.approx(me.t_end)


def test_chunks_join_into_the_single_run():
    # exact stitching: continuing from the last state reproduces one long run
    m = vi.model("oscillator-stop", beta=0.002, R=0.995, Delta=0.01)
    tr, me = simulate_to_stationarity(m, 0.3, 0.4, t_chunk=37.0, t_max=150.0, window=10)
    one = vi.simulate(m, 0.3, 0.4, 150.0)
    assert tr.provenance.options["chunks"] == 5 and tr.t[-1] == 150.0
    assert len(tr.impacts) == len(one.impacts)
    np.testing.assert_allclose(tr.impacts.t, one.impacts.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(tr.impacts.v_minus, one.impacts.v_minus, rtol=0, atol=1e-9)
    tq = np.linspace(0.0, 150.0, 3001)
    s1, v1 = tr(tq)
    s2, v2 = one(tq)
    assert np.max(np.abs(s1 - s2)) < 1e-9 and np.max(np.abs(v1 - v2)) < 1e-9
    # decaying amplitude: not stationary, and the message says where it stopped
    assert not me.stationary and me.status == "not_stationary" and "t_max = 150" in me.message


# ---------------------------------------------------------------- statuses that are not motions
def test_no_impacts():
    tr = vi.simulate(vi.model("oscillator-stop", Delta=10.0), 0.5, 0.0, 50.0)
    me = measure(tr)
    assert me.status == "no_impacts" and me.n_impacts == 0 and not me.stationary
    assert math.isnan(me.impact_speed) and "no impacts" in me.message


def test_impacts_ceased():
    # damped: the amplitude falls below the clearance Delta = 0.1 after a few impacts
    tr = vi.simulate(vi.model("oscillator-stop", beta=0.05, Delta=0.1), 0.5, 0.0, 500.0)
    me = measure(tr)
    assert 0 < len(tr.impacts) < 50
    assert me.status == "no_impacts" and "no impacts since" in me.message


def test_sticking_reported():
    # pre-compressed stop (Delta < 0): chatter, then the mass rests on the stop
    m = vi.model("oscillator-stop", Delta=-0.1)
    tr, me = simulate_to_stationarity(m, 0.5, 0.0, t_chunk=200.0, t_max=5000.0)
    assert tr.status == "sticking" and me.status == "sticking" and not me.stationary
    assert tr.t[-1] < 5000.0  # the loop ends with the chunk in which the mass came to rest
    assert "rests on stop" in me.message


def test_too_few_impacts():
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    me = measure(vi.simulate(m, 0.0, 1.0, 20.0))
    assert me.status == "too_few_impacts" and me.n_impacts == 6 and not me.stationary
    assert me.impact_speed == pytest.approx(1.0, abs=1e-12)


def test_measurement_is_frozen_and_validates():
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    tr = vi.simulate(m, 0.0, 1.0, 20.0)
    me = measure(tr, window=4)
    assert isinstance(me, Measurement) and me.window == 4
    assert me.to_dict()["provenance"]["options"]["window"] == 4
    with pytest.raises(dataclasses.FrozenInstanceError):
        me.impact_speed = 0.0
    with pytest.raises(vi.SimulationError, match="window"):
        measure(tr, window=3)
    with pytest.raises(vi.SimulationError, match="Trajectory"):
        measure("not a trajectory")
    with pytest.raises(vi.SimulationError, match="t_max"):
        simulate_to_stationarity(m, 0.0, 1.0, t_chunk=10.0, t_max=-1.0)
    with pytest.raises(vi.SimulationError, match="t_end"):
        simulate_to_stationarity(m, 0.0, 1.0, t_chunk=10.0, t_max=20.0, t_end=5.0)
