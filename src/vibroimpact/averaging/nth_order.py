r"""Averaging to any order N for standard forms with small jumps (generalizing Eqs. 59-70).

Derivation (see ``docs/averaging.md`` for the full text).  Write the near-identity transformation
(59) as ``x = x1 + sum_{k>=1} eps**k u_k(x1, phi)`` (the paper's ``x_{k+1} = u_k``) and the slow
flow (60) as ``dx1/dphi = sum_k eps**k E_k(x1)``, with x1 continuous at the jumps.  Substituting
into the standard form (58) and collecting ``eps**k``:

between jumps (phi != phi0 + j pi)::

    du_k/dphi = R_k - E_k,
    R_k = [ F(x1 + delta, phi) ]_k  -  sum_{j=1}^{k-1} (du_j/dx1) E_{k-j}

at the jumps phi_j in {phi0, phi0 + pi} (mod 2 pi)::

    u_k(phi_j+) - u_k(phi_j-) = J_k(phi_j) = [ G_j(x1 + delta(phi_j-)) ]_k

where ``F = sum eps**m f_m``, ``G_j = sum eps**m g_m`` (at phi0: ``g``; at phi0 + pi: ``g_odd``
of an alternating form, else ``g`` again), ``delta = sum_{j>=1} eps**j u_j`` and
``[.]_k`` is the coefficient of eps**k of the Taylor expansion in delta,
``[f_m(x1 + delta)]_{k-m} = sum_alpha d^alpha f_m(x1) [delta^alpha]_{k-m} / alpha!``.  Only
u_1, ..., u_{k-1} enter R_k and J_k.  u_k is bounded (2 pi-periodic) iff its increase over one
period, smooth parts plus both jumps, vanishes::

    E_k = < R_k > + (J_k(phi0) + J_k(phi0 + pi)) / (2 pi)

with ``< . >`` the average (7) over the smooth pieces.  For k = 1 this is Eq. (10)/(66); for k = 2
it is Eq. (67) (R_2 = f2 + f1' u_1 - u_1' E_1, J_2 = g1' u_1(phi_j-) + g2).  Then
``u_k = int (R_k - E_k) + (jumps passed) + c_k(x1)``, with the free function c_k fixed by the
gauge (default: zero mean of u_k over a full period, jumps included, so ``<du_j/dx1> = 0``).
"""

from __future__ import annotations

import itertools
from math import factorial

import sympy as sp

from vibroimpact.errors import AveragingError

__all__ = ["GAUGES", "average_recursion"]

GAUGES = ("zero-mean", "start", "paper")
"""Conventions for the free functions c_k(x1) of Eq. (68):

``"zero-mean"`` (default)
    the mean of u_k over a full period, jumps included, vanishes;
``"start"``
    u_k(phi0+) = 0 (x = x1 just after the jump at phi0, a stroboscopic gauge);
``"paper"``
    c_k is minus the mean of ``int_{phi0}^{phi} (R_k - E_k)`` *without* the accumulated jumps,
    which is how Eq. (69) was evaluated in Eq. (77) of the paper; u_k then has a non-zero mean.
"""


def multi_indices(n: int, max_total: int) -> list:
    """All alpha in N^n with |alpha| <= max_total, by total degree, each degree in reverse
    lexicographic order: (0, 0), (1, 0), (0, 1), (2, 0), (1, 1), (0, 2), ..."""
    out = []
    for total in range(max_total + 1):
        for combo in itertools.combinations_with_replacement(range(n), total):
            alpha = [0] * n
            for i in combo:
                alpha[i] += 1
            out.append(tuple(alpha))
    return out


