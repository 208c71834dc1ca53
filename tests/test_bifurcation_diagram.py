"""Brute-force bifurcation diagrams (vibroimpact.sweep.bifurcation_diagram).

The reference system is the classic impact oscillator s'' + s = cos(Omega t), stop at s = 0,
R = 0.8 (catalogue ``forced-stop`` with beta = 0, q = 1, Delta = 0). Its period-1 orbits with
one impact per forcing period (index n = 2 of :func:`periodic_orbits`) are closed forms with
Floquet multipliers from the exact impact map: they are the independent reference for
the diagram's period-1 points, and a bisection on their multipliers locates the period
doubling (a multiplier through -1) that the diagram must show.
"""

from __future__ import annotations

import math
import os

import numpy as np
import pytest
from scipy.optimize import brentq

import vibroimpact as vi
from vibroimpact.analysis.orbits import periodic_orbits
from vibroimpact.errors import SweepError
from vibroimpact.sweep import (
    BifurcationDiagram,
    OrbitCurve,
    bifurcation_diagram,
    orbit_curves,
)
from vibroimpact.sweep.bifurcation import run_chain
from vibroimpact.sweep.executors import make_executor
from vibroimpact.sweep.schedule import run_calls

CLASSIC = {"beta": 0.0, "q": 1.0, "Delta": 0.0, "R": 0.8}


def _model():
    return vi.model("forced-stop").with_params(**CLASSIC)


def _orbit(omega):
    (orb,) = periodic_orbits(_model().with_params(Omega=omega), 2)
    return orb


def _pd_omega():
    """Omega where the period-1 orbit's smallest real multiplier crosses -1 (bisection on
    the closed-form multipliers; for Omega < 2.645 they are complex, |mu| = R = 0.8)."""
    def g(omega):
        mu = _orbit(omega).multipliers
        return float(np.min(mu.real)) + 1.0 if np.all(np.abs(mu.imag) < 1e-12) else 1.0

    return brentq(g, 2.646, 2.66, xtol=1e-10)


def test_period_one_points_are_the_closed_form_orbit():
    # well inside the stable range of the period-1 orbit (multipliers |mu| = 0.8); from
    # the default start (0, 0.1) at Omega = 2.6 the motion goes to a coexisting orbit (6
    # impacts in 6 forcing periods), so the down-sweep starts at 2.5
    values = np.linspace(2.3, 2.5, 7)
    d = bifurcation_diagram("forced-stop", "Omega", values, fixed=CLASSIC, transient=300,
                            record=20, executor="serial")
    assert d.status == "ok" and d.section == "phase"
    for direction in ("up", "down"):
        assert list(d.distinct(direction, tol=1e-7)) == [1] * values.size
        for i, omega in enumerate(values):
            orb = _orbit(omega)
            assert orb.stable
            sec = d.section_at(direction, i)
            assert d.status_at(direction, i) == "ok" and sec["v_minus"].size == 20
            # the simulation's accuracy (rtol 1e-10) against the exact fixed point
            np.testing.assert_allclose(sec["v_minus"], orb.v_minus, rtol=0, atol=1e-7)
            dphase = np.angle(np.exp(1j * (sec["phase"] - orb.phase)))
            np.testing.assert_allclose(dphase, 0.0, atol=1e-7)
            np.testing.assert_allclose(sec["interval"], 2 * math.pi / omega, rtol=1e-8)


