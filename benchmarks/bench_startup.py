"""Start-up latency of whole processes: the package, ``--help`` and ``models``, against baselines.

Each row is the wall time of a fresh ``python`` process (the median of --repeat runs, all
commands interleaved round by round so that a load change on the machine hits them alike):

  python -c pass                    the interpreter alone (the floor)
  python -c "import scipy, sympy"   the two big libraries (the baseline of the old package face)
  python -c "import vibroimpact"    the package face
  python -m vibroimpact --help      building every command's parser
  python -m vibroimpact models      the catalogue listing

Every vibroimpact row is run twice: with this tree's sources, and with the previous
implementation (git revision --baseline, default 9bea781, checked out with ``git worktree add``
into a temporary directory and run with its own PYTHONPATH). Printed: the times, the ratio
previous / now, and each time over the interpreter floor.

Run:  python benchmarks/bench_startup.py [--repeat N] [--baseline REV] [--src DIR]
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

COMMANDS = {
    "python -c pass": ["-c", "pass"],
    "import scipy, sympy": ["-c", "import scipy, sympy"],
    "import vibroimpact": ["-c", "import vibroimpact"],
    "vibroimpact --help": ["-m", "vibroimpact", "--help"],
    "vibroimpact models": ["-m", "vibroimpact", "models"],
}
#: rows that run the package (once per source tree); the others run once
PACKAGE_ROWS = ("import vibroimpact", "vibroimpact --help", "vibroimpact models")


def wall(args: list[str], src: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(src), MPLBACKEND="Agg")
    t0 = time.perf_counter()
    res = subprocess.run([sys.executable, *args], env=env, stdout=subprocess.DEVNULL,
                         stderr=subprocess.PIPE, text=True)
    dt = time.perf_counter() - t0
    if res.returncode != 0:
        raise SystemExit(f"{' '.join(args)} failed (PYTHONPATH={src}):\n{res.stderr}")
    return dt


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--baseline", default="9bea781", help="git revision of the previous "
                    "implementation (default: %(default)s)")
    ap.add_argument("--src", type=Path, default=ROOT / "src", help="the source tree measured "
                    "as 'now' (default: this checkout's src/)")
    opts = ap.parse_args()

    with tempfile.TemporaryDirectory(prefix="bench-startup-") as tmp:
        old = Path(tmp) / "baseline"
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "--quiet",
                        str(old), opts.baseline], check=True)
        try:
            trees = {"now": opts.src.resolve(), "previous": old / "src"}
            runs = [(label, tree) for label in COMMANDS
                    for tree in (trees if label in PACKAGE_ROWS else ("now",))]
            times: dict[tuple[str, str], list[float]] = {run: [] for run in runs}
            for label, tree in runs:  # warm-up: byte-code compiled, files in the page cache
                wall(COMMANDS[label], trees[tree])
            for _ in range(opts.repeat):
                for label, tree in runs:
                    times[label, tree].append(wall(COMMANDS[label], trees[tree]))
        finally:
            subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(old)],
                           check=False)

    med = {run: statistics.median(ts) for run, ts in times.items()}
    floor = med["python -c pass", "now"]
    print(f"median of {opts.repeat} runs each; previous = git {opts.baseline}; "
          f"python {sys.version.split()[0]}")
    print(f"{'command':<22} {'now [s]':>8} {'previous [s]':>13} {'previous/now':>13} "
          f"{'now - python [s]':>17}")
    for label in COMMANDS:
        now = med[label, "now"]
        prev = med.get((label, "previous"))
        ratio = f"{prev / now:13.1f}" if prev is not None else f"{'':13}"
        prev_text = f"{prev:13.3f}" if prev is not None else f"{'':13}"
        print(f"{label:<22} {now:8.3f} {prev_text} {ratio} {now - floor:17.3f}")


if __name__ == "__main__":
    main()
