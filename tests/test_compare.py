"""The result convention of predictions, comparisons and measurements, and what ``compare``
says when the horizon is shortened.

References: the simulator (vibroimpact.simulate) from the same initial state; the error norms are
recomputed here directly from ``prediction.s`` and ``trajectory(t)``.
"""

from __future__ import annotations

import dataclasses
import json
import math
import re

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.analysis import (
    Comparison,
    Measurement,
    Prediction,
    StationaryComparison,
    compare,
    compare_stationary,
    measure,
    predict,
    simulate_to_stationarity,
    stationary,
)
from vibroimpact.results import PROVENANCE_KEYS, Provenance, Result


# ---------------------------------------------------------------- compare of a NaN prediction
@pytest.fixture(scope="module")
def nan_pair():
    # beta, 1 - R not small: the first-order amplitude falls to |Delta| and below (A -> 0), the
    # van der Pol variables are undefined from there on and s, v are NaN
    m = vi.model("oscillator-stop", beta=0.3, R=0.7, Delta=0.1)
    t = np.linspace(0.0, 30.0, 301)
    return predict(m, -0.1, 1.0, t), vi.simulate(m, -0.1, 1.0, 30.0)


def test_compare_of_a_prediction_that_turned_nan_says_why(nan_pair):
    pred, traj = nan_pair
    bad = ~np.isfinite(pred.s)
    assert bad.any() and not bad[0]           # the situation: finite first, NaN later
    i = int(np.argmax(bad))
    c = compare(pred, traj)
    assert c.status == "prediction_not_finite" and c.horizon_shortened
    assert c.horizon == pytest.approx(pred.t[i - 1])
    assert f"not finite from t = {pred.t[i]:.6g} on" in c.message
    assert "the slow flow left its domain" in c.message and "shortened" in c.message
    # the errors are those over the finite part, recomputed here
    sel = pred.t <= pred.t[i - 1]
    s_sim, v_sim = traj(pred.t[sel])
    assert c.n_points == int(sel.sum())
    assert c.s_max_error == np.max(np.abs(pred.s[sel] - s_sim))
    assert c.v_max_error == np.max(np.abs(pred.v[sel] - v_sim))
    assert all(math.isfinite(x) for x in (c.s_max_error, c.s_rms_error, c.v_max_error,
                                          c.s_horizon_error))
    # a horizon chosen inside the finite part is the caller's: not flagged
    inside = compare(pred, traj, horizon=5.0)
    assert inside.status == "ok" and not inside.horizon_shortened and inside.horizon == 5.0
    # beyond it: shortened, and the reason is still the NaN
    beyond = compare(pred, traj, horizon=25.0)
    assert beyond.status == "prediction_not_finite" and beyond.horizon == c.horizon


def test_compare_statuses_name_the_reason():
    m = vi.model("oscillator-stop", beta=0.05, R=0.95, Delta=0.05)
    pred = predict(m, 0.0, 1.0, np.linspace(0.0, 10.0, 101))
    full, short = vi.simulate(m, 0.0, 1.0, 10.0), vi.simulate(m, 0.0, 1.0, 5.0)
    c = compare(pred, full)
    assert (c.status, c.message, c.horizon_shortened) == ("ok", "ok", False)
    c = compare(pred, short)
    assert c.status == "trajectory_ended" and c.horizon == pytest.approx(5.0)
    c = compare(pred, full, horizon=20.0)
    assert c.status == "horizon_beyond_data" and "horizon = 20 is beyond" in c.message
    assert c.horizon == pytest.approx(10.0)


