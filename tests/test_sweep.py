"""Sweeps: the same rows from every executor, failures recorded per point, resume from the CSV
after an interruption, dask LocalCluster on loopback, and a worker killed mid-sweep."""

from __future__ import annotations

import concurrent.futures as cf
import importlib
import math
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.cli import main
from vibroimpact.sweep import SweepError, SweepInterrupted, SweepResult, sweep

sweep_mod = importlib.import_module("vibroimpact.sweep")
task_mod = importlib.import_module("vibroimpact.sweep.task")
pd = pytest.importorskip("pandas")

VOLATILE = ["elapsed", "worker"]  # differ between runs by nature (timing, process id)


# ------------------------------------------------------------- user tasks (module level: picklable)
def poly(model, x, y=0.0, **_):
    """A pure function of the point, with a failure at x = 2 and an extra column at x = 3."""
    if x == 2:
        raise ValueError(f"x = {x} is not allowed here")
    out = {"f": x**2 + 10 * y, "g": math.sin(x) * y}
    if x == 3:
        out["h"] = 1.0  # a column that appears late: the CSV header grows
    return out


def crash_once(model, x, marker, **_):
    """Makes its worker process exit, the first time it is run for x = 3 (marker file)."""
    flag = Path(marker) / f"crashed-{x:g}"
    if x == 3 and not flag.exists():
        flag.write_text(str(os.getpid()))
        os._exit(13)
    return {"f": 2.0 * x, "pid": os.getpid()}


def crash_always(model, x, **_):
    """Kills its worker every time, for x = 1."""
    if x == 1:
        os._exit(7)
    return {"f": x + 0.5}


def kernel_cache_use(model, x, **_):
    """Simulates in the worker and reports how its integrator kernels were obtained."""
    from vibroimpact.simulate._backends import kernels

    m = vi.model("friction-stop", Delta=0.05 + 0.01 * x)
    vi.simulate(m, 0.0, 0.1, 20.0, method="dopri5", rtol=1e-8)
    used = kernels(m, 5).dispatchers()  # the generic kernel and rhs, rate; or the model's own
    return {"hits": min(sum(d.stats.cache_hits.values()) for d in used),
            "misses": sum(sum(d.stats.cache_misses.values()) for d in used)}


def nap(model, x, **_):
    """Quick for x < 2; a minute (far longer than any test may wait) from x = 2 on."""
    if x >= 2:
        time.sleep(60.0)
    return {"f": float(x)}


def frame(res: SweepResult):
    return res.to_frame().drop(columns=VOLATILE)


# ---------------------------------------------------------------------------- executors agree
def test_serial_and_processes_give_identical_rows():
    # mass in a clearance: exact stitching, so the two runs agree to the bit
    kw = dict(model="mass-clearance", progress=False,
              options={"t_max": 400.0, "t_chunk": 200.0, "window": 20})
    varied = {"R": [0.9, 1.0], "Delta": [0.5, 1.0, 2.0]}
    a = sweep("simulate", varied, {"v0": 0.7}, executor="serial", **kw)
    b = sweep("simulate", varied, {"v0": 0.7}, executor="processes", workers=2, **kw)
    pd.testing.assert_frame_equal(frame(a), frame(b))
    assert b.executor == "processes (2 workers)"
    assert len(a) == 6 and a.status_counts == {"ok": 6}
    # grid order: the last name varies fastest
    assert list(a.to_frame()["Delta"]) == [0.5, 1.0, 2.0] * 2
    # R = 1: stationary at the initial speed, omega = pi v / (2 Delta) (flights 2 Delta / v)
    el = a.to_frame()[a.to_frame()["R"] == 1.0]
    assert np.allclose(el["sim_impact_speed"], 0.7, rtol=1e-12)
    assert np.allclose(el["sim_frequency"], math.pi * 0.7 / (2 * el["Delta"]), rtol=1e-12)
    assert el["sim_stationary"].all()
    # R < 1: the speed decays geometrically, never stationary
    lossy = a.to_frame()[a.to_frame()["R"] == 0.9]
    assert set(lossy["sim_status"]) <= {"not_stationary", "no_impacts", "too_few_impacts"}
    assert not lossy["sim_stationary"].any()


