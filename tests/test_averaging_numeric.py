"""The numeric (quadrature) averaging path above first order (``method="numeric"``, order N).

(1) On trigonometric-polynomial standard forms the structured engine gives E_k and u_k exactly:
    the numeric path must reproduce them (Sec. 5.2 scaled, orders 2 and 3; pure restitution
    E_k = -r**k x/(k pi); Sec. 4.1, a 2-D form with jumps, in every gauge).
(2) The friction-clearance energy form (Eq. 54, sqrt(2E - z**2): no closed-form average):
    E_2 against an independent nested-quadrature evaluation of Eq. (67), and the second-order
    slow flow against the standard form integrated with its jumps (error ~ eps**2).
(3) ``average`` "auto" and the ``average`` CLI give the numeric slow flow at once.
"""

from __future__ import annotations

import json
import time

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad, solve_ivp

import vibroimpact as vi
from test_averaging_support import A, fitted_slope, psi, scaled_sec41, scaled_sec52, theta, v
from vibroimpact.averaging import StandardForm, average
from vibroimpact.cli import main

P52 = {"H1": -2.0, "H2": -1.0, "H3": 5.0, "d": 1.0, "r": 1.0}
P41 = {"b": 1.0, "d": 1.0, "r": 1.0}


def _E_at(sl, k, i, x, params):
    sf = sl.standard_form
    fn = sp.lambdify((*sf.x, *sf.parameters), sl.E[k - 1][i], "math")
    return float(fn(*x, *(params[s.name] for s in sf.parameters)))


def _assert_same_E(exact, num, points, params):
    assert num.method == "numeric" and num.numeric and exact.method == "structured"
    for k in range(1, exact.order + 1):
        for i in range(exact.standard_form.n):
            for x in points:
                want = _E_at(exact, k, i, x, params)
                got = _E_at(num, k, i, x, params)
                assert got == pytest.approx(want, rel=1e-9, abs=1e-10), (k, i, x)


# ---------------------------------------------------------------- (1) exact references
@pytest.mark.parametrize("order", [2, 3])
def test_sec52_scalar_form_matches_structured(order):
    sf = scaled_sec52(order)
    _assert_same_E(average(sf, order), average(sf, order, method="numeric"),
                   [(0.3,), (1.0,), (2.5,)], P52)


@pytest.mark.parametrize("phase", [0, sp.pi / 2])
@pytest.mark.parametrize("order", [2, 3])
def test_pure_restitution_gives_the_log_R_series(order, phase):
    r = sp.Symbol("r")
    sf = StandardForm(x=(v,), phi=sp.Symbol("z"), f=[0], g=[-r * v], jump_phase=phase)
    sl = average(sf, order, method="numeric")
    for x in (0.5, 2.0):
        for k in range(1, order + 1):
            assert _E_at(sl, k, 0, (x,), {"r": 0.3}) == pytest.approx(
                -(0.3**k) * x / (k * np.pi), rel=1e-12)


@pytest.mark.parametrize("gauge", ["zero-mean", "paper", "start"])
def test_two_variable_form_with_jumps_matches_structured_in_every_gauge(gauge):
    sf = scaled_sec41(2)
    exact = average(sf, 2, gauge=gauge)
    num = average(sf, 2, method="numeric", gauge=gauge)
    _assert_same_E(exact, num, [(1.0, 0.3), (0.5, -1.0), (2.0, 2.0)], P41)
    # the near-identity term u1 (to_x), also at and just before the jumps (right limits)
    ph = np.array([-1.0, 0.0, 0.4, np.pi - 1e-9, np.pi, 4.0, 2 * np.pi, 7.5])
    X1 = np.array([[1.0] * 4 + [0.6] * 4, [0.3] * 4 + [-1.0] * 4])
    want = exact.to_x(X1, ph, eps=0.1, params=P41, terms=2)
    got = num.to_x(X1, ph, eps=0.1, params=P41, terms=2)
    assert np.max(np.abs(got - want)) < 1e-12


def test_third_order_two_variables_matches_structured():
    sf = scaled_sec41(3)
    _assert_same_E(average(sf, 3), average(sf, 3, method="numeric"), [(0.7, 0.2)], P41)


def test_numeric_slow_flow_is_flagged_in_text_and_latex():
    sl = average(scaled_sec52(2), 2, method="numeric")
    assert "(numeric, gauge zero-mean)" in sl.text() and "E2_A(A, H1" in sl.text()
    assert "numeric" in sl.latex()
    assert str(sl.near_identity(1)).startswith("u1_A(psi, A")
    with pytest.raises(vi.VibroImpactError, match="numba"):
        sl.lambdify(jit=True)


