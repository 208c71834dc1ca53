"""``vibroimpact simulate MODEL --s0 --v0 --t-end [...]``: one event-driven simulation."""

from __future__ import annotations

import sys
from collections.abc import Sequence

from .._json import dumps
from ..simulate.methods import FAILED_STATUSES, METHODS
from .common import EXIT_ERROR, EXIT_OK, PROG, add_model_arguments, check_output, number


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("simulate", help="simulate a catalogue model or a model file",
                       description="Event-driven simulation of a catalogue model or a TOML user "
                       "model file from (s0, v0) at t = 0 to t_end; prints a summary.")
    add_model_arguments(p)
    p.add_argument("--s0", type=number, required=True, help="initial displacement")
    p.add_argument("--v0", type=number, required=True, help="initial velocity")
    p.add_argument("--t-end", dest="t_end", type=number, required=True, help="final time (> 0)")
    p.add_argument("--rtol", type=number, default=1e-10, help="relative tolerance "
                   "(default 1e-10)")
    p.add_argument("--method", choices=METHODS, default="auto",
                   help="integrator (default auto: exact stitching where possible, else dopri5)")
    p.add_argument("--out", metavar="CSV", help="write the trajectory records to this CSV file")
    p.add_argument("--plot", metavar="PNG", help="write a plot of s(t) and s'(t) to this file")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")


def _format_summary(traj, files: Sequence[str], n_show: int = 3) -> str:
    summ = traj.to_dict()
    params = ", ".join(f"{k}={v:g}" for k, v in traj.provenance.parameters.items())
    c = summ["counters"]
    lines = [
        f"model      {traj.provenance.model}  ({params})",
        f"method     {summ['method']}",
        f"status     {summ['status']}: {summ['message']}",
        f"final      t = {summ['t_end']:.10g}, s = {summ['final_state']['s']:.10g}, "
        f"v = {summ['final_state']['v']:.10g}",
        f"impacts    {summ['impacts']}",
        "counters   " + ", ".join(f"{k} {v}" for k, v in c.items()),
    ]
    if summ["sticking"]:
        lines.append("sticking   " + "; ".join(f"stop {int(k)} from t = {a:.6g} to {b:.6g}"
                                             for a, b, k in summ["sticking"]))
    imp = traj.impacts
    n = len(imp)
    if n:
        lines.append("")
        lines.append(f"{'#':>6}  {'t':>16}  {'stop':>4}  {'v-':>14}  {'v+':>14}")
        idx = list(range(n)) if n <= 2 * n_show else [*range(n_show), -1,
                                                      *range(n - n_show, n)]
        for i in idx:
            if i < 0:
                lines.append(f"{'...':>6}")
                continue
            lines.append(f"{i + 1:>6}  {imp.t[i]:>16.10g}  {int(imp.stop[i]):>4}  "
                         f"{imp.v_minus[i]:>14.8g}  {imp.v_plus[i]:>14.8g}")
    for f in files:
        lines.append(f"wrote {f}")
    return "\n".join(lines)


def _save_plot(traj, model, path: str) -> None:
    from matplotlib.figure import Figure

    from ..plotting import save_figure

    fig = Figure(figsize=(9.5, 6.0), layout="constrained")
    ax_s, ax_v = fig.subplots(2, 1, sharex=True)
    label = f"simulation ({traj.method})"
    traj.plot(ax=ax_s, label=label)
    for i in range(len(model.stops)):
        ax_s.axhline(model.stop_position(i), color="0.5", ls="--", lw=0.8,
                     label="stop" if i == 0 else None)
    ax_s.set_xlabel("")
    traj.plot(ax=ax_v, velocity=True, label=label)
    prov = traj.provenance
    ax_v.set_title("")
    ax_s.set_title("")
    params = ", ".join(f"{k} = {v:g}" for k, v in prov.parameters.items())
    fig.suptitle(f"{prov.model}: {params}; s0 = {prov.options['s0']:g}, "
                 f"v0 = {prov.options['v0']:g}",
                 fontsize=11)
    for ax in (ax_s, ax_v):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    save_figure(fig, path)


def run(args) -> int:
    from ..model_file import resolve_model
    from ..simulate import simulate

    check_output(args.out, "--out")
    check_output(args.plot, "--plot", plot=True)
    m = resolve_model(args.model, dict(args.params))
    traj = simulate(m, args.s0, args.v0, args.t_end, rtol=args.rtol, method=args.method)
    files = []
    if args.out:
        traj.to_csv(args.out)
        files.append(args.out)
    if args.plot:
        _save_plot(traj, m, args.plot)
        files.append(args.plot)
    if args.json:
        summ = traj.to_dict()
        if files:
            summ["files"] = files
        print(dumps(summ, indent=2))
    else:
        print(_format_summary(traj, files))
    if traj.status in FAILED_STATUSES:
        print(f"{PROG}: error: simulation failed ({traj.status}): {traj.message}",
              file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK
