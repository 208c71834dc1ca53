"""Forced stop: first-order response against exact periodic orbits and simulated sweeps.

Two routes that must agree: (i) the closed-form flight + Newton/brentq on the period-1 impact map
(vibroimpact.analysis.orbits), itself checked against the event-driven simulator; (ii) the
first-order averaged response.  Errors must shrink like eps when beta, q, 1 - R, Delta and the
detuning 2 - Omega are all scaled by eps (the averaging theorem, Sec. 3.3).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.analysis.forced_flow import ForcedSlowFlow, ForcedSlowFlowN
from vibroimpact.analysis.orbits import LinearForcedFlight, periodic_orbits
from vibroimpact.analysis.response import frequency_response
from vibroimpact.analysis.stationary import stationary_points
from vibroimpact.analysis.validation import match_orbits, simulated_frequency_sweep

EPS = (0.02, 0.01, 0.005)


def _scaled(eps, **kw):
    return vi.model("forced-stop", beta=eps, q=eps, R=1 - eps, Delta=eps, **kw)


def test_closed_form_flight_against_simulator():
    m = vi.model("forced-stop", Omega=1.93, Delta=5.0)      # stop far away: no impact
    fl = LinearForcedFlight.from_model(m)
    tr = vi.simulate(m, 0.3, -0.2, 40.0, t0=1.3, rtol=1e-12)
    assert len(tr.impacts) == 0
    t = np.linspace(1.3, 40.0, 50)
    s, v = fl.state(1.3, 0.3, -0.2, t)
    ss, vv = tr(t)
    # the simulator's dense output (7th-order interpolant) is good to ~1e-8 here
    np.testing.assert_allclose(s, ss, atol=5e-8)
    np.testing.assert_allclose(v, vv, atol=5e-8)
    np.testing.assert_allclose(fl.state(1.3, 0.3, -0.2, tr.t[-1]), (tr.s[-1], tr.v[-1]),
                               atol=1e-9)


def test_exact_orbits_are_fixed_points_of_the_simulator():
    m = vi.model("forced-stop", Omega=1.95)
    orbs = periodic_orbits(m, 2)
    assert len(orbs) == 2 and [o.stable for o in orbs] == [False, True]
    for o in orbs:
        tr = vi.simulate(m, m.stop_position(0), o.v_plus, o.t0 + 1.5 * o.period, t0=o.t0,
                         rtol=1e-12)
        assert tr.impacts.t[0] == pytest.approx(o.t0 + o.period, abs=1e-8)
        assert tr.impacts.v_plus[0] == pytest.approx(o.v_plus, abs=1e-8)
        assert o.period == pytest.approx(2 * math.pi / 1.95)
    # the stable one attracts a long simulation started near it
    o = orbs[1]
    tr = vi.simulate(m, m.stop_position(0), 1.1 * o.v_plus, o.t0 + 3000.0, t0=o.t0)
    assert abs(tr.impacts.v_plus[-1] - o.v_plus) < 1e-7


@pytest.mark.parametrize("kappa", [5.0, 8.0])
def test_errors_against_exact_orbits_scale_with_eps(kappa):
    """Stable and unstable branch at Omega = 2 - kappa eps: amplitude and impact-phase errors."""
    errs = []
    for eps in EPS:
        m = _scaled(eps)
        w = 2 - kappa * eps
        pred = stationary_points(ForcedSlowFlow(m, 2), w, 1e-6, 10.0)
        rows = match_orbits(w, pred, periodic_orbits(m.with_params(Omega=w), 2))
        assert len(rows) == 2 and all(r["note"] == "" for r in rows)
        assert sorted(r["stable_pred"] for r in rows) == [False, True]
        assert all(r["stable_pred"] == r["stable_exact"] for r in rows)
        rows.sort(key=lambda r: r["stable_pred"])
        errs.append([(r["error_A"], r["error_phase"]) for r in rows])
    errs = np.array(errs)                       # (eps, branch, [A, phase])
    for b in range(2):
        for k in range(2):
            slope = np.polyfit(np.log(EPS), np.log(errs[:, b, k]), 1)[0]
            assert 0.85 < slope < 1.15, (b, k, slope)
        # error per eps: O(1) constants (A is O(1) here)
        assert np.all(errs[:, b, 0] / np.array(EPS) < 0.3)


def _exact_fold(m, lo, hi, n=2):
    """Largest Omega with two exact period-1 orbits (bisection)."""
    def two(w):
        return len(periodic_orbits(m.with_params(Omega=w), n, samples=360)) >= 2

    assert two(lo) and not two(hi)
    for _ in range(16):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if two(mid) else (lo, mid)
    return 0.5 * (lo + hi)


def test_fold_against_exact_saddle_node():
    errs = []
    for eps in (0.02, 0.01):
        m = _scaled(eps)
        r = frequency_response(m, (2 - 10 * eps, 2 - 2 * eps))
        (fold,) = r.folds
        wf = _exact_fold(m, 2 - 5 * eps, 2 - 2 * eps)
        # the fold's detuning is O(eps); its error is O(eps^2) (measured: 8.5 eps^2 at
        # eps = 0.02, 8.7 eps^2 at 0.01, 8.75 eps^2 at 0.005)
        errs.append(abs(fold.omega - wf))
    assert errs[0] / 0.02**2 < 12 and errs[1] / 0.01**2 < 12
    assert 0.2 < errs[1] / errs[0] < 0.3


def test_sweep_up_and_down_shows_the_jump_at_the_fold():
    m = vi.model("forced-stop")
    r = frequency_response(m, (1.85, 2.0), simulate=11)
    (fold,) = r.folds
    up = [p for p in r.simulated if p["direction"] == "up"]
    down = [p for p in r.simulated if p["direction"] == "down"]
    below = [p for p in up if p["omega"] < fold.omega]
    above = [p for p in up if p["omega"] > fold.omega]
    # sweeping up: on the stable impacting branch (period-1, within 2% of the prediction)...
    assert below and all(p["impacting"] and p["period1"] for p in below)
    assert all(p["error_A"] < 0.02 * p["A_pred_stable"] for p in below)
    # ... until the fold, then a jump down to the non-impacting motion
    assert above and all(not p["impacting"] for p in above)
    assert below[-1]["A"] > 10 * above[0]["A"]
    # sweeping down from beyond the fold the motion stays non-impacting (hysteresis): the
    # coexisting non-impacting motion reported in r.warnings
    assert all(not p["impacting"] for p in down if p["omega"] < fold.omega)
    assert any("non-impacting" in w for w in r.warnings)


def test_sweep_keeps_the_forcing_phase_continuous():
    m = vi.model("forced-stop")
    a = simulated_frequency_sweep(m, [1.9, 1.9], s0=-0.01, v0=0.3, t_settle=2000.0)
    b = simulated_frequency_sweep(m, [1.9], s0=-0.01, v0=0.3, t_settle=4000.0)
    assert a[-1]["A"] == pytest.approx(b[0]["A"], rel=1e-6)


def test_resonance_four_against_exact_orbits():
    m = vi.model("forced-stop", q=0.02)
    r = frequency_response(m, (3.85, 3.9), exact=3)
    rows = [x for x in r.exact if np.isfinite(x.get("A_pred", np.nan))]
    assert len(rows) == 6
    assert all(x["stable_pred"] == x["stable_exact"] for x in rows)
    assert max(x["error_A"] / x["A_exact"] for x in rows) < 0.01


@pytest.mark.slow
@pytest.mark.ci
def test_full_response_with_exact_and_simulation():
    m = vi.model("forced-stop")
    r = frequency_response(m, (1.8, 2.05), exact=25, simulate=25)
    matched = [x for x in r.exact if np.isfinite(x["error_A"])]
    assert len(matched) >= 20
    assert all(x["stable_pred"] == x["stable_exact"] for x in matched)
    # away from the fold (|Omega - Omega_f| > 0.01) first-order errors are O(eps) A
    (fold,) = r.folds
    far = [x for x in matched if fold.omega - x["omega"] > 0.01]
    assert max(x["error_A"] / x["A_exact"] for x in far) < 0.01
    sim = [x for x in r.simulated if x["impacting"] and x["period1"]]
    assert sim and max(x["error_A"] / x["A_pred_stable"] for x in sim) < 0.03


@pytest.mark.parametrize("kappa", [5.0, 8.0])
def test_second_order_errors_scale_with_eps_squared(kappa):
    eps_values = (0.01, 0.005, 0.0025)
    errs = []
    for eps in eps_values:
        m = _scaled(eps)
        w = 2 - kappa * eps
        flow = ForcedSlowFlowN(m, 2, 2, ForcedSlowFlow(m, 2))
        rows = match_orbits(w, stationary_points(flow, w, 1e-6, 10.0),
                            periodic_orbits(m.with_params(Omega=w), 2))
        assert len(rows) == 2 and all(r["stable_pred"] == r["stable_exact"] for r in rows)
        rows.sort(key=lambda r: r["stable_pred"])
        errs.append([(r["error_A"], r["error_phase"]) for r in rows])
    errs = np.array(errs)
    for b in range(2):
        for k in range(2):
            slope = np.polyfit(np.log(eps_values), np.log(errs[:, b, k]), 1)[0]
            assert 1.7 < slope < 2.3, (b, k, slope)


def test_second_order_fold_against_exact_saddle_node():
    errs = []
    for eps in (0.02, 0.01):
        m = _scaled(eps)
        r = frequency_response(m, (2 - 10 * eps, 2 - 2 * eps), order=2)
        (fold,) = r.folds
        errs.append(abs(fold.omega - _exact_fold(m, 2 - 5 * eps, 2 - 2 * eps)))
    # first order: ~8.7 eps^2; second order: O(eps^3)
    assert errs[1] < 0.5 * 8.7 * 0.01**2
    assert errs[1] < 0.25 * errs[0]


def test_preloaded_stop_sweeps_jump_both_ways():
    """Delta < 0 (hardening): sweeping down follows the stable branch to the fold and drops;
    sweeping up stays on a low-velocity (chattering, not period-1) motion past the fold and
    jumps up later: two-way hysteresis around the fold."""
    m = vi.model("forced-stop", Delta=-0.01, q=0.02)
    r = frequency_response(m, (1.95, 2.2), simulate=8)
    (fold,) = r.folds
    assert 2.0 < fold.omega < 2.03
    up = {round(p["omega"], 6): p for p in r.simulated if p["direction"] == "up"}
    down = {round(p["omega"], 6): p for p in r.simulated if p["direction"] == "down"}
    for w, p in down.items():
        if w > fold.omega:
            assert p["period1"] and p["error_A"] < 0.02 * p["A_pred_stable"]
        else:
            assert p["A"] < 0.1 and not p["period1"]
    w_h = min(w for w in down if w > fold.omega)          # between the fold and the up-jump
    assert down[w_h]["A"] > 10 * up[w_h]["A"] and not up[w_h]["period1"]
    assert any(w.startswith("pre-loaded stop") for w in r.warnings)


UPPER = """
name = "forced-upper"
equation = "-2*beta*v - s - k3*s**3 + q*cos(w*t)"
[[stops]]
position = "Delta"
side = "upper"
R = "R"
[parameters.beta]
value = 0.01
small = true
[parameters.q]
value = 0.01
small = true
[parameters.k3]
value = 0.0
small = true
[parameters.w]
value = 2.0
range = [0, "inf"]
[parameters.Delta]
value = 0.01
small = true
[parameters.R]
value = 0.99
range = [0, 1]
"""


def test_user_model_file_upper_stop_and_nonlinear_flight(tmp_path):
    from vibroimpact.model_file import load_model

    p = tmp_path / "upper.toml"
    p.write_text(UPPER)
    m = load_model(p)
    # upper stop, linear flight (k3 = 0): the mirror image of forced-stop, exact orbits agree
    r = frequency_response(m, (1.85, 1.98), exact=3)
    ref = frequency_response(vi.model("forced-stop"), (1.85, 1.98))
    assert r.folds[0].omega == pytest.approx(ref.folds[0].omega, abs=1e-9)
    ok = [x for x in r.exact if np.isfinite(x["error_A"])]
    assert len(ok) == 4 and max(x["error_A"] / x["A_exact"] for x in ok) < 0.01  # 1.98: none
    assert all(x["stable_pred"] == x["stable_exact"] for x in ok)
    # weak cubic spring: Duffing hardening of the backbone, 2 * 3 k3 A^2 / 8; exact orbits
    # unavailable (nonlinear flights) and said so
    r = frequency_response(m.with_params(k3=0.05), (1.85, 1.95), exact=3)
    assert "3*A**2*k3/4" in r.backbone["expr"]
    assert r.exact == () and any("no exact periodic orbits" in w for w in r.warnings)
    assert any(w.startswith("nonlinear flights") for w in r.warnings)


@pytest.mark.slow
@pytest.mark.ci
@pytest.mark.parametrize("kappa", [5.0, 8.0])
def test_third_order_errors_scale_with_eps_cubed(kappa):
    """Order 3: beta, q, 1 - R, Delta and the detuning 2 - Omega scaled together by eps; the
    error of the stationary points (both branches) against the exact period-1 orbits
    (psi-means A_psi, chi_psi, which are A1, chi1 of the zero-mean gauge) shrinks like eps^3
    (the averaging theorem at order 3), and is below the second-order error.  The slope is fitted
    where the eps^4 terms no longer show (eps <= 0.01; from eps = 0.02 the fitted slope of the
    stable branch at kappa = 5 is 2.68, from eps = 0.01 it is 2.86)."""
    from vibroimpact.analysis.validation import exact_errors

    eps_values = (0.01, 0.005, 0.0025)
    errs, errs2 = [], []
    for eps in eps_values:
        m = _scaled(eps)
        w = 2 - kappa * eps
        for order, out in ((3, errs), (2, errs2)):
            rows = [r for r in exact_errors(m, [w], order=order) if np.isfinite(r["error_A"])]
            assert len(rows) == 2 and all(r["stable_pred"] == r["stable_exact"] for r in rows)
            rows.sort(key=lambda r: r["stable_pred"])
            out.append([(r["error_A"], r["error_phase"]) for r in rows])
    errs, errs2 = np.array(errs), np.array(errs2)
    for b in range(2):
        for k in range(2):
            slope = np.polyfit(np.log(eps_values), np.log(errs[:, b, k]), 1)[0]
            assert slope >= 2.7, (b, k, slope, errs[:, b, k])
    assert np.all(errs[-1] < errs2[-1])


def test_exact_resonance_orbit_is_not_lost():
    """beta = 0, Delta = 0, Omega = 2 exactly: every flight of duration T = pi returns to the
    stop (the position condition no longer involves V+), yet the period-1 orbit exists.  By
    hand: z'' + z = q sgn(z) cos(2t) with s_p = -(q/3) cos(2t); the return needs s_p(t0) = 0 and
    -R s'(t0 + pi) = V+ gives V+ = 4 R q/(3 (1 - R)), |v-| = V+/R = 4q/(3(1 - R))."""
    q, R = 0.01, 0.99
    for W in (2.0, 2.0 + 1e-7):
        orbs = periodic_orbits(vi.model("forced-stop", beta=0.0, Delta=0.0, q=q, R=R, Omega=W), 2)
        assert len(orbs) == 1 and orbs[0].stable
        assert abs(orbs[0].v_minus) == pytest.approx(4 * q / (3 * (1 - R)), rel=1e-6)
    # exactly at the resonance the closed form holds to rounding
    (o,) = periodic_orbits(vi.model("forced-stop", beta=0.0, Delta=0.0, q=q, R=R, Omega=2.0), 2)
    assert abs(o.v_minus) == pytest.approx(4 * q / (3 * (1 - R)), rel=1e-12)
    assert math.cos(2 * o.t0) == pytest.approx(0.0, abs=1e-12)


