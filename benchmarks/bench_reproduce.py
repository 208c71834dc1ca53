"""Benchmark of ``vibroimpact reproduce``: Fig. 11 alone and every figure, warm.

Times ``python -m vibroimpact reproduce fig11`` (target <= 3 s) and the whole ``reproduce``
(target <= 20 s on 2 cores) with this checkout's source and, in the same run, with a baseline
commit (default ``main``) checked out in a temporary git worktree.  Each side runs in a
subprocess with its own ``PYTHONPATH`` and its own kernel cache ``VIBROIMPACT_CACHE_DIR``; every
command is run once before it is timed (warm: compiled kernels on disk), the best of ``--repeat``
runs is kept, and the ratio baseline / current is printed.  The temporary worktree is removed at
the end.

Usage::

    python benchmarks/bench_reproduce.py [--baseline COMMIT] [--repeat N] [--fig11-only]
"""

from __future__ import annotations

import argparse
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _env(src: Path, cache: Path) -> dict:
    env = dict(os.environ)
    env.update(PYTHONPATH=str(src), VIBROIMPACT_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    return env


def _run(args, env, out: Path) -> float:
    cmd = [sys.executable, "-m", "vibroimpact", "reproduce", *args, "--out", str(out),
           "--no-progress"]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t0


def _best(args, env, out, repeat) -> float:
    _run(args, env, out)  # warm-up: kernel cache and sympy results on disk
    return min(_run(args, env, out) for _ in range(repeat))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--baseline", default="main", help="git commit of the baseline")
    ap.add_argument("--repeat", type=int, default=1, help="timed runs per command (best kept)")
    ap.add_argument("--fig11-only", action="store_true", help="skip the whole reproduce")
    a = ap.parse_args(argv)
    commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", a.baseline], check=True,
                            capture_output=True, text=True).stdout.strip()
    print(f"python {platform.python_version()}, {os.cpu_count()} cores; baseline {commit[:10]}")
    jobs = [("fig11", ["fig11"])] + ([] if a.fig11_only else [("reproduce", [])])
    with tempfile.TemporaryDirectory(prefix="bench-reproduce-") as tmp:
        tmp = Path(tmp)
        base = tmp / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", str(base),
                        commit], check=True, capture_output=True)
        try:
            sides = {"baseline": _env(base / "src", tmp / "cache-baseline"),
                     "current": _env(ROOT / "src", tmp / "cache-current")}
            for name, args in jobs:
                t = {side: _best(args, env, tmp / f"out-{side}", a.repeat)
                     for side, env in sides.items()}
                print(f"{name:10s} baseline {t['baseline']:7.2f} s   current "
                      f"{t['current']:7.2f} s   ratio {t['baseline'] / t['current']:5.2f}x")
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(base)],
                           check=False, capture_output=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
