"""Measured error order of the slow flow against direct integration of the standard form.

Reference: ``integrate_with_jumps`` (solve_ivp between the jumps, the jump map applied at
phi0 + j pi, rtol 1e-12), independent of the engine.  Fair comparison: x1(0) is obtained by
inverting the near-identity map at phi = 0 (``SlowFlow.initial_condition``), and the order-N
prediction of x is x1 + eps u_1 + ... + eps**(N-1) u_{N-1} (Eq. 59); the error is the max over
phi in [0, 1/eps].  Theory (paper Sec. 3.3 and 5.1): O(eps**N).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

from test_averaging_support import (
    A,
    Delta,
    fitted_slope,
    h1,
    h2,
    h3,
    integrate_with_jumps,
    scaled_sec41,
    scaled_sec52,
)
from vibroimpact.averaging import SlowFlow, average

EPS = np.array([0.04, 0.02, 0.01])
H1, H2, H3, d, r, b = sp.symbols("H1 H2 H3 d r b")
# Sec. 5.2 scaled: h = eps*H, Delta = eps*d, 1-R = eps*r; eps = 0.01 is close to Fig. 9
# (h1 = -0.02, h3 = 0.05, R = 0.99); H2 and d reduced so that eps = 0.04 is still asymptotic.
P52 = {H1: -2.0, H2: -1.0, H3: 5.0, d: 1.0, r: 1.0}
P41 = {b: 1.0, d: 1.0, r: 1.0}


@functools.cache
def _sf(which, order):
    return scaled_sec52(order) if which == "52" else scaled_sec41(order)


def _errors(sf, sl, params, x0, eps_values=EPS):
    errs = []
    for e in eps_values:
        L = 1.0 / e
        ph = np.linspace(0.0137, L, 300)  # 0.0137: no output point on a jump
        truth = integrate_with_jumps(sf, x0, L, e, params, ph)
        x1_0 = sl.initial_condition(x0, 0.0, eps=e, params=params)
        sol = sl.integrate(x1_0, (0.0, L), eps=e, params=params, t_eval=ph)
        assert sol.success
        errs.append(np.max(np.abs(sol.x - truth)))
    return np.array(errs)


@pytest.mark.parametrize("order, lo, hi", [(1, 0.8, 1.2), (2, 1.75, 2.25), (3, 2.7, 3.3)])
def test_error_order_sec52(order, lo, hi):
    sf = _sf("52", 3)
    errs = _errors(sf, average(sf, order), P52, [1.0])
    slope = fitted_slope(EPS, errs)
    assert lo <= slope <= hi, (errs, slope)


@pytest.mark.parametrize("order, lo, hi", [(1, 0.8, 1.2), (2, 1.7, 2.3)])
def test_error_order_sec41_two_variables(order, lo, hi):
    sf = _sf("41", 2)
    errs = _errors(sf, average(sf, order), P41, [1.0, 0.3])
    slope = fitted_slope(EPS, errs)
    assert lo <= slope <= hi, (errs, slope)


def test_printed_eq79_is_only_first_order_accurate():
    # The slow flow with E2 as printed in (79) (scaled: h -> H, Delta -> d, 1-R -> r; every term
    # of (79) is quadratic in the small parameters), paired with the zero-mean near-identity
    # term, the gauge in which all other terms of (79) are exact (test_averaging_paper.py).
    # Its error decays only like eps (measured slope 1.05): the printed E2 is wrong, and the
    # engine's E2 (slope 2.0) is right.  Smaller eps than elsewhere: the wrong term, of size
    # eps r^2 A/pi after phi = 1/eps, must dominate the O(eps^2) remainder.
    sf = _sf("52", 2)
    pg = average(sf, 2)
    PI = sp.pi
    e2_79 = (Delta / PI * (-h1 + h3 * A**2 / 4 + 2 / PI * r) - h1 * h2 * A**2 / PI
             - sp.Rational(7, 20) / PI * h2 * h3 * A**4
             + r / PI * A * (r / 2 - sp.Rational(14, 9) / PI * h2 * A))
    e2_79 = e2_79.subs({h1: H1, h2: H2, h3: H3, Delta: d})
    printed = SlowFlow(standard_form=sf, order=2, E=(pg.E[0], (e2_79,)), u=pg.u,
                       method="structured", gauge="zero-mean")
    eps_values = np.array([0.02, 0.01, 0.005, 0.0025])
    errs_printed = _errors(sf, printed, P52, [1.0], eps_values)
    errs_engine = _errors(sf, pg, P52, [1.0], eps_values)
    assert fitted_slope(eps_values, errs_printed) < 1.3
    assert fitted_slope(eps_values, errs_engine) > 1.8
    ratio = errs_printed / errs_engine
    assert np.all(np.diff(ratio) > 0) and ratio[-1] > 3, ratio
