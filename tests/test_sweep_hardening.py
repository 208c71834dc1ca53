"""Sweeps under attack: huge grids, bad output paths, a killed forkserver, two writers of one
file, damaged files to resume from, a SIGKILLed parent, and grid values as written."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import pandas as pd
import pytest

from vibroimpact.cli import main
from vibroimpact.sweep import MAX_POINTS, SweepError, sweep
from vibroimpact.sweep.grid import Grid, decimal_axis

SRC = str(Path(__file__).resolve().parents[1] / "src")


# ------------------------------------------------------------- user tasks (module level: picklable)
def poly(model, x, y=0.0, **_):
    return {"f": x**2 + 10 * y}


def kill_forkserver_once(model, x, marker, **_):
    """At x = 2, the first time: kill the forkserver (this worker's parent), then exit."""
    flag = Path(marker) / "killed"
    if x == 2 and not flag.exists():
        flag.write_text(str(os.getppid()))
        os.kill(os.getppid(), signal.SIGKILL)
        os._exit(13)
    return {"f": 2.0 * x}


def held(model, x, marker, **_):
    """At x = 0, until killed (at most 60 s); quick at every other point."""
    if x == 0 and not Path(marker, "killed").exists():
        Path(marker, f"held-{os.getpid()}").write_text(str(os.getppid()))
        time.sleep(60.0)
    return {"f": 2.0 * x}


def wait_for(model, x, marker, **_):
    """Writes its pid, then sleeps until the file ``go`` appears in ``marker`` (at most 60 s)."""
    Path(marker, f"pid-{os.getpid()}").write_text("")
    deadline = time.monotonic() + 60.0
    while not Path(marker, "go").exists() and time.monotonic() < deadline:
        time.sleep(0.02)
    return {"f": float(x)}


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except (FileNotFoundError, ProcessLookupError, IndexError):
        return False
    return state not in ("Z", "X")  # a zombie (no reaper in a container) is gone too


def _ppid(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[1])


def _children(pid: int) -> list[int]:
    out = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if _ppid(int(p.name)) == pid:
                    out.append(int(p.name))
            except (FileNotFoundError, ProcessLookupError, IndexError, ValueError):
                pass
    return out


# ------------------------------------------------------------------ item: unbounded grids
def test_a_grid_beyond_the_limit_is_refused_before_it_is_built():
    t0 = time.monotonic()
    # 10^9 points from three small axes, and one axis of 10^9 values: neither is materialised
    with pytest.raises(SweepError, match=f"limit of {MAX_POINTS} points.*MAX_POINTS"):
        sweep(poly, {"x": range(1000), "y": range(1000), "z": range(1000)}, executor="serial")
    with pytest.raises(SweepError, match="1000000000 points.*about 2.5 TB"):
        sweep(poly, {"x": range(10**9)}, executor="serial")
    with pytest.raises(SweepError, match="more than 1000000 values"):
        sweep(poly, {"x": iter(range(10**9))}, executor="serial")
    assert time.monotonic() - t0 < 5.0
    # within the limit the grid is computed point by point, not stored
    g = Grid({"x": range(1000), "y": range(1000)})
    assert g.size == MAX_POINTS and g.point(123_456) == {"x": 123, "y": 456}
    assert g.index({"x": 123, "y": 456}) == 123_456 and g.index({"x": 0.5, "y": 1}) is None


def test_cli_huge_range_refused_in_one_line_under_an_address_space_limit(tmp_path):
    # 1 GiB of address space: the serial sweep of three points runs in ~0.6 GB of it; the
    # 10^9-point range asked for 23 GB before the check
    limit = 1 << 30
    code = ("import resource, sys; "
            f"resource.setrlimit(resource.RLIMIT_AS, ({limit}, {limit})); "
            "from vibroimpact.cli import main; sys.exit(main(sys.argv[1:]))")
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    base = [sys.executable, "-c", code, "sweep", "friction-stop", "--what", "stationary",
            "--order", "1", "--executor", "serial", "--no-progress"]
    huge = subprocess.run([*base, "--vary", "Delta=0.01:0.1:1000000000"], env=env,
                          capture_output=True, text=True, timeout=120)
    assert huge.returncode == 2, huge.stderr
    lines = huge.stderr.strip().splitlines()
    assert len(lines) == 1 and "limit of 1000000 points" in lines[0], huge.stderr
    assert "Traceback" not in huge.stderr and "MemoryError" not in huge.stderr
    # the product of axes within the limit each, and a small sweep under the same limit
    prod = subprocess.run([*base, "--vary", "Delta=0.01:0.1:10000", "--vary",
                           "R=0.9:0.99:10000"], env=env, capture_output=True, text=True,
                          timeout=120)
    assert prod.returncode == 2 and "100000000 points" in prod.stderr, prod.stderr
    small = subprocess.run([*base, "--vary", "Delta=0.01:0.05:3"], env=env,
                           capture_output=True, text=True, timeout=300)
    assert small.returncode == 0, small.stderr
    assert "3 points (3 ok)" in small.stdout


# ---------------------------------------------------------------- item: outputs checked first
def test_bad_plot_path_or_format_refused_before_any_point(tmp_path, capsys):
    out = tmp_path / "s.csv"
    argv = ["sweep", "mass-clearance", "--vary", "Delta=0.5:1.5:3", "--set", "R=1", "--what",
            "simulate", "--executor", "serial", "--no-progress", "--out", str(out)]
    for plot, why in ((tmp_path / "s.xyz", "unsupported format"),
                      (tmp_path, "is a directory")):
        t0 = time.monotonic()
        assert main([*argv, "--plot", str(plot)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "--plot" in err and why in err, err
        assert not out.exists()  # nothing was computed
        assert time.monotonic() - t0 < 5.0
    blocker = tmp_path / "file"
    blocker.write_text("")
    assert main([*argv[:-1], str(blocker / "s.csv")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "--out" in err and "cannot create the directory" in err


def test_out_into_a_missing_directory_and_values_as_written(tmp_path, capsys):
    out = tmp_path / "new" / "dir" / "s.csv"  # created, as simulate --out does
    code = main(["sweep", "mass-clearance", "--vary", "Delta=0.01:0.1:10", "--set", "R=1",
                 "--what", "simulate", "--executor", "serial", "--v0", "0.5", "--t-max",
                 "20", "--t-chunk", "20", "--window", "4", "--out", str(out), "--no-progress"])
    text = capsys.readouterr().out
    assert code == 0, text
    # numpy.linspace(0.01, 0.1, 10)[1] is 0.020000000000000004: written as the user wrote it
    assert "0.020000000000000004" not in out.read_text()
    df = pd.read_csv(out, skiprows=1, dtype={"Delta": str})
    assert list(df["Delta"]) == ["0.01", "0.02", "0.03", "0.04", "0.05", "0.06", "0.07",
                                 "0.08", "0.09", "0.1"]
    assert "\n 0.02 " in text or "\n0.02 " in text
    # the values are the exact decimals, and the ends are kept
    assert decimal_axis(0.01, 0.1, 10) == [k / 100 for k in range(1, 11)]
    assert decimal_axis(1e-3, 1.0, 4, log=True) == [0.001, 0.01, 0.1, 1.0]
    # values that are not short decimals are left as computed (within rounding)
    third = decimal_axis(0.0, 1.0, 4)[1]
    assert abs(third - 1 / 3) < 1e-15


# --------------------------------------------------------------- item: a killed forkserver
def test_forkserver_killed_with_its_worker_is_replaced_and_the_sweep_completes(tmp_path):
    # as `pkill -9 -f forkserver` does (the workers are forks of it: the same command line):
    # the forkserver and its worker killed together, from outside, in the middle of a point
    def killer():
        deadline = time.monotonic() + 60.0
        while time.monotonic() < deadline:
            held_files = list(tmp_path.glob("held-*"))
            if held_files:
                worker = int(held_files[0].name[5:])
                forkserver = int(held_files[0].read_text())
                (tmp_path / "killed").write_text(f"{forkserver} {worker}")
                for pid in (forkserver, worker):
                    os.kill(pid, signal.SIGKILL)
                return
            time.sleep(0.02)

    thread = threading.Thread(target=killer, daemon=True)
    thread.start()
    res = sweep(held, {"x": [0, 1, 2, 3, 4, 5]}, {"marker": str(tmp_path)},
                executor="processes", workers=1, progress=False)
    thread.join()
    forkserver, worker = map(int, (tmp_path / "killed").read_text().split())
    assert not _alive(forkserver) and not _alive(worker)
    assert res.status == "ok" and res.status_counts == {"ok": 6}
    assert list(res.to_frame()["f"]) == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]
    assert res.to_frame()["attempts"][0] == 2


def test_killed_forkserver_is_replaced_and_the_sweep_completes(tmp_path):
    res = sweep(kill_forkserver_once, {"x": [0, 1, 2, 3, 4, 5]}, {"marker": str(tmp_path)},
                executor="processes", workers=1, progress=False)
    killed = int((tmp_path / "killed").read_text())
    assert not _alive(killed)
    assert res.status == "ok" and res.status_counts == {"ok": 6}
    assert list(res.to_frame()["f"]) == [0.0, 2.0, 4.0, 6.0, 8.0, 10.0]


def test_pool_that_fails_at_submission_is_replaced(monkeypatch):
    # a dead forkserver that is not yet seen dead: ProcessPoolExecutor.submit forks a new
    # worker through it and fails with EOFError (the traceback of a killed forkserver)
    import concurrent.futures as cf

    real = cf.ProcessPoolExecutor.submit
    fails = {"n": 0}

    def submit(self, *args, **kw):
        if fails["n"] < 2:
            fails["n"] += 1
            raise EOFError("unexpected EOF")
        return real(self, *args, **kw)

    monkeypatch.setattr(cf.ProcessPoolExecutor, "submit", submit)
    res = sweep(poly, {"x": [0, 1, 2]}, executor="processes", workers=1, progress=False)
    assert fails["n"] == 2 and res.status_counts == {"ok": 3}
    assert list(res.to_frame()["attempts"]) == [1, 1, 1]


def test_pool_that_cannot_be_restarted_stops_in_one_line_with_a_resume_hint(tmp_path,
                                                                           monkeypatch):
    import concurrent.futures as cf

    def submit(self, *args, **kw):
        raise ConnectionRefusedError(111, "Connection refused")

    monkeypatch.setattr(cf.ProcessPoolExecutor, "submit", submit)
    out = tmp_path / "s.csv"
    with pytest.raises(SweepError) as info:
        sweep(poly, {"x": [0, 1, 2]}, executor="processes", workers=1, progress=False,
              out=out)
    msg = str(info.value)
    assert "\n" not in msg and "could not be restarted" in msg
    assert f"0 of 3 points done; the finished rows are in {out}" in msg
    assert "run the same sweep again to resume" in msg


# -------------------------------------------------------- item: two writers of the same file
def test_second_writer_of_the_same_file_is_refused(tmp_path):
    out = tmp_path / "s.csv"
    marker = tmp_path / "m"
    marker.mkdir()
    first: dict = {}

    def run_first():
        first["res"] = sweep(wait_for, {"x": [0, 1, 2]}, {"marker": str(marker)},
                             executor="serial", out=out, progress=False)

    thread = threading.Thread(target=run_first)
    thread.start()
    try:
        deadline = time.monotonic() + 30.0
        while not list(marker.glob("pid-*")) and time.monotonic() < deadline:
            time.sleep(0.02)
        before = out.read_bytes()
        with pytest.raises(SweepError, match="being written by another sweep running now"):
            sweep(wait_for, {"x": [0, 1, 2]}, {"marker": str(marker)}, executor="serial",
                  out=out, progress=False)
        assert out.read_bytes() == before
    finally:
        (marker / "go").write_text("")
        thread.join(60.0)
    assert first["res"].status_counts == {"ok": 3}
    df = pd.read_csv(out, skiprows=1)
    assert sorted(df["x"]) == [0, 1, 2]  # each point once
    # the lock is released at the end: the same sweep resumes (nothing left to compute)
    again = sweep(wait_for, {"x": [0, 1, 2]}, {"marker": str(marker)}, executor="serial",
                  out=out, progress=False)
    assert again.n_resumed == 3 and again.n_computed == 0


def test_second_writer_in_another_process_is_refused(tmp_path):
    out = tmp_path / "s.csv"
    marker = tmp_path / "m"
    marker.mkdir()
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            "import test_sweep_hardening as t; "
            "from vibroimpact.sweep import sweep; "
            f"sweep(t.wait_for, {{'x': [0, 1]}}, {{'marker': {str(marker)!r}}}, executor='serial', "
            f"out={str(out)!r}, progress=False)")
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    try:
        deadline = time.monotonic() + 60.0
        while not list(marker.glob("pid-*")) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert list(marker.glob("pid-*")), "the first sweep did not start"
        with pytest.raises(SweepError, match="being written by another sweep"):
            sweep(wait_for, {"x": [0, 1]}, {"marker": str(marker)}, executor="serial",
                  out=out, progress=False)
    finally:
        (marker / "go").write_text("")
        proc.wait(60.0)
    assert proc.returncode == 0
    assert sorted(pd.read_csv(out, skiprows=1)["x"]) == [0, 1]


# ------------------------------------------------------------- item: damaged files on resume
def _written(tmp_path) -> Path:
    out = tmp_path / "s.csv"
    sweep(poly, {"x": [0, 1, 2, 3]}, {"y": 1.0}, executor="serial", out=out, progress=False)
    return out


def _edit_lines(path: Path, edit) -> bytes:
    lines = path.read_text().splitlines(keepends=True)
    edit(lines)
    path.write_text("".join(lines))
    return path.read_bytes()


def _set_field(line: str, col: int, value: str) -> str:
    fields = line.rstrip("\n").split(",")
    fields[col] = value
    return ",".join(fields) + "\n"


@pytest.mark.parametrize("damage, match", [
    (lambda ls: ls.pop(1), r"line 2: the column header should start with index,x,y,status"),
    (lambda ls: ls.insert(3, "this is not a row\n"), r"line 4: 1 fields where the header has"),
    (lambda ls: ls.append(ls[3]), r"line 7: the point x=1 is already in line 4"),
    (lambda ls: ls.__setitem__(3, _set_field(ls[3], 0, "99")),
     r"line 4: index 99 is out of range: the grid has 4 points"),
    (lambda ls: ls.__setitem__(3, _set_field(ls[3], 0, "-1")),
     r"line 4: index -1 is not a point number"),
    (lambda ls: ls.__setitem__(3, _set_field(ls[3], 0, "2")),
     r"line 4: the row x=1 with index 2 conflicts with the grid \(it is point 1"),
    (lambda ls: ls.__setitem__(4, _set_field(ls[4], 1, "7")),
     r"line 5: the row x=7 with index 2 conflicts with the grid \(point 2 of the grid is "
     r"x=2\)"),
    (lambda ls: ls.__setitem__(3, _set_field(ls[3], 2, "5.0")),
     r"line 4: y = 5.0 conflicts with the fixed value y = 1.0"),
])
def test_damaged_file_is_refused_with_its_line_and_left_untouched(tmp_path, damage, match):
    out = _written(tmp_path)
    before = _edit_lines(out, damage)
    with pytest.raises(SweepError, match=match) as info:
        sweep(poly, {"x": [0, 1, 2, 3]}, {"y": 1.0}, executor="serial", out=out,
              progress=False)
    assert "left as it is" in str(info.value) and "\n" not in str(info.value)
    assert out.read_bytes() == before


def test_binary_file_is_refused_not_a_traceback(tmp_path, capsys):
    out = tmp_path / "s.csv"
    data = bytes(range(256)) * 4
    out.write_bytes(data)
    with pytest.raises(SweepError, match=r"line 2: not text \(byte 128 is not UTF-8\)"):
        sweep(poly, {"x": [0, 1]}, executor="serial", out=out, progress=False)
    assert out.read_bytes() == data
    code = main(["sweep", "mass-clearance", "--vary", "Delta=1", "--set", "R=1", "--what",
                 "simulate", "--executor", "serial", "--no-progress", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "not text" in err and "Traceback" not in err
    assert out.read_bytes() == data


def test_api_out_into_a_missing_directory(tmp_path):
    out = tmp_path / "a" / "b" / "s.csv"
    res = sweep(poly, {"x": [0, 1]}, executor="serial", out=out, progress=False)
    assert res.out == str(out) and sorted(pd.read_csv(out, skiprows=1)["x"]) == [0, 1]
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(SweepError, match="cannot create the directory"):
        sweep(poly, {"x": [0, 1]}, executor="serial", out=blocker / "s.csv", progress=False)


def test_resume_over_another_grid_of_the_same_sweep(tmp_path):
    # the rows are matched on their values: a sub-grid or a larger grid resumes from them
    out = _written(tmp_path)
    sub = sweep(poly, {"x": [3, 1]}, {"y": 1.0}, executor="serial", out=out, progress=False)
    assert sub.n_resumed == 2 and sub.n_computed == 0
    assert [r["f"] for r in sub.rows] == [19.0, 11.0]
    more = sweep(poly, {"x": [0, 1, 2, 3, 4]}, {"y": 1.0}, executor="serial", out=out,
                 progress=False)
    assert more.n_resumed == 4 and more.n_computed == 1
    meta = json.loads(out.read_text().splitlines()[0].split(" ", 2)[2])
    assert meta["grid"] is None  # rows of several grids: the index is no longer checked
    again = sweep(poly, {"x": [0, 1, 2, 3, 4]}, {"y": 1.0}, executor="serial", out=out,
                  progress=False)
    assert again.n_computed == 0 and again.n_resumed == 5
    # a point twice is refused whatever the grid
    _edit_lines(out, lambda ls: ls.append(ls[2]))
    with pytest.raises(SweepError, match="is already in line 3"):
        sweep(poly, {"x": [0, 1]}, {"y": 1.0}, executor="serial", out=out, progress=False)


# ---------------------------------------------------------- item: die with the parent process
def test_workers_forkserver_and_tracker_die_with_a_killed_sweep(tmp_path):
    marker = tmp_path / "m"
    marker.mkdir()
    code = (f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); "
            "import test_sweep_hardening as t; "
            "from vibroimpact.sweep import sweep; "
            f"sweep(t.wait_for, {{'x': [0, 1, 2, 3]}}, {{'marker': {str(marker)!r}}}, workers=2, "
            "progress=False)")
    env = {**os.environ, "PYTHONPATH": SRC + os.pathsep + os.environ.get("PYTHONPATH", "")}
    proc = subprocess.Popen([sys.executable, "-c", code], env=env)
    try:
        deadline = time.monotonic() + 90.0
        while len(list(marker.glob("pid-*"))) < 2 and time.monotonic() < deadline:
            time.sleep(0.05)
        workers = [int(p.name[4:]) for p in marker.glob("pid-*")]
        assert len(workers) == 2, "the workers did not start"
        forkserver = {_ppid(w) for w in workers}
        helpers = set(_children(proc.pid))  # the forkserver and the resource tracker
        assert forkserver <= helpers and len(helpers) >= 2, (forkserver, helpers)
        proc.kill()  # SIGKILL: no clean-up of its own
        proc.wait(10.0)
        gone = set(workers) | helpers
        deadline = time.monotonic() + 10.0
        while [p for p in gone if _alive(p)] and time.monotonic() < deadline:
            time.sleep(0.05)
        assert not [p for p in gone if _alive(p)]
    finally:
        (marker / "go").write_text("")
        if proc.poll() is None:
            proc.kill()


def test_bad_executor_and_max_attempts_are_refused_before_the_output_is_touched(tmp_path):
    out = tmp_path / "o.csv"
    for kw, frag in (({"executor": "bogus"}, "executor = 'bogus' is not one of"),
                     ({"executor": "serial", "max_attempts": "x"}, "must be an integer >= 1")):
        with pytest.raises(SweepError, match=frag):
            sweep(poly, {"x": [0, 1]}, out=out, progress=False, **kw)
        assert not out.exists()


def test_duplicate_axis_values_are_found_in_linear_time():
    t0 = time.monotonic()
    with pytest.raises(SweepError, match="repeats"):
        Grid({"a": [0.0] * 200_000})
    assert time.monotonic() - t0 < 5.0
