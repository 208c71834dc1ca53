"""``vibroimpact sweep MODEL --vary NAME=SPEC ...``: a parameter sweep from the command line.

A thin layer over :func:`vibroimpact.sweep`: parse the grid, run, print the summary table
(stdout), the progress bar on stderr. Exit code 0 when the sweep completed (failing points are
rows with status ``error``, listed in the summary), 1 when every point failed, 130 when
interrupted (Ctrl-C: the workers are stopped, the rows finished are in --out, and the same
command resumes from them).
"""

from __future__ import annotations

import argparse
import sys

from .._json import dumps
from .common import EXIT_ERROR, EXIT_OK, add_model_arguments, check_output, number

_WHAT = ("both", "simulate", "stationary")


def _vary(text: str) -> tuple[str, tuple]:
    """``NAME=START:STOP:NUM[:log]``, ``NAME=V1,V2,...`` or ``NAME=V`` -> (name, axis), the
    axis ``("range", start, stop, num, log)`` or ``("values", [v1, ...])``: a range is built
    in :func:`run`, after its size is checked against the limit of points."""
    name, sep, spec = text.partition("=")
    name, spec = name.strip(), spec.strip()
    if not sep or not name or not spec:
        raise argparse.ArgumentTypeError(
            f"expected NAME=START:STOP:NUM or NAME=V1,V2,... (e.g. Delta=0.0025:0.2:40), "
            f"got {text!r}")
    try:
        if ":" in spec:
            parts = spec.split(":")
            log = len(parts) == 4 and parts[3].strip().lower() == "log"
            if len(parts) not in (3, 4) or (len(parts) == 4 and not log):
                raise ValueError
            a, b, n = float(parts[0]), float(parts[1]), int(parts[2])
            if n < 1:
                raise ValueError
            if log and (a <= 0 or b <= 0):
                raise argparse.ArgumentTypeError(
                    f"a log-spaced range needs positive ends, got {text!r}")
            return name, ("range", a, b, n, log)
        return name, ("values", [float(v) for v in spec.split(",")])
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"cannot read the values of {name} in {text!r}: use START:STOP:NUM (NUM >= 1 "
            "points, ends included), START:STOP:NUM:log, or a comma-separated list") from None


def parse_orders(text: str) -> tuple[int, ...]:
    """``1``, ``2`` or ``1,2`` (as ``vibroimpact stationary --order``)."""
    try:
        orders = tuple(int(x) for x in text.split(",") if x.strip())
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected orders like 1,2, got {text!r}") from None
    if not orders or any(k not in (1, 2) for k in orders):
        raise argparse.ArgumentTypeError(f"orders must be 1 and/or 2, got {text!r}")
    return tuple(dict.fromkeys(orders))  # each once, as given


def _positive_int(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text!r}")
    return n


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "sweep", help="run a parameter sweep (simulation and/or stationary predictions)",
        description="Sweep a model over a grid of parameter values (the Cartesian product of "
        "every --vary): simulate each point to stationarity and measure it, compute the "
        "stationary predictions of order 1, 2, or both. Points run on local processes "
        "(default), serially, or on a dask cluster; with --out the rows are written as they "
        "finish and a re-run resumes where an interrupted one stopped.")
    add_model_arguments(p, example="R=0.99", verb="fix")
    p.add_argument("--vary", action="append", type=_vary, default=[], required=True,
                   metavar="NAME=SPEC", help="a grid axis (repeatable): START:STOP:NUM "
                   "(linspace), START:STOP:NUM:log, or V1,V2,...; e.g. Delta=0.0025:0.2:40")
    p.add_argument("--what", choices=_WHAT, default="both",
                   help="simulate (to stationarity, measured), stationary (predictions) or "
                   "both (default)")
    p.add_argument("--order", type=parse_orders, default=(1, 2), metavar="K[,K]",
                   help="orders of the stationary predictions (default 1,2)")
    p.add_argument("--executor", choices=("processes", "serial", "dask"), default=None,
                   help="where points run (default processes; dask with --scheduler)")
    where = p.add_mutually_exclusive_group()  # a scheduler's workers are its own
    where.add_argument("--workers", type=_positive_int, default=None, metavar="N",
                       help="worker processes (or dask LocalCluster workers); default: all "
                       "CPUs; not with --scheduler")
    where.add_argument("--scheduler", metavar="ADDR", default=None,
                       help="dask scheduler address, e.g. tcp://10.0.0.5:8786 (its workers "
                       "are its own: not with --workers)")
    g = p.add_argument_group("simulation (--what simulate|both)")
    g.add_argument("--s0", type=number, default=None,
                   help="initial displacement (default per model: the paper's figures)")
    g.add_argument("--v0", type=number, default=None, help="initial velocity (same)")
    g.add_argument("--t-max", dest="t_max", type=number, default=None,
                   help="longest simulated time (default 20000)")
    g.add_argument("--t-chunk", dest="t_chunk", type=number, default=None,
                   help="simulate in chunks of this length, checking stationarity after each "
                   "(default 500)")
    g.add_argument("--tol", type=number, default=None,
                   help="stationary when the impact speed drifts less than this over the "
                   "window (default 1e-4)")
    g.add_argument("--window", type=_positive_int, default=None,
                   help="impacts measured (default 50)")
    g.add_argument("--rtol", type=number, default=None, help="integrator tolerance "
                   "(default 1e-10)")
    p.add_argument("--out", metavar="CSV", help="write rows as points finish; resume from it")
    p.add_argument("--retry-failed", action="store_true",
                   help="with --out: recompute the points recorded as errors")
    p.add_argument("--plot", metavar="PNG", help="plot the results against the first --vary")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.add_argument("--json", action="store_true", help="print the rows as JSON")