def test_user_function_rows_and_failures_processes():
    res = sweep(poly, {"x": [0, 1, 2, 3], "y": [0.5, 1.5]}, executor="processes", workers=2,
                progress=False)
    df = res.to_frame().set_index(["x", "y"])
    assert res.status_counts == {"ok": 6, "error": 2}
    assert df.loc[(1, 1.5), "f"] == 1 + 15
    bad = df.loc[2]
    assert (bad["status"] == "error").all()
    assert bad["message"].str.contains("ValueError: x = 2 is not allowed here").all()
    assert bad["f"].isna().all()
    assert df.loc[(3, 0.5), "h"] == 1.0 and math.isnan(df.loc[(0, 0.5), "h"])
    assert "failures" in res.text() and "x = 2 is not allowed" in res.text()


def test_builtin_task_failures_recorded_not_fatal():
    # s0 beyond the stop at -Delta = -0.1: a SimulationError for that point only
    res = sweep("simulate", {"s0": [0.5, -0.5]}, {"Delta": 0.1}, model="oscillator-stop",
                executor="serial", progress=False, options={"t_max": 100.0, "t_chunk": 50.0})
    ok, bad = res.rows
    assert ok["status"] == "ok" and ok["sim_status"] == "too_few_impacts"  # 100 time units
    assert bad["status"] == "error" and "violates stop 0" in bad["message"]
    # the friction law's slip limit is an outcome of the motion, not a failure of the point
    res = sweep("simulate", {"v_b": [0.3]}, model="friction-stop", executor="serial",
                progress=False, options={"t_max": 2000.0})
    assert res.rows[0]["status"] == "ok" and res.rows[0]["sim_status"] == "slip_limit"


def test_stationary_failure_is_an_error_status_per_point(monkeypatch):
    def broken(model, order):
        raise ImportError("x")

    monkeypatch.setattr(task_mod, "stationary", broken)
    res = sweep("both", {"Delta": [0.05, 0.1]}, model="friction-stop", executor="serial",
                progress=False, options={"orders": (1, 2), "t_max": 1500.0})
    for r in res.rows:
        assert r["status"] == "partial" and r["sim_status"] == "stationary"
        assert r["order1_status"] == r["order2_status"] == "error"
        assert "order 1: ImportError: x" in r["message"]
    assert res.status == "partial"
    res = sweep("stationary", {"Delta": [0.05]}, model="friction-stop", executor="serial",
                progress=False)
    assert res.rows[0]["status"] == "error" and res.status == "error"


def test_stationary_adapter_picks_the_stable_nontrivial_solution(monkeypatch):
    from types import SimpleNamespace as NS

    def fake(model, order):
        sols = (NS(kind="trivial", x={"A": 0.0}, stable=False, frequency=math.nan,
                   impact_speed=0.0, impact_speed_lower=None, valid=False),
                NS(kind="nontrivial", x={"A": 0.3}, stable=False, frequency=1.1,
                   impact_speed=0.3, impact_speed_lower=None, valid=True),
                NS(kind="nontrivial", x={"A": 0.6 + order}, stable=True, frequency=0.9,
                   impact_speed=0.61, impact_speed_lower=None, valid=True))
        if model.values["Delta"] > 0.1:
            return NS(solutions=(), status="none", message="no nontrivial solution")
        if order == 2 and model.values["Delta"] > 0.06:
            raise ZeroDivisionError("float division by zero")
        return NS(solutions=sols, status="ok", message="ok")

    monkeypatch.setattr(task_mod, "stationary", fake)
    res = sweep("stationary", {"Delta": [0.05, 0.08, 0.2]}, model="friction-stop",
                executor="serial", progress=False)
    a, b, c = res.rows
    assert a["status"] == "ok" and a["order1_amplitude"] == 1.6 and a["order2_amplitude"] == 2.6
    assert a["order1_stable"] is True and a["order1_n_solutions"] == 3
    assert a["order1_impact_speed"] == 0.61 and a["order1_frequency"] == 0.9
    assert b["status"] == "partial" and b["order2_status"] == "error"
    assert "ZeroDivisionError" in b["message"] and b["order1_status"] == "ok"
    assert c["status"] == "ok" and c["order1_status"] == "none"
    assert c["order1_n_solutions"] == 0 and math.isnan(c["order1_amplitude"])


