"""Command line: ``vibroimpact models | simulate | reproduce``.

A thin layer over the library: parse, call one library function, print. Every
:class:`~vibroimpact.VibroImpactError` and every bad command-line value ends as one line
``vibroimpact: error: ...`` on stderr, with exit code 1 (domain error) or 2 (usage error).
Nothing happens at import; :func:`main` is the entry point (``python -m vibroimpact`` too).
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
from collections.abc import Sequence

from ._json import dumps
from .commands.common import (
    EXIT_ERROR,
    EXIT_OK,
    EXIT_USAGE,
    PROG,
    Parser,
    UsageError,
    add_model_arguments,
    number,
)

#: simulation statuses that are failures of the run rather than outcomes of the model
_FAILED_STATUSES = ("max_steps", "step_too_small", "nonfinite")


def build_parser() -> argparse.ArgumentParser:
    """The argument parser (built on demand, never at import)."""
    from ._version import __version__
    from .simulate import METHODS

    parser = Parser(prog=PROG, description="Near-elastic vibro-impact analysis after "
                     "Thomsen & Fidlin (2008): catalogue models, simulation, paper figures.")
    parser.add_argument("--version", action="version", version=f"{PROG} {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    p = sub.add_parser("models", help="list the catalogue models with their parameters",
                       description="List the catalogue models: name, description, and each "
                       "parameter with its default and valid range.")
    p.add_argument("name", nargs="?", help="describe only this model (equation, stops, ...)")
    p.add_argument("--json", action="store_true", help="machine-readable output")

    p = sub.add_parser("simulate", help="simulate a catalogue model or a model file",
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

    p = sub.add_parser("reproduce", help="regenerate the paper's figures and report.md",
                       description="Regenerate Figs. 1, 3, 5, 6, 8, 9, 10, 11 and 12 of Thomsen & "
                       "Fidlin (2008) from scratch: analytical predictions derived from the models "
                       "(transformation + averaging) against simulations. Writes PNG, SVG, the CSV "
                       "data of each figure and DIR/report.md (tables of errors, parameters, "
                       "conventions, errata).")
    p.add_argument("figures", nargs="*", metavar="FIG",
                   help="figures to make, e.g. fig3 or 3 (default: all)")
    p.add_argument("--out", default="figures", metavar="DIR",
                   help="output directory (default: figures)")
    p.add_argument("--only", action="append", metavar="FIG",
                   help="same as the positional FIG (repeatable)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    for _name, mod in _plugins():
        mod.add_parser(sub)
    return parser


#: Sub-commands that live in their own module ``vibroimpact.commands.<name>``; each module
#: defines ``add_parser(subparsers)`` and ``run(args) -> int``. Listed here, loaded when present.
PLUGINS = ("average", "stationary", "sweep", "response")


def _plugins():
    import importlib
    import importlib.util

    for name in PLUGINS:
        if importlib.util.find_spec(f"vibroimpact.commands.{name}") is not None:
            yield name, importlib.import_module(f"vibroimpact.commands.{name}")


# ---------------------------------------------------------------------------------- commands
def _models_data(name: str | None) -> dict:
    from .catalog import model, models

    names = [name] if name is not None else list(models())
    out = {}
    for n in names:
        m = model(n)
        out[n] = {
            "description": m.description,
            "reference": m.reference,
            "equation": f"s'' = {m.F}",
            "stops": [{"side": st.side, "position": str(st.position), "R": str(st.R)}
                      for st in m.stops],
            "parameters": [{"name": p.name, "default": p.default, "range": p.range_text,
                            "description": p.description} for p in m.parameters],
        }
    return out


def _cmd_models(args) -> int:
    data = _models_data(args.name)
    if args.json:
        print(dumps(data, indent=2))
        return EXIT_OK
    if args.name is not None:
        from .catalog import model

        print(model(args.name).describe())
        return EXIT_OK
    width = max(len(n) for n in data)
    for i, (n, d) in enumerate(data.items()):
        if i:
            print()
        print(f"{n:<{width}}  {d['description']}")
        pw = max((len(p["name"]) for p in d["parameters"]), default=0)
        for p in d["parameters"]:
            default = f"{p['default']:g}"
            print(f"    {p['name']:<{pw}} = {default:<9} in {p['range']:<14} {p['description']}")
    return EXIT_OK


def _format_summary(traj, files: Sequence[str], n_show: int = 3) -> str:
    summ = traj.summary()
    params = ", ".join(f"{k}={v:g}" for k, v in summ["parameters"].items())
    c = summ["counters"]
    lines = [
        f"model      {summ['model']}  ({params})",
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

    from .plotting import save_figure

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
    params = ", ".join(f"{k} = {v:g}" for k, v in prov["parameters"].items())
    fig.suptitle(f"{prov['model']}: {params}; s0 = {prov['s0']:g}, v0 = {prov['v0']:g}",
                 fontsize=11)
    for ax in (ax_s, ax_v):
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)
    save_figure(fig, path)


def _cmd_simulate(args) -> int:
    from .model_file import resolve_model
    from .simulate import simulate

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
        summ = traj.summary()
        if files:
            summ["files"] = files
        print(dumps(summ, indent=2))
    else:
        print(_format_summary(traj, files))
    if traj.status in _FAILED_STATUSES:
        print(f"{PROG}: error: simulation failed ({traj.status}): {traj.message}",
              file=sys.stderr)
        return EXIT_ERROR
    return EXIT_OK


def _cmd_reproduce(args) -> int:
    from .figures import reproduce

    figs = [*args.figures, *(args.only or [])]
    command = "vibroimpact reproduce " + " ".join([*figs, "--out", args.out])
    files = reproduce(args.out, figs or None, progress=not args.no_progress, command=command)
    for f in files:
        print(f)
    return EXIT_OK


_COMMANDS = {"models": _cmd_models, "simulate": _cmd_simulate, "reproduce": _cmd_reproduce}


def _error(message: str, code: int) -> int:
    print(f"{PROG}: error: {' '.join(str(message).split())}", file=sys.stderr)
    return code


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); return the exit code."""
    from .errors import VibroImpactError

    try:
        args = build_parser().parse_args(argv)
    except UsageError as exc:
        return _error(str(exc), EXIT_USAGE)
    except SystemExit as exc:  # --help, --version
        return exc.code if isinstance(exc.code, int) else EXIT_OK
    if args.command is None:
        names = ["models", "simulate", "reproduce"] + [n for n, _ in _plugins()]
        return _error(f"a command is required: {', '.join(names)} (see '{PROG} --help')",
                      EXIT_USAGE)
    try:
        run = _COMMANDS.get(args.command) or dict(_plugins())[args.command].run
        return run(args)
    except VibroImpactError as exc:
        return _error(str(exc), EXIT_ERROR)
    except BrokenPipeError:  # stdout closed early (| head): stop quietly, as Unix tools do
        try:
            devnull = os.open(os.devnull, os.O_WRONLY)
            os.dup2(devnull, sys.stdout.fileno())
        except (OSError, ValueError):
            pass
        return EXIT_ERROR
    except OSError as exc:  # unwritable --out / --plot path, full disk, ...
        what = exc.strerror or str(exc)
        return _error(f"{exc.filename}: {what}" if exc.filename else what, EXIT_ERROR)
    except KeyboardInterrupt as exc:  # e.g. vibroimpact.sweep.SweepInterrupted: what was kept
        if argv is None:
            # the program itself (not an in-process call): it ends now, and a second ^C (a
            # terminal or timeout(1) send more than one) must not turn its exit into a traceback
            signal.signal(signal.SIGINT, signal.SIG_IGN)
        return _error(f"interrupted: {exc}" if str(exc) else "interrupted", 130)
