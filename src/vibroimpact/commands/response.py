"""``vibroimpact response MODEL --omega LO:HI:NUM``: frequency response of a forced stop.

A thin layer over :func:`vibroimpact.analysis.response.frequency_response`: the averaged
equations, the implicit closed form, the branches with their stability, folds, peak, validity
warnings, and a table of the errors against exact periodic orbits (``--exact``, default 15
frequencies) and simulated sweeps up and down in Omega (``--simulate``).  ``--json`` prints the
result's ``to_dict()``, ``--plot`` writes the figure, ``--csv`` the curve points (both paths
checked before the run).  NUM in ``--omega`` and the counts K are at most
:data:`MAX_FREQUENCIES` (the same limit as the library's).
"""

from __future__ import annotations

import argparse
import math

from .._json import dumps
from .common import EXIT_ERROR, EXIT_OK, add_model_arguments, check_output

#: most frequencies of --omega and of --exact / --simulate; the library's
#: vibroimpact.analysis.response_args.MAX_FREQUENCIES (kept equal by a test)
MAX_FREQUENCIES = 20_000


def _omega(text: str):
    """LO:HI:NUM -> NUM frequencies (numpy imported here: the command module stays light)."""
    parts = text.split(":")
    try:
        if len(parts) in (2, 3):
            a, b = float(parts[0]), float(parts[1])
            n = int(parts[2]) if len(parts) == 3 else 121
            if n > MAX_FREQUENCIES:
                raise argparse.ArgumentTypeError(
                    f"NUM = {n} frequencies is above the limit {MAX_FREQUENCIES} (the curve is "
                    f"continued between LO and HI: a few hundred are plenty), got {text!r}")
            if n < 2 or not (math.isfinite(a) and math.isfinite(b) and 0 < a < b):
                raise ValueError
            import numpy as np

            return np.linspace(a, b, n)
    except ValueError:
        pass
    raise argparse.ArgumentTypeError(
        f"expected LO:HI:NUM with finite 0 < LO < HI and 2 <= NUM <= {MAX_FREQUENCIES} (e.g. "
        f"1.8:2.2:200; a bound starting with '-' must be given as --omega=LO:HI:NUM), got "
        f"{text!r}")


def _count(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a non-negative integer, got {text!r}") from None
    if not 0 <= n <= MAX_FREQUENCIES:
        raise argparse.ArgumentTypeError(f"must be an integer 0..{MAX_FREQUENCIES}, got {text!r}")
    return n


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "response", help="frequency response of a harmonically forced oscillator with a stop",
        description="First-order averaged frequency response A(Omega) near a resonance "
        "Omega ~ n found by the engine (for forced-stop: n = 2, 4, ...): all branches with "
        "their stability, folds, peak, backbone; compared with exact periodic orbits (shooting "
        "on the impact map) and, with --simulate, simulated sweeps up and down in Omega.")
    add_model_arguments(p, example="q=0.02")
    p.add_argument("--omega", type=_omega, required=True, metavar="LO:HI:NUM",
                   help=f"forcing frequencies, finite 0 < LO < HI, 2 <= NUM <= "
                   f"{MAX_FREQUENCIES}, e.g. 1.8:2.2:200; "
                   "a value starting with '-' (negative or lower bound) must be given as "
                   "--omega=LO:HI:NUM")
    p.add_argument("--n", type=int, default=None,
                   help="resonance index, 1..12 (default: the resonance nearest the range)")
    p.add_argument("--order", type=int, choices=(1, 2, 3), default=1,
                   help="averaging order (1: implicit closed form; 2, 3: E1 + ... + EN, "
                   "continuation)")
    p.add_argument("--exact", type=_count, default=15, metavar="K",
                   help="compare with exact periodic orbits at K frequencies (default 15, 0: "
                   "off)")
    p.add_argument("--simulate", type=_count, nargs="?", const=25, default=0, metavar="K",
                   help="simulated sweeps up and down at K frequencies (default K = 25)")
    p.add_argument("--sim-time", dest="sim_time", type=float, default=None,
                   help="simulated time per sweep point (default 60 / slow-flow damping)")
    p.add_argument("--plot", metavar="PNG", help="write the response figure")
    p.add_argument("--csv", metavar="CSV", help="write the curve points")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _fmt(x, spec=".5g"):
    width = "".join(c for c in spec.split(".")[0] if c.isdigit())
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-".rjust(int(width or 0))
    if isinstance(x, bool) or type(x).__name__ == "bool_":
        return "yes" if x else "no"
    return format(x, spec)


def run(args) -> int:
    import sys

    from ..analysis.response import frequency_response
    from ..model_file import resolve_model

    check_output(args.plot, "--plot", plot=True)
    check_output(args.csv, "--csv")
    model = resolve_model(args.model, dict(args.params))
    r = frequency_response(model, args.omega, n=args.n, exact=args.exact,
                           simulate=args.simulate, sim_time=args.sim_time, order=args.order)
    files = []
    if args.plot:
        from matplotlib.figure import Figure

        from ..plotting import save_figure

        fig = Figure(figsize=(9.5, 4.5), layout="constrained")
        r.plot(fig.add_subplot())
        save_figure(fig, args.plot, dpi=130)
        files.append(args.plot)
    if args.csv:
        r.to_csv(args.csv)
        files.append(args.csv)
    if args.json:
        print(dumps(r.to_dict(), indent=1))
        for f in files:
            print(f"wrote {f}", file=sys.stderr)
        return EXIT_OK if r.status == "ok" else EXIT_ERROR
    ordname = {1: "first", 2: "second", 3: "third"}[r.order]
    near = (f"{r.n} omega(a)" if r.kind == "clearance" else f"{r.n}")
    near = f"Omega ~ {near}" if r.n else "none"
    print(f"{r.model}: {ordname}-order frequency response, resonance {near} "
          f"(first-order resonances found: n = {list(r.resonant_indices)})")
    print(f"status: {r.status} - {r.message}")
    for e in r.equations:
        print("  " + e)
    if r.closed_form:
        print(f"  implicit closed form{' (first order)' if r.order > 1 else ''}: "
              f"{r.closed_form.removeprefix('(first order) ')}")
    if r.backbone.get("expr"):
        print(f"  backbone: {r.backbone['expr']}")
    for b in r.branches:
        i = b.omega.argsort()
        print(f"branch {b.index} ({'stable' if b.stable else 'unstable'}): Omega "
              f"{b.omega[i[0]]:.5g}..{b.omega[i[-1]]:.5g}, A {b.A.min():.5g}..{b.A.max():.5g}, "
              f"{len(b.omega)} points")
    for f in r.folds:
        print(f"fold ({f.kind}): Omega = {f.omega:.7g}, A = {f.A:.6g}")
    if r.peak:
        print(f"peak: A = {r.peak['A']:.6g} at Omega = {r.peak['omega']:.7g}")
    if r.exact:
        print("\nerrors against exact periodic orbits (shooting on the impact map):")
        print("(A, chi of an exact orbit: means over the van der Pol angle psi)")
        print(f"{'Omega':>9} {'A_pred':>9} {'A_exact':>9} {'|dA|':>9} {'|dchi|':>9} "
              f"{'stable':>7} {'exact':>6}  note")
        for x in r.exact:
            if "A_pred" not in x:
                print(f"{x['omega']:9.5g}  {x.get('note', '')}")
                continue
            print(f"{x['omega']:9.5g} {_fmt(x['A_pred'], '9.5g')} {_fmt(x['A_exact'], '9.5g')} "
                  f"{_fmt(x['error_A'], '9.2e')} {_fmt(x['error_phase'], '9.2e')} "
                  f"{_fmt(x['stable_pred']):>7} {_fmt(x['stable_exact']):>6}  {x['note']}")
    if r.simulated:
        print("\nsimulated sweeps (each point continues from the previous final state):")
        print(f"{'dir':>4} {'Omega':>9} {'A_sim':>9} {'A_pred':>9} {'|dA|':>9} impacting "
              "period-1")
        for x in r.simulated:
            print(f"{x['direction']:>4} {x['omega']:9.5g} {_fmt(x['A'], '9.5g')} "
                  f"{_fmt(x['A_pred_stable'], '9.5g')} {_fmt(x['error_A'], '9.2e')} "
                  f"{_fmt(x['impacting']):>9} {_fmt(x['period1']):>8}")
    for w in r.warnings:
        print(f"warning: {w}")
    for f in files:
        print(f"wrote {f}")
    return EXIT_OK if r.status == "ok" else EXIT_ERROR
