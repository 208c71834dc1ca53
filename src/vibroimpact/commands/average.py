"""``vibroimpact average MODEL [--set NAME=VALUE] [--order N] [--latex | --json]``.

Prints the transformation chain of the model (unfolding + slow variables, and the slow phase
chi for a forced model), the unfolded system, the standard form (9)/(58) and its slow flow
(Eq. 10, 60) to order N, for a catalogue model or a TOML user model file.  A thin layer over
:func:`vibroimpact.transform` and :func:`vibroimpact.average` (its ``method="auto"`` policy).
A forced model is averaged near the resonance Omega ~ n / c (``--n``, or the first-order
resonance nearest the model's forcing frequency).
"""

from __future__ import annotations

import argparse
import sys

from .._json import dumps
from ..errors import UsageError
from .common import EXIT_OK, add_model_arguments


def _order(text: str) -> int:
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}") from None
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return n


def _chain(text: str) -> tuple[str, str]:
    parts = tuple(p.strip() for p in text.replace("+", ",").split(","))
    if len(parts) != 2 or not all(parts):
        raise argparse.ArgumentTypeError(
            f"expected UNFOLDING,SLOW (e.g. clearance,energy), got {text!r}")
    return parts


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "average", help="transformation chain, standard form and slow flow of a model",
        description="Transform a catalogue model or a TOML model file to the standard form with "
        "small jumps (unfolding + van der Pol / velocity / energy variables, derived from the "
        "model) and average it to order N; prints the chain, the unfolded system, the standard "
        "form and the slow flow.")
    add_model_arguments(p)
    p.add_argument("--order", type=_order, default=1, help="averaging order N (default 1)")
    p.add_argument("--small", action="append", metavar="NAME",
                   help="declare a parameter small (repeatable; default: the parameters the "
                   "model marks small, and R meaning 1 - R small)")
    p.add_argument("--chain", type=_chain, metavar="UNFOLDING,SLOW",
                   help="explicit chain, e.g. unfold-lower,van-der-pol or clearance,energy "
                   "(default: chosen from the model)")
    p.add_argument("--method", choices=("auto", "structured", "generic", "numeric"),
                   default="auto", help="averaging method (default auto: exact structured "
                   "averaging; else, above first order and for polynomial-trigonometric "
                   "terms, sympy integration; else quadrature (numeric, any order))")
    p.add_argument("--force", action="store_true",
                   help="average above the maximum order 6 (the cost grows about 2.8x per "
                   "order; an estimate and a progress bar are shown)")
    p.add_argument("--n", type=_order, default=None, metavar="N",
                   help="forced models: the resonance index (Omega ~ N, N <= 12; default: the "
                   "first-order resonance nearest the model's Omega)")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--latex", action="store_true", help="print LaTeX")
    g.add_argument("--json", action="store_true", help="machine-readable output")


def _numeric_E(sl, values) -> list | None:
    import sympy as sp

    """E_k with the parameter values substituted (None for the quadrature path)."""
    if sl.numeric:
        return None
    subs = {p: values[p.name] for p in sl.parameters if p.name in values}
    return [[sp.N(e.xreplace(subs), 10) for e in row] for row in sl.E]


def _data(tr, sl) -> dict:
    sf = tr.standard_form
    sfd = sf.to_dict()
    u = tr.z_system
    vals = dict(tr.model.values)
    num = _numeric_E(sl, vals)
    return {
        "model": tr.model.name,
        "description": tr.model.description,
        "parameters": vals,
        "chain": list(tr.chain),
        "small": list(tr.small),
        "unfolded": {"unfolding": f"s = {u.unfolding.rhs}", "equation": f"z'' = {u.equation}",
                     "jump": f"z'+ - z'- = {u.jump}", "at": u.where},
        "standard_form": {k: sfd[k] for k in ("x", "phi", "eps", "f", "g", "g_odd",
                                               "jump_phase")},
        "inverse": {k: str(e) for k, e in tr.inverse.items()},
        "time": {"kind": tr.time[0], "expression": str(tr.time[1])},
        "slow_flow": {
            "order": sl.order, "method": sl.method, "gauge": sl.gauge,
            "E": [[str(e) for e in row] for row in sl.E],
            "E_at_values": None if num is None else [[str(e) for e in row] for row in num],
        },
    }


def _text(tr, sl) -> str:
    lines = [tr.model.describe(), "", tr.text(), "", sl.text()]
    num = _numeric_E(sl, tr.model.values)
    if num is not None:
        lines.append("  with the parameter values:")
        for i, name in enumerate(sl.standard_form.names):
            rhs = " + ".join(f"({e})" for e in (row[i] for row in num))
            lines.append(f"    d{name}_1/d{sl.phi} = {rhs}")
    else:
        lines.append("  (E by quadrature: an implemented function of the state and parameters)")
    return "\n".join(lines)