@pytest.mark.slow
@pytest.mark.ci
def test_second_order_observables_scale_with_eps_squared():
    """The impact speed |v-| and the peak distance max |s - d| that a user measures, predicted
    at the order of the flow (order 2: x1 + u_1(x1, psi), Eq. 59), against the exact period-1
    orbits (|v_minus|, s_max): errors O(eps) at first order and O(eps^2) at second, both
    branches, Omega = 2 - 5 eps with beta, q, 1 - R, Delta = eps."""
    from vibroimpact.analysis.validation import exact_errors

    eps_values = (0.01, 0.005, 0.0025)
    err = {1: [], 2: []}
    for eps in eps_values:
        m = _scaled(eps)
        for order in (1, 2):
            rows = [r for r in exact_errors(m, [2 - 5 * eps], order=order)
                    if np.isfinite(r["impact_speed_error"])]
            assert len(rows) == 2
            rows.sort(key=lambda r: r["stable_pred"])
            err[order].append([(r["impact_speed_error"], r["peak_error"]) for r in rows])
    e1, e2 = np.array(err[1]), np.array(err[2])     # (eps, branch, [impact speed, peak])

    def slope(e):
        return np.polyfit(np.log(eps_values), np.log(e), 1)[0]

    for b in range(2):
        assert 0.85 < slope(e1[:, b, 0]) < 1.15 and 0.85 < slope(e1[:, b, 1]) < 1.15
        assert 1.7 < slope(e2[:, b, 0]) < 2.3, e2[:, b, 0]
    # the peak of the stable branch: eps^2; on the unstable one the eps^2 coefficient is small
    # (measured with this code: about 1.6e-5, 6.6e-6, 2.0e-6, against 1.9e-3, 9e-4, 4.5e-4 at
    # first order)
    assert 1.7 < slope(e2[:, 1, 1]) < 2.3, e2[:, 1, 1]
    assert np.all(e2[:, :, 1] < 0.05 * e1[:, :, 1])


