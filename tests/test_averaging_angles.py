"""Angle variables in the structured engine: the slow phase chi of a forced form.

A state variable that enters only through cos and sin (chi of the forced standard form (58),
``cos(2 psi - chi)``) is averaged exactly with cos chi, sin chi as coefficients; checked against
the engine's quadrature path (numeric integration over psi of the recursion, x-derivatives as
Taylor jets) at every order up to 3, and by the error order of the slow flow against direct
integration of the standard form.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from test_averaging_support import fitted_slope, integrate_with_jumps
from vibroimpact.analysis.resonance import slow_flow
from vibroimpact.averaging import average
from vibroimpact.averaging.core import angle_variables
from vibroimpact.averaging.piecewise import TrigBackend
from vibroimpact.forms import A_sym, chi_sym
from vibroimpact.transform.forced import forced_standard_form


def test_shifted_harmonic_of_negative_frequency():
    # a negative harmonic with a shift: cos(b - 2 phi) = cos(2 phi) cos b + sin(2 phi) sin b
    # (= cos(2 phi - b), not cos(2 phi + b)), sin(b - 2 phi) = sin b cos 2 phi - cos b sin 2 phi
    phi, b = sp.symbols("phi b", real=True)
    B = TrigBackend(phi, [b], angles=[b])
    for e in (sp.cos(b - 2 * phi), sp.sin(b - 2 * phi), sp.cos(3 * phi + b) * sp.sin(b - phi)):
        got = B.piece_expr(B.piece(e))
        for pv, bv in ((0.3, 1.1), (2.0, -0.7)):
            assert float(got.subs({phi: pv, b: bv})) == pytest.approx(
                float(e.subs({phi: pv, b: bv})), abs=1e-14)


@pytest.fixture(scope="module")
def forced3():
    return forced_standard_form(vi.model("forced-stop"), 2, order=3).standard_form


def test_chi_is_detected_as_an_angle(forced3):
    assert angle_variables(forced3) == (chi_sym,)
    eq19 = vi.transform(vi.model("oscillator-stop"), order=1).standard_form
    assert angle_variables(eq19) == ()


def test_structured_against_quadrature_to_third_order(forced3):
    ex = average(forced3, 3, method="structured")
    num = average(forced3, 3, method="numeric")
    assert ex.method == "structured" and num.method == "numeric"
    rng = np.random.default_rng(11)
    for _ in range(3):
        pt = {A_sym: rng.uniform(0.3, 1.5), chi_sym: rng.uniform(-3, 3)}
        pt.update({p: rng.uniform(0.005, 0.05) for p in forced3.parameters})
        for k in range(3):
            for i in range(2):
                e_num = num.E[k][i]
                ref = float(sp.lambdify(e_num.args, e_num)(*(pt[a] for a in e_num.args)))
                got = float(ex.E[k][i].xreplace(pt))
                assert got == pytest.approx(ref, rel=1e-9, abs=1e-15), (k + 1, i)


def test_slow_flow_third_order_in_the_model_symbols(forced3):
    m = vi.model("forced-stop")
    E = slow_flow(m, 2, 3)
    assert len(E) == 3
    num = average(forced3, 3, method="numeric")
    vals = dict(beta=0.02, q=0.03, Delta=0.04, R=0.95, Omega=1.97)
    A, chi = 0.9, 0.4
    phys = {sp.Symbol(k, real=True): v for k, v in vals.items()}
    phys.update({A_sym: A, chi_sym: chi})
    scaled = {"A": A, "chi": chi, "beta": vals["beta"], "q": vals["q"], "Delta": vals["Delta"],
              "r": 1 - vals["R"], "nu": 2 - vals["Omega"]}
    for k in range(3):
        for i in range(2):
            e = num.E[k][i]
            ref = float(sp.lambdify(e.args, e)(*(scaled[str(a)] for a in e.args)))
            assert float(E[k][i].xreplace(phys)) == pytest.approx(ref, rel=1e-9, abs=1e-15)
    # the first row is the paper's first-order structure: damping -beta A - (1 - R) A / pi
    EA1 = E[0][0].xreplace({sp.Symbol("q", real=True): 0})
    assert float(EA1.xreplace(phys)) == pytest.approx(
        -vals["beta"] * A - (1 - vals["R"]) * A / math.pi, rel=1e-12)


def test_forced_slow_flow_error_order_against_the_standard_form(forced3):
    # the order-N slow flow with its near-identity terms (Eq. 59) against direct integration
    # of the (A, chi) standard form with its jumps (solve_ivp between them, independent of the
    # engine): the error over psi in [0, 1/eps] is O(eps**N); measured slopes 0.96, 1.96, 2.95
    params = dict(zip(forced3.parameters, (0.5, 1.0, 1.0, 1.0, 1.0), strict=True))
    assert [p.name for p in params] == ["Delta", "beta", "nu", "q", "r"]
    eps_values = np.array([0.04, 0.02, 0.01])
    x0 = [1.0, 0.5]
    truths = []
    for e in eps_values:
        ph = np.linspace(0.0137, 1 / e, 300)  # 0.0137: no output point on a jump
        truths.append((ph, integrate_with_jumps(forced3, x0, 1 / e, e, params, ph)))
    for order, lo, hi in ((1, 0.8, 1.2), (2, 1.75, 2.25), (3, 2.7, 3.3)):
        sl = average(forced3, order)
        errs = []
        for e, (ph, truth) in zip(eps_values, truths, strict=True):
            x1_0 = sl.initial_condition(x0, 0.0, eps=e, params=params)
            sol = sl.integrate(x1_0, (0.0, 1 / e), eps=e, params=params, t_eval=ph)
            assert sol.success
            errs.append(np.max(np.abs(sol.x - truth)))
        assert lo < fitted_slope(eps_values, np.array(errs)) < hi, (order, errs)
