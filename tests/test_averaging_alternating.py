"""Alternating jumps: a standard form whose jumps at phi0 + 2 j pi and phi0 + (2 j + 1) pi differ.

The form is that of two stops with different jump laws (e.g. a clearance whose potential takes
different values at its two stops).  References, independent of the engine:
* first order: E_1 = <f_1> + (g_1 + g_odd_1)/(2 pi), the average over one period with both jumps,
  integrated here by sympy;
* any order: the error of the order-N slow flow against ``integrate_with_jumps`` (solve_ivp
  between the jumps, the even and odd jump maps applied at their points) must fall like eps**N
  on phi in [0, 1/eps] (paper Sec. 3.3, 5.1; the recursion of ``averaging/nth_order.py`` with
  the two jump points taken apart).
"""

from __future__ import annotations

import functools

import numpy as np
import pytest
import sympy as sp

from test_averaging_support import A, c, eps, fitted_slope, integrate_with_jumps, psi, s, theta
from vibroimpact.averaging import StandardForm, average
from vibroimpact.errors import AveragingError

b, d, r, q = sp.symbols("b d r q")
PARAMS = {b: 1.0, d: 1.0, r: 1.0, q: 0.7}
EPS = np.array([0.04, 0.02, 0.01])


@functools.cache
def _form(order):
    """Sec. 4.1 (Eq. 17) scaled (beta = eps b, Delta = eps d, 1 - R = eps r), with a second stop
    law at the odd impacts: A+ - A- = -eps q r A, theta+ - theta- = eps q d / A."""
    Adot = -2 * eps * b * A * c**2 + eps * d * c * sp.sign(s)
    thdot = 2 * eps * b * s * c - eps * d / A * sp.Abs(s)
    return StandardForm.from_series(x=(A, theta), phi=psi,
                                    rhs=[Adot / (1 + thdot), thdot / (1 + thdot)],
                                    jump=[-eps * r * A, 0], jump_odd=[-eps * q * r * A,
                                                                      eps * q * d / A],
                                    eps=eps, order=order, domain={A: (0.05, 10)})


def test_first_order_is_the_mean_with_both_jumps():
    sf = _form(1)
    assert sf.alternating
    sl = average(sf, 1)
    f1 = sf.f_k(1)
    for i in range(2):
        # sign/Abs of sin(psi) resolved by hand on (0, pi) and (pi, 2 pi)
        mean = (sp.integrate(f1[i].subs({sp.sign(s): 1, sp.Abs(s): s}), (psi, 0, sp.pi))
                + sp.integrate(f1[i].subs({sp.sign(s): -1, sp.Abs(s): -s}),
                               (psi, sp.pi, 2 * sp.pi))) / (2 * sp.pi)
        ref = mean + (sf.g_k(1)[i] + sf.g_odd_k(1)[i]) / (2 * sp.pi)
        assert sp.simplify(sl.E[0][i] - ref) == 0, (i, sl.E[0][i], ref)
    # E_1 of A: -b A - r A (1 + q)/(2 pi); of theta: -d/(pi A) (1 - q/2)
    assert sp.simplify(sl.E[0][0] - (-b * A - r * A * (1 + q) / (2 * sp.pi))) == 0
    assert sp.simplify(sl.E[0][1] - (-2 * d / (sp.pi * A) + q * d / (2 * sp.pi * A))) == 0


def test_equal_jumps_are_not_alternating():
    sf = _form(1)
    same = StandardForm(x=sf.x, phi=sf.phi, f=sf.f, g=sf.g, g_odd=sf.g, domain=sf.domain)
    plain = StandardForm(x=sf.x, phi=sf.phi, f=sf.f, g=sf.g, domain=sf.domain)
    assert not same.alternating and same == plain
    assert same.g_odd_k(1) == plain.g_k(1)


def _errors(order, method):
    sf = _form(3)
    sl = average(sf, order, method=method)
    x0 = [1.0, 0.3]
    errs = []
    for e in EPS:
        L = 1.0 / e
        ph = np.linspace(0.0137, L, 300)
        truth = integrate_with_jumps(sf, x0, L, e, PARAMS, ph)
        x1_0 = sl.initial_condition(x0, 0.0, eps=e, params=PARAMS)
        sol = sl.integrate(x1_0, (0.0, L), eps=e, params=PARAMS, t_eval=ph)
        assert sol.success
        errs.append(np.max(np.abs(sol.x - truth)))
    return np.array(errs)


@pytest.mark.parametrize("order, lo, hi", [(1, 0.8, 1.25), (2, 1.7, 2.3), (3, 2.6, 3.4)])
def test_error_order_with_alternating_jumps(order, lo, hi):
    errs = _errors(order, "structured")
    slope = fitted_slope(EPS, errs)
    assert lo <= slope <= hi, (errs, slope)


def test_numeric_backend_takes_both_jumps():
    # the quadrature path at order 2 against the same independent reference
    errs = _errors(2, "numeric")
    assert 1.7 <= fitted_slope(EPS, errs) <= 2.3, errs
    # and the alternating term matters: averaging with g at both jumps misses it at order 1
    sf = _form(1)
    wrong = average(StandardForm(x=sf.x, phi=sf.phi, f=sf.f, g=sf.g, domain=sf.domain), 1)
    right = average(sf, 1, method="numeric")
    vals = {A: 1.0, theta: 0.0, **PARAMS}
    # the difference is the odd jump's share, (1 - q) r A/(2 pi)
    diff = float(right.E[0][0].subs(vals)) - float(wrong.E[0][0].subs(vals))
    assert diff == pytest.approx((1 - 0.7) / (2 * np.pi), rel=1e-10)


def test_a_jump_that_depends_on_phi_is_refused():
    sf = _form(1)
    with pytest.raises(AveragingError, match=r"jump g_odd1\[A\]"):
        StandardForm(x=sf.x, phi=sf.phi, f=sf.f, g=sf.g, g_odd=[[A * sp.cos(psi), 0]],
                     domain=sf.domain)


def test_display_names_both_jump_points():
    sf = _form(1)
    text = str(sf)
    assert "at psi = 0 + 2*j*pi" in text and "at psi = 0 + (2*j + 1)*pi" in text
    g_odd = sf.to_dict()["g_odd"]
    assert [[sp.sympify(e, locals={"A": A}) for e in row] for row in g_odd] == \
        [[-q * r * A, d * q / A]]
    assert "(2 j + 1)" in sf._repr_latex_()
    assert set(sf.to_frame()["kind"]) == {"f", "g", "g_odd"}
