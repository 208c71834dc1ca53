"""The short-call path of ``simulate``: the compiled stitching driver (initial impact or rest,
flights, buffer growth and trimming in one call), the inline validation of the usual float
arguments, and the record block the Runge-Kutta driver grows and trims. Each result is checked
against an independent computation: the stitching kernel run once in buffers large enough for
the whole run, the closed-form impact law and force at t0, the slow validation path."""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.simulate import _stitching

METHODS = ["stitch", "dopri5", "dop853"]


def osc(**kw):
    return vi.model("oscillator-stop", **kw)


def test_stitching_driver_grows_its_buffers_without_changing_the_motion():
    # undamped, R = 1: ~1000 impacts in [0, 3000], so the records (1024) and the impacts (256)
    # outgrow their first buffers several times; the reference is the kernel itself, run once
    # from the same state into buffers that hold the whole run (no resumption)
    m = osc(beta=0.0, R=1.0, Delta=0.01)
    tr = vi.simulate(m, 0.5, 0.5, 3000.0, method="stitch")
    assert tr.status == "done" and len(tr.impacts) > 800
    rec, imp = np.empty((5, 4 * len(tr.t))), np.empty((4, 2 * len(tr.impacts)))
    cnt = np.zeros(5, dtype=np.int64)
    cnt[0] = 1
    rec[:, 0] = (0.0, 0.5, 0.5, 0.0, 0.0)
    state = np.array([0.0, 0.5, 0.5, 0.0, -1.0])
    fopt = np.array([3000.0, math.inf, 1e-10, 1e-10, math.inf, tr.provenance.options[
        "chatter_velocity"]])
    code = _stitching.stitch(state, np.array([0.0, 1.0, 0.0]), np.array([[-0.01], [1.0], [1.0]]),
                             fopt, np.zeros(3, dtype=np.int64), rec, imp, cnt, np.empty((0, 0)))
    n, k = int(cnt[0]), int(cnt[1])
    assert code == 0 and (n, k) == (len(tr.t), len(tr.impacts))
    assert np.array_equal(tr.t, rec[0, :n]) and np.array_equal(tr.s, rec[1, :n])
    assert np.array_equal(tr.v, rec[2, :n]) and np.array_equal(tr.a[1:], rec[3, 1:n])
    assert tr.a[0] == -0.5  # F = -s - 2 beta v at the initial record, set by the driver
    for row, name in enumerate(("t", "v_minus", "v_plus")):
        assert np.array_equal(getattr(tr.impacts, name), imp[row, :k])
    assert tr.impacts.stop.dtype == np.int64 and not tr.impacts.stop.any()
    assert tr.counters["records"] == n and tr.counters["impacts"] == k


@pytest.mark.parametrize("method", METHODS)
def test_a_start_on_the_stop_moving_into_it_is_an_impact_at_t0(method):
    beta, R, delta, v0 = 0.05, 0.7, 0.02, -0.3
    tr = vi.simulate(osc(beta=beta, R=R, Delta=delta), -delta, v0, 5.0, method=method)
    imp = tr.impacts
    assert imp.t[0] == 0.0 and imp.v_minus[0] == v0 and imp.v_plus[0] == -R * v0
    assert tr.t[0] == tr.t[1] == 0.0 and tr.v[0] == v0 and tr.v[1] == -R * v0
    # F(s, v) = -s - 2 beta v on both sides of the impact (Eq. 11 of the paper)
    assert tr.a[0] == pytest.approx(delta - 2 * beta * v0, rel=1e-15)
    assert tr.a[1] == pytest.approx(delta + 2 * beta * R * v0, rel=1e-15)


@pytest.mark.parametrize("method", METHODS)
def test_a_start_resting_on_a_stop_pushed_into_it_stays_there(method):
    # Delta < 0: the spring's equilibrium lies beyond the stop at s = 0.05, so the force pushes
    # the mass into it; at rest on the stop it stays there to t_end
    tr = vi.simulate(osc(Delta=-0.05, R=0.6), 0.05, 0.0, 5.0, method=method)
    assert tr.status == "sticking" and len(tr.impacts) == 0
    assert tr.sticking == [(0.0, 5.0, 0)]
    assert tr.a[0] == 0.0 and tr.t[-1] == 5.0 and (tr.s == 0.05).all() and (tr.v == 0.0).all()
    assert "rests on stop 0" in tr.message


@pytest.mark.parametrize("method", METHODS)
def test_max_impacts_keeps_the_records_to_the_last_impact(method):
    tr = vi.simulate(osc(beta=0.0, R=1.0), 0.5, 0.5, 1000.0, method=method, max_impacts=300)
    assert tr.status == "max_impacts" and len(tr.impacts) == 300
    assert tr.t[-1] == tr.t[-2] == tr.impacts.t[-1] and tr.v[-1] == tr.impacts.v_plus[-1]
    assert tr.counters["records"] == len(tr.t) and tr.counters["impacts"] == 300
    assert tr.message == f"stopped after max_impacts = 300 impacts at t = {tr.t[-1]:.6g}"


@pytest.mark.parametrize("method", METHODS)
def test_max_records_bounds_the_records_kept(method):
    tr = vi.simulate(osc(beta=0.0, R=1.0), 0.5, 0.5, 3000.0, method=method, max_records=1500)
    assert tr.status == "max_records" and 1500 - 4 < len(tr.t) <= 1500
    assert tr.t[-1] < 3000.0 and "max_records = 1500" in tr.message
    assert len(tr.impacts) == tr.counters["impacts"]


