"""Fixed costs of the simulator against a recorded revision, measured in the same run.

Rows:
  call   the fixed cost of one ``vi.simulate`` call: a short run (t in [0, 1]) of
         oscillator-stop (stitch) and of friction-stop (dopri5, 19 steps and an impact; dop853),
         kernels warm; best of rounds of the mean time per call. "+ read" also reads
         ``.impacts`` and ``.message`` of the result, and "+ all" reads every field
         (``to_dict()`` and ``.t``; the provenance is built at its first read)
  jit    a new model with a cold kernel cache: ``import vibroimpact`` (numba is imported at
         the first simulation, no longer with the package) and the first ``vi.simulate``
         (dopri5) of friction-stop in a fresh process and cache directory, i.e. code generation
         + numba compilation + disk write, after another model (forced-stop) has been run once
         from the same source tree (so that what is compiled once per installation is
         compiled); then "warm", the same in later processes that load the cache (best of 3)
  run    a long run of the compiled kernel on the same model (friction-stop, dopri5, rtol 1e-8,
         t in [0, 3000]), to show that the warm path did not get slower

The baseline is the source tree of a git revision (default 9bea781, before the driver over
backends), extracted with ``git archive`` into a temporary directory and run in subprocesses
with its own PYTHONPATH and its own cache directory; the current tree (copied without its
__pycache__) is run the same way.

Run:  python benchmarks/bench_overhead.py [--baseline REV] [--repeat N]
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CALL = """
import json, sys, time
import vibroimpact as vi
repeat = int(sys.argv[1])
out = {}
def call(m, method):
    return vi.simulate(m, 0.0, 0.1, 1.0, method=method)
def read(m, method):
    tr = vi.simulate(m, 0.0, 0.1, 1.0, method=method)
    return tr.impacts, tr.message
def read_all(m, method):
    tr = vi.simulate(m, 0.0, 0.1, 1.0, method=method)
    return tr.to_dict(), tr.t
for name, method in (("oscillator-stop", "stitch"), ("friction-stop", "dopri5"),
                     ("friction-stop", "dop853")):
    m = vi.model(name)
    vi.simulate(m, 0.0, 0.1, 1.0, method=method)
    for label, fn in (("", call), (" + read", read), (" + all", read_all)):
        best = float("inf")
        for _ in range(repeat):
            n = 2000
            t0 = time.perf_counter()
            for _ in range(n):
                fn(m, method)
            best = min(best, (time.perf_counter() - t0) / n)
        out[method + label] = best
print(json.dumps(out))
"""

JIT = """
import json, sys, time
t1 = time.perf_counter()
import vibroimpact as vi
m = vi.model(sys.argv[1])
vi.simulate(m, 0.0, 0.1, 1.0, method="dopri5")
t2 = time.perf_counter()
best = float("inf")
for _ in range(5):
    t3 = time.perf_counter()
    vi.simulate(m, 0.0, 0.1, 3000.0, method="dopri5", rtol=1e-8)
    best = min(best, time.perf_counter() - t3)
print(json.dumps({"first": t2 - t1, "run": best}))
"""


def run(src: Path, code: str, cache: Path, *args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), VIBROIMPACT_CACHE_DIR=str(cache),
               MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       env=env, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="9bea781")
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        base = tmp / "baseline"
        base.mkdir()
        archive = subprocess.run(["git", "-C", str(ROOT), "archive", args.baseline, "src"],
                                 capture_output=True, check=True).stdout
        subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
        # the current tree copied too: both start without numba's cache of the package
        shutil.copytree(ROOT / "src", tmp / "current" / "src",
                        ignore=shutil.ignore_patterns("__pycache__"))
        trees = {f"baseline {args.baseline}": base / "src", "current": tmp / "current" / "src"}
        res = {}
        for label, src in trees.items():
            run(src, JIT, tmp / f"install-{len(res)}", "forced-stop")
            cache = tmp / f"cache-{len(res)}"
            jit = run(src, JIT, cache, "friction-stop")  # cold: a fresh cache directory
            # the same cache, now filled: best of three processes (the machine may be shared)
            warms = [run(src, JIT, cache, "friction-stop") for _ in range(3)]
            warm = {k: min(w[k] for w in warms) for k in warms[0]}
            call = run(src, CALL, cache, str(args.repeat))
            res[label] = (jit, warm, call)
    (bj, bw, bc), (cj, cw, cc) = res.values()
    rows = [(f"call: vi.simulate fixed cost, {k} [us]", 1e6 * bc[k], 1e6 * cc[k])
            for k in cc if k in bc]
    rows += [
        ("jit: import + first call, new model, cold [s]", bj["first"], cj["first"]),
        ("jit: import + first call, warm cache [s]", bw["first"], cw["first"]),
        ("run: friction-stop dopri5 1e-8, t <= 3000 [s]", min(bj["run"], bw["run"]),
         min(cj["run"], cw["run"])),
    ]
    names = list(res)
    print(f"{'':50} {names[0]:>18} {names[1]:>12} {'ratio':>7}")
    for label, b, c in rows:
        print(f"{label:50} {b:18.4g} {c:12.4g} {b / c:6.2f}x")


if __name__ == "__main__":
    main()