def _latex(tr, sl) -> str:
    import sympy as sp

    u = tr.z_system
    sf = tr.standard_form
    where = r"\tfrac{\pi}{2} + j\pi" if u.kind == "clearance" else "0"
    rows = [r"% " + f"{tr.model.name}: chain {' -> '.join(tr.chain)}",
            r"\begin{aligned}",
            f"s &= {sp.latex(u.unfolding.rhs)} \\\\",
            f"\\ddot z &= {sp.latex(u.equation)} \\quad (z \\ne {where}) \\\\",
            f"\\dot z_+ - \\dot z_- &= {sp.latex(u.jump)} \\\\"]
    rows += [row + " \\\\" for row in sf.latex_rows()]
    rows.append(sl.latex())
    rows.append(r"\end{aligned}")
    return "\n".join(rows)


def _index(m, n):
    """The resonance index: ``n`` checked, or the first-order resonance nearest Omega."""
    from ..analysis.resonance import MAX_INDEX, resonances, resonances_at
    from ..errors import TransformError
    from ..model import forcing_frequency

    P, c = forcing_frequency(m)
    W = float(c * m.values[P.name])
    if n is not None:
        if n > MAX_INDEX:
            raise UsageError(f"--n must be an integer in 1..{MAX_INDEX}, got {n}")
        if not resonances_at(m, n):
            raise TransformError(f"model {m.name!r}: Omega ~ {n} is not a first-order resonance "
                                 "(the averaged forcing vanishes there)")
        return n, W
    top = min(MAX_INDEX, max(8, int(W) + 2))
    found = resonances(m, max_index=top)
    if not found:
        raise TransformError(f"model {m.name!r}: no first-order resonance n <= {top} found")
    return min(found, key=lambda r: abs(r.frequency - W)).n, W


def _run_forced(m, args) -> int:
    import sympy as sp

    from ..analysis.resonance import slow_flow
    from ..averaging import average
    from ..errors import TransformError
    from ..transform import transform

    for opt in ("small", "chain"):
        if getattr(args, opt):
            raise TransformError(f"--{opt} does not apply to the forced model {m.name!r}: its "
                                 "chain (unfolding, van der Pol, slow phase chi) and ordering "
                                 "(the parameters it marks small, 1 - R, the detuning) are fixed")
    if len(m.stops) == 2:
        return _run_forced_clearance(m, args)
    from ..transform.ballistic import is_ballistic

    if is_ballistic(m):
        return _run_forced_ballistic(m, args)
    n, W = _index(m, args.n)
    tr = transform(m, n=n, order=args.order)
    sl = average(tr.standard_form, args.order, method=args.method, allow_long=args.force)
    # the same average (cached), in the model's symbols
    E = slow_flow(m, n, args.order, method=args.method, allow_long=args.force)
    W_sym = tr.details["omega"]  # this model's forcing frequency, e.g. Omega
    chi_text = f"chi = {n}*psi - {W_sym}*t"
    if args.json:
        data = _data(tr, sl)
        data.update({"resonance_index": n, "forcing_frequency": W, "slow_phase": chi_text})
        data["slow_flow"]["E"] = [[str(e) for e in row] for row in E]
        data["slow_flow"]["E_at_values"] = None
        print(dumps(data, indent=2))
        return EXIT_OK
    A, chi = sl.x
    if args.latex:
        rows = [f"% {m.name}: slow flow near {W_sym} ~ {n}, {chi_text}", r"\begin{aligned}"]
        for i, x in enumerate((A, chi)):
            rhs = " + ".join(f"\\varepsilon^{{{k + 1}}} \\left({sp.latex(row[i])}\\right)"
                             for k, row in enumerate(E))
            rows.append(f"\\frac{{d{sp.latex(x)}}}{{d\\psi}} &= {rhs} \\\\")
        rows.append(r"\end{aligned}")
        print("\n".join(rows))
        return EXIT_OK
    lines = [m.describe(), "", tr.text(), "",
             f"forced: slow flow near the resonance {W_sym} ~ {n}, {chi_text} "
             f"(order {args.order}, {sl.method}; eps = 1, the small parameters and the detuning "
             "in the coefficients)"]
    if sl.method == "numeric":
        lines.append("  (E by quadrature: an implemented function of the state and parameters)")
    for k, row in enumerate(E, start=1):
        lines.append(f"  E{k}: dA/dpsi   = {row[0]}")
        lines.append(f"      dchi/dpsi = {row[1]}")
    print("\n".join(lines))
    return EXIT_OK


