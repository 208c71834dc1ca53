"""Sweeps: the same rows from every executor, failures recorded per point, resume from the CSV
after an interruption, dask LocalCluster on loopback, and a worker killed mid-sweep."""

from __future__ import annotations

import importlib
import math
import os
from pathlib import Path

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.cli import main
from vibroimpact.sweep import SweepError, SweepResult, sweep

sweep_mod = importlib.import_module("vibroimpact.sweep")  # vibroimpact.sweep is the function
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
    """Simulates in the worker and reports how its integrator kernel was obtained."""
    from vibroimpact.simulate.codegen import kernel_module

    m = vi.model("friction-stop", Delta=0.05 + 0.01 * x)
    vi.simulate(m, 0.0, 0.1, 20.0, method="dopri5", rtol=1e-8)
    k = kernel_module(m).integrate
    sig = next(iter(k.signatures))
    return {"hits": k.stats.cache_hits.get(sig, 0), "misses": k.stats.cache_misses.get(sig, 0)}


def frame(res: SweepResult):
    return res.frame.drop(columns=VOLATILE)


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
    assert list(a.frame["Delta"]) == [0.5, 1.0, 2.0] * 2
    # R = 1: stationary at the initial speed, omega = pi v / (2 Delta) (flights 2 Delta / v)
    el = a.frame[a.frame["R"] == 1.0]
    assert np.allclose(el["sim_impact_speed"], 0.7, rtol=1e-12)
    assert np.allclose(el["sim_frequency"], math.pi * 0.7 / (2 * el["Delta"]), rtol=1e-12)
    assert el["sim_stationary"].all()
    # R < 1: the speed decays geometrically, never stationary
    assert set(a.frame[a.frame["R"] == 0.9]["sim_status"]) <= {"not_stationary", "no_impacts",
                                                                "too_few_impacts"}
    assert not a.frame[a.frame["R"] == 0.9]["sim_stationary"].any()


def test_user_function_rows_and_failures_processes():
    res = sweep(poly, {"x": [0, 1, 2, 3], "y": [0.5, 1.5]}, executor="processes", workers=2,
                progress=False)
    df = res.frame.set_index(["x", "y"])
    assert res.status_counts == {"ok": 6, "error": 2}
    assert df.loc[(1, 1.5), "f"] == 1 + 15
    bad = df.loc[2]
    assert (bad["status"] == "error").all()
    assert bad["message"].str.contains("ValueError: x = 2 is not allowed here").all()
    assert bad["f"].isna().all()
    assert df.loc[(3, 0.5), "h"] == 1.0 and math.isnan(df.loc[(0, 0.5), "h"])
    assert "failures" in res.summary() and "x = 2 is not allowed" in res.summary()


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


def test_stationary_unavailable_is_an_error_status_per_point(monkeypatch):
    monkeypatch.setattr(sweep_mod, "_stationary_function", lambda: (None, "ImportError: x"))
    res = sweep("both", {"Delta": [0.05, 0.1]}, model="friction-stop", executor="serial",
                progress=False, options={"orders": (1, 2), "t_max": 1500.0})
    for r in res.rows:
        assert r["status"] == "partial" and r["sim_status"] == "stationary"
        assert r["order1_status"] == r["order2_status"] == "unavailable"
        assert "vibroimpact.stationary is not available" in r["message"]
    res = sweep("stationary", {"Delta": [0.05]}, model="friction-stop", executor="serial",
                progress=False)
    assert res.rows[0]["status"] == "error"


def test_stationary_adapter_picks_the_stable_nontrivial_solution(monkeypatch):
    from types import SimpleNamespace as NS

    def fake(model, order):
        sols = (NS(kind="trivial", x={"A": 0.0}, stable=False, frequency=math.nan,
                   impact_speed=0.0, valid=False),
                NS(kind="nontrivial", x={"A": 0.3}, stable=False, frequency=1.1,
                   impact_speed=0.3, valid=True),
                NS(kind="nontrivial", x={"A": 0.6 + order}, stable=True, frequency=0.9,
                   impact_speed=0.61, valid=True))
        if model.values["Delta"] > 0.1:
            return NS(solutions=(), status="none", message="no nontrivial solution")
        if order == 2 and model.values["Delta"] > 0.06:
            raise ZeroDivisionError("float division by zero")
        return NS(solutions=sols, status="ok", message="ok")

    monkeypatch.setattr(sweep_mod, "_stationary_function", lambda: (fake, None))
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
    if sweep_mod._stationary_function()[0] is None:
        pytest.skip("vibroimpact.stationary is not available")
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
    assert list(res.frame["f"]) == [0.0, 3.0, 6.0, 9.0, 12.0, 15.0]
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
    assert list(res.frame["f"]) == [2.0 * x for x in range(8)]
    assert res.frame.loc[3, "attempts"] == 2
    assert res.frame.loc[3, "pid"] != int((tmp_path / "crashed-3").read_text())


def test_point_that_always_kills_its_worker_is_an_error_the_others_complete():
    res = sweep(crash_always, {"x": [0, 1, 2, 3, 4, 5]}, executor="processes", workers=2,
                progress=False, max_attempts=2)
    df = res.frame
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
               for m in res.frame["message"])
    assert list(res.frame["attempts"]) == [1, 1, 1]  # not retried: it cannot work


def test_workers_load_kernels_from_the_disk_cache():
    kernel_cache_use(None, 0)  # compiled (or loaded) here, written to the on-disk cache
    res = sweep(kernel_cache_use, {"x": [0, 1, 2, 3]}, executor="processes", workers=2,
                progress=False)
    assert res.status_counts == {"ok": 4}, res.rows[0]["message"]
    # every worker process loaded the machine code from the cache: no compilation there
    assert (res.frame["hits"] >= 1).all() and (res.frame["misses"] == 0).all()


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
        assert list(by_address.frame["f"]) == [0.0, 1.0]
    assert (tmp_path / "crashed-3").exists()
    assert res.status_counts == {"ok": 8}
    assert list(res.frame["f"]) == [2.0 * x for x in range(8)]
    assert res.frame.loc[3, "pid"] != int((tmp_path / "crashed-3").read_text())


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


def test_result_frame_dataset_and_initial_states():
    res = sweep(poly, {"x": [0, 1], "y": [0.0, 1.0, 2.0]}, executor="serial", progress=False)
    assert res.frame.shape[0] == 6
    try:
        import xarray  # noqa: F401
    except ImportError:
        assert res.dataset is None
    else:
        ds = res.dataset
        assert ds["f"].shape == (2, 3)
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
                 "--vary", "Delta=2", "--no-progress"]) == 1
