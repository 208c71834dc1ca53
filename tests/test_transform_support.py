"""Shared helpers of the transform tests (no tests in this module).

``branch_equal`` compares expressions that contain the paper's switching functions
(sgn z, sgn(sin psi), |sin psi|, M(z) = sgn(cos z), Pi(z) = asin(sin z)) branch by branch:
on every branch the switches are replaced by their values, then simplify(a - b) == 0 and a
numeric substitution at a point inside the branch.
``integrate_exact`` integrates a Transformed's exact system (scipy solve_ivp in phi between the
jumps, the jump map at every phi0 + j pi): the reference for the round trips.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from vibroimpact.transform.slow_variables import psi_sym
from vibroimpact.transform.unfold import z_sym

PI = sp.pi


def _branches(kind):
    s, c = sp.sin(psi_sym), sp.cos(psi_sym)
    if kind == "z":  # sgn z
        return [({sp.sign(z_sym): 1, sp.Abs(z_sym): z_sym}, {z_sym: 0.37}),
                ({sp.sign(z_sym): -1, sp.Abs(z_sym): -z_sym}, {z_sym: -0.41})]
    if kind == "psi":  # sgn(sin psi), |sin psi|
        return [({sp.sign(s): 1, sp.Abs(s): s}, {psi_sym: 0.7}),
                ({sp.sign(s): -1, sp.Abs(s): -s}, {psi_sym: 4.1})]
    if kind == "clearance":  # M(z), Pi(z) on (-pi/2, pi/2) and (pi/2, 3 pi/2)
        return [({sp.sign(sp.cos(z_sym)): 1, sp.asin(sp.sin(z_sym)): z_sym}, {z_sym: 0.3}),
                ({sp.sign(sp.cos(z_sym)): -1, sp.asin(sp.sin(z_sym)): PI - z_sym},
                 {z_sym: 2.2})]
    raise ValueError(kind)
    del c


def resolve(expr, rep):
    """Replace the switching functions of ``expr`` (Piecewise pairs too) on one branch."""
    e = sp.sympify(expr)
    if isinstance(e, sp.Piecewise):
        raise TypeError("compare Piecewise pairs piece by piece")
    return e.xreplace(rep)


def branch_equal(a, b, kind, values):
    """a == b on every branch of ``kind``: symbolic (simplify) and numeric (at ``values``)."""
    for rep, point in _branches(kind):
        ea, eb = resolve(a, rep), resolve(b, rep)
        diff = sp.expand(ea - eb)
        if diff != 0 and sp.simplify(diff) != 0:  # expand settles most cases cheaply
            return False
        subs = {**values, **point}
        va = complex(ea.subs(subs).evalf())
        vb = complex(eb.subs(subs).evalf())
        if not abs(va - vb) <= 1e-12 * (1 + abs(va)):
            return False
    return True


def sym_equal(a, b, values=None):
    """simplify(a - b) == 0 plus a numeric substitution."""
    if sp.simplify(sp.sympify(a) - sp.sympify(b)) != 0:
        return False
    if values:
        va = complex(sp.sympify(a).subs(values).evalf())
        vb = complex(sp.sympify(b).subs(values).evalf())
        return abs(va - vb) <= 1e-12 * (1 + abs(va))
    return True


def integrate_exact(tr, x0, phi0, phi_end, phi_eval, rtol=1e-12, atol=1e-13):
    """Integrate ``dx/dphi = tr.rhs`` with ``x+ = x- + tr.jump(x-)`` at jump_phase + j pi.

    ``x0`` is the state at ``phi0`` (not on a jump point); returns x at ``phi_eval`` (sorted,
    in (phi0, phi_end], none on a jump point).
    """
    f = tr.numeric_rhs()
    jump = tr.numeric_jump()
    p0 = float(tr.jump_phase)
    out = np.empty((len(x0), len(phi_eval)))
    y = np.asarray(x0, dtype=float)
    lo = phi0
    j = int(np.floor((phi0 - p0) / np.pi)) + 1
    while lo < phi_end:
        hi = min(p0 + j * np.pi, phi_end)
        sol = solve_ivp(f, (lo, hi), y, method="DOP853", rtol=rtol, atol=atol,
                        dense_output=True)
        assert sol.success, sol.message
        mask = (phi_eval > lo) & (phi_eval <= hi)
        if np.any(mask):
            out[:, mask] = sol.sol(phi_eval[mask])
        y = sol.y[:, -1]
        if hi == p0 + j * np.pi:
            y = y + jump(y)
        lo = hi
        j += 1
    return out