def test_the_diagram_splits_at_the_period_doubling():
    omega_pd = _pd_omega()
    # reference: the multipliers at the crossing are -1 and -R^2 (their product, the det of
    # the impact map of the undamped flight, is R^2), omega_pd = 2.65334773 for these parameters
    mu = np.sort(_orbit(omega_pd).multipliers.real)
    np.testing.assert_allclose(mu, [-1.0, -CLASSIC["R"] ** 2], atol=1e-5)
    h = 0.002  # the diagram's resolution: values at omega_pd + h (k + 1/2)
    values = omega_pd + h * (np.arange(-5, 6) + 0.5)
    d = bifurcation_diagram("forced-stop", "Omega", values, fixed=CLASSIC, transient=400,
                            record=40, directions=("up",), executor="serial")
    assert d.status == "ok"
    spread = np.array([np.ptp(d.section_at("up", i)["v_minus"]) for i in range(values.size)])
    before, after = values < omega_pd, values > omega_pd
    assert np.all(spread[before] < 1e-6), spread
    assert np.all(spread[after] > 1e-4), spread
    # two branches past it: the recorded velocities alternate between two values
    assert np.all(d.distinct("up", tol=1e-6)[after] == 2)
    # the split grows as sqrt(Omega - omega_pd) (a flip bifurcation): its square, fitted
    # linearly, vanishes at the crossing of the closed-form multiplier within the resolution
    slope, icpt = np.polyfit(values[after][:3], spread[after][:3] ** 2, 1)
    assert abs(-icpt / slope - omega_pd) < h


def test_the_overlay_changes_style_at_the_period_doubling():
    omega_pd = _pd_omega()
    values = np.linspace(2.6, 2.7, 11)
    (curve,) = orbit_curves("forced-stop", "Omega", values, fixed=CLASSIC)
    assert isinstance(curve, OrbitCurve)
    np.testing.assert_array_equal(curve.stable, values < omega_pd)
    np.testing.assert_allclose(curve.value, [abs(_orbit(w).v_minus) for w in values])


def test_each_value_continues_from_the_last_post_impact_state():
    # the same value twice (run_chain takes any order): the second run starts from the last
    # post-impact state of the first, the forcing phase kept, so the two records together are
    # one simulation of 2 x 30 impacts
    opts = {"transient": 0, "record": 30, "t_max": 1e4, "rtol": 1e-11, "method": "auto"}
    out = run_chain(("catalog", "forced-stop"), "Omega", [2.5, 2.5], 0, CLASSIC, opts)
    assert out["status"] == ["ok", "ok"]
    m = _model().with_params(Omega=2.5)
    s0, v0 = vi.sweep.default_initial_state(m)
    ref = vi.simulate(m, s0, v0, 1e4, rtol=1e-11, max_impacts=60).impacts
    np.testing.assert_allclose(out["impacts"]["v_minus"], ref.v_minus, atol=1e-8)
    np.testing.assert_allclose(out["impacts"]["phase"], np.mod(2.5 * ref.t, 2 * math.pi),
                               atol=1e-8)
    assert math.isfinite(out["impacts"]["interval"][30])  # the interval across the restart
    np.testing.assert_allclose(out["impacts"]["interval"][1:], np.diff(ref.t), atol=1e-8)


def test_chatter_and_rest_are_statuses_not_values():
    # complete chatter at Omega = 2.88 from the default start (the mass rests on the stop
    # between chatter sequences); the autonomous oscillator pressed onto its stop (stop at
    # s = 0.1 above the equilibrium) chatters to rest for good
    d = bifurcation_diagram("forced-stop", "Omega", [2.88, 2.885], fixed=CLASSIC,
                            directions=("up",), executor="serial")
    assert d.status_at("up", 0) == "chatter" and "chatter" in d.points["message"][0]
    r = bifurcation_diagram("oscillator-stop", "beta", [0.05, 0.1],
                            fixed={"Delta": -0.1, "R": 0.8}, executor="serial")
    assert set(r.points["status"]) == {"sticking"} and r.status == "ok"
    assert r.section == "interval" and not r.impacts["v_minus"].size
    # a motion that never reaches the stop: no impacts, said so
    n = bifurcation_diagram("oscillator-stop", "beta", [0.01, 0.02], fixed={"Delta": 0.1},
                            t_max=100.0, executor="serial")
    assert set(n.points["status"]) == {"no_impacts"}