@pytest.mark.parametrize("method", ["dopri5", "dop853"])
def test_max_records_message_states_the_bytes_of_the_records_kept(method):
    # t, s, v, a, rest: 5 float64 = 40 bytes a record, plus 2 m dense coefficients (m = 4 for
    # dopri5, 7 for dop853) unless dense_output=False, which the message then does not suggest
    m = 4 if method == "dopri5" else 7
    for dense, size in ((True, 40 + 16 * m), (False, 40)):
        tr = vi.simulate(osc(beta=0.0, R=1.0), 0.5, 0.5, 3000.0, method=method,
                         max_records=1500, dense_output=dense)
        assert tr.status == "max_records" and f"about {size} bytes each" in tr.message
        assert ("pass dense_output=False" in tr.message) == dense


@pytest.mark.parametrize("method", METHODS)
def test_a_short_run_keeps_no_larger_buffer(method):
    tr = vi.simulate(osc(), 0.0, 0.1, 1.0, method=method)
    for x in (tr.t, tr.s, tr.v, tr.a):
        assert x.base is None or x.base.shape[-1] == len(tr.t)
    assert tr.impacts.t.base is None or tr.impacts.t.base.shape[-1] == len(tr.impacts)


@pytest.mark.parametrize("method", METHODS)
def test_the_interpolant_returns_the_records_at_their_times(method):
    tr = vi.simulate(osc(beta=0.05, R=0.8), 0.5, 0.5, 30.0, method=method, rtol=1e-8)
    single = np.flatnonzero(np.diff(tr.t) > 0)[1:]  # records that are not an impact's first
    s, v = tr(tr.t[single])
    assert np.array_equal(s, tr.s[single]) and np.array_equal(v, tr.v[single])
    # between the records: the closed-form stitched flight (exact) is the reference
    ref = vi.simulate(osc(beta=0.05, R=0.8), 0.5, 0.5, 30.0, method="stitch")
    tq = np.linspace(0.0, 30.0, 301)
    tol = 0.0 if method == "stitch" else 1e-6
    assert np.allclose(tr(tq)[0], ref(tq)[0], rtol=0.0, atol=tol + 1e-15)


def test_dense_output_off_interpolates_the_records():
    m = vi.model("friction-stop")
    a = vi.simulate(m, 0.0, 0.1, 20.0, method="dopri5", dense_output=False)
    b = vi.simulate(m, 0.0, 0.1, 20.0, method="dopri5")
    assert np.array_equal(a.t, b.t) and np.array_equal(a.s, b.s)
    tq = np.linspace(0.0, 20.0, 201)
    assert np.allclose(a(tq)[0], b(tq)[0], atol=1e-5)


@pytest.mark.parametrize("method", METHODS)
def test_integers_and_numpy_scalars_run_as_their_floats(method):
    m = osc()
    ref = vi.simulate(m, 0.0, 1.0, 20.0, method=method, rtol=1e-6, max_impacts=3)
    for args, kw in [((0, 1, 20), {"rtol": 1e-6, "max_impacts": 3}),
                     ((np.float64(0.0), np.float32(1.0), np.int64(20)),
                      {"rtol": np.float64(1e-6), "max_impacts": np.int64(3), "t0": 0}),
                     ((0.0, 1.0, 20.0), {"rtol": 1e-6, "atol": 1e-6, "max_impacts": 3.0,
                                         "max_records": np.int32(10_000_000)})]:
        tr = vi.simulate(m, *args, method=method, **kw)
        assert np.array_equal(tr.t, ref.t) and np.array_equal(tr.s, ref.s)
        assert tr.message == ref.message and tr.counters == ref.counters


def test_the_stop_bounds_of_the_inline_check():
    m = vi.model("mass-clearance", Delta=1.0)
    for s0 in (-1.0, 1.0):  # on a stop: admissible
        assert vi.simulate(m, s0, 0.0, 1.0).t.size
    for s0, msg in ((-1.0 - 1e-15, "violates stop 0"), (1.0 + 1e-15, "violates stop 1")):
        with pytest.raises(vi.SimulationError, match=msg):
            vi.simulate(m, s0, 0.0, 1.0)
    with pytest.raises(vi.SimulationError, match="v0 = 0.7 must be below v_limit"):
        vi.simulate(vi.model("friction-stop"), 0.0, 0.7, 1.0)


@pytest.mark.parametrize("kw, match", [
    ({"s0": math.nan}, "s0 = nan is not finite"),
    ({"v0": "x"}, "v0 must be a real number"),
    ({"t_end": math.inf}, "t_end = inf is not finite"),
    ({"t0": 2.0}, "t_end = 1 must be greater than t0 = 2"),
    ({"rtol": 0.1}, "rtol = 0.1 is outside the valid range"),
    ({"atol": -1.0}, "atol = -1 is outside the valid range"),
    ({"max_impacts": 0}, "max_impacts = 0 must be an integer >= 1"),
    ({"max_steps": 2.5}, "max_steps = 2.5 must be an integer >= 1"),
    ({"max_records": 15}, "max_records = 15 must be an integer >= 16"),
])
def test_bad_arguments_get_one_line_errors(kw, match):
    args = {"s0": 0.0, "v0": 0.1, "t_end": 1.0} | kw
    s0, v0, t_end = args.pop("s0"), args.pop("v0"), args.pop("t_end")
    with pytest.raises(vi.SimulationError, match=match) as exc:
        vi.simulate(osc(), s0, v0, t_end, **args)
    assert "\n" not in str(exc.value)
