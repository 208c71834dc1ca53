"""``vibroimpact average`` for a forced model: the slow flow (A, chi) near a resonance.

A time-dependent model has no autonomous standard form (Eq. 9); near the resonance
Omega ~ n / c it has the standard form (58) in the amplitude A and the slow phase
chi = n psi - Omega t (see :mod:`vibroimpact.forced.transform`), averaged here to order N.
The resonance index n is given (``--n``) or the first-order resonance nearest the model's
current forcing frequency.
"""

from __future__ import annotations

import sympy as sp

from .._json import dumps
from ..errors import TransformError
from .common import EXIT_OK


def _index(m, n):
    from ..forced.transform import forcing_frequency, resonances, resonances_at

    P, c = forcing_frequency(m)
    W = float(c * m.values[P.name])
    if n is not None:
        if not resonances_at(m, n):
            raise TransformError(f"model {m.name!r}: Omega ~ {n} is not a first-order resonance "
                                 "(the averaged forcing vanishes there)")
        return n, W
    found = resonances(m, max_index=max(8, int(W) + 2))
    if not found:
        raise TransformError(f"model {m.name!r}: no first-order resonance n <= 8 found")
    return min(found, key=lambda r: abs(r.frequency - W)).n, W


def run_forced(m, args) -> int:
    from ..forced.transform import slow_flow

    for opt in ("small", "chain"):
        if getattr(args, opt):
            raise TransformError(f"--{opt} does not apply to the forced model {m.name!r}: its "
                                 "chain (unfolding, van der Pol, slow phase chi) is fixed")
    if args.method not in ("auto", "structured"):
        raise TransformError(f"--method {args.method}: the forced slow flow is averaged exactly "
                             "(structured) only")
    if len(m.stops) != 1:
        raise TransformError(f"model {m.name!r}: the forced clearance has a numeric first-order "
                             "slow flow only (energy-angle form, averages by quadrature); use "
                             "'vibroimpact response' for its frequency response")
    n, W = _index(m, args.n)
    E = slow_flow(m, n, args.order)
    A, chi = sp.Symbol("A", positive=True), sp.Symbol("chi", real=True)
    if args.json:
        print(dumps({"model": m.name, "parameters": dict(m.values), "resonance_index": n,
                     "forcing_frequency": W, "x": ["A", "chi"], "phi": "psi",
                     "slow_phase": f"chi = {n}*psi - Omega*t",
                     "slow_flow": {"order": args.order, "method": "structured",
                                   "E": [[str(e) for e in row] for row in E]}}, indent=2))
        return EXIT_OK
    if args.latex:
        rows = [f"% {m.name}: slow flow near Omega ~ {n}, chi = {n} psi - Omega t",
                r"\begin{aligned}"]
        for i, x in enumerate((A, chi)):
            rhs = " + ".join(f"\\varepsilon^{{{k + 1}}} \\left({sp.latex(row[i])}\\right)"
                             for k, row in enumerate(E))
            rows.append(f"\\frac{{d{sp.latex(x)}}}{{d\\psi}} &= {rhs} \\\\")
        rows.append(r"\end{aligned}")
        print("\n".join(rows))
        return EXIT_OK
    lines = [m.describe(), "",
             f"forced: slow flow near the resonance Omega ~ {n} (first-order resonances of a "
             "one-sided stop are even: the unfolding multiplies the forcing by sgn z)",
             f"  z = A sin(psi), z' = A cos(psi), chi = {n}*psi - Omega*t; order {args.order}, "
             "eps = 1 (small parameters and the detuning in the coefficients)"]
    for k, row in enumerate(E, start=1):
        lines.append(f"  E{k}: dA/dpsi   = {row[0]}")
        lines.append(f"      dchi/dpsi = {row[1]}")
    print("\n".join(lines))
    return EXIT_OK
