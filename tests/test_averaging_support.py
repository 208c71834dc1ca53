"""Shared inputs and references for the averaging tests (no tests in this module).

The standard forms below are typed in from the paper (Thomsen & Fidlin, JSV 311, 2008); each
function names its equation.  ``integrate_with_jumps`` is an independent reference: it integrates
a standard form directly (``solve_ivp`` between the jumps, the jump map at phi0 + j pi) from the
raw expressions (numpy ``sign``/``abs``), without using the engine's piece splitting.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy.integrate import solve_ivp

from vibroimpact.averaging import StandardForm

A, theta, psi, z, v, E = sp.symbols("A theta psi z v E")
beta, Delta, R, h1, h2, h3 = sp.symbols("beta Delta R h1 h2 h3")
eps = sp.Symbol("epsilon")
c, s = sp.cos(psi), sp.sin(psi)


def sf_eq19():
    """Eq. (19): viscously damped oscillator with an offset stop, state (A, theta)."""
    return StandardForm(
        x=(A, theta), phi=psi,
        f=[[-2 * beta * A * c**2 + Delta * c * sp.sign(s),
            2 * beta * s * c - Delta / A * sp.Abs(s)]],
        g=[[-(1 - R) * A, 0]], domain={A: (0.05, 10)}, small=(beta, Delta))


def sf_eq29():
    """Eq. (29): free mass in a clearance, dv/dz = 0, jumps at z = pi/2 + j pi."""
    return StandardForm(x=(v,), phi=z, f=[0], g=[-(1 - R) * v], jump_phase=sp.pi / 2)


def f1_sec43():
    """Eq. (37) right-hand sides (the dA/dpsi, dtheta/dpsi of first order, Sec. 4.3)."""
    fA = (Delta + h2 * A**2 * c**2) * c * sp.sign(s) - (h1 + h3 * A**2 * c**2) * A * c**2
    fth = -(Delta / A + h2 * A * c**2) * sp.Abs(s) + (h1 + h3 * A**2 * c**2) * c * s
    return fA, fth


def sf_eq37():
    """Eq. (37) as the standard form (9) for (A, theta) (Sec. 4.3, first order)."""
    fA, fth = f1_sec43()
    return StandardForm(x=(A, theta), phi=psi, f=[[fA, fth]], g=[[-(1 - R) * A, 0]],
                        domain={A: (0.05, 10)})


def sf_eq72(order=2):
    """Eqs. (72)-(73): Sec. 5.2, dA/dpsi = f1/(1 + w) expanded, f_k = f1 (-w)**(k-1), w = thetadot.

    The paper prints f1, f2 (72) and g1, g2 (73); f3 = f1 w**2 is the next term of the same
    expansion of Eq. (71) (needed for the third order).
    """
    fA, fth = f1_sec43()
    # denominator of (71): 1 - (...)|sin| + (...) cos sin = 1 + fth (psidot = 1 + thetadot)
    f = [fA * (-fth) ** (k - 1) for k in range(1, order + 1)]
    return StandardForm(x=(A,), phi=psi, f=f, g=[-(1 - R) * A], domain={A: (0.05, 10)},
                        small=(Delta, h1, h2, h3))


def f_eq54_pieces():
    """Eq. (54) on (-pi/2, pi/2) (V = z**2/2, M = 1) and (pi/2, 3pi/2) (V = (z-pi)**2/2, M = -1)."""
    hb1, hb2, hb3 = sp.symbols("hb1 hb2 hb3")

    def piece(V, M):
        return (-hb1 * sp.sqrt(2 * (E - V)) - 2 * hb2 * (E - V) * M
                - hb3 * (2 * (E - V)) ** sp.Rational(3, 2))

    return (piece(z**2 / 2, 1), piece((z - sp.pi) ** 2 / 2, -1)), (hb1, hb2, hb3)


def sf_eq54():
    """Eq. (54): energy form of the two-stop friction oscillator, jumps at z = pi/2 + j pi."""
    pieces, _ = f_eq54_pieces()
    return StandardForm(x=(E,), phi=z, f=[pieces], g=[-(1 - R**2) * (E - sp.pi**2 / 8)],
                        jump_phase=-sp.pi / 2, domain={E: (1.3, 10)})


def scaled_sec52(order=2):
    """Sec. 5.2 with every small parameter scaled by eps (h_i = eps*H_i, Delta = eps*d,
    1 - R = eps*r) and truncated at eps**order: a standard form with explicit bookkeeping."""
    H1, H2, H3, d, r = sp.symbols("H1 H2 H3 d r")
    fA, fth = f1_sec43()
    sub = {h1: eps * H1, h2: eps * H2, h3: eps * H3, Delta: eps * d}
    rhs = (fA / (1 + fth)).subs(sub)
    return StandardForm.from_series(x=(A,), phi=psi, rhs=[rhs], jump=[-eps * r * A], eps=eps,
                                    order=order, domain={A: (0.05, 10)})


def scaled_sec41(order=2):
    """Sec. 4.1 (Eq. 17) with beta = eps*b, Delta = eps*d, 1 - R = eps*r, the exact
    dA/dpsi = Adot/(1 + thetadot), dtheta/dpsi = thetadot/(1 + thetadot) expanded to eps**order."""
    b, d, r = sp.symbols("b d r")
    Adot = -2 * eps * b * A * c**2 + eps * d * c * sp.sign(s)
    thdot = 2 * eps * b * s * c - eps * d / A * sp.Abs(s)
    return StandardForm.from_series(x=(A, theta), phi=psi,
                                    rhs=[Adot / (1 + thdot), thdot / (1 + thdot)],
                                    jump=[-eps * r * A, 0], eps=eps, order=order,
                                    domain={A: (0.05, 10)})


def integrate_with_jumps(sf, x0, phi_end, eps_value, params, phi_eval, rtol=1e-12, atol=1e-14):
    """Reference solution of the standard form itself (Eq. 58), jumps applied exactly.

    Parameters
    ----------
    sf : StandardForm
    x0 : state at phi = phi0 (just after the jump there); the jumps at phi0 + j pi are g for
        even j and g_odd for odd j (:meth:`StandardForm.g_odd_k`)
    phi_end : float
    eps_value : float
    params : dict symbol -> value
    phi_eval : sorted array of output points in (phi0, phi_end), none on a jump point.

    Returns
    -------
    ndarray (n, len(phi_eval))
    """
    syms = (sf.phi, *sf.x)
    rhs = [sp.Add(*[eps_value ** k * sf.f_k(k)[i] for k in range(1, sf.max_order + 1)])
           for i in range(sf.n)]
    def jump_map(g_k):
        jump = [sp.Add(*[eps_value ** k * g_k(k)[i] for k in range(1, sf.max_order + 1)])
                for i in range(sf.n)]
        return sp.lambdify(sf.x, [sp.sympify(e).subs(params) for e in jump], "numpy")

    rhs = [sp.sympify(e).subs(params) for e in rhs]
    frhs = sp.lambdify(syms, rhs, "numpy")
    # the jump at phi0 + j pi: g for even j, g_odd for odd j (the same unless alternating)
    fjump = {0: jump_map(sf.g_k), 1: jump_map(sf.g_odd_k)}
    phi0 = float(sf.jump_phase)
    out = np.empty((sf.n, len(phi_eval)))
    y = np.array(x0, dtype=float)
    lo = phi0
    j = 1
    while lo < phi_end:
        hi = min(phi0 + j * np.pi, phi_end)
        mask = (phi_eval >= lo) & (phi_eval <= hi)
        sol = solve_ivp(lambda t, yy: np.asarray(frhs(t, *yy), dtype=float), (lo, hi), y,
                        method="DOP853", rtol=rtol, atol=atol, dense_output=True)
        assert sol.success, sol.message
        if np.any(mask):
            out[:, mask] = sol.sol(phi_eval[mask])
        y = sol.y[:, -1]
        if hi == phi0 + j * np.pi:
            y = y + np.asarray(fjump[j % 2](*y), dtype=float)
        lo = hi
        j += 1
    return out


def fitted_slope(eps_values, errors):
    """Least-squares slope of log(error) against log(eps)."""
    return float(np.polyfit(np.log(eps_values), np.log(errors), 1)[0])


def sym_equal(a, b, subs_values=None, tol=1e-12):
    """Symbolic equality (simplify(a - b) == 0) plus a numeric substitution check."""
    diff = sp.simplify(sp.sympify(a) - sp.sympify(b))
    if diff != 0:
        return False
    if subs_values is not None:
        va = complex(sp.sympify(a).subs(subs_values).evalf())
        vb = complex(sp.sympify(b).subs(subs_values).evalf())
        return abs(va - vb) <= tol * (1 + abs(va))
    return True
