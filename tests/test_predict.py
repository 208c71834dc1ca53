"""Predicted time histories (slow flow + back-transformation) against simulation.

References: the simulator (vibroimpact.simulate, rtol 1e-10) from the same initial state.
Tolerances follow from the averaging theorem (Sec. 3.3, 5.1): on phi = O(1/eps) the first-order
error is O(eps) and the second-order one O(eps^2), so the fitted error orders against eps
(all small parameters scaled together) must be close to 1 and 2.
"""

from __future__ import annotations

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.analysis import compare, fit_order, predict
from vibroimpact.errors import VibroImpactError

EPS = (0.04, 0.02, 0.01)


def _errors(name, params_of, s0_of, v0, horizon_of):
    out = {1: [], 2: []}
    for e in EPS:
        m = vi.model(name, **params_of(e))
        s0 = s0_of(m)
        T = horizon_of(e)
        sim = vi.simulate(m, s0, v0, T)
        t = np.linspace(0.0, T, 3001)
        for order in (1, 2):
            out[order].append(compare(predict(m, s0, v0, t, order=order), sim).s_max_error)
    return out


@pytest.mark.parametrize("name, params_of, v0", [
    ("oscillator-stop", lambda e: dict(Delta=e, R=1 - e, beta=e), 1.0),       # Sec. 4.1
    ("friction-stop", lambda e: dict(h1=-2 * e, h2=-e, h3=e, R=1 - e, Delta=e), -1.0),  # 4.3
])
def test_error_orders_on_the_slow_time_scale(name, params_of, v0):
    err = _errors(name, params_of, lambda m: m.stop_position(0), v0, lambda e: 1 / e)
    k1, k2 = fit_order(EPS, err[1]), fit_order(EPS, err[2])
    assert 0.85 < k1 < 1.15, err
    assert 1.8 < k2 < 2.2, err
    assert max(err[1][i] / EPS[i] for i in range(3)) < 3   # C eps with an O(1) constant
    assert max(err[2][i] / EPS[i] ** 2 for i in range(3)) < 3


def test_mass_in_clearance_fixed_horizon():
    # the clearance forms have z, not time, as the independent variable: t = int dz/v carries
    # the O(eps) error of v, so on a fixed horizon (not 1/eps) the first-order error is O(eps)
    err = _errors("mass-clearance", lambda e: dict(R=1 - e, Delta=1.0), lambda m: 0.0, 1.0,
                  lambda e: 10.0)
    assert fit_order(EPS, err[1]) > 0.9
    assert all(b < a / 10 for a, b in zip(err[1], err[2], strict=True))


def test_prediction_reports_validity():
    m = vi.model("oscillator-stop", Delta=0.1, R=0.9, beta=0.1)
    p = predict(m, -0.1, 1.0, np.linspace(0, 30, 301))
    assert p.status == "warning"
    assert any("t*" in c for c in p.validity)            # horizon beyond t* = O(1/eps)
    assert any("Delta" in c for c in p.validity)         # A no longer >> |Delta|
    ok = predict(vi.model("oscillator-stop"), -0.01, 1.0, np.linspace(0, 20, 201))
    assert ok.status == "ok" and ok.validity == ()


def test_elastic_case_is_exact():
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    t = np.linspace(0, 20, 401)
    p = predict(m, 0.0, 1.0, t)
    assert np.max(np.abs(p.s - np.abs(np.sin(t)))) < 1e-12  # Eq. (2), (A, theta) = (1, 0)


def test_bad_times_are_rejected():
    with pytest.raises(VibroImpactError, match="increasing"):
        predict(vi.model("oscillator-stop"), 0.0, 1.0, [3.0, 1.0])


# ---------------------------------------------------------------- input checks and validity flags
OS = vi.model("oscillator-stop")  # Delta = 0.01, beta = 0.01, R = 0.99


@pytest.mark.parametrize("t", [[np.nan], [0.0, np.inf], [1.0, np.nan]])
def test_non_finite_times_are_rejected_fast(t):
    with pytest.raises(vi.SimulationError, match="finite times"):  # refused, never a hang
        predict(OS, 0.5, 0.0, t)


@pytest.mark.parametrize("s0, v0, name", [(np.nan, 0.0, "s0"), (0.5, np.inf, "v0"),
                                          ("a", 0.0, "s0")])
def test_bad_initial_state_values_are_rejected(s0, v0, name):
    with pytest.raises(vi.SimulationError, match=name):
        predict(OS, s0, v0, [10.0])