def test_validation_is_a_function_of_its_own_and_results_follow_the_convention():
    import json

    from vibroimpact.analysis.validation import ResponseValidation, validate_response
    from vibroimpact.results import PROVENANCE_KEYS

    m = vi.model("forced-stop")
    r = frequency_response(m, (1.85, 2.0))
    assert r.exact == () and r.kind == "one_stop" and r.model == "forced-stop"
    v = validate_response(r, exact=3, simulate=2, sim_time=300.0)
    assert isinstance(v, ResponseValidation) and v.status == "ok"
    # the same rows as asking frequency_response for them
    both = frequency_response(m, (1.85, 2.0), exact=3)
    assert [x["A_exact"] for x in v.exact] == [x["A_exact"] for x in both.exact]
    assert len(v.simulated) == 4 and v.provenance.options["sim_time_per_point"] == 300.0
    assert set(v.to_frame()["source"]) == {"exact", "simulated"}
    orbit = periodic_orbits(m.with_params(Omega=1.9), 2)[0]
    for res in (r, r.branches[0], r.folds[0], orbit, v):
        d = json.loads(res.to_json())
        assert d["type"] == type(res).__name__ and tuple(d["provenance"]) == PROVENANCE_KEYS
        assert d["provenance"]["model"] == "forced-stop" and d["status"] == "ok"
        assert len(res.to_frame()) >= 1
    assert json.loads(r.to_json())["kind"] == "one_stop"
    assert orbit.provenance.method == "shooting" and orbit.provenance.options == {"n": 2}
    with pytest.raises(vi.VibroImpactError, match="FrequencyResponse"):
        validate_response(object())