def test_autonomous_section_is_the_time_between_impacts():
    d = bifurcation_diagram("friction-stop", "Delta", [0.04, 0.05], transient=20, record=5,
                            executor="serial")
    assert d.section == "interval" and d.status == "ok"
    assert np.all(np.isnan(d.impacts["phase"]))
    # each flight is close to half a period of the unit oscillator, pi (Sec. 4.3)
    assert np.all(np.abs(d.impacts["interval"] - math.pi) < 0.5)


def test_saved_and_loaded_back(tmp_path):
    d = bifurcation_diagram("forced-stop", "Omega", [2.4, 2.5, 2.88], fixed=CLASSIC,
                            transient=20, record=7, executor="serial")
    d.save(tmp_path / "bd")
    e = BifurcationDiagram.load(tmp_path / "bd")
    assert e.status == d.status and e.message == d.message and e.parameter == "Omega"
    assert e.provenance == d.provenance
    np.testing.assert_array_equal(e.values, d.values)
    for c in d.impacts:
        np.testing.assert_array_equal(e.impacts[c], d.impacts[c])
    for c in ("direction", "index", "status", "message", "n_impacts"):
        assert list(e.points[c]) == list(d.points[c])
    assert e.to_frame().equals(d.to_frame())
    assert list(d.to_frame().columns[:4]) == ["direction", "index", "Omega", "impact"]
    (tmp_path / "bd" / "impacts.csv").write_text("t,phase\n1,2\n")
    with pytest.raises(SweepError, match="do not belong together"):
        BifurcationDiagram.load(tmp_path / "bd")


def test_chunks_and_processes_give_the_serial_diagram():
    kw = {"fixed": CLASSIC, "transient": 50, "record": 5, "chunks": 2, "overlap": 2}
    values = np.linspace(2.3, 2.5, 6)
    a = bifurcation_diagram("forced-stop", "Omega", values, executor="serial", **kw)
    b = bifurcation_diagram("forced-stop", "Omega", values, executor="processes", workers=2,
                            **kw)
    assert b.executor.startswith("processes")
    for c in a.impacts:
        np.testing.assert_array_equal(a.impacts[c], b.impacts[c])
    # chunked and unbroken agree on a stable period-1 branch (the warm-up reaches it)
    c = bifurcation_diagram("forced-stop", "Omega", values, executor="serial",
                            **{**kw, "chunks": 1})
    np.testing.assert_allclose(c.impacts["v_minus"], a.impacts["v_minus"], atol=1e-6)


def test_plot(tmp_path):
    d = bifurcation_diagram("forced-stop", "Omega", np.linspace(2.6, 2.7, 6), fixed=CLASSIC,
                            transient=50, record=10, executor="serial")
    curves = orbit_curves(vi.model("forced-stop"), "Omega", d.values, fixed=CLASSIC)
    ax = d.plot(orbits=[*curves, (d.values, np.full(6, 0.5), np.ones(6, bool))])
    assert ax.get_xlabel() == "Omega"
    ax = d.plot(y="phase")
    assert ax.get_ylim() == (0.0, 2 * math.pi)
    with pytest.raises(SweepError, match="not one of"):
        d.plot(y="amplitude")


@pytest.mark.parametrize("kw, match", [
    ({"values": [2.0]}, "at least 2 values"),
    ({"values": [2.5, 2.4]}, "must increase"),
    ({"values": [2.5, 2.5]}, "must increase"),
    ({"values": [2.4, float("nan")]}, "finite"),
    ({"parameter": "omega"}, "not a parameter"),
    ({"fixed": {"Omega": 2.0}}, "both varied and fixed"),
    ({"fixed": {"gamma": 2.0}}, "'gamma' is not a parameter"),
    ({"record": 0}, "record = 0"),
    ({"transient": -1}, "transient = -1"),
    ({"chunks": 3}, "more than the 2 values"),
    ({"directions": ("up", "sideways")}, "directions"),
    ({"t_max": 0.0}, "t_max"),
    ({"method": "euler"}, "method = 'euler'"),
    ({"values": np.linspace(1, 2, 100_000), "record": 1000}, "more than the limit"),
    ({"executor": "threads"}, "executor"),
    ({"s0": float("nan")}, "s0 = nan is not finite"),
])
def test_bad_input_is_one_line(kw, match):
    args = {"parameter": "Omega", "values": [2.4, 2.5], **kw}
    with pytest.raises(SweepError, match=match) as info:
        bifurcation_diagram("forced-stop", args.pop("parameter"), args.pop("values"),
                            executor=args.pop("executor", "serial"), **args)
    assert "\n" not in str(info.value)


