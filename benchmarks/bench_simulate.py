"""Simulator speed and accuracy against scipy's solve_ivp, measured in the same run.

Problems:
  P1  s'' + 0.02 s' + s = 0 for s > -0.01, R = 0.99, (s0, v0) = (0.5, 0.5), t in [0, 200]
  P2  s'' + s = -(h1 s' + h2 s'^2 + h3 s'^3) for s < 0.05, R = 0.99,
      (h1, h2, h3) = (-0.02, -0.1, 0.05), (s0, v0) = (0, 0.1), t in [0, 3000]

Error = max |impact time - reference impact time| over the impacts both runs found (and the
count difference is printed): the reference is exact stitching for P1 and vibroimpact's dop853 at
rtol = 1e-14 for P2 (checked against scipy DOP853 at 1e-13 in tests/test_simulate.py).
Baseline: scipy solve_ivp RK45 with a terminal event, restarted after each impact
(vibroimpact's method="scipy"). Rows "=err M@TOL" are the fastest vibroimpact run (method M at
tolerance TOL, searched over rtol x 10^(k/2)) whose error is no larger than scipy's: the
speed-up at equal error of the Runge-Kutta kernels. Rows "auto (M)" are what a user gets by
default, vi.simulate(..., rtol=rtol) with method="auto", M the method it chose (exact stitching
for P1, whose flights are linear; dopri5 or dop853 for P2). JIT times (defined in
bench_overhead.py) are reported apart, beside the revision 838325a.

Exact-stitching throughput (last lines): impacts/s of the API call vi.simulate(method="stitch")
and of the numba kernel alone, on the same long no-decay case (beta = 0, R = 1, t in
[0, 2e5 pi], ~2e5 impacts) and on P1 itself; best of the rounds, with median and worst, since
the machine may be shared.

Run:  python benchmarks/bench_simulate.py [--repeat N]
"""

from __future__ import annotations

import argparse
import tempfile
import time
from pathlib import Path

import numpy as np
from bench_overhead import cold  # a sibling: the folder of the script is on sys.path

import vibroimpact as vi
from vibroimpact.simulate import _stitching
from vibroimpact.simulate._backends import kernels
from vibroimpact.simulate.codegen import kernel_module

JIT_BASELINE = "838325a"  # the revision before the tiered kernels


def sim(*args, **kw):
    """vi.simulate, with its impacts read (what a caller of the simulator reads)."""
    tr = vi.simulate(*args, **kw)
    _ = tr.impacts
    return tr


def best_time(fn, repeat, min_time=0.05):
    """Best over ``repeat`` rounds of the mean time per call, each round >= min_time long."""
    t0 = time.perf_counter()
    out = fn()
    once = time.perf_counter() - t0
    loops = max(1, int(min_time / max(once, 1e-9)))
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        best = min(best, (time.perf_counter() - t0) / loops)
    return best, out


def all_times(fn, repeat, min_time=0.05):
    """Mean time per call of each of ``repeat`` rounds (each round >= min_time long), sorted."""
    t0 = time.perf_counter()
    out = fn()
    once = time.perf_counter() - t0
    loops = max(1, int(min_time / max(once, 1e-9)))
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for _ in range(loops):
            fn()
        times.append((time.perf_counter() - t0) / loops)
    return sorted(times), out


def fmt_rate(n, times):
    """n events per call as events/s: best round, and the spread (median, worst)."""
    return (f"{n / times[0]:,.0f} impacts/s (best of {len(times)}; median "
            f"{n / times[len(times) // 2]:,.0f}, worst {n / times[-1]:,.0f})")


