"""Fixed costs of the simulator against a recorded revision, measured in the same run.

Rows:
  call   the fixed cost of one ``vi.simulate`` call: a short run (t in [0, 1]) of
         oscillator-stop (stitch) and of friction-stop (dopri5, 19 steps and an impact; dop853),
         kernels warm; best of rounds of the mean time per call. "+ read" also reads
         ``.impacts`` and ``.message`` of the result, and "+ all" reads every field
         (``to_dict()`` and ``.t``; the provenance is built at its first read)
  jit    the compilation a user waits for, each row the first ``vi.simulate`` (dopri5, t in
         [0, 1]) of friction-stop in a new process, ``import vibroimpact`` included, unless said:
         - "empty cache, new tree": a fresh source tree and an empty cache directory: nothing
           compiled before, neither what is compiled once per installation (the event
           location, beside the package) nor once per cache directory (the generic kernels)
         - "empty cache dir": the same in a new cache directory of a tree that has run once
           (what the baseline called cold: its whole kernel compiled; here the generic one)
         - "new model" (cold): friction-stop never compiled in this cache directory, which
           has run another model (forced-stop) once, so that what is compiled once per
           installation or cache directory is compiled: the generic kernel and friction-stop's
           own rhs and rate only (the baseline compiles its whole specialised kernel)
         - "new model, same process": the same first call timed in a process that has just
           run forced-stop (numba imported and warm), no import counted
         - "switch": the call after which friction-stop leaves the generic kernel for its own
           (the specialised compilation the tiers defer; the baseline pays it at the first
           call: its "new model, same process" row is printed beside it)
         - "warm": later processes, the specialised kernel in the cache (best of 3)
  run    a long run of the compiled kernel on the same model (friction-stop, dopri5, rtol 1e-8,
         t in [0, 30000]: 0.27 M steps) in the warm processes, the specialised kernel, to show
         that the warm path did not get slower; and on the generic kernel, in the cold process

The baseline is the source tree of a git revision (default 838325a, before the tiered
kernels), extracted with ``git archive`` into a temporary directory and run in subprocesses
with its own PYTHONPATH and its own cache directories; the current tree (copied without its
__pycache__) is run the same way. The runs of the two trees are interleaved, step by step; the
cold steps are repeated ``--rounds`` times in fresh trees and directories (best of them).

Run:  python benchmarks/bench_overhead.py [--baseline REV] [--repeat N] [--rounds N]
"""

from __future__ import annotations

import argparse
import json
import math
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
out = {"first": t2 - t1}
if len(sys.argv) > 2 and sys.argv[2] == "switch":
    # leave the generic kernel now (the tiers do it after SWITCH_SECONDS of generic run time)
    from vibroimpact.simulate import _backends
    tier = _backends.kernels(m, 5)
    if hasattr(tier, "specialise"):
        tier.specialise()
        t3 = time.perf_counter()
        vi.simulate(m, 0.0, 0.1, 1.0, method="dopri5")
        out["switch"] = time.perf_counter() - t3
best = float("inf")
for _ in range(5):
    t3 = time.perf_counter()
    vi.simulate(m, 0.0, 0.1, 30000.0, method="dopri5", rtol=1e-8)
    best = min(best, time.perf_counter() - t3)
out["run"] = best
print(json.dumps(out))
"""

SAME = """
import json, time
import vibroimpact as vi
vi.simulate(vi.model("forced-stop"), 0.0, 0.1, 1.0, method="dopri5")
m = vi.model("friction-stop")
t1 = time.perf_counter()
vi.simulate(m, 0.0, 0.1, 1.0, method="dopri5")
print(json.dumps({"first": time.perf_counter() - t1}))
"""


def run(src: Path, code: str, cache: Path, *args) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), VIBROIMPACT_CACHE_DIR=str(cache),
               MPLBACKEND="Agg")
    p = subprocess.run([sys.executable, "-c", code, *args], capture_output=True, text=True,
                       env=env, check=True)
    return json.loads(p.stdout.strip().splitlines()[-1])


def trees(tmp: Path, baseline: str) -> dict[str, Path]:
    """Fresh copies of the baseline's and the current source trees (no numba cache)."""
    base = tmp / "baseline"
    base.mkdir()
    archive = subprocess.run(["git", "-C", str(ROOT), "archive", baseline, "src"],
                             capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(base)], input=archive, check=True)
    shutil.copytree(ROOT / "src", tmp / "current" / "src",
                    ignore=shutil.ignore_patterns("__pycache__"))
    return {f"baseline {baseline}": base / "src", "current": tmp / "current" / "src"}