def test_a_forcing_that_is_not_harmonic_is_refused():
    m = vi.ImpactOscillator.from_strings(
        "ramp", "-s + a*t", [("-1", "lower", "0.8")],
        [vi.Parameter("a", 0.01)])
    with pytest.raises(SweepError, match="harmonic forcing"):
        bifurcation_diagram(m, "a", [0.01, 0.02], executor="serial")


def test_command_line(tmp_path, monkeypatch, capsys):
    from vibroimpact import cli
    from vibroimpact.commands import bifurcation

    monkeypatch.setattr(cli, "command_modules", lambda: {"bifurcation": bifurcation})
    sets = [x for k, v in CLASSIC.items() for x in ("--set", f"{k}={v:g}")]
    out = tmp_path / "bd"
    code = cli.main(["bifurcation", "forced-stop", "--vary", "Omega=2.6:2.7:5", *sets,
                     "--transient", "30", "--record", "5", "--executor", "serial",
                     "--out", str(out), "--plot", str(tmp_path / "bd.png"), "--orbits", "2"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "status     ok" in text and (out / "impacts.csv").exists()
    assert (tmp_path / "bd.png").stat().st_size > 0
    d = BifurcationDiagram.load(out)
    assert d.values.tolist() == [2.6, 2.625, 2.65, 2.675, 2.7]
    assert d.options["record"] == 5 and d.options["transient"] == 30
    for argv, match in [(["--vary", "Omega=2.7:2.6:5"], "must be less than"),
                        (["--vary", "Omega=2.6:2.7:1"], "N >= 2"),
                        (["--vary", "Omega=2.6:2.7:5", "--record", "0"], "--record"),
                        (["--vary", "W=2.6:2.7:5"], "not a parameter"),
                        (["--vary", "Omega=2.6:2.7:5", "--orbits", "2"], "give --plot"),
                        (["--vary", "Omega=2.6:2.7:5", "--orbits", "3", "--plot",
                          str(tmp_path / "x.png")], "even index")]:
        assert cli.main(["bifurcation", "forced-stop", *argv, "--out", str(out)]) == 2
        err = capsys.readouterr().err
        assert match in err and err.count("\n") == 1, err


def test_a_call_that_kills_its_worker_is_retried_then_recorded():
    # os._exit kills the worker process (the pool breaks and is replaced); the innocent call
    # lost with it is resubmitted and completes
    runner = make_executor("processes", 1, None, 2)
    out = run_calls(runner, [(os._exit, 1), (math.sqrt, 4.0)], 2)
    assert "the worker died 2 times" in out[0]["failure"] and out[1] == 2.0


def test_a_user_model_gives_the_catalogue_diagram():
    # s'' + s = cos(omega t), stop at s = 0, R = 0.8, written by hand: the forcing frequency
    # is inferred from the equation, the model object travels to the workers
    m = vi.ImpactOscillator.from_strings("classic", "-s + cos(omega*t)",
                                         [("0", "lower", "0.8")],
                                         [vi.Parameter("omega", 2.5, low=0.0, low_open=True)])
    kw = {"transient": 100, "record": 10, "executor": "serial"}
    a = bifurcation_diagram(m, "omega", [2.4, 2.5], **kw)
    b = bifurcation_diagram("forced-stop", "Omega", [2.4, 2.5], fixed=CLASSIC, **kw)
    assert a.section == "phase" and a.status == "ok"
    for c in ("v_minus", "phase", "interval"):
        np.testing.assert_allclose(a.impacts[c], b.impacts[c], atol=1e-8)