def err(tr, ref):
    n = min(len(tr.impacts), len(ref.impacts))
    return float(np.max(np.abs(tr.impacts.t[:n] - ref.impacts.t[:n]))), len(tr.impacts) - len(
        ref.impacts)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args(argv)

    P1 = (vi.model("oscillator-stop", beta=0.01, R=0.99, Delta=0.01), 0.5, 0.5, 200.0)
    P2 = (vi.model("friction-stop"), 0.0, 0.1, 3000.0)

    # JIT time, in subprocesses with fresh source trees and cache directories, this tree beside
    # the baseline revision (see bench_overhead.py for the definitions); then the kernels of
    # P1 and P2 used below are their specialised ones (compiled here if need be)
    with tempfile.TemporaryDirectory() as tmp:
        jit, _ = cold(Path(tmp), JIT_BASELINE)
    (bl, b), (_, c) = jit.items()
    for key, what in (("new model", "import + first call of a new model, generic kernel cached"),
                      ("same process", "first call of a new model after another model"),
                      ("switch", "later switch to the model's specialised kernel"),
                      ("empty dir", "import + first call, empty cache directory"),
                      ("empty", "import + first call, empty cache and fresh install")):
        base = "compiled at the first call" if key == "switch" else f"{b[key]:.2f} s"
        print(f"JIT (dopri5, friction-stop) {what}: {c[key]:.2f} s ({bl}: {base})")
    for m in (P1[0], P2[0]):
        for order in (5, 8):
            kernels(m, order).specialise()
    for m in (P1[0], P2[0]):
        for meth in ("dopri5", "dop853"):
            vi.simulate(m, 0.5 if m is P1[0] else 0.0, 0.1, 1.0, method=meth)
    vi.simulate(P1[0], 0.5, 0.5, 1.0, method="stitch")
    assert kernel_module(P2[0]).integrate.signatures

    refs = {
        "P1": vi.simulate(*P1, method="stitch"),
        "P2": vi.simulate(*P2, method="dop853", rtol=1e-14, atol=1e-14),
    }
    print(f"reference impacts: P1 {len(refs['P1'].impacts)}, P2 {len(refs['P2'].impacts)}\n")
    hdr = (f"{'problem':7} {'rtol':>6} {'method':>20} {'time [s]':>10} {'impacts/s':>11} "
           f"{'error':>9} {'dN':>3} {'speed-up':>9}")
    print(hdr)
    print("-" * len(hdr))
    for name, prob in (("P1", P1), ("P2", P2)):
        ref = refs[name]
        for rtol in (1e-6, 1e-10):
            ts, sc = best_time(lambda prob=prob, rtol=rtol: sim(
                *prob, method="scipy", rtol=rtol, atol=rtol), 2)
            rows = [("scipy RK45", ts, sc)]
            for meth in ("dopri5", "dop853"):
                tv, tr = best_time(lambda prob=prob, rtol=rtol, meth=meth: sim(
                    *prob, method=meth, rtol=rtol, atol=rtol), args.repeat)
                rows.append((f"vi {meth}", tv, tr))
            # at equal error: the fastest vibroimpact run whose error is no larger than scipy's
            e_sc, dn_sc = err(sc, ref)
            best = None
            for meth in ("dopri5", "dop853"):
                for k in range(-2, 7):
                    tol = min(rtol * 10 ** (k / 2), 1e-3)
                    x = vi.simulate(*prob, method=meth, rtol=tol, atol=tol)
                    e_x, dn_x = err(x, ref)
                    if e_x <= e_sc and dn_x == 0:
                        tx, _ = best_time(lambda prob=prob, tol=tol, meth=meth: sim(
                            *prob, method=meth, rtol=tol, atol=tol), args.repeat)
                        if best is None or tx < best[1]:
                            best = (f"{meth}@{tol:.0e}", tx, x)
            if best is not None:
                rows.append(("=err " + best[0], best[1], best[2]))
            ta, tr = best_time(lambda prob=prob, rtol=rtol: sim(
                *prob, rtol=rtol, atol=rtol), args.repeat)
            rows.append((f"auto ({tr.method})", ta, tr))
            for label, t, x in rows:
                e, dn = err(x, ref)
                sp = f"{ts / t:9.0f}x" if label != "scipy RK45" else ""
                print(f"{name:7} {rtol:6.0e} {label:>20} {t:10.4f} {len(x.impacts) / t:11.0f} "
                      f"{e:9.1e} {dn:3d} {sp:>10}")
        if name == "P1":
            tv, tr = best_time(lambda: sim(*P1, method="stitch"), args.repeat)
            e, dn = err(tr, ref)
            rate = len(tr.impacts) / tv
            print(f"{name:7} {'exact':>6} {'vi stitch':>20} {tv:10.4f} {rate:11.0f} "
                  f"{e:9.1e} {dn:3d} {ts / tv:9.0f}x  (vs RK45 at 1e-10)")
    # exact-stitching throughput on many impacts: the API call (what users get) and the kernel
    # alone on the same case (the difference is the Python layer + record buffers)
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.01)
    t_nd = 2e5 * np.pi
    rounds = max(args.repeat, 5)
    ts, tr = all_times(lambda: sim(m, 0.5, 0.5, t_nd, method="stitch"), rounds)
    n_nd = len(tr.impacts)
    print(f"\nexact stitching, P1 with beta = 0, R = 1 (no decay), t in [0, 2e5 pi], {n_nd} "
          f"impacts:")
    print(f"  API  vi.simulate(..., method='stitch') incl. record buffers, Trajectory: "
          f"{fmt_rate(n_nd, ts)}")
    stops = np.array([[-0.01], [1.0], [1.0]])  # position, sign, R
    iopt = np.array([0, 0, 0], dtype=np.int64)  # flight kind: damped oscillator
    dco = np.empty((0, 0))

    def kernel(c, R, t_end, n_runs, rec, imp):
        n = 0
        stops[2, 0] = R
        lin = np.array([0.0, 1.0, c])
        fopt = np.array([t_end, np.inf, 1e-10, 1e-10, np.inf, 1e-6])
        for _ in range(n_runs):
            cnt = np.zeros(6, dtype=np.int64)
            state = np.array([0.0, 0.5, 0.5, 0.0, -1.0])
            _stitching.stitch(state, lin, stops, fopt, iopt, rec, imp, cnt, dco)
            n += cnt[1]
        return n
    big = (np.empty((5, 2 * n_nd + 16)), np.empty((4, n_nd + 16)))  # preallocated, reused
    ts, n = all_times(lambda: kernel(0.0, 1.0, t_nd, 1, *big), rounds)
    print(f"  kernel alone (_stitching.stitch, preallocated buffers, no Python layer): "
          f"{fmt_rate(n, ts)}")
    small = (np.empty((5, 400)), np.empty((4, 200)))
    ts, n = all_times(lambda: kernel(0.02, 0.99, 200.0, 2000, *small), rounds)
    print(f"exact stitching kernel alone on P1 itself (beta = 0.01, R = 0.99; 2000 runs of "
          f"[0, 200], {n // 2000} impacts each): {fmt_rate(n, ts)}")
    ts, tr = all_times(lambda: sim(*P1, method="stitch"), rounds, min_time=0.2)
    print(f"  API on P1 itself (one vi.simulate call of {len(tr.impacts)} impacts, fixed Python "
          f"cost included): {fmt_rate(len(tr.impacts), ts)}")
    # the Runge-Kutta kernel alone on P1 (what is left at zero fixed cost): the compiled dopri5
    # and dop853 loops with preallocated buffers, against the API call of the same run
    for meth, order, rtol in (("dopri5", 5, 1e-6), ("dop853", 8, 3e-6)):
        mod = kernel_module(P1[0], order)
        prm = np.array(P1[0].numeric.p, dtype=float)
        stops1 = np.array([[-0.01], [1.0], [0.99]])
        iopt1 = np.array([1, 10**8, order], dtype=np.int64)
        fopt1 = np.array([200.0, np.inf, rtol, rtol, np.inf, 10 * rtol])
        m_d = 4 if order == 5 else 7
        bufs = (np.empty((5, 4096)), np.empty((4, 512)), np.empty((2 * m_d, 4096)))

        def rk(mod=mod, prm=prm, stops1=stops1, iopt1=iopt1, fopt1=fopt1, bufs=bufs, rtol=rtol,
               order=order):
            rec, imp, dco = bufs
            cnt = np.zeros(5, dtype=np.int64)
            cnt[0] = 1
            rec[:, 0] = (0.0, 0.5, 0.5, 0.0, 0.0)
            state = np.array([0.0, 0.5, 0.5, 0.5 * rtol ** (0.125 if order == 8 else 0.2), -1.0])
            mod.integrate(state, prm, stops1, fopt1, iopt1, rec, imp, cnt, dco)
            return int(cnt[1])
        tk, n = all_times(rk, rounds)
        ta, tr = all_times(lambda meth=meth, rtol=rtol: sim(*P1, method=meth, rtol=rtol,
                                                            atol=rtol), rounds)
        print(f"{meth} on P1 at rtol {rtol:g} ({n} impacts, {tr.counters['steps']} steps): kernel "
              f"alone {1e6 * tk[0]:.1f} us, API call {1e6 * ta[0]:.1f} us (best of {rounds})")

if __name__ == "__main__":
    main()
