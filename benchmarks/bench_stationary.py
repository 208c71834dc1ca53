"""Benchmark of second-order ``stationary()`` on Fig. 11 (friction-clearance, energy form,
numeric slow flow), and the table of the two second-order truncations against simulation.

``speed`` (default): the 22 second-order ``stationary()`` calls of Fig. 11 (14 points of its
second-order curve and the 8 simulated h1 values, each after its first-order call as the
figure does), timed with this tree's sources and with the previous implementation (git revision
``--baseline``, default db9d746, checked out with ``git worktree add`` into a temporary directory)
in the same run, each in its own subprocess and kernel cache; printed: CPU seconds of the
calls (first pass: including the one-off transformation and compilation; second pass: a fresh
set of h1 values, compiled functions reused), and the ratio previous / now.

``truncation``: the Delta of Figs. 10 and 12 (friction-stop, Fig. 9 caption), second order, the
impact speed |v-| and the peak distance from the stop max(Delta - s) with the near-identity term x2
at the first-order amplitude (``observables="consistent"``) and at the second-order amplitude
(``"at_amplitude"``), against ``simulate_to_stationarity`` at rtol 1e-10 (mean over the last
100 impacts). The peak is the maximum of Delta - s over one period of psi of the predicted
x(psi) = A + eps x2(., psi).

Run:  python benchmarks/bench_stationary.py [speed|truncation] [--baseline REV] [--src DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

SPEED = r"""
import json, time
import numpy as np
from vibroimpact.catalog import model
from vibroimpact.analysis.stationary import stationary
FIG11 = {"Delta": 1.0, "R": 0.95, "h2": 0.0, "h3": 0.0}
H1 = (-0.01, -0.02, -0.04, -0.06, -0.08, -0.1, -0.15, -0.2)
out = {}
for label, hs in (("first pass", [*np.linspace(-0.005, -0.2, 14), *H1]),
                  ("second pass", list(np.linspace(-0.0075, -0.195, 22)))):
    roots, cpu = [], 0.0
    for h in hs:
        m = model("friction-clearance", **dict(FIG11, h1=float(h)))
        stationary(m, 1)
        t0 = time.process_time()
        s = stationary(m, 2, second_order="root").nontrivial[0]
        cpu += time.process_time() - t0
        roots.append(s.x["E"])
    out[label] = (cpu, roots)
print(json.dumps(out))
"""

TRUNCATION = r"""
import json
import numpy as np
from vibroimpact.analysis.measure import simulate_to_stationarity
from vibroimpact.analysis.predict import transformed
from vibroimpact.analysis.stationary import stationary
from vibroimpact.catalog import model
FIG9 = {"h1": -0.02, "h2": -0.1, "h3": 0.05, "R": 0.99}
rows = []
for D in (0.0, 0.01, 0.02, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3):
    m = model("friction-stop", **dict(FIG9, Delta=D))
    st = stationary(m, 2)
    sol = st.nontrivial[0]
    a11, a = sol.x_first["A"], sol.x["A"]
    sl, tr = st.slow_flow, transformed(m, 2)
    params = {s.name: float(m.values[s.name]) for s in sl.parameters}
    j = float(sl.standard_form.jump_phase)
    psi = np.linspace(j + 1e-9, j + np.pi - 1e-9, 20001)
    row = {"Delta": D}
    for name, base in (("consistent", a11), ("at_amplitude", a)):
        x = sl.to_x(np.vstack([np.full_like(psi, base), np.zeros_like(psi)]), psi,
                    params=params)
        x[0] += a - base
        _, s, v = tr.to_original(x, psi)
        row[name] = (abs(float(v[-1])), float(np.max(D - s)))
        opt = stationary(m, 2, observables=name).nontrivial[0].impact_speed
        assert abs(opt - row[name][0]) < 1e-12, (name, opt, row[name][0])
    _, meas = simulate_to_stationarity(m, D, -a11, t_chunk=1000.0, t_max=8000.0, tol=1e-7,
                                       window=100, rtol=1e-10)
    row["sim"] = (meas.impact_speed, meas.peak_distance, meas.status)
    rows.append(row)
print(json.dumps(rows))
"""


def run(code: str, src: Path, cache: str) -> object:
    env = {**os.environ, "PYTHONPATH": str(src), "VIBROIMPACT_CACHE_DIR": cache,
           "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", code], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.strip().splitlines()[-1])


def speed(opts) -> int:
    with tempfile.TemporaryDirectory(prefix="bench-stationary-") as tmp:
        old = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(old), opts.baseline], check=True)
        try:
            res = {"now": run(SPEED, opts.src.resolve(), str(Path(tmp) / "cache-now")),
                   "previous": run(SPEED, old / "src", str(Path(tmp) / "cache-previous"))}
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False)
    print(f"22 second-order stationary() calls of Fig. 11 (root of E1 + eps E2); previous = "
          f"git {opts.baseline}; CPU seconds")
    print(f"{'':12} {'now [s]':>8} {'previous [s]':>13} {'previous/now':>13} "
          f"{'max rel. root difference':>25}")
    for label in ("first pass", "second pass"):
        (t_now, r_now), (t_prev, r_prev) = res["now"][label], res["previous"][label]
        diff = max(abs(a - b) / abs(b) for a, b in zip(r_now, r_prev, strict=True))
        print(f"{label:12} {t_now:8.2f} {t_prev:13.2f} {t_prev / t_now:13.1f} {diff:25.1e}")
    return 0


def truncation(opts) -> int:
    with tempfile.TemporaryDirectory(prefix="bench-stationary-") as tmp:
        rows = run(TRUNCATION, opts.src.resolve(), str(Path(tmp) / "cache"))
    print("friction-stop (Fig. 9 caption), second order, error = prediction - simulation "
          "(rtol 1e-10)")
    print(f"{'Delta':>6} | {'|v-| sim':>9} {'consistent':>11} {'at_ampl.':>10} | "
          f"{'peak sim':>9} {'consistent':>11} {'at_ampl.':>10} | status")
    for r in rows:
        (vs, ps, status), (vc, pc), (va, pa) = r["sim"], r["consistent"], r["at_amplitude"]
        print(f"{r['Delta']:6.3f} | {vs:9.5f} {vc - vs:11.2e} {va - vs:10.2e} | "
              f"{ps:9.5f} {pc - ps:11.2e} {pa - ps:10.2e} | {status}")
    return 0


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("mode", nargs="?", choices=("speed", "truncation"), default="speed")
    ap.add_argument("--baseline", default="db9d746", help="git revision of the previous code")
    ap.add_argument("--src", type=Path, default=ROOT / "src", help="sources measured as 'now'")
    opts = ap.parse_args(argv)
    return speed(opts) if opts.mode == "speed" else truncation(opts)


if __name__ == "__main__":
    sys.exit(main())