def run(args) -> int:
    from ..errors import SweepError
    from ..sweep import sweep
    from ..sweep.grid import check_size, decimal_axis

    # every output checked before the first point runs: no result is lost at the end
    check_output(args.out, "--out")
    check_output(args.plot, "--plot", plot=True)
    counts: dict[str, int] = {}
    for name, axis in args.vary:
        if name in counts:
            raise SweepError(f"--vary {name} given twice; give each parameter once")
        counts[name] = axis[3] if axis[0] == "range" else len(axis[1])
    check_size(counts)  # before a range of 10^9 values is built
    varied = {name: (decimal_axis(*axis[1:], name=name) if axis[0] == "range" else axis[1])
              for name, axis in args.vary}
    options: dict[str, object] = {}
    if args.what != "simulate":
        options["orders"] = tuple(args.order)
    if args.what != "stationary":
        for key in ("s0", "v0", "t_max", "t_chunk", "tol", "window", "rtol"):
            val = getattr(args, key)
            if val is not None:
                options[key] = val
    executor = args.executor or ("dask" if args.scheduler else "processes")
    res = sweep(args.what, varied, dict(args.params), model=args.model, executor=executor,
                workers=args.workers, scheduler=args.scheduler, out=args.out,
                progress=not args.no_progress, options=options,
                retry_failed=args.retry_failed)
    if args.plot:
        plot_sweep(res, args.plot)
    if args.json:
        print(dumps(res.to_dict(), indent=2))
    else:
        print(res.text())
        if args.plot:
            print(f"wrote {args.plot}")
    if res.status == "error":
        print("vibroimpact: error: every point of the sweep failed: "
              f"{res.rows[0].get('message')}", file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def plot_sweep(res, path: str) -> None:
    """Measured (circles) and predicted (order 1 solid, order 2 dotted) impact speed and
    frequency against the first varied parameter, one curve per value of the others."""
    import numpy as np
    from matplotlib.figure import Figure

    from ..plotting import save_figure

    x_name = next(iter(res.varied))
    others = [k for k in res.varied if k != x_name]
    cols = res.columns
    orders = sorted({c.split("_")[0][5:] for c in cols if c.startswith("order")
                     and c.endswith("_impact_speed")})
    panels = [("impact_speed", "impact speed |v-|"), ("frequency", "frequency ω")]
    if not any(c in cols for c in ("sim_impact_speed",
                                   *(f"order{k}_impact_speed" for k in orders))):
        panels = [(c, c) for c in cols if c not in ("index", "elapsed", "attempts", x_name)
                  and all(isinstance(r.get(c), int | float) and not isinstance(r.get(c), bool)
                          for r in res.rows)][:2]
    fig = Figure(figsize=(8.0, 3.2 * max(len(panels), 1)), layout="constrained")
    axes = fig.subplots(max(len(panels), 1), 1, sharex=True, squeeze=False)[:, 0]
    groups: dict[tuple, list] = {}
    for r in res.rows:
        groups.setdefault(tuple(r[k] for k in others), []).append(r)
    styles = {"1": "-", "2": ":"}
    for ax, (col, label) in zip(axes, panels, strict=False):
        for gi, (gkey, rows) in enumerate(groups.items()):
            color = f"C{gi % 10}"
            suffix = ", ".join(f"{k}={v:g}" for k, v in zip(others, gkey, strict=True))
            suffix = f" ({suffix})" if suffix else ""
            x = np.array([r[x_name] for r in rows], dtype=float)
            order_ix = np.argsort(x)

            def series(c, rows=rows, order_ix=order_ix):
                y = np.array([np.nan if r.get(c) is None else r.get(c) for r in rows],
                             dtype=float)
                return y[order_ix]

            xs = x[order_ix]
            if f"sim_{col}" in cols:
                ax.plot(xs, series(f"sim_{col}"), "o", ms=4, mfc="none", color=color,
                        label="simulation" + suffix)
            for k in orders:
                if f"order{k}_{col}" in cols:
                    ax.plot(xs, series(f"order{k}_{col}"), styles.get(k, "--"), color=color,
                            label=f"order {k}" + suffix)
            if col in cols:
                ax.plot(xs, series(col), "o-", ms=3, color=color, label=col + suffix)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel(x_name)
    fixed = ", ".join(f"{k}={v:g}" if isinstance(v, int | float) else f"{k}={v}"
                      for k, v in res.fixed.items())
    fig.suptitle(f"{res.model or res.task}: sweep over {x_name}" + (f"; {fixed}" if fixed
                                                                     else ""), fontsize=10)
    save_figure(fig, path)
