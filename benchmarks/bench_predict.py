"""Benchmark of the second-order prediction on the friction oscillator in a clearance (Sec. 4.4).

``predict(model("friction-clearance"), 0, v0, t, order=2)`` (energy form, Eq. 54; its
second-order slow flow is numeric: quadratures over the period) with t = 0 .. 40 (801 points),
timed in a fresh process for the current source and for a recorded previous revision (exported
with ``git archive`` into a temporary directory), one after the other in the same run:

- cold: the first call in the process (transformation, averaging and the quadratures),
- warm: a second call from another initial state (transformation and averaging cached).

Prints both, the ratio previous / current, the largest difference of s and v between the two,
and the error of each against the simulation (rtol 1e-12). The default baseline predates the
end-node correction of the time integral t(z) (4e-4 at t = 20), which is most of the
difference; ``tests/test_predict.py`` shows the interpolated flow equal to the flow itself to
round-off. Target: warm <= 1 s.

Usage::

    python benchmarks/bench_predict.py [--baseline REV] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

#: the revision measured as the previous implementation
BASELINE = "9bea781"

CHILD = r"""
import json, sys, time
import numpy as np
import vibroimpact as vi

m = vi.model("friction-clearance")
t = np.linspace(0.0, 40.0, 801)
t0 = time.perf_counter()
p = vi.predict(m, 0.0, 2.0, t, order=2)
cold = time.perf_counter() - t0
warm = []
for k in range(int(sys.argv[1])):
    t0 = time.perf_counter()
    q = vi.predict(m, 0.0, 2.1 + 0.01 * k, t, order=2)
    warm.append(time.perf_counter() - t0)
sim = vi.simulate(m, 0.0, 2.0, 40.0, rtol=1e-12)
s_sim, _ = sim(t)
json.dump({"file": vi.__file__, "cold": cold, "warm": min(warm), "s": p.s.tolist(),
           "v": p.v.tolist(), "s_warm": q.s.tolist(),
           "sim_error": float(np.max(np.abs(p.s - s_sim)))}, sys.stdout)
"""


def _run(src: Path, repeat: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", CHILD, str(repeat)], env=env, check=True,
                         capture_output=True, text=True)
    return json.loads(out.stdout)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE, help=f"git revision (default {BASELINE})")
    ap.add_argument("--repeat", type=int, default=2, help="warm calls, best of N")
    args = ap.parse_args(argv)

    root = Path(__file__).resolve().parents[1]
    with tempfile.TemporaryDirectory() as tmp:
        archive = subprocess.run(["git", "-C", str(root), "archive", args.baseline, "src"],
                                 check=True, capture_output=True).stdout
        subprocess.run(["tar", "-x", "-C", tmp], input=archive, check=True)
        base = _run(Path(tmp) / "src", args.repeat)
    cur = _run(root / "src", args.repeat)
    print(f"predict(friction-clearance, order=2), t = 0..40 (801 points), {os.cpu_count()} "
          "cpu(s) visible")
    print(f"{'':12s}{'previous (' + args.baseline + ')':>22s}{'current':>12s}{'ratio':>9s}")
    for key in ("cold", "warm"):
        print(f"{key:12s}{base[key]:20.2f} s{cur[key]:10.2f} s{base[key] / cur[key]:8.1f}x")
    ds = max(abs(a - b) for a, b in zip(base["s"], cur["s"], strict=True))
    dv = max(abs(a - b) for a, b in zip(base["v"], cur["v"], strict=True))
    dw = max(abs(a - b) for a, b in zip(base["s_warm"], cur["s_warm"], strict=True))
    print(f"max |s_current - s_previous| = {ds:.2g}, |v ...| = {dv:.2g}, "
          f"second state |s ...| = {dw:.2g}")
    print(f"max |s - s_simulated|: previous {base['sim_error']:.3g}, current "
          f"{cur['sim_error']:.3g}   (target warm <= 1 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