def _run_forced_ballistic(m, args) -> int:
    """A forced ballistic flight at one stop (a ball on a vibrating table): the chain
    unfold -> ballistic -> slow phase near the flight time n T, averaged exactly."""
    from ..averaging import average
    from ..model import forcing_frequency
    from ..transform import transform

    P, c = forcing_frequency(m)
    n = 1 if args.n is None else args.n
    tr = transform(m, n=n, order=args.order)
    sl = average(tr.standard_form, args.order, method=args.method, allow_long=args.force)
    chi_text = f"chi = {2 * n}*phi - {c * P}*t"
    if args.json:
        data = _data(tr, sl)
        data.update({"resonance_index": n, "forcing_frequency": float(c * m.values[P.name]),
                     "slow_phase": chi_text})
        print(dumps(data, indent=2))
    elif args.latex:
        print(_latex(tr, sl))
    else:
        print(f"{_text(tr, sl)}\n\nballistic flight: slow flow near the period-{n} orbits "
              f"(flight time {n} T), {chi_text}, V = V_r + eps xi with V_r = "
              f"{tr.details['V_r']} (eps = sqrt of the small parameters, eps = 1 in the "
              "coefficients)" + (f"\n  ({tr.message})" if tr.message else ""))
    return EXIT_OK


def _run_forced_clearance(m, args) -> int:
    """A forced clearance: the chain clearance -> action-angle -> slow phase, for
    Omega ~ n omega(a) (odd n when the equilibrium is at the centre, any n off it), or for a free
    mass clearance -> velocity -> slow phase; averaged to any order."""
    from ..analysis.clearance_flow import clearance_index
    from ..analysis.free_clearance_flow import free_clearance_index
    from ..averaging import average
    from ..errors import TransformError
    from ..model import forcing_frequency
    from ..transform import transform
    from ..transform.free_clearance import is_free_flight

    P, c = forcing_frequency(m)
    W = float(c * m.values[P.name])
    free = is_free_flight(m)
    n, _, reason = (free_clearance_index if free else clearance_index)(m, args.n)
    if reason:
        raise TransformError(reason)
    tr = transform(m, n=n, order=args.order)
    sl = average(tr.standard_form, args.order, method=args.method, allow_long=args.force)
    chi_text = f"chi = {n}*phi - {c * P}*t"
    if args.json:
        data = _data(tr, sl)
        data.update({"resonance_index": n, "forcing_frequency": W, "slow_phase": chi_text})
        print(dumps(data, indent=2))
    elif args.latex:
        print(_latex(tr, sl))
    elif free:
        print(f"{_text(tr, sl)}\n\nforced free mass in a clearance: slow flow near z' = "
              f"{c * P}/{n}, chi = {n}*z - {c * P}*t, z' = w_r + eps xi with w_r = "
              f"{tr.details['w_r']} (eps = sqrt of the small parameters, eps = 1 in the "
              f"coefficients){tr.message and chr(10) + '  ' + tr.message}")
    else:
        note = ("" if W > n else f"\n  (at Omega = {W:g} <= n = {n} there is no resonance "
                "Omega = n omega(a): omega(a) > 1)")
        print(f"{_text(tr, sl)}\n\nforced clearance: slow flow near the resonance {c * P} ~ "
              f"{n} omega(a), {chi_text}, alpha = alpha_r + eps xi with alpha_r = "
              f"{tr.details['alpha_r']} (the arc half-angle asin(Delta/a); eps = sqrt of the "
              f"small parameters, eps = 1 in the coefficients){note}")
    return EXIT_OK


def run(args) -> int:
    from ..averaging import average, check_order
    from ..catalog.multibody import MultibodyOscillator
    from ..errors import AveragingError, TransformError
    from ..model import t_sym
    from ..model_file import resolve_model
    from ..transform import transform

    try:  # before the transformation to that order
        check_order(args.order, allow_long=args.force)
    except AveragingError as exc:
        raise UsageError(f"--order: {exc}") from None
    m = resolve_model(args.model, dict(args.params))
    if isinstance(m, MultibodyOscillator):  # an N-DOF model: through its light-mass limit
        lim = m.light_mass_limit()
        print(f"note: {lim.summary()}", file=sys.stderr)
        m = lim.model
    if m.F.has(t_sym):  # forcing: standard form (58) near a resonance
        return _run_forced(m, args)
    if args.n is not None:
        raise TransformError(f"--n (resonance index) applies to forced models only; "
                             f"{m.name!r} is autonomous")
    tr = transform(m, small=args.small, chain=args.chain, order=max(args.order, 1))
    sl = average(tr.standard_form, args.order, method=args.method, allow_long=args.force)
    if args.json:
        print(dumps(_data(tr, sl), indent=2))
    elif args.latex:
        print(_latex(tr, sl))
    else:
        print(_text(tr, sl))
    return EXIT_OK
