"""Benchmark of the first-order resonance scan ``resonances(model("forced-stop"), max_index=N)``.

Each implementation runs in a fresh process (sympy's caches cold), first the previous one (a
recorded revision checked out with ``git worktree add`` into a temporary directory, on its own
PYTHONPATH), then the current source, in the same run. Prints the wall time of each, the ratio
previous / current, and whether both find the same indices and the same E_1 (symbolic
difference zero). Target: max_index = 32 in <= 3 s.

Usage::

    python benchmarks/bench_resonances.py [--baseline REV] [--max-index N ...]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

#: the revision measured as the previous implementation (one standard form and one average per n)
BASELINE = "db9d746"

CHILD = r"""
import json, pickle, sys, time
import vibroimpact as vi
from vibroimpact.analysis.resonance import resonances

m = vi.model("forced-stop")
t0 = time.perf_counter()
found = resonances(m, max_index=int(sys.argv[1]))
wall = time.perf_counter() - t0
json.dump({"file": vi.__file__, "time": wall, "n": [r.n for r in found],
           "E1": pickle.dumps([r.E1 for r in found]).hex()}, sys.stdout)
"""


def _run(src: Path, max_index: int) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    out = subprocess.run([sys.executable, "-c", CHILD, str(max_index)], env=env, check=True,
                         capture_output=True, text=True)
    res = json.loads(out.stdout)
    assert Path(res["file"]).resolve().is_relative_to(src.resolve()), res["file"]
    return res


def _same_E1(a: str, b: str) -> bool:
    """Whether the E_1 of the two children (pickled sympy tuples) differ by zero."""
    import pickle

    import sympy as sp

    ea, eb = pickle.loads(bytes.fromhex(a)), pickle.loads(bytes.fromhex(b))
    return len(ea) == len(eb) and all(
        sp.simplify(x - y) == 0
        for ra, rb in zip(ea, eb, strict=True) for x, y in zip(ra, rb, strict=True))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default=BASELINE, help=f"git revision (default {BASELINE})")
    ap.add_argument("--max-index", type=int, nargs="+", default=[8, 32])
    args = ap.parse_args(argv)

    root = Path(__file__).resolve().parents[1]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tree = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(root), "worktree", "add", "--detach", "--quiet",
                        str(tree), args.baseline], check=True)
        try:
            for n in args.max_index:
                rows.append((n, _run(tree / "src", n), _run(root / "src", n)))
        finally:
            subprocess.run(["git", "-C", str(root), "worktree", "remove", "--force", str(tree)],
                           check=True)
    print(f"resonances(forced-stop, max_index=N), fresh process each, {os.cpu_count()} cpu(s)")
    print(f"{'N':>4s}{'previous (' + args.baseline + ')':>22s}{'current':>12s}{'ratio':>9s}"
          "  same result")
    for n, base, cur in rows:
        same = base["n"] == cur["n"] and _same_E1(base["E1"], cur["E1"])
        print(f"{n:4d}{base['time']:20.2f} s{cur['time']:10.2f} s"
              f"{base['time'] / cur['time']:8.1f}x  {same}")
    print("(target: N = 32 in <= 3 s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