# ---------------------------------------------------------------- the result convention
@pytest.fixture(scope="module")
def results():
    m = vi.model("oscillator-stop", beta=0.05, R=0.95, Delta=0.05)
    t = np.linspace(0.0, 10.0, 101)
    pred = predict(m, 0.0, 1.0, t, order=2)
    traj = vi.simulate(m, 0.0, 1.0, 10.0)
    fs = vi.model("friction-stop")
    _, meas = simulate_to_stationarity(fs, fs.stop_position(0), -0.6, t_chunk=500.0,
                                       t_max=3000.0, tol=1e-3, window=20)
    sc = compare_stationary(stationary(fs, 1), meas)
    return {"model": m, "fs": fs, "prediction": pred, "comparison": compare(pred, traj),
            "measurement": measure(traj, window=4), "stationary_measurement": meas,
            "stationary_comparison": sc}


@pytest.mark.parametrize("key, cls", [("prediction", Prediction), ("comparison", Comparison),
                                      ("measurement", Measurement),
                                      ("stationary_comparison", StationaryComparison)])
def test_every_result_follows_the_convention(results, key, cls):
    r = results[key]
    assert isinstance(r, cls) and isinstance(r, Result)
    assert dataclasses.is_dataclass(r) and isinstance(r.provenance, Provenance)
    with pytest.raises(dataclasses.FrozenInstanceError):
        r.status = "changed"
    assert re.fullmatch(r"[a-z]+(_[a-z]+)*", r.status)
    assert isinstance(r.message, str) and r.message
    d = json.loads(r.to_json())
    assert list(d)[:4] == ["type", "status", "message", "provenance"]
    assert d["type"] == cls.__name__ and d["status"] == r.status
    assert list(d["provenance"]) == list(PROVENANCE_KEYS)
    assert d == json.loads(json.dumps(r.to_dict(), allow_nan=True).replace("NaN", "null"))
    assert not any(k == "params" or k.endswith("_err") for k in d)
    df = r.to_frame()
    assert len(df) >= 1 and len(df.columns) >= 1


def test_provenance_carries_model_parameters_order_and_options(results):
    m, pred, c = results["model"], results["prediction"], results["comparison"]
    assert pred.provenance.model == pred.model == "oscillator-stop"
    assert pred.parameters == dict(m.values) == pred.provenance.parameters
    assert pred.order == pred.provenance.order == 2 and pred.provenance.method == "averaging"
    assert (pred.s0, pred.v0, pred.t0, pred.t_end) == (0.0, 1.0, 0.0, 10.0)
    assert pred.provenance.options["form"] == "vdp"
    assert c.order == 2 and c.provenance.method == "compare"
    assert c.provenance.parameters == pred.parameters
    assert c.provenance.options["horizon"] == c.horizon
    assert c.provenance.options["simulation_method"] == "stitch"
    me = results["measurement"]
    assert me.provenance.method == "measure" and me.window == 4 and me.tol == 1e-4
    assert me.provenance.parameters == pred.parameters
    sc, meas = results["stationary_comparison"], results["stationary_measurement"]
    assert sc.order == 1 and sc.provenance.model == "friction-stop"
    assert sc.status == ("ok" if meas.stationary else meas.status)


def test_prediction_frame_holds_the_time_history(results):
    pred = results["prediction"]
    df = pred.to_frame()
    assert list(df.columns) == ["t", "s", "v", "phi", "x1_A", "x1_theta", "x_A", "x_theta"]
    np.testing.assert_array_equal(df["s"].to_numpy(), pred.s)
    np.testing.assert_array_equal(df["x_theta"].to_numpy(), pred.x[1])
    d = pred.to_dict()
    assert d["t_end"] == 10.0 and d["n_points"] == 101 and d["variables"] == ["A", "theta"]


def test_stationary_comparison_errors_are_predicted_minus_measured(results):
    sc, meas = results["stationary_comparison"], results["stationary_measurement"]
    (sol,) = stationary(results["fs"], 1).nontrivial
    assert sc.impact_speed_error == sol.impact_speed - meas.impact_speed
    assert sc.frequency_error == sol.frequency - meas.frequency
    assert sc.to_dict()["impact_speed_error"] == sc.impact_speed_error