def test_stationary_task_first_order_closed_form():
    from vibroimpact.analysis.stationary import stationary

    assert task_mod.stationary is stationary  # the stationary task is wired
    res = sweep("stationary", {"Delta": [0.02, 0.05]}, model="friction-stop",
                executor="serial", progress=False, options={"orders": (1,)})
    # Eq. (38)/(40) at the Fig. 9 parameters: A1inf = sqrt(-8 beta_hat / (3 h3)), independent
    # of Delta; beta_hat = h1/2 + (1 - R)/pi
    beta_hat = -0.02 / 2 + (1 - 0.99) / math.pi
    A1 = math.sqrt(-8 * beta_hat / (3 * 0.05))
    for r in res.rows:
        assert r["status"] == "ok", r["message"]
        assert r["order1_amplitude"] == pytest.approx(A1, rel=1e-8)
        assert r["order1_stable"] is True


def test_both_task_compares_like_with_like_off_centre():
    # an off-centre backlash (examples/backlash_self_excited.toml, f0 = 0.3): the two stops'
    # speeds differ, and the simulation's column is the mean |v-| over the impacts of both;
    # the prediction's column is the same mean, so its error against the simulation is the
    # averaging error, O(eps^2) at order 2 (halving eps: at least 2**1.5 smaller), where the
    # upper stop's speed alone would be off by O(1)
    path = str(Path(__file__).resolve().parents[1] / "examples" / "backlash_self_excited.toml")
    errors = []
    for eps in (0.04, 0.02):
        res = sweep("both", {"h1": [-eps]}, {"R": 1 - eps}, model=path,
                    executor="serial", progress=False, options={"orders": (2,)})
        (r,) = res.rows
        assert r["status"] == "ok" and r["sim_stationary"], r["message"]
        errors.append(abs(r["order2_impact_speed"] - r["sim_impact_speed"]))
    assert errors[1] < errors[0] / 2**1.5
    assert errors[0] < 0.01 * r["sim_impact_speed"]


def test_stationary_task_of_a_ballistic_flight_is_not_applicable_with_the_reason():
    # stationary() of the bouncing ball gives BallisticStationary (xi, chi, take-off and impact
    # speeds), which the order{k}_* columns do not describe: a status that says so, not an
    # AttributeError
    path = str(Path(__file__).resolve().parents[1] / "examples" / "bouncing_ball.toml")
    cols, failed = task_mod.stationary_columns(vi.load_model(path), {"orders": (1,)})
    assert cols["order1_status"] == "not_applicable" and not failed
    assert "ballistic flight" in cols["order1_message"] and math.isnan(cols["order1_amplitude"])


# ------------------------------------------------------------------------------------ resume
calls: list[float] = []


def counted(model, x, **_):
    calls.append(x)
    if x == 99:
        raise KeyboardInterrupt  # an interruption in the middle of the sweep
    return {"f": 3.0 * x}


def test_resume_after_interruption(tmp_path):
    out = tmp_path / "sweep.csv"
    calls.clear()
    with pytest.raises(KeyboardInterrupt):
        sweep(counted, {"x": [0, 1, 2, 99, 4, 5]}, {"y": 1.0}, executor="serial", out=out,
              progress=False)
    assert calls == [0, 1, 2, 99]
    text = out.read_text().splitlines()
    assert text[0].startswith("# vibroimpact-sweep") and len(text) == 2 + 3
    # a write cut in the middle of a line (the process killed while appending)
    with open(out, "a") as fh:
        fh.write("7,4,1.0,ok,,12.")
    calls.clear()
    res = sweep(counted, {"x": [0, 1, 2, 3, 4, 5]}, {"y": 1.0}, executor="serial", out=out,
                progress=False)
    assert sorted(calls) == [3, 4, 5]  # only the missing points
    assert res.n_resumed == 3 and res.n_computed == 3 and res.status_counts == {"ok": 6}
    assert list(res.to_frame()["f"]) == [0.0, 3.0, 6.0, 9.0, 12.0, 15.0]
    # the file holds every point once, and reads back as the same rows
    df = pd.read_csv(out, comment=None, skiprows=1)
    assert sorted(df["x"]) == [0, 1, 2, 3, 4, 5]
    calls.clear()
    again = sweep(counted, {"x": [0, 1, 2, 3, 4, 5]}, {"y": 1.0}, executor="serial", out=out,
                  progress=False)
    assert calls == [] and again.n_computed == 0
    pd.testing.assert_frame_equal(frame(again), frame(res))
    # a different sweep in the same file is refused, not mixed
    with pytest.raises(SweepError, match="different sweep"):
        sweep(counted, {"x": [0, 1]}, {"y": 2.0}, executor="serial", out=out, progress=False)