def test_horizon_far_beyond_t_star_is_refused_or_flagged():
    with pytest.raises(vi.SimulationError, match=r"far beyond the horizon of validity t\*"):
        predict(OS, 0.5, 0.0, [1e6])                     # refused with the reason
    p = predict(OS, 0.5, 0.0, np.linspace(0.0, 2000.0, 5))  # 20 t*: A1 reaches 0 on the way
    assert p.status == "warning"
    if not np.all(np.isfinite(p.s)):
        assert any("not defined (NaN)" in c for c in p.validity)


@pytest.mark.parametrize("bad, expect", [
    ((None, 0.5, 0.0, [10.0]), "model must be an ImpactOscillator .* got NoneType"),
    (("oscillator-stop", 0.5, 0.0, [10.0]), r"got str; .*vibroimpact.model\('oscillator-stop'\)"),
    ((OS, "a", 0.0, [10.0]), "s0 must be a real number"),
])
def test_wrong_argument_types_give_clear_errors(bad, expect):
    with pytest.raises(VibroImpactError, match=expect):
        predict(*bad)


def test_initial_state_beyond_the_stop_is_refused_like_simulate():
    with pytest.raises(vi.SimulationError, match="violates stop 0"):
        predict(OS, -0.5, 0.0, [10.0])


@pytest.mark.parametrize("s0, v0, what", [(0.0, 0.0, "at rest"),
                                          (0.005, 0.0, "below the distance")])
def test_no_impacts_is_flagged(s0, v0, what):
    p = predict(OS, s0, v0, [10.0])
    assert p.status == "warning"
    (c,) = [c for c in p.validity if "no impacts" in c]
    assert what in c and "averaging theorem does not apply" in c


def test_prediction_flags_parameters_that_are_not_small():
    p = predict(vi.model("oscillator-stop", beta=0.5, R=0.1), 0.5, 0.0, [1.0])
    assert any("beta = 0.5 is not small" in c for c in p.validity)
    assert any("1 - R = 0.9 is not small" in c and "beta, 1 - R, |Delta| << 1" in c
               for c in p.validity)
    assert not any("not small" in c for c in predict(OS, 0.5, 0.0, [1.0]).validity)


# ---------------------------------------------------------------- compare and fit_order
@pytest.fixture(scope="module")
def pair():
    m = vi.model("oscillator-stop", beta=0.05, R=0.95, Delta=0.05)
    t = np.linspace(0.0, 10.0, 101)
    return m, predict(m, 0.0, 1.0, t), vi.simulate(m, 0.0, 1.0, 10.0)


def test_compare_argument_types(pair):
    _, pred, traj = pair
    with pytest.raises(VibroImpactError, match="prediction must be a Prediction .* NoneType"):
        compare(None, None)
    with pytest.raises(VibroImpactError, match="swapped"):
        compare(traj, pred)
    with pytest.raises(VibroImpactError, match="trajectory must be a Trajectory"):
        compare(pred, pred)
    with pytest.raises(VibroImpactError, match="result must be a Stationary .* NoneType"):
        vi.compare_stationary(None, None)


def test_compare_refuses_other_model_or_parameters(pair):
    m, pred, _ = pair
    other = vi.simulate(m.with_params(beta=0.01), 0.0, 1.0, 10.0)
    with pytest.raises(VibroImpactError, match=r"different parameter values: beta = 0.05"):
        compare(pred, other)
    fs = vi.simulate(vi.model("friction-stop"), 0.0, -0.5, 10.0)
    with pytest.raises(VibroImpactError, match="model 'oscillator-stop' but the trajectory"):
        compare(pred, fs)


def test_compare_refuses_another_initial_state(pair):
    m, pred, _ = pair
    other = vi.simulate(m, 0.1, 1.0, 10.0)
    with pytest.raises(VibroImpactError, match=r"starts from \(t0, s0, v0\) = \(0, 0, 1\) but "
                       r"the trajectory from \(0, 0.1, 1\)"):
        compare(pred, other)
    assert pred.t0 == 0.0


def test_compare_says_when_the_horizon_is_shortened(pair):
    m, pred, traj = pair
    assert not compare(pred, traj).horizon_shortened
    short = vi.simulate(m, 0.0, 1.0, 5.0)
    c = compare(pred, short)
    assert c.horizon_shortened and c.horizon == pytest.approx(5.0)
    assert "trajectory ends at t = 5" in c.message
    assert compare(pred, traj, horizon=20.0).horizon_shortened