# ---------------------------------------------------------------- (2) friction-clearance
def _friction_clearance_scaled():
    """The model's energy form (Eq. 54) with h_i = eps H_i and 1 - R**2 = eps r (Delta = 1)."""
    sf0 = vi.transform(vi.model("friction-clearance"), order=1).standard_form
    H1, H2, H3, r = sp.symbols("H1 H2 H3 r")
    byname = {s.name: s for s in sf0.parameters}
    sub = {byname["h1"]: H1, byname["h2"]: H2, byname["h3"]: H3,
           byname["R"]: sp.sqrt(1 - r)}
    return StandardForm(x=sf0.x, phi=sf0.phi, f=[[e.subs(sub) for e in sf0.f[0]]],
                        g=[[sp.expand(e.subs(sub)) for e in sf0.g[0]]],
                        jump_phase=sf0.jump_phase, domain=sf0.domain, eps=sf0.eps)


PFC = {"Delta": 1.0, "H1": -1.0, "H2": 0.5, "H3": 0.3, "r": 1.5}


def _eq67_by_nested_quadrature(sf, e_val, params):
    """E1, E2 of a scalar form with jumps at phi0 + j pi, Eq. (66)-(67), zero-mean gauge,
    by scipy.quad (u1 by an inner quad): independent of the engine's recursion."""
    (E,), z = sf.x, sf.phi
    subs = {s: params[s.name] for s in sf.parameters}
    (fa,), (fb,) = sf.pieces(1)
    fa_, fb_ = (sp.lambdify(z, f.subs(subs).subs(E, e_val)) for f in (fa, fb))
    dfa, dfb = (sp.lambdify(z, sp.diff(f, E).subs(subs).subs(E, e_val)) for f in (fa, fb))
    g = float(sf.g_k(1)[0].subs(subs).subs(E, e_val))
    dg = float(sp.diff(sf.g_k(1)[0], E).subs(subs).subs(E, e_val))
    lo = float(sf.jump_phase)
    mid, hi = lo + np.pi, lo + 2 * np.pi
    o = {"epsabs": 1e-14, "epsrel": 1e-13, "limit": 200}
    Ia, Ib = quad(fa_, lo, mid, **o)[0], quad(fb_, mid, hi, **o)[0]
    E1 = (Ia + Ib + 2 * g) / (2 * np.pi)

    def w(s):  # int_{phi0+}^{s} (f1 - E1) + jumps passed
        if s < mid:
            return quad(fa_, lo, s, **o)[0] - E1 * (s - lo)
        return Ia - E1 * (mid - lo) + g + quad(fb_, mid, s, **o)[0] - E1 * (s - mid)

    c = -(quad(w, lo, mid, **o)[0] + quad(w, mid, hi, **o)[0]) / (2 * np.pi)
    I2 = quad(lambda s: dfa(s) * (w(s) + c), lo, mid, **o)[0] \
        + quad(lambda s: dfb(s) * (w(s) + c), mid, hi, **o)[0]
    left = (w(mid) - g + c) + (w(hi) + c)  # u1 just before the two jumps
    return E1, (I2 + dg * left) / (2 * np.pi)


@pytest.mark.filterwarnings("ignore::scipy.integrate.IntegrationWarning")
def test_friction_clearance_E2_matches_nested_quadrature_of_eq67():
    sf = _friction_clearance_scaled()
    sl = average(sf, 2)
    assert sl.method == "numeric"
    for e_val in (1.4, 2.5, 8.0):
        E1, E2 = _eq67_by_nested_quadrature(sf, e_val, PFC)
        assert _E_at(sl, 1, 0, (e_val,), PFC) == pytest.approx(E1, rel=1e-10, abs=1e-12)
        assert _E_at(sl, 2, 0, (e_val,), PFC) == pytest.approx(E2, rel=1e-8, abs=1e-11)
        assert abs(E2) > 1e-3  # a genuine second-order term (H2 enters only here)


def _integrate_with_jumps_periodic(sf, x0, phi_end, eps_value, params, phi_eval):
    """The standard form itself, jumps applied at phi0 + j pi; f is written on one period
    [phi0, phi0 + 2 pi) (a Piecewise in phi), so phi is reduced modulo 2 pi."""
    subs = {s: params[s.name] for s in sf.parameters}
    rhs = sp.lambdify((sf.phi, *sf.x), [eps_value * f.subs(subs) for f in sf.f[0]], "numpy")
    jump = sp.lambdify(sf.x, [eps_value * g.subs(subs) for g in sf.g[0]], "numpy")
    phi0 = float(sf.jump_phase)
    out = np.empty((sf.n, len(phi_eval)))
    y = np.array(x0, dtype=float)
    lo, j = phi0, 1
    while lo < phi_end:
        hi = min(phi0 + j * np.pi, phi_end)
        mid = 0.5 * (lo + hi)
        shift = phi0 + np.mod(mid - phi0, 2 * np.pi) - mid

        def f(t, yy, _s=shift):
            with np.errstate(invalid="ignore"):  # numpy evaluates both Piecewise branches
                return np.asarray(rhs(t + _s, *yy), dtype=float)

        sol = solve_ivp(f, (lo, hi), y, method="DOP853", rtol=1e-12, atol=1e-14,
                        dense_output=True)
        assert sol.success, sol.message
        mask = (phi_eval >= lo) & (phi_eval <= hi)
        if np.any(mask):
            out[:, mask] = sol.sol(phi_eval[mask])
        y = sol.y[:, -1]
        if hi == phi0 + j * np.pi:
            y = y + np.asarray(jump(*y), dtype=float)
        lo, j = hi, j + 1
    return out


