"""SlowFlow: printing, compiled right-hand sides, integration, near-identity map."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
import sympy as sp

from test_averaging_support import A, Delta, R, beta, psi, sf_eq19, theta
from vibroimpact.averaging import average
from vibroimpact.errors import AveragingError

PARAMS = {"beta": 0.01, "Delta": 0.02, "R": 0.97}


def test_text_and_latex():
    sl = average(sf_eq19(), 2)
    txt = sl.text()
    assert "order 2" in txt and "E2[theta]" in txt and str(sl) == txt
    tex = sl.latex()
    assert r"\frac{dA_{1}}{d\psi}" in tex and r"\epsilon^{2}" in tex
    theta_row = tex.split("\\\\")[1]
    assert "A_{1}" in theta_row and "A}" not in theta_row.replace("A_{1}", "")
    assert sl._repr_latex_().startswith("$\\begin{aligned}")
    eqs = sl.equations()
    assert len(eqs) == 2 and isinstance(eqs[0], sp.Eq)


def test_rhs_and_lambdify_agree_with_sympy():
    sl = average(sf_eq19(), 2)
    assert [s.name for s in sl.parameters] == ["Delta", "R", "beta"]
    f = sl.lambdify()
    got = f(0.3, np.array([0.8, 0.1]), 0.5, 0.02, 0.97, 0.01)
    vals = {A: 0.8, theta: 0.1, sl.eps: 0.5, Delta: 0.02, R: 0.97, beta: 0.01}
    want = [float(e.subs(vals)) for e in sl.rhs]
    np.testing.assert_allclose(got, want, rtol=1e-13)
    fj = sl.lambdify(jit=True)
    np.testing.assert_allclose(fj(0.3, 0.8, 0.1, 0.5, 0.02, 0.97, 0.01), want, rtol=1e-13)
    assert sl.lambdify() is f  # compiled once


def test_integrate_first_order_is_eq21():
    # Eq. (21): A1 = C1 exp(-beta~ t), theta1 = -2 Delta/(pi C1 beta~) exp(beta~ t) + C2 with
    # the tilde restored (docs/errata.md); here phi plays the role of t (Eq. 18).
    sl = average(sf_eq19(), 1)
    sol = sl.integrate([1.0, 0.0], (0.0, 50.0), params=PARAMS)
    assert sol.success and sol.x1.shape == (2, 200) and np.array_equal(sol.x, sol.x1)
    bt = PARAMS["beta"] + (1 - PARAMS["R"]) / np.pi
    np.testing.assert_allclose(sol.x1[0], np.exp(-bt * sol.phi), rtol=1e-8)
    th = -2 * PARAMS["Delta"] / (np.pi * bt) * (np.exp(bt * sol.phi) - 1)
    np.testing.assert_allclose(sol.x1[1], th, rtol=1e-7, atol=1e-10)


def test_near_identity_has_zero_mean_and_the_jump():
    sl = average(sf_eq19(), 2)
    u1 = sl.near_identity(1, 0)
    assert isinstance(u1, sp.Piecewise)
    vals = {A: 0.8, Delta: 0.02, R: 0.97, beta: 0.01}
    p0, p1 = (e.subs(vals) for e in sl.u[0][0])
    mean = (sp.integrate(p0, (psi, 0, sp.pi)) + sp.integrate(p1, (psi, sp.pi, 2 * sp.pi)))
    assert abs(float(mean)) < 1e-14
    jump_pi = float(p1.subs(psi, sp.pi) - p0.subs(psi, sp.pi))
    jump_0 = float(p0.subs(psi, 0) - p1.subs(psi, 2 * sp.pi))
    assert jump_pi == pytest.approx(-(1 - 0.97) * 0.8, rel=1e-13)  # g1 = -(1-R)A, Eq. (63)
    assert jump_0 == pytest.approx(-(1 - 0.97) * 0.8, rel=1e-13)


def test_to_x_and_initial_condition_round_trip():
    sl = average(sf_eq19(), 2)
    x0 = np.array([0.9, 0.2])
    x1 = sl.initial_condition(x0, 0.4, eps=0.1, params=PARAMS)
    np.testing.assert_allclose(sl.to_x(x1, 0.4, eps=0.1, params=PARAMS), x0, rtol=1e-13)
    # periodic in phi
    a = sl.to_x(x1, 0.4, eps=0.1, params=PARAMS)
    b = sl.to_x(x1, 0.4 + 6 * np.pi, eps=0.1, params=PARAMS)
    np.testing.assert_allclose(a, b, rtol=1e-12)


def test_missing_parameters_are_named():
    sl = average(sf_eq19(), 1)
    with pytest.raises(AveragingError, match="Delta"):
        sl.integrate([1.0, 0.0], (0, 1), params={"beta": 0.1, "R": 0.9})


def test_an_equal_form_from_elsewhere_gets_its_own_provenance():
    # the cache key is the form (its provenance is not part of equality): a second, equal form
    # with another provenance must get the same averages under its own provenance
    from vibroimpact.results import Provenance

    base = sf_eq19()
    a = replace(base, provenance=Provenance(model="first", method="chain-a"))
    b = replace(base, provenance=Provenance(model="second", method="chain-b"))
    sa, sb = average(a, 1), average(b, 1)
    assert sa.E == sb.E
    assert sa.provenance.model == "first" and sb.provenance.model == "second"
    assert sb.provenance.options["chain"] == "chain-b"
    assert sb.standard_form.provenance.model == "second"
    assert average(a, 1).provenance.model == "first"
