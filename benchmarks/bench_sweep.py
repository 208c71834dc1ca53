"""The Fig. 10 sweep: serial against 2 worker processes, measured in the same run.

Sweep: friction-stop (Sec. 4.3, Eq. 33), h1 = -0.02, h2 = -0.1, h3 = 0.05, R = 0.99, Delta from
0.0025 to 0.2 (N = 100 values); at each point the simulation to stationarity (from the Fig. 9
initial state (0, 0.1), measured over the last 50 impacts) and the stationary predictions of
orders 1 and 2 (task "both", the default; or "simulate" alone).

Rows (best of --repeat rounds each, serial and parallel rounds interleaved):
  serial, warm      this process, its per-process state warm (numba kernels loaded, the
                    symbolic slow flow derived once before timing)
  2 procs, warm     a ProcessPoolExecutor kept across sweeps, each worker warmed the same way
  2 procs, cold     executor="processes": pool start-up and each worker's first-point set-up
                    (imports, kernel load from the on-disk numba cache, the symbolic
                    transformation and averaging) included
Speed-up = serial warm / 2 procs warm. The numba cache is warmed before anything is timed.
The set-up per process (symbolic derivation) is printed apart: it is not cached on disk, so
each new worker process pays it once.

Run:  python benchmarks/bench_sweep.py [--points N] [--repeat N] [--what both|simulate]
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import importlib
import os
import time

import numpy as np

import vibroimpact as vi

sweep_mod = importlib.import_module("vibroimpact.sweep")

FIG10 = {"h1": -0.02, "h2": -0.1, "h3": 0.05, "R": 0.99}


def spin(model, Delta, n=300_000, **_):
    """A CPU-bound dummy task of fixed work (calibration: the speed-up this machine allows
    right now, with whatever else is running on it)."""
    x = 0.0
    for k in range(n):
        x += (k % 7) * 1e-9
    return {"x": x}


def warm(pool, what, workers):
    """One set-up point on every worker of ``pool`` (points that take seconds each, so that
    every idle worker takes one), returning the distinct worker ids seen."""
    seen = set()
    for _ in range(3):
        res = sweep_mod.sweep(what, {"Delta": np.linspace(0.01, 0.02, 2 * workers)}, FIG10,
                              model="friction-stop", executor=pool, progress=False)
        seen |= {r["worker"] for r in res.rows}
        if len(seen) >= workers:
            break
    return seen


def timed(fn, repeat):
    best, out = np.inf, None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--points", type=int, default=100)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--what", choices=("both", "simulate"), default="both")
    args = ap.parse_args(argv)
    what = args.what or "both"
    deltas = np.linspace(0.0025, 0.2, args.points)
    grid = {"Delta": deltas}
    print(f"Fig. 10 sweep: friction-stop {FIG10}, Delta in [0.0025, 0.2], {args.points} "
          f"points, task {what!r}; {os.cpu_count()} CPUs, {args.workers} workers")

    # numba cache warm (compiles once into the on-disk cache if it is cold)
    t0 = time.perf_counter()
    vi.simulate(vi.model("friction-stop"), 0.0, 0.1, 10.0)
    print(f"  numba kernels (load or compile)       {time.perf_counter() - t0:7.2f} s")
    # the per-process set-up of the tasks: first point in this process
    t0 = time.perf_counter()
    row = sweep_mod.run_point(what, ("catalog", "friction-stop"), {**FIG10, "Delta": 0.05},
                              {}, vi.model("friction-stop").param_names)
    setup = time.perf_counter() - t0
    print(f"  first point in a process (set-up)     {setup:7.2f} s   status {row['status']}")

    def run(executor, task=what, **kw):
        model = None if callable(task) else "friction-stop"
        fixed = {} if callable(task) else FIG10
        return sweep_mod.sweep(task, grid, fixed, model=model, executor=executor,
                               progress=False, **kw)

    def best_pair(pool, task):
        """Best of ``repeat`` interleaved rounds (serial, then the pool): load from other
        processes that comes and goes hits both alike."""
        ts, tp, out = np.inf, np.inf, [None, None]
        for _ in range(args.repeat):
            a, ra = timed(lambda: run("serial", task), 1)
            b, rb = timed(lambda: run(pool, task), 1)
            if a < ts:
                ts, out[0] = a, ra
            if b < tp:
                tp, out[1] = b, rb
        return ts, tp, out

    pool = cf.ProcessPoolExecutor(args.workers, mp_context=sweep_mod.process_context())
    try:
        t0 = time.perf_counter()
        seen = warm(pool, what, args.workers)
        print(f"  warming {len(seen)} pool workers                  "
              f"{time.perf_counter() - t0:7.2f} s")
        t_serial, t_par, (res_s, res_p) = best_pair(pool, what)
        # calibration on the same pool: fixed CPU work per point, no vibroimpact involved
        c_ser, c_par, _ = best_pair(pool, spin)
    finally:
        pool.shutdown()
    print(f"  serial, warm                          {t_serial:7.2f} s   "
          f"({1e3 * t_serial / args.points:.1f} ms/point)")
    busy = float(res_p.to_frame()["elapsed"].sum())
    print(f"  {args.workers} procs, warm                         {t_par:7.2f} s   "
          f"(time in tasks {busy:.2f} s = {busy / (args.workers * t_par):.0%} of "
          f"{args.workers} x wall)")
    t_cold, _ = timed(lambda: run("processes", workers=args.workers), 1)
    print(f"  {args.workers} procs, cold (start-up + set-up)     {t_cold:7.2f} s")
    print(f"  calibration (fixed CPU work/point): serial {c_ser:.2f} s, {args.workers} procs "
          f"{c_par:.2f} s -> {c_ser / c_par:.2f} x available now "
          f"(load average {open('/proc/loadavg').read().split()[0]})")

    a, b = res_s.to_frame(), res_p.to_frame()
    cols = [c for c in a.columns if c not in ("elapsed", "worker")]
    same = a[cols].equals(b[cols])
    print(f"  serial and parallel rows identical: {same}; statuses {res_p.status_counts}")
    speedup = t_serial / t_par
    print(f"  speed-up, {args.workers} workers vs serial (warm)    {speedup:7.2f} x   "
          f"(target >= 1.7: {'met' if speedup >= 1.7 else 'NOT met'})")
    print(f"  sweep time on {args.workers} workers, warm          {t_par:7.2f} s   "
          f"(target <= 10 s: {'met' if t_par <= 10 else 'NOT met'})")
    print(f"  sweep time on {args.workers} workers, cold          {t_cold:7.2f} s   "
          f"(target <= 10 s: {'met' if t_cold <= 10 else 'NOT met'}; includes "
          f"~{setup:.1f} s set-up per worker)")
    if "sim_impact_speed" in a:
        sim = a["sim_impact_speed"].to_numpy()
        print(f"  simulated impact speed over Delta: {sim.min():.4f} .. {sim.max():.4f}; "
              f"stationary at {int(a['sim_stationary'].sum())}/{len(a)} points")


if __name__ == "__main__":
    main()