def test_resume_retry_failed_and_growing_header(tmp_path):
    out = tmp_path / "s.csv"
    first = sweep(poly, {"x": [0, 1, 2, 3]}, executor="serial", out=out, progress=False)
    assert first.status_counts == {"ok": 3, "error": 1}
    header = out.read_text().splitlines()[1].split(",")
    assert "h" in header  # the late column was added to the header (file rewritten)
    again = sweep(poly, {"x": [0, 1, 2, 3]}, executor="serial", out=out, progress=False,
                  retry_failed=True)
    assert again.n_computed == 1 and again.n_resumed == 3


# --------------------------------------------------------------------------- workers that die
def test_process_worker_killed_mid_sweep(tmp_path):
    res = sweep(crash_once, {"x": [0, 1, 2, 3, 4, 5, 6, 7]}, {"marker": str(tmp_path)},
                executor="processes", workers=2, progress=False)
    assert (tmp_path / "crashed-3").exists()  # the worker did exit
    assert res.status_counts == {"ok": 8}
    assert list(res.to_frame()["f"]) == [2.0 * x for x in range(8)]
    assert res.to_frame().loc[3, "attempts"] == 2
    assert res.to_frame().loc[3, "pid"] != int((tmp_path / "crashed-3").read_text())


def test_point_that_always_kills_its_worker_is_an_error_the_others_complete():
    res = sweep(crash_always, {"x": [0, 1, 2, 3, 4, 5]}, executor="processes", workers=2,
                progress=False, max_attempts=2)
    df = res.to_frame()
    assert res.status_counts == {"ok": 5, "error": 1}
    assert df.loc[1, "status"] == "error" and "worker died 2 times" in df.loc[1, "message"]
    assert list(df.loc[df["status"] == "ok", "f"]) == [0.5, 2.5, 3.5, 4.5, 5.5]


def test_task_the_workers_cannot_import_is_an_error_per_point(monkeypatch):
    # a function of a module that exists only in this process (as in a notebook): it pickles
    # here, and fails to unpickle in the workers
    import sys
    import types

    mod = types.ModuleType("vi_sweep_only_here")

    def local(model, x, **_):
        return {"f": x}

    local.__module__ = mod.__name__
    local.__qualname__ = "local"
    mod.local = local
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    res = sweep(local, {"x": [0, 1, 2]}, executor="processes", workers=2, progress=False)
    assert res.status_counts == {"error": 3}
    assert all("could not be loaded in the worker" in m and "vi_sweep_only_here" in m
               for m in res.to_frame()["message"])
    assert list(res.to_frame()["attempts"]) == [1, 1, 1]  # not retried: it cannot work


def test_workers_load_kernels_from_the_disk_cache():
    kernel_cache_use(None, 0)  # compiled (or loaded) here, written to the on-disk cache
    res = sweep(kernel_cache_use, {"x": [0, 1, 2, 3]}, executor="processes", workers=2,
                progress=False)
    assert res.status_counts == {"ok": 4}, res.rows[0]["message"]
    # every worker process loaded the machine code from the cache: no compilation there
    assert (res.to_frame()["hits"] >= 1).all() and (res.to_frame()["misses"] == 0).all()