@pytest.mark.parametrize("small, errors, expect", [
    ([1, 2], [1], "same length"),
    ([1], [1], "at least 2"),
    ([1, 2, 3], [0, 0, 0], "errors must be positive"),
    ([0, 1], [1, 2], "small must be positive"),
    ([2, 2], [1, 2], "distinct"),
    (["a", 1], [1, 2], "small must be a 1-d sequence"),
])
def test_fit_order_validates(small, errors, expect):
    with pytest.raises(VibroImpactError, match=expect):
        fit_order(small, errors)


def test_fit_order_slope():
    assert fit_order([0.1, 0.01], [0.2, 0.002]) == pytest.approx(2.0)


def test_energy_form_leaving_its_domain_is_reported_not_raised():
    # damping wins (h1 > 0): the energy decays to the grazing energy, impacts stop; the slow
    # flow's quadratures leave their domain there, which is reported as validity
    m = vi.model("friction-clearance", h1=0.02, R=0.99, h2=0.0, h3=0.0, Delta=1.0)
    t = np.linspace(0.0, 100.0, 2001)
    p = predict(m, 0.0, 1.6, t, order=1)
    assert p.status == "warning"
    assert any("energy fell to the grazing energy" in c for c in p.validity)
    t_nan = t[np.argmax(np.isnan(p.s))]
    sim = vi.simulate(m, 0.0, 1.6, 100.0)
    # the prediction ends where the simulated impacts end (within a half period)
    assert abs(t_nan - sim.impacts.t[-1]) < np.pi / 2
    assert np.all(np.isfinite(p.s[t < sim.impacts.t[-1] - np.pi]))


def test_energy_form_second_order_prediction_error_is_smaller():
    m = vi.model("friction-clearance", h1=-0.01, R=0.99, h2=0.0, h3=0.0, Delta=1.0)
    t = np.linspace(0.0, 40.0, 801)
    sim = vi.simulate(m, 0.0, 2.0, 40.0)
    e1 = compare(predict(m, 0.0, 2.0, t, order=1), sim).s_max_error
    e2 = compare(predict(m, 0.0, 2.0, t, order=2), sim).s_max_error
    # eps = 1 - R^2 + |h1| ~ 0.03: first order O(eps) per unit energy, second order O(eps^2)
    assert e2 < e1 / 10


def test_energy_form_from_below_the_grazing_energy_is_refused_at_once():
    import time

    # s0 = v0 = 0.5 inside the clearance |s| < 1: E = 0.617 < V(stop) = pi^2/8, no impacts
    # (refused at once: the slow flow does not apply there)
    m = vi.model("friction-clearance", h1=-0.05)
    t0 = time.perf_counter()
    with pytest.raises(vi.SimulationError, match=r"gives E = 0.61685, not above the grazing "
                                                 r"energy V\(stop\) = 1.2337"):
        predict(m, 0.5, 0.5, np.linspace(0.0, 10.0, 11))
    assert time.perf_counter() - t0 < 10


# ---------------------------------------------------------------- the energy form at order 2
@pytest.mark.parametrize("params, v0", [
    (dict(h1=-0.15), 5.0),   # E = 30.84, above the loose box [1.345, 22.34] of the standard form
    ({}, 1.02),              # E = 1.28, just above the grazing energy pi^2/8 = 1.2337
])
def test_energy_form_order_two_predicts_every_impacting_state(params, v0):
    # only the grazing energy bounds the order-2 energy form
    m = vi.model("friction-clearance", **params)
    t = np.linspace(0.0, 20.0, 401)
    sim = vi.simulate(m, 0.0, v0, 20.0)
    p2 = predict(m, 0.0, v0, t, order=2)
    assert np.all(np.isfinite(p2.s)) and np.all(np.isfinite(p2.v))
    e1 = compare(predict(m, 0.0, v0, t, order=1), sim).s_max_error
    e2 = compare(p2, sim).s_max_error
    # simulation reference; measured ratios ~ 9 and 13: the second order is an improvement
    assert e2 < e1 / 5