def average_recursion(sf, order: int, backend, *, gauge: str = "zero-mean", progress=None):
    """Run the order-N recursion on a standard form with a given piece backend.

    Parameters
    ----------
    sf : StandardForm
    order : int
        N >= 1: E_1..E_N and u_1..u_N are computed.
    backend : TrigBackend or GenericBackend
    gauge : str
        One of :data:`GAUGES`.
    progress : callable, optional
        Called with k after E_k and u_k are done (a progress bar).

    Returns
    -------
    E : list of list of scalar
        ``E[k-1][i]``.
    u : list of list of list of piece
        ``u[k-1][i][p]`` the piece of u_k (component i) on interval p.
    """
    if gauge not in GAUGES:
        raise AveragingError(f"gauge must be one of {GAUGES}, got {gauge!r}")
    b = backend
    n = sf.n
    xs = sf.x
    intervals = sf.intervals
    npieces = len(intervals)
    phi0 = sf.jump_phase
    mid_jump = phi0 + sp.pi
    jp = next(p for p, (lo, _) in enumerate(intervals) if sp.simplify(lo - mid_jump) == 0)
    zero = b.const(b.scalar(0))
    inv2pi = b.scalar(1 / (2 * sp.pi))

    F = {m: [[b.piece(e) for e in row] for row in sf.pieces(m)] for m in range(1, order + 1)}
    # the jumps at phi0 (pt 0) and at phi0 + pi (pt 1); the same unless the form alternates
    G = {(m, 0): [b.scalar(e) for e in sf.g_k(m)] for m in range(1, order + 1)}
    for m in range(1, order + 1):
        G[m, 1] = [b.scalar(e) for e in sf.g_odd_k(m)] if sf.alternating else G[m, 0]

    dF_memo: dict = {}

    def dF(m, alpha):
        key = (m, alpha)
        if key not in dF_memo:
            if sum(alpha) == 0:
                dF_memo[key] = F[m]
            else:
                i = next(j for j, a in enumerate(alpha) if a)
                prev = dF(m, alpha[:i] + (alpha[i] - 1,) + alpha[i + 1:])
                dF_memo[key] = [[b.diff(c, xs[i]) for c in row] for row in prev]
        return dF_memo[key]

    dG_memo: dict = {}

    def dG(m, alpha, pt):
        if not sf.alternating:
            pt = 0
        key = (m, alpha, pt)
        if key not in dG_memo:
            if sum(alpha) == 0:
                dG_memo[key] = G[m, pt]
            else:
                i = next(j for j, a in enumerate(alpha) if a)
                prev = dG(m, alpha[:i] + (alpha[i] - 1,) + alpha[i + 1:], pt)
                dG_memo[key] = [b.diff_scalar(c, xs[i]) for c in prev]
        return dG_memo[key]

    u: list = []  # u[j-1][i][p]
    uleft: dict = {}  # jump point -> u[j-1][i] values just before it

    # coefficient of eps**d in delta**alpha, on each piece (flow) or at a jump point (scalars)
    cflow: dict = {}

    def coef_flow(alpha, d):
        key = (alpha, d)
        if key in cflow:
            return cflow[key]
        tot = sum(alpha)
        if tot == 0:
            res = [b.const(b.scalar(1)) if d == 0 else zero for _ in range(npieces)]
        elif d < tot:
            res = [zero] * npieces
        else:
            i = next(j for j, a in enumerate(alpha) if a)
            rest = alpha[:i] + (alpha[i] - 1,) + alpha[i + 1:]
            res = [zero] * npieces
            for j in range(1, d - (tot - 1) + 1):
                sub = coef_flow(rest, d - j)
                uj = u[j - 1][i]
                res = [b.add(r, b.mul(uj[p], sub[p])) for p, r in enumerate(res)]
        cflow[key] = res
        return res

    cjump: dict = {}

    def coef_jump(pt, alpha, d):
        key = (pt, alpha, d)
        if key in cjump:
            return cjump[key]
        tot = sum(alpha)
        if tot == 0:
            res = b.scalar(1) if d == 0 else b.scalar(0)
        elif d < tot:
            res = b.scalar(0)
        else:
            i = next(j for j, a in enumerate(alpha) if a)
            rest = alpha[:i] + (alpha[i] - 1,) + alpha[i + 1:]
            res = b.scalar(0)
            for j in range(1, d - (tot - 1) + 1):
                res = res + uleft[pt][j - 1][i] * coef_jump(pt, rest, d - j)
        cjump[key] = res
        return res

    E: list = []
    for k in range(1, order + 1):
        # R_k on every piece, J_k at both jump points
        R = [[zero] * npieces for _ in range(n)]
        J = {0: [b.scalar(0)] * n, 1: [b.scalar(0)] * n}
        for m in range(1, k + 1):
            for alpha in multi_indices(n, k - m):
                w = b.scalar(sp.Rational(1, sp.prod([factorial(a) for a in alpha])))
                cf = coef_flow(alpha, k - m)
                dfa = dF(m, alpha)
                for i in range(n):
                    for p in range(npieces):
                        term = b.mul(dfa[p][i], cf[p])
                        if sum(alpha):
                            term = b.scale(term, w)
                        R[i][p] = b.add(R[i][p], term)
                for pt in (0, 1):
                    dga = dG(m, alpha, pt)
                    cj = coef_jump(pt, alpha, k - m)
                    for i in range(n):
                        J[pt][i] = J[pt][i] + dga[i] * cj * w
        for j in range(1, k):
            Ekj = E[k - j - 1]
            for i in range(n):
                for p in range(npieces):
                    for ell in range(n):
                        if b.is_zero_scalar(Ekj[ell]):
                            continue
                        d = b.diff(u[j - 1][i][p], xs[ell])
                        R[i][p] = b.sub(R[i][p], b.scale(d, Ekj[ell]))
        Ek = []
        for i in range(n):
            tot = J[0][i] + J[1][i]
            for p, (lo, hi) in enumerate(intervals):
                tot = tot + b.definite(R[i][p], lo, hi)
            Ek.append(tot * inv2pi)
        E.append(Ek)
        # u_k: integrate from phi0+, adding the jump at phi0 + pi
        uk = []
        for i in range(n):
            pieces, pieces_nojump = [], []
            start = b.scalar(0)
            start_nj = b.scalar(0)
            for p, (lo, hi) in enumerate(intervals):
                if p == jp:
                    start = start + J[1][i]
                integrand = b.sub(R[i][p], b.const(Ek[i]))
                prim = b.antiderivative(integrand, lo)
                pieces.append(b.add(prim, b.const(start)))
                pieces_nojump.append(b.add(prim, b.const(start_nj)))
                end = b.evaluate(prim, hi)
                start = start + end
                start_nj = start_nj + end
            if gauge == "start":
                c = b.scalar(0)
            else:
                src = pieces if gauge == "zero-mean" else pieces_nojump
                mean = b.scalar(0)
                for p, (lo, hi) in enumerate(intervals):
                    mean = mean + b.definite(src[p], lo, hi)
                c = -mean * inv2pi
            uk.append([b.add(pc, b.const(c)) for pc in pieces])
        u.append(uk)
        # left limits at the jump points, for the next J
        uleft.setdefault(0, []).append(
            [b.evaluate(uk[i][npieces - 1], intervals[-1][1]) for i in range(n)])
        uleft.setdefault(1, []).append(
            [b.evaluate(uk[i][jp - 1], intervals[jp - 1][1]) for i in range(n)])
        if progress is not None:
            progress(k)
    return E, u
