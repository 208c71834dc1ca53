"""Benchmark of the averaging engine on the paper's Sec. 5.2 (friction oscillator, one stop).

Prints the wall time of the second- and third-order averaging of Eqs. (72)-(73) (targets: <= 5 s
and <= 60 s on 2 cores) with the structured engine, and the ratio against a generic
implementation (same recursion, every piece integrated by ``sympy.integrate`` and the averages
simplified) measured in the same run, for the second order only (it takes much longer).
``--forced`` adds the forced (A, chi) form of ``forced-stop`` at Omega ~ 2, orders 2 and 3 (the
slow phase chi averaged as an angle variable), against its quadrature path at one point.

Usage::

    python benchmarks/bench_averaging.py [--skip-generic] [--repeat N] [--forced]
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import sympy as sp

from vibroimpact.averaging import StandardForm, average, clear_cache
from vibroimpact.averaging.generic import GenericBackend
from vibroimpact.averaging.nth_order import average_recursion


def sec52_standard_form(order: int) -> StandardForm:
    """Eqs. (71)-(73): dA/dpsi = f1/(1 + w), f_k = f1 (-w)**(k-1), A+ - A- = -(1-R)A-."""
    A, psi, D, h1, h2, h3, R = sp.symbols("A psi Delta h1 h2 h3 R")
    c, s = sp.cos(psi), sp.sin(psi)
    f1 = (D + h2 * A**2 * c**2) * c * sp.sign(s) - (h1 + h3 * A**2 * c**2) * A * c**2
    w = -(D / A + h2 * A * c**2) * sp.Abs(s) + (h1 + h3 * A**2 * c**2) * c * s
    f = [f1 * (-w) ** (k - 1) for k in range(1, order + 1)]
    return StandardForm(x=(A,), phi=psi, f=f, g=[-(1 - R) * A], domain={A: (0.05, 10)})


def _time(fn, repeat):
    best = float("inf")
    for _ in range(repeat):
        clear_cache()
        t0 = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - t0)
    return best, out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--skip-generic", action="store_true", help="skip the slow baseline")
    ap.add_argument("--repeat", type=int, default=3, help="best of N for the engine")
    ap.add_argument("--forced", action="store_true", help="also the forced-stop (A, chi) form")
    args = ap.parse_args(argv)

    print(f"python {platform.python_version()}, sympy {sp.__version__}, "
          f"{os.cpu_count()} cpu(s) visible")
    t_build2, sf2 = _time(lambda: sec52_standard_form(2), 1)
    t_build3, sf3 = _time(lambda: sec52_standard_form(3), 1)
    print(f"standard form construction + validation: order 2 {t_build2:.2f} s, "
          f"order 3 {t_build3:.2f} s")
    t2, sl2 = _time(lambda: average(sf2, 2), args.repeat)
    print(f"structured, order 2: {t2:8.3f} s   (target <= 5 s)")
    t3, _ = _time(lambda: average(sf3, 3), max(1, args.repeat - 1))
    print(f"structured, order 3: {t3:8.3f} s   (target <= 60 s)")
    first = average(sf2, 2)
    t0 = time.perf_counter()
    again = average(sf2, 2)
    print(f"cached repeat call:  {time.perf_counter() - t0:8.2e} s   (same object: "
          f"{again is first})")
    if not args.skip_generic:
        syms = set(sf2.x) | set(sf2.parameters)
        t0 = time.perf_counter()
        E, _u = average_recursion(sf2, 2, GenericBackend(sf2.phi, syms))
        tg = time.perf_counter() - t0
        same = sp.simplify(E[1][0] - sl2.E[1][0]) == 0
        print(f"generic sympy.integrate, order 2: {tg:8.3f} s   (same E2: {same})")
        print(f"speed-up structured / generic at order 2: {tg / t2:8.1f}x")
    if args.forced:
        _forced(args.repeat)
    return 0


def _forced(repeat):
    from vibroimpact.catalog import model
    from vibroimpact.transform.forced import forced_standard_form

    for order in (2, 3):
        sf = forced_standard_form(model("forced-stop"), 2, order=order).standard_form
        t, _ = _time(lambda sf=sf, order=order: average(sf, order), max(1, repeat - 1))
        tq, sq = _time(lambda sf=sf, order=order: average(sf, order, method="numeric"), 1)
        e = sq.E[-1][0]
        t0 = time.perf_counter()
        sp.lambdify(e.args, e)(*([0.5] * len(e.args)))
        tp = time.perf_counter() - t0
        print(f"forced-stop (A, chi), order {order}: structured {t:8.3f} s; quadrature "
              f"set-up {tq:.3f} s + {tp:.3f} s at one point")


if __name__ == "__main__":
    raise SystemExit(main())