# ------------------------------------------------------------------------------------- dask
@pytest.mark.slow
@pytest.mark.ci
def test_dask_local_cluster_matches_serial():
    pytest.importorskip("distributed")
    kw = dict(model="mass-clearance", progress=False,
              options={"t_max": 400.0, "t_chunk": 200.0, "window": 20})
    varied = {"Delta": [0.5, 1.0, 2.0]}
    a = sweep("simulate", varied, {"R": 1.0}, executor="serial", **kw)
    b = sweep("simulate", varied, {"R": 1.0}, executor="dask", workers=2, **kw)
    assert b.executor.startswith("dask (LocalCluster")
    pd.testing.assert_frame_equal(frame(a), frame(b))


@pytest.mark.slow
@pytest.mark.ci
def test_dask_worker_killed_mid_sweep(tmp_path):
    distributed = pytest.importorskip("distributed")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as cluster, \
            distributed.Client(cluster) as client:
        res = sweep(crash_once, {"x": [0, 1, 2, 3, 4, 5, 6, 7]}, {"marker": str(tmp_path)},
                    executor=client, progress=False)
        assert res.executor.startswith("dask (tcp://127.0.0.1")
        # the same cluster by its address (the CLI's --scheduler)
        by_address = sweep(poly, {"x": [0, 1]}, scheduler=cluster.scheduler_address,
                           progress=False)
        assert by_address.executor == f"dask ({cluster.scheduler_address})"
        assert list(by_address.to_frame()["f"]) == [0.0, 1.0]
    assert (tmp_path / "crashed-3").exists()
    assert res.status_counts == {"ok": 8}
    assert list(res.to_frame()["f"]) == [2.0 * x for x in range(8)]
    assert res.to_frame().loc[3, "pid"] != int((tmp_path / "crashed-3").read_text())


# ------------------------------------------------------------------------- API and CLI checks
def test_bad_arguments_are_refused_up_front():
    with pytest.raises(SweepError, match="neither a parameter"):
        sweep("simulate", {"Deltaa": [0.1]}, model="friction-stop", executor="serial")
    with pytest.raises(vi.ModelError, match="R"):
        sweep("simulate", {"Delta": [0.1]}, {"R": 2.0}, model="friction-stop",
              executor="serial")
    with pytest.raises(SweepError, match="repeats"):
        sweep(poly, {"x": [1, 1]}, executor="serial")
    with pytest.raises(SweepError, match="needs model"):
        sweep("simulate", {"x": [1]}, executor="serial")
    with pytest.raises(SweepError, match="module level"):
        sweep(lambda model, x: {}, {"x": [1]}, executor="processes")
    with pytest.raises(SweepError, match="executor"):
        sweep(poly, {"x": [1]}, executor="threads")
    with pytest.raises(vi.ModelError, match="unknown model"):
        sweep("simulate", {"Delta": [0.1]}, model="no-such-model", executor="serial")


def test_result_frame_dataset_and_initial_states(monkeypatch):
    import xarray as xr  # in the [test] and [dask] extras: this branch runs in CI

    res = sweep(poly, {"x": [0, 1], "y": [0.0, 1.0, 2.0]}, executor="serial", progress=False)
    assert res.to_frame().shape[0] == 6
    ds = res.to_xarray()
    assert isinstance(ds, xr.Dataset)
    assert dict(ds.sizes) == {"x": 2, "y": 3}
    assert list(ds["x"].values) == [0, 1] and list(ds["y"].values) == [0.0, 1.0, 2.0]
    assert ds["f"].dims == ("x", "y")
    np.testing.assert_array_equal(ds["f"].values, [[0.0, 10.0, 20.0], [1.0, 11.0, 21.0]])
    assert ds["g"].sel(x=1, y=2.0).item() == pytest.approx(2 * math.sin(1))
    assert (ds["status"].values == "ok").all() and "index" not in ds
    assert ds.attrs["task"] == res.task and res.task.endswith("test_sweep.poly")
    assert ds.attrs["fixed"] == "{}" and ds.attrs["model"] == ""
    # without xarray: to_xarray() says what to install
    monkeypatch.setitem(sys.modules, "xarray", None)
    with pytest.raises(vi.VibroImpactError, match="pip install xarray"):
        res.to_xarray()
    monkeypatch.undo()
    assert sweep_mod.default_initial_state(vi.model("friction-stop")) == (0.0, 0.1)
    assert sweep_mod.default_initial_state(vi.model("oscillator-stop", Delta=0.02)) == (
        -0.02, 1.0)
    # a stop at s = -0.05 < 0 of friction-stop: s0 = 0 violates it, start on the stop instead
    s0, v0 = sweep_mod.default_initial_state(vi.model("friction-stop", Delta=-0.05))
    assert s0 == -0.05 and v0 < 0


