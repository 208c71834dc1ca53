"""``vibroimpact stationary MODEL [--set NAME=VALUE] [--order 1,2] [--simulate] [--json]``.

Stationary solutions of the model's slow flow (amplitude or energy, stability, frequency, the
impact speed they predict) at each requested order; with ``--simulate`` the simulated stationary
motion (impact speed |v-| and frequency pi/<impact interval>, measured over the last impacts)
and the errors, side by side. A thin layer over
:func:`vibroimpact.analysis.stationary_report.stationary_report`; ``--json`` prints its
``to_dict()``.
"""

from __future__ import annotations

import argparse

from .._json import dumps
from .common import EXIT_ERROR, EXIT_OK, UsageError, add_model_arguments


def _orders(text: str) -> list[int]:
    try:
        out = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected orders like 1,2, got {text!r}") from None
    if not out or any(o not in (1, 2, 3) for o in out):
        raise argparse.ArgumentTypeError(f"orders must be among 1, 2 and 3 (3: forced models), "
                                         f"got {text!r}")
    return out


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "stationary", help="stationary amplitudes, stability and frequency (with --simulate: "
        "against simulation)",
        description="Stationary solutions of the averaged slow flow of a model (derived by "
        "transformation + averaging): amplitude or energy, stability (eigenvalues of the slow "
        "flow Jacobian), frequency and the impact speed they predict, at each order. With "
        "--simulate, the simulated stationary motion and the errors.")
    add_model_arguments(p)
    p.add_argument("--order", type=_orders, default=[1, 2], metavar="1,2",
                   help="averaging orders (default 1,2; 3 for forced models)")
    p.add_argument("--second-order", choices=("perturbative", "root"), default="perturbative",
                   help="second-order amplitude: A11 + eps A12 (Eq. 84, default) or the root "
                   "of E1 + eps E2")
    p.add_argument("--simulate", action="store_true",
                   help="simulate to stationarity and compare")
    p.add_argument("--t-max", dest="t_max", type=float, default=20000.0,
                   help="longest simulation (default 20000)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def run(args) -> int:
    from ..analysis.stationary_report import stationary_report
    from ..model_file import resolve_model

    m = resolve_model(args.model, dict(args.params))
    if 3 in args.order and m.is_autonomous:
        raise UsageError(f"--order: order 3 is for forced models; {m.name!r} is autonomous "
                         "(orders 1 and/or 2)")
    rep = stationary_report(m, args.order, second_order=args.second_order,
                            simulate=args.simulate, t_max=args.t_max)
    results, skipped, meas = rep.results, rep.unavailable, rep.measurement
    # a simulation that did not settle (or has no impacts) measures nothing to compare with
    unsettled = rep.status == "not_stationary"
    if args.json:
        print(dumps(rep.to_dict(), indent=2))
        return EXIT_ERROR if unsettled else EXIT_OK
    params = ", ".join(f"{k}={v:g}" for k, v in m.values.items())
    print(f"model      {m.name}  ({params})")
    for r in results:
        print(f"\norder {r.order}" + (f" ({r.second_order})" if r.order == 2 else "")
              + f": {r.status}" + (f" - {r.message}" if r.status != "ok" else ""))
        for sol in r.solutions:
            xs = ", ".join(f"{k} = {v:.6g}" for k, v in sol.x.items())
            stab = "stable" if sol.stable else "unstable"
            line = f"  {sol.kind:<10} {xs:<16} {stab:<8} eig {sol.eigenvalues[0]:+.4g}"
            if sol.kind == "nontrivial":
                line += f"  omega {sol.frequency:.6g}  |v-| {sol.impact_speed:.6g}"
                if sol.impact_speed_lower is not None:
                    line += f" (upper stop), {sol.impact_speed_lower:.6g} (lower stop)"
            print(line)
            for c in sol.conditions:
                print(f"             note: {c}")
    for o, msg in skipped.items():
        print(f"\norder {o}: not available - {msg}")
    if args.simulate:
        print()
        if meas is None:
            print("simulation  skipped (no nontrivial stationary solution to start from)")
        elif unsettled:
            print(f"simulation  not stationary: {meas.message} (status {meas.status}, "
                  f"{meas.n_impacts} impacts, t = {meas.t_end:g}); no errors to report")
            return EXIT_ERROR
        else:
            print(f"simulation  {meas.status}: |v-| = {meas.impact_speed:.6g}, "
                  f"omega = {meas.frequency:.6g} (last {meas.n_impacts} impacts, "
                  f"t = {meas.t_end:g})")
            print(f"\n{'order':>5}  {'|v-| pred':>12}  {'|v-| sim':>12}  {'error':>10}  "
                  f"{'omega pred':>12}  {'omega sim':>12}  {'error':>10}")
            for r in results:
                for sol in r.nontrivial:
                    ev = sol.impact_speed - meas.impact_speed
                    ew = sol.frequency - meas.frequency
                    print(f"{r.order:>5}  {sol.impact_speed:>12.6g}  {meas.impact_speed:>12.6g}"
                          f"  {ev:>+10.3g}  {sol.frequency:>12.6g}  {meas.frequency:>12.6g}"
                          f"  {ew:>+10.3g}")
    return EXIT_OK