@pytest.mark.parametrize("order, lo, hi", [(1, 0.8, 1.2), (2, 1.75, 2.25)])
def test_friction_clearance_error_order_against_the_standard_form(order, lo, hi):
    # fair start: x1(phi0) by inverting the near-identity map; prediction x1 + eps u1 at
    # order 2 (Eq. 59); max error over phi in [phi0, 1/eps]
    sf = _friction_clearance_scaled()
    sl = average(sf, order)
    assert sl.method == "numeric"
    phi0 = float(sf.jump_phase)
    eps_values = np.array([0.04, 0.02, 0.01])
    errs = []
    for e in eps_values:
        L = 1.0 / e
        ph = np.linspace(phi0 + 0.0137, L, 300)  # no output point on a jump
        truth = _integrate_with_jumps_periodic(sf, [2.0], L, e, PFC, ph)
        x1_0 = sl.initial_condition([2.0], phi0, eps=e, params=PFC)
        sol = sl.integrate(x1_0, (phi0, L), eps=e, params=PFC, t_eval=ph)
        assert sol.success
        errs.append(np.max(np.abs(sol.x - truth)))
    slope = fitted_slope(eps_values, np.array(errs))
    assert lo <= slope <= hi, (errs, slope)


# ---------------------------------------------------------------- (3) auto path and CLI
def test_auto_goes_to_quadrature_at_once_for_eq54():
    from vibroimpact.averaging import clear_cache

    clear_cache()
    tr = vi.transform(vi.model("friction-clearance"))
    t0 = time.perf_counter()
    sl = average(tr.standard_form, 2)
    assert time.perf_counter() - t0 < 5.0  # was ~100 s in sympy.integrate, then an error
    assert sl.method == "numeric" and len(sl.u) == 2
    vals = tr.model.values
    rate = sl.lambdify()(0.0, [2.0], 1.0, *(vals[s.name] for s in sl.parameters))
    assert np.all(np.isfinite(rate))


def test_auto_still_tries_sympy_on_polynomial_trigonometric_terms():
    # sqrt(x) is outside the structured class, but the phi-dependence is trigonometric:
    # sympy.integrate gives the closed form quickly
    x = sp.Symbol("x")
    sf = StandardForm(x=(x,), phi=psi, f=[sp.sqrt(x) * sp.cos(psi) ** 2 + x * sp.sin(psi)],
                      g=[-x / 3], domain={x: (0.1, 2)})
    sl = average(sf, 2)
    assert sl.method == "generic"
    num = average(sf, 2, method="numeric")
    for k in (1, 2):
        assert _E_at(num, k, 0, (1.3,), {}) == pytest.approx(
            float(sl.E[k - 1][0].subs(x, 1.3)), rel=1e-10, abs=1e-13)


def test_non_trig_form_of_two_variables_second_order():
    # 1/(2 + cos psi): not polynomial in cos, straight to quadrature; E1 = <f1> known
    A_, th = A, theta
    sf = StandardForm(x=(A_, th), phi=psi, f=[[A_ / (2 + sp.cos(psi)), sp.sin(psi) / A_]],
                      domain={A_: (0.1, 5)})
    sl = average(sf, 2)
    assert sl.method == "numeric"
    assert _E_at(sl, 1, 0, (1.5, 0.0), {}) == pytest.approx(1.5 / 3**0.5, rel=1e-12)
    assert _E_at(sl, 1, 1, (1.5, 0.0), {}) == pytest.approx(0.0, abs=1e-14)
    assert np.isfinite(_E_at(sl, 2, 0, (1.5, 0.0), {}))


def test_cli_average_second_order_without_closed_form(capsys):
    assert main(["average", "friction-clearance", "--order", "2"]) == 0
    out = capsys.readouterr().out
    assert "slow flow, order 2 (numeric" in out and "by quadrature" in out
    assert main(["average", "friction-clearance", "--order", "2", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["slow_flow"]["method"] == "numeric" and data["slow_flow"]["order"] == 2
    assert data["slow_flow"]["E"][1][0].startswith("E2_E(")
    assert main(["average", "friction-clearance", "--order", "2", "--latex"]) == 0
    assert "numeric" in capsys.readouterr().out