def cold(tmp: Path, baseline: str) -> tuple[dict[str, dict], dict[str, Path]]:
    """One round of the cold rows (fresh trees and cache directories), trees interleaved; and
    the trees (their cache directories ``<tmp>/<label>-a`` hold friction-stop)."""
    src = trees(tmp, baseline)
    out = {label: {} for label in src}
    for label, tree in src.items():  # nothing compiled: the tree nor the cache directory
        out[label]["empty"] = run(tree, JIT, tmp / f"{label}-a", "forced-stop")["first"]
    for label, tree in src.items():  # the tree compiled, the cache directory empty
        out[label]["empty dir"] = run(tree, JIT, tmp / f"{label}-c", "friction-stop")["first"]
    for label in src:  # a second directory with forced-stop only, for the in-process row
        shutil.copytree(tmp / f"{label}-a", tmp / f"{label}-b")
    for label, tree in src.items():
        jit = run(tree, JIT, tmp / f"{label}-a", "friction-stop")
        out[label]["new model"], out[label]["run generic"] = jit["first"], jit["run"]
    for label, tree in src.items():
        out[label]["same process"] = run(tree, SAME, tmp / f"{label}-b")["first"]
    for label, tree in src.items():
        out[label]["switch"] = run(tree, JIT, tmp / f"{label}-a", "friction-stop",
                                   "switch").get("switch", math.nan)
    return out, src


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="838325a")
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--rounds", type=int, default=1, help="rounds of the cold rows")
    args = ap.parse_args(argv)
    rounds = []
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.rounds):
            (Path(tmp) / str(k)).mkdir()
            out, src = cold(Path(tmp) / str(k), args.baseline)
            rounds.append(out)
        labels = list(src)
        res = {label: {key: min(r[label][key] for r in rounds) for key in rounds[0][label]}
               for label in labels}
        cache = {label: Path(tmp) / str(args.rounds - 1) / f"{label}-a" for label in labels}
        warms = {label: [] for label in labels}
        for _ in range(3):  # the specialised kernel cached: best of three processes
            for label in labels:
                warms[label].append(run(src[label], JIT, cache[label], "friction-stop"))
        calls = {label: run(src[label], CALL, cache[label], str(args.repeat))
                 for label in labels}
    for label in labels:
        res[label]["warm"] = min(w["first"] for w in warms[label])
        res[label]["run"] = min(w["run"] for w in warms[label])
    (bl, cl) = labels
    b, c = res[bl], res[cl]
    rows = [(f"call: vi.simulate fixed cost, {k} [us]", 1e6 * calls[bl][k], 1e6 * calls[cl][k])
            for k in calls[cl] if k in calls[bl]]
    rows += [
        ("jit: import + first call, empty cache, new tree [s]", b["empty"], c["empty"]),
        ("jit: import + first call, empty cache dir [s]", b["empty dir"], c["empty dir"]),
        ("jit: import + first call, new model (cold) [s]", b["new model"], c["new model"]),
        ("jit: first call, new model, same process [s]", b["same process"], c["same process"]),
        ("jit: the switch to the specialised kernel [s]", b["same process"], c["switch"]),
        ("jit: import + first call, warm cache [s]", b["warm"], c["warm"]),
        ("run: friction-stop dopri5 1e-8, t <= 30000 [s]", b["run"], c["run"]),
        ("run: the same on the generic kernel [s]", b["run"], c["run generic"]),
    ]
    print(f"{'':50} {labels[0]:>18} {labels[1]:>12} {'ratio':>7}")
    for label, x, y in rows:
        print(f"{label:50} {x:18.4g} {y:12.4g} {x / y:6.2f}x")
    print("(switch: the baseline compiles the specialised kernel at the first call; its column "
          "repeats its same-process row.\n run on the generic kernel: the baseline column is its "
          "specialised kernel)")


if __name__ == "__main__":
    main()