def test_energy_form_order_two_leaving_its_domain_ends_at_once():
    import time

    # damping wins: the energy decays to the grazing energy (as in the order-1 test above);
    # the numeric order-2 flow is NaN below it: the prediction must end there promptly, not
    # let solve_ivp shrink its step against NaN
    m = vi.model("friction-clearance", h1=0.02, R=0.99, h2=0.0, h3=0.0, Delta=1.0)
    t = np.linspace(0.0, 100.0, 2001)
    start = time.perf_counter()
    p = predict(m, 0.0, 1.6, t, order=2)
    assert time.perf_counter() - start < 120
    assert any("energy fell to the grazing energy" in c for c in p.validity)
    sim = vi.simulate(m, 0.0, 1.6, 100.0)
    t_nan = t[np.argmax(np.isnan(p.s))]
    assert abs(t_nan - sim.impacts.t[-1]) < np.pi / 2
    assert np.all(np.isfinite(p.s[t < sim.impacts.t[-1] - np.pi]))


def test_energy_form_time_integral_against_adaptive_quadrature():
    # t(z) = t0 + int rate(x(z), z) dz of the order-2 prediction (Chebyshev interpolant between
    # impacts) against scipy.integrate.quad of the same integrand, x(z) = to_x(x1(z), z) with
    # x1 from an independent tight solve_ivp. The interpolant's end nodes sit on the jumps: taken
    # on the far side they gave 1.4e-5 .. 2.7e-5 per half period (4e-4 at t = 20).
    from scipy.integrate import quad, solve_ivp

    from vibroimpact.analysis import transformed
    from vibroimpact.averaging import average

    m = vi.model("friction-clearance")
    t = np.linspace(0.0, 20.0, 11)
    p = predict(m, 0.0, 2.0, t, order=2)
    tr = transformed(m, 2)
    sl = average(tr.standard_form, 2)
    vals = {s.name: float(m.values[s.name]) for s in sl.parameters}
    pv = [vals[s.name] for s in sl.parameters]
    fn = sl.lambdify()
    x0, z0 = tr.from_original(0.0, 0.0, 2.0)
    x10 = sl.initial_condition(x0, z0, params=vals)
    sol = solve_ivp(lambda z, y: fn(z, y, 1.0, *pv), (z0, p.phi[-1]), x10, method="DOP853",
                    rtol=1e-13, atol=1e-14, dense_output=True)

    def rate(z):
        x = sl.to_x(sol.sol(z).reshape(-1, 1), np.array([z]), params=vals)
        return float(np.ravel(tr.rate(x, np.array([z])))[0])

    jumps = -np.pi / 2 + np.pi * np.arange(1, 64)
    pts = np.unique(np.concatenate([[z0], jumps[(jumps > z0) & (jumps < p.phi[-1])], p.phi]))
    pieces = [quad(rate, a, b, epsabs=1e-14, epsrel=1e-13, limit=200)[0]
              for a, b in zip(pts[:-1], pts[1:], strict=True)]
    t_ref = np.concatenate([[0.0], np.cumsum(pieces)])[np.searchsorted(pts, p.phi)]
    assert np.max(np.abs(t_ref - p.t)) < 1e-10
    # the slow variable and the near-identity map (interpolated in E) against the flow itself
    np.testing.assert_allclose(p.x1, sol.sol(p.phi), rtol=1e-9)
    np.testing.assert_allclose(p.x, sl.to_x(p.x1, p.phi, params=vals), rtol=1e-12)


@pytest.mark.parametrize("params, v0, T", [
    (dict(h1=-0.15), 5.0, 20.0),                                   # E grows 30.8 -> 43.7
    (dict(h1=0.02, R=0.99, h2=0.0, h3=0.0, Delta=1.0), 1.6, 40.0),  # decays to grazing
])
def test_energy_form_interpolated_flow_equals_the_flow_itself(monkeypatch, params, v0, T):
    import importlib

    # the numeric order-2 flow of one slow variable is interpolated in E (Chebyshev, rebuilt
    # as E leaves its interval); without it every evaluation is a quadrature
    mod = importlib.import_module("vibroimpact.analysis.predict")
    m = vi.model("friction-clearance", **params)
    t = np.linspace(0.0, T, 201)
    fast = predict(m, 0.0, v0, t, order=2)
    monkeypatch.setattr(mod, "CHEB_DEGREES", ())  # no interpolant: the flow itself
    slow = predict(m, 0.0, v0, t, order=2)
    assert abs(fast.x1[0, -1] - fast.x1[0, 0]) > 0.3 * fast.x1[0, 0] or np.isnan(slow.s[-1])
    np.testing.assert_array_equal(np.isnan(fast.s), np.isnan(slow.s))
    np.testing.assert_allclose(fast.x, slow.x, rtol=1e-11)
    np.testing.assert_allclose(fast.s, slow.s, rtol=0, atol=1e-10)
    np.testing.assert_allclose(fast.v, slow.v, rtol=0, atol=1e-10)
