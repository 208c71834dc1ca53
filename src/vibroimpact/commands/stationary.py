"""``vibroimpact stationary MODEL [--set NAME=VALUE] [--order 1,2] [--simulate] [--json]``.

Stationary solutions of the model's slow flow (amplitude or energy, stability, frequency, the
impact speed they predict) at each requested order; with ``--simulate`` the simulated stationary
motion (impact speed |v-| and frequency pi/<impact interval>, measured over the last impacts)
and the errors, side by side. A thin layer over :func:`vibroimpact.stationary` and
:func:`vibroimpact.simulate_to_stationarity`. ``--json`` prints the ``to_dict()`` of the result
(one order) or a list of them: one ``Stationary`` per order, then with ``--simulate`` the
``Measurement`` and one ``StationaryComparison`` per order.
"""

from __future__ import annotations

import argparse

from .._json import dumps
from .common import EXIT_ERROR, EXIT_OK, add_model_arguments


def _orders(text: str) -> list[int]:
    try:
        out = [int(x) for x in text.split(",") if x.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected orders like 1,2, got {text!r}") from None
    if not out or any(o not in (1, 2) for o in out):
        raise argparse.ArgumentTypeError(f"orders must be 1 and/or 2, got {text!r}")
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
                   help="averaging orders (default 1,2)")
    p.add_argument("--second-order", choices=("perturbative", "root"), default="perturbative",
                   help="second-order amplitude: A11 + eps A12 (Eq. 84, default) or the root "
                   "of E1 + eps E2")
    p.add_argument("--simulate", action="store_true",
                   help="simulate to stationarity and compare")
    p.add_argument("--t-max", dest="t_max", type=float, default=20000.0,
                   help="longest simulation (default 20000)")
    p.add_argument("--json", action="store_true", help="machine-readable output")


def _simulate(m, results):
    import numpy as np

    from ..analysis.measure import simulate_to_stationarity
    from ..analysis.predict import transformed

    # start on the first-order stationary solution (phase a little after an impact)
    first = next((r for r in results if r.order == 1), results[0])
    if not first.nontrivial:
        return None
    tr = transformed(m, 1)
    amp = first.nontrivial[0].x_first
    x = np.zeros((len(tr.x), 1))
    for i, s in enumerate(tr.x):
        x[i, 0] = amp.get(str(s), 0.0)
    phi = np.array([float(tr.standard_form.jump_phase) + 0.3])
    _, s0, v0 = (float(np.ravel(a)[0]) for a in tr.to_original(x, phi))
    return s0, v0, simulate_to_stationarity


def run(args) -> int:
    import sys

    from ..analysis.stationary import stationary
    from ..errors import VibroImpactError
    from ..model_file import resolve_model

    m = resolve_model(args.model, dict(args.params))

    results, skipped = [], {}
    for o in args.order:
        try:
            results.append(stationary(m, o, second_order=args.second_order))
        except VibroImpactError as exc:
            if o == 1 or len(args.order) == 1:
                raise
            skipped[o] = str(exc)  # e.g. no closed-form second order: report, keep order 1
    meas = None
    if args.simulate:
        start = _simulate(m, results)
        if start is not None:
            s0, v0, sim_to_stat = start
            _, meas = sim_to_stat(m, s0, v0, t_chunk=1000.0, t_max=args.t_max, tol=1e-7,
                                  window=100)
    # a simulation that did not settle (or has no impacts) measures nothing to compare with
    unsettled = meas is not None and not (meas.stationary and meas.n_impacts > 0)
    if args.json:
        # one to_dict() per result: a Stationary per order, then the Measurement and one
        # StationaryComparison per order (a single result is printed as itself)
        out = [r.to_dict() for r in results]
        if meas is not None:
            out.append(meas.to_dict())
            if not unsettled:
                from ..analysis.compare import compare_stationary

                out += [compare_stationary(r, meas).to_dict() for r in results if r.nontrivial]
        print(dumps(out[0] if len(out) == 1 else out, indent=2))
        for o, msg in skipped.items():
            print(f"order {o}: not available - {msg}", file=sys.stderr)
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
