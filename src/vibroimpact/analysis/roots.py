"""Root finding for the stationary amplitudes of a one-dimensional slow flow (Sec. 3.3, 5.2).

``roots_1d`` brackets every sign change of E on a grid; ``e1_screen`` evaluates a first-order
quadrature E1 on the whole grid at once (vectorized Gauss-Legendre); ``root_near`` finds the
second-order root next to its perturbative estimate.
"""

from __future__ import annotations

import numpy as np

from ..forms import safe_lambdify

__all__ = ["roots_1d", "e1_screen", "root_near"]


def roots_1d(fun, lo, hi, n=400, logscale=True, screen=None):
    """Roots in every sign change on a grid; ``screen(grid)``: values at once (NaN: ask fun)."""
    from scipy.optimize import brentq

    grid = np.geomspace(lo, hi, n) if logscale else np.linspace(lo, hi, n)
    vals = np.full(n, np.nan) if screen is None else np.array(screen(grid), dtype=float)
    todo = ~np.isfinite(vals)
    vals[todo] = [fun(g) for g in grid[todo]]
    out = []
    for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True):
        if not (np.isfinite(fa) and np.isfinite(fb)):
            continue
        if fa == 0:
            out.append(float(a))
        elif fa * fb < 0:
            out.append(float(brentq(fun, a, b, xtol=1e-14, rtol=1e-13)))
    return out


def e1_screen(sl, ia, phase):
    """``screen(a, pv)``: E1 = (int f1 dphi + g1 + g1_odd) / (2 pi) of a first-order quadrature
    flow (both jumps of a period: Eq. 10, and alternating jumps) at
    every amplitude in ``a`` by Gauss-Legendre with 64 and 128 nodes per piece; NaN where it is
    not 100 times its error estimate clear of zero (there the exact E1 decides the sign)."""
    sf, zero = sl.standard_form, {sl.x[i]: 0 for i in phase}
    args = (sf.phi, sl.x[ia], *sl.parameters)
    fs = [safe_lambdify(args, pc[ia].xreplace(zero), "numpy") for pc in sf.pieces(1)]
    g = safe_lambdify(args[1:], (sf.g_k(1)[ia] + sf.g_odd_k(1)[ia]).xreplace(zero), "numpy")
    rules = [np.polynomial.legendre.leggauss(m) for m in (64, 128)]
    iv = [((float(hi) + float(lo)) / 2, (float(hi) - float(lo)) / 2) for lo, hi in sf.intervals]

    def screen(a, pv):
        with np.errstate(all="ignore"):
            tot = [np.broadcast_to(g(a, *pv), a.shape) for _ in rules]
            for f, (mid, half) in zip(fs, iv, strict=True):
                for j, (t, w) in enumerate(rules):
                    v = np.broadcast_to(f(mid + half * t, a[:, None], *pv), (a.size, t.size))
                    tot[j] = tot[j] + half * v @ w
        err = np.abs(tot[1] - tot[0]) + 1e-9 * (1.0 + np.abs(tot[1]))
        return np.where(np.abs(tot[1]) > 100 * err, tot[1] / (2 * np.pi), np.nan)

    return screen


def root_near(fun, x0, a_ref, lo, hi):
    """The root of ``fun`` nearest ``a_ref`` found by expanding a bracket around ``x0`` in
    [lo, hi] (Brent's method once the sign changes), or None when no sign change is found.

    The half-width starts at 1% of |x0 - a_ref| (the second-order root is O(eps^2) from the
    perturbative estimate x0, which is O(eps) from the first-order root a_ref) and grows by 4
    until it reaches both ends of [lo, hi]."""
    from scipy.optimize import brentq

    f0 = fun(x0)
    if not np.isfinite(f0):
        return None
    if f0 == 0:
        return float(x0)
    h = 0.01 * abs(x0 - a_ref) + 1e-9 * abs(x0)
    while True:
        a, b = max(lo, x0 - h), min(hi, x0 + h)
        fa, fb = fun(a), fun(b)
        found = [(a, x0) for fx in (fa,) if np.isfinite(fx) and fx * f0 <= 0]
        found += [(x0, b) for fx in (fb,) if np.isfinite(fx) and fx * f0 <= 0]
        if found:
            roots = [float(brentq(fun, u, v, xtol=1e-14, rtol=1e-13)) for u, v in found]
            return min(roots, key=lambda r: abs(r - a_ref))
        if a <= lo and b >= hi:
            return None
        h *= 4.0