def test_cli_sweep(tmp_path, capsys):
    out, png = tmp_path / "s.csv", tmp_path / "s.png"
    code = main(["sweep", "mass-clearance", "--vary", "Delta=0.5:1.5:3", "--set", "R=1",
                 "--what", "simulate", "--executor", "serial", "--v0", "0.5", "--t-max",
                 "300", "--window", "20", "--out", str(out), "--plot", str(png),
                 "--no-progress"])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "3 points (3 ok)" in text and "stationary" in text
    assert out.exists() and png.stat().st_size > 1000
    df = pd.read_csv(out, skiprows=1)
    assert np.allclose(df["sim_frequency"], math.pi * 0.5 / (2 * df["Delta"]), rtol=1e-12)
    code = main(["sweep", "mass-clearance", "--vary", "Delta=0.5,1", "--set", "R=1",
                 "--what", "simulate", "--executor", "serial", "--v0", "0.5", "--t-max",
                 "300", "--window", "20", "--json", "--no-progress"])
    import json

    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["status_counts"] == {"ok": 2} and len(data["rows"]) == 2
    assert main(["sweep", "mass-clearance", "--vary", "Delta=0.5:1"]) == 2  # usage error
    assert main(["sweep", "mass-clearance", "--vary", "Delta=1", "--set", "R=1",
                 "--vary", "Delta=2", "--no-progress"]) == 2  # bad input: Delta twice


def test_orders_are_1_and_or_2_in_the_cli(capsys):
    from vibroimpact.commands.sweep import parse_orders

    for what, order in (("stationary", "3"), ("both", "7"), ("both", "1,3"), ("both", "0")):
        code = main(["sweep", "friction-stop", "--vary", "Delta=0.01:0.02:2", "--what", what,
                     "--order", order, "--no-progress"])
        err = capsys.readouterr().err
        assert code == 2, (what, order, err)  # refused up front, as `vibroimpact stationary`
        assert err.count("\n") == 1 and "orders must be 1 and/or 2" in err, err
    assert parse_orders("2") == (2,) and parse_orders("2,1,2") == (2, 1)


def test_orders_are_validated_by_the_api():
    kw = dict(model="friction-stop", executor="serial", progress=False)
    for task, where, extra in (
            ("stationary", "options\\['orders'\\]", dict(options={"orders": (3,)})),
            ("both", "options\\['orders'\\]", dict(options={"orders": 7})),
            ("both", "options\\['orders'\\]", dict(options={"orders": ()})),
            ("stationary", "options\\['orders'\\]", dict(options={"orders": (1, 2.5)})),
            ("stationary", "options\\['orders'\\]", dict(options={"orders": True})),
            ("stationary", "options\\['orders'\\]", dict(options={"orders": "12"})),
            ("stationary", "fixed\\['orders'\\]", dict(fixed={"orders": 3}))):
        with pytest.raises(SweepError, match=where + r" = .*orders must be 1 and/or 2"):
            sweep(task, {"Delta": [0.01]}, **kw, **extra)
    with pytest.raises(SweepError, match=r"varied\['orders'\].*1 and/or 2"):
        sweep("stationary", {"Delta": [0.01], "orders": [1, 3]}, **kw)
    with pytest.raises(SweepError, match="the option is 'orders', 1 and/or 2"):
        sweep("stationary", {"Delta": [0.01]}, **kw, options={"order": 1})
    assert isinstance(SweepError("x"), vi.VibroImpactError)


