"""The structured trigonometric-polynomial algebra against sympy's own integrate/trigsimp."""

from __future__ import annotations

import sympy as sp
from hypothesis import given, settings
from hypothesis import strategies as st

from vibroimpact.averaging.piecewise import TrigBackend
from vibroimpact.errors import NotTrigPolynomial

phi, x, a = sp.symbols("phi x a")
B = TrigBackend(phi, [x, a])

FACTORS = [sp.sin(phi), sp.cos(phi), sp.sin(2 * phi), sp.cos(3 * phi), phi, x, a / x,
           sp.cos(phi + sp.pi / 2), sp.sin(phi - sp.pi), sp.Integer(2) / 3]


@settings(max_examples=30, deadline=None)
@given(st.lists(st.lists(st.sampled_from(FACTORS), min_size=1, max_size=4), min_size=1,
                max_size=3),
       st.sampled_from([(0, sp.pi), (sp.pi, 2 * sp.pi), (sp.pi / 2, 3 * sp.pi / 2)]))
def test_definite_integral_matches_sympy(terms, interval):
    expr = sp.Add(*[sp.Mul(*t) for t in terms])
    lo, hi = interval
    got = B.scalar_expr(B.definite(B.piece(expr), lo, hi))
    want = sp.integrate(expr, (phi, lo, hi))
    vals = {x: 0.7, a: -1.3}
    assert abs(complex((got - want).subs(vals).evalf())) < 1e-12


@settings(max_examples=30, deadline=None)
@given(st.lists(st.sampled_from(FACTORS), min_size=1, max_size=5))
def test_product_and_antiderivative_round_trip(factors):
    expr = sp.Mul(*factors)
    piece = B.piece(expr)
    back = B.piece_expr(piece)
    vals = {x: 0.7, a: -1.3}
    for p in (0.3, 2.1, 5.0):
        assert abs(complex((back - expr).subs(vals).subs(phi, p).evalf())) < 1e-12
    prim = B.piece_expr(B.antiderivative(piece, sp.pi / 2))
    assert abs(complex(prim.subs(vals).subs(phi, sp.pi / 2).evalf())) < 1e-12
    d = sp.diff(prim, phi) - expr
    for p in (0.3, 2.1, 5.0):
        assert abs(complex(d.subs(vals).subs(phi, p).evalf())) < 1e-11


def test_x_derivative_and_rejections():
    p = B.piece(a / x * sp.sin(phi) ** 2)
    d = B.piece_expr(B.diff(p, x))
    assert sp.simplify(d - (-a / x**2 * sp.sin(phi) ** 2)) == 0
    for bad in (sp.sqrt(2 + sp.cos(phi)), sp.sin(phi / 2), 1 / (2 + sp.cos(phi)),
                sp.sqrt(x) * sp.sin(phi)):
        try:
            B.piece(bad)
        except NotTrigPolynomial:
            continue
        raise AssertionError(f"{bad} accepted")
