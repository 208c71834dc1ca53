"""Pure restitution: dx/dphi = 0 between jumps, x+ = R x- at every phi = phi0 + j pi.

Exact answer: x(phi) = x0 R**(number of jumps passed), i.e. the slow growth rate is
ln(R)/pi per unit phi, so with 1 - R = eps r the order-N slow flow must be the Taylor polynomial
    dx1/dphi = x1 ln(1 - eps r)/pi = -x1 sum_k (eps r)**k / (k pi),   E_k = -r**k x1/(k pi).
This is the independent check of the jump terms of Eq. (67) and of the general recursion.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from test_averaging_support import A, Delta, R, h1, h2, h3, sf_eq72, v
from vibroimpact.averaging import StandardForm, average

r, eps = sp.symbols("r epsilon")


@pytest.mark.parametrize("phase", [0, sp.pi / 2])
@pytest.mark.parametrize("order", [1, 2, 3, 5])
def test_rate_equals_taylor_polynomial_of_log_R(order, phase):
    sf = StandardForm(x=(v,), phi=sp.Symbol("z"), f=[0], g=[-r * v], eps=eps, jump_phase=phase)
    sl = average(sf, order)
    for k in range(1, order + 1):
        assert sp.simplify(sl.E[k - 1][0] - (-r**k * v / (k * sp.pi))) == 0


def test_sec52_with_only_restitution_left_gives_the_log_R_series():
    # Eq. (72)-(73) with Delta = h = 0: A+ = R A-.  E1 + E2 = -(1-R)A/pi - (1-R)^2 A/(2 pi),
    # the expansion of A ln(R)/pi; the printed Eq. (79) has +(1-R)^2 A/(2 pi) here.
    sl = average(sf_eq72(2), 2)
    sub = {Delta: 0, h1: 0, h2: 0, h3: 0}
    e1, e2 = (sl.E[k][0].subs(sub) for k in (0, 1))
    assert sp.simplify(e1 + (1 - R) * A / sp.pi) == 0
    assert sp.simplify(e2 + (1 - R) ** 2 * A / (2 * sp.pi)) == 0
    rate = sp.series(sp.log(1 - sp.Symbol("q")) / sp.pi, sp.Symbol("q"), 0, 3).removeO()
    assert sp.simplify((e1 + e2) / A - rate.subs(sp.Symbol("q"), 1 - R)) == 0


@pytest.mark.parametrize("order", [1, 2, 3])
def test_near_identity_reproduces_the_exact_staircase(order):
    # x = x1 + sum_{k<=N} eps^k u_k must match x0 R^{jumps} to O(eps^(N+1)) at fixed phi,
    # with x1 = x1(0) exp(lambda_N phi); check the error ratio between eps and eps/2.
    sf = StandardForm(x=(v,), phi=sp.Symbol("z"), f=[0], g=[-r * v], eps=eps)
    sl = average(sf, order)
    phis = np.array([0.3, 2.0, 3.5, 5.9, 8.0])
    errs = []
    for e in (0.02, 0.01):
        x1_0 = sl.initial_condition([1.0], 0.0, eps=e, params={r: 1.0}, terms=order)
        sol = sl.integrate(x1_0, (0.0, 9.0), eps=e, params={r: 1.0}, t_eval=phis)
        approx = sl.to_x(sol.x1, phis, eps=e, params={r: 1.0}, terms=order)[0]
        exact = (1 - e) ** np.floor(phis / np.pi)
        errs.append(np.max(np.abs(approx - exact)))
    ratio = errs[0] / errs[1]
    assert 2 ** (order + 1) * 0.8 < ratio < 2 ** (order + 1) * 1.25, (errs, ratio)