def test_workers_are_refused_where_they_would_be_ignored(capsys):
    code = main(["sweep", "mass-clearance", "--vary", "Delta=1", "--workers", "2",
                 "--scheduler", "tcp://127.0.0.1:1", "--no-progress"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1, err
    assert "--scheduler" in err and "--workers" in err and "not allowed" in err
    with pytest.raises(SweepError, match="workers = 2 and scheduler = .* exclude each other"):
        sweep(poly, {"x": [1]}, workers=2, scheduler="tcp://127.0.0.1:1", progress=False)
    with pytest.raises(SweepError, match="does not apply to an executor instance"), \
            cf.ThreadPoolExecutor(1) as pool:
        sweep(poly, {"x": [1]}, executor=pool, workers=2, progress=False)
    fake_client = type("Client", (), {"submit": lambda *a, **k: None})()
    with pytest.raises(SweepError, match="does not apply to a distributed.Client"):
        sweep(poly, {"x": [1]}, executor=fake_client, workers=2, progress=False)
    with pytest.raises(SweepError, match="does not apply to executor='serial'"):
        sweep(poly, {"x": [1]}, executor="serial", workers=2, progress=False)
    for bad in (0, -1, 1.5, True):
        with pytest.raises(SweepError, match="must be a positive integer"):
            sweep(poly, {"x": [1]}, workers=bad, progress=False)


# ------------------------------------------------------------------------------ interruption
def _csv_rows(path: Path) -> list[str]:
    """The finished rows of a sweep file (after its comment and header lines)."""
    try:
        lines = path.read_text().splitlines()
    except FileNotFoundError:
        return []
    return lines[2:]


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state not in ("Z", "X")  # a zombie (no reaper in a container) is gone too


def test_interrupt_terminates_running_workers_and_keeps_finished_rows(tmp_path):
    # points 2.. sleep for a minute in their workers: the sweep must not wait for them
    out = tmp_path / "s.csv"
    stop = threading.Event()

    def interrupt_after_two_rows():
        deadline = time.monotonic() + 30.0
        while not stop.is_set() and time.monotonic() < deadline:
            if len(_csv_rows(out)) >= 2:
                time.sleep(0.2)  # the sleepers are running now
                if not stop.is_set():
                    os.kill(os.getpid(), signal.SIGINT)
                return
            time.sleep(0.02)

    handler = signal.getsignal(signal.SIGINT)
    thread = threading.Thread(target=interrupt_after_two_rows, daemon=True)
    thread.start()
    t0 = time.monotonic()
    try:
        with pytest.raises(SweepInterrupted) as info:
            sweep(nap, {"x": [0, 1, 2, 3, 4, 5]}, executor="processes", workers=2, out=out,
                  progress=False)
    finally:
        stop.set()
        thread.join()
    elapsed = time.monotonic() - t0
    assert elapsed < 20.0  # not the minute of the sleeping points
    assert isinstance(info.value, KeyboardInterrupt)
    assert (info.value.done, info.value.total, info.value.out) == (2, 6, str(out))
    assert "2 of 6 points done" in str(info.value) and str(out) in str(info.value)
    assert signal.getsignal(signal.SIGINT) is handler  # restored
    df = pd.read_csv(out, skiprows=1)
    assert sorted(df["x"]) == [0, 1] and list(df["status"]) == ["ok", "ok"]
    # the workers (of the rows, and so the ones sleeping on points 2, 3) are gone
    pids = {int(w.rsplit(":", 1)[1]) for w in df["worker"]}
    assert not [pid for pid in pids if _alive(pid)]
    # resume: only the missing points (the sleepers replaced by quick ones here)
    res = sweep(nap, {"x": [0, 1, -2, -3]}, executor="serial", out=out, progress=False)
    assert res.n_resumed == 2 and res.n_computed == 2 and res.status_counts == {"ok": 4}


def test_cli_sigint_stops_promptly_without_traceback_and_resumes(tmp_path, capsys):
    out = tmp_path / "t.csv"
    cmd = [sys.executable, "-m", "vibroimpact", "sweep", "friction-stop", "--vary",
           "Delta=0.0025:0.2:400", "--what", "simulate", "--workers", "2", "--out", str(out),
           "--no-progress"]
    # a session of its own: SIGINT goes to the whole process group (parent, forkserver and
    # workers), as a terminal's Ctrl-C and timeout(1) send it
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                            start_new_session=True)
    try:
        deadline = time.monotonic() + 60.0
        while len(_csv_rows(out)) < 3 and proc.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        assert proc.poll() is None, proc.communicate()
        assert len(_csv_rows(out)) >= 3, "no rows after 60 s"
        t0 = time.monotonic()
        os.killpg(proc.pid, signal.SIGINT)
        time.sleep(0.2)
        try:  # a second Ctrl-C while it stops
            os.killpg(proc.pid, signal.SIGINT)
        except ProcessLookupError:
            pass
        _, err = proc.communicate(timeout=15.0)
        elapsed = time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.communicate()
    assert elapsed < 10.0, elapsed
    assert proc.returncode == 130, err
    assert "Traceback" not in err, err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("vibroimpact: error: interrupted: the sweep stopped with ")
    assert f"of 400 points done; the finished rows are in {out}" in lines[0]
    # the file holds the rows finished before the interruption, whole
    df = pd.read_csv(out, skiprows=1)
    n = len(df)
    assert 3 <= n < 400 and f"with {n} of 400" in lines[0]
    assert (df["status"] == "ok").all() and df["sim_impact_speed"].notna().all()
    pids = {int(w.rsplit(":", 1)[1]) for w in df["worker"]}
    assert not [pid for pid in pids if _alive(pid)]
    # the same sweep resumes from them (here over the finished points only: nothing to run)
    values = ",".join(repr(float(v)) for v in df["Delta"])
    code = main(["sweep", "friction-stop", "--vary", f"Delta={values}", "--what", "simulate",
                 "--out", str(out), "--no-progress"])
    text = capsys.readouterr().out
    assert code == 0 and f"0 computed, {n} resumed" in text, text


# ---------------------------------------------------------------------- result convention
def test_result_follows_the_convention(capsys):
    import json

    from vibroimpact.results import PROVENANCE_KEYS, Result

    res = sweep(poly, {"x": [0, 1, 2, 3]}, {"y": 0.5}, executor="serial", progress=False)
    assert isinstance(res, Result)
    assert res.status == "partial"  # x = 2 fails, the others do not
    assert res.message.startswith("4 points (1 error, 3 ok)")
    assert "point 2: ValueError: x = 2 is not allowed here" in res.message
    d = json.loads(res.to_json())
    assert list(d)[:4] == ["type", "status", "message", "provenance"]
    assert d["type"] == "SweepResult" and tuple(d["provenance"]) == PROVENANCE_KEYS
    prov = d["provenance"]
    assert prov["model"] is None and prov["method"] == res.task and prov["order"] is None
    assert prov["options"]["varied"] == {"x": [0, 1, 2, 3]}
    assert prov["options"]["fixed"] == {"y": 0.5} and prov["options"]["executor"] == "serial"
    assert d["varied"] == {"x": [0, 1, 2, 3]} and d["status_counts"] == {"ok": 3, "error": 1}
    assert [r["f"] for r in d["rows"]] == [5.0, 6.0, None, 14.0]  # NaN as null
    assert "params" not in json.dumps(d)
    assert res.to_frame().shape == (4, len(res.columns))
    ok = sweep("stationary", {"Delta": [0.02]}, model="friction-stop", executor="serial",
               progress=False, options={"orders": (1,)})
    assert ok.status == "ok" and ok.provenance.model == "friction-stop"
    assert ok.provenance.method == "stationary" and ok.provenance.order == 1
    assert ok.provenance.options["options"] == {"orders": [1]}
    # the CLI's --json is exactly to_dict()
    argv = ["sweep", "mass-clearance", "--vary", "Delta=0.5,1", "--set", "R=1", "--what",
            "simulate", "--executor", "serial", "--v0", "0.5", "--t-max", "300", "--window",
            "20", "--json", "--no-progress"]
    assert main(argv) == 0
    data = json.loads(capsys.readouterr().out)
    again = sweep("simulate", {"Delta": [0.5, 1.0]}, {"R": 1.0}, model="mass-clearance",
                  executor="serial", progress=False,
                  options={"v0": 0.5, "t_max": 300.0, "window": 20})
    expected = json.loads(again.to_json())
    for x in (data, expected):  # differ between runs by nature
        x.pop("elapsed")
        x["provenance"].pop("created")
        for r in x["rows"]:
            for k in VOLATILE:
                r.pop(k)
    assert data == expected
