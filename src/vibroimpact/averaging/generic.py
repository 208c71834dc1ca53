"""Generic symbolic backend: pieces are sympy expressions, integrated with ``sympy.integrate``.

Used (i) as the fallback for terms outside the trigonometric-polynomial class of
:mod:`~vibroimpact.averaging.piecewise` that sympy can still integrate in closed form (e.g. the
square roots of the energy form, Eq. 54, whose average is Eq. 55), and (ii) as the "generic sympy
implementation" baseline of ``benchmarks/bench_averaging.py``.  It implements the same backend
interface as :class:`~vibroimpact.averaging.piecewise.TrigBackend`.
"""

from __future__ import annotations

import sympy as sp

from ..errors import IntegrationFailed

__all__ = ["GenericBackend"]


class GenericBackend:
    """Pieces and scalars are sympy expressions; calculus by ``sympy.integrate``.

    Parameters
    ----------
    phi : sympy.Symbol
        Independent variable.
    simplify : bool, optional
        Apply ``sympy.simplify`` to the averages (slow; the baseline does, as a generic
        implementation typically would, to keep the expressions from swelling).
    """

    name = "generic"
    exact = True

    def __init__(self, phi: sp.Symbol, symbols=(), *, simplify: bool = True):
        self.phi = phi
        self._eta = sp.Dummy("eta")
        self._simplify = simplify

    def scalar(self, expr):
        return sp.sympify(expr)

    def piece(self, expr):
        return sp.sympify(expr)

    def const(self, c):
        return c

    @staticmethod
    def add(a, b):
        return a + b

    @staticmethod
    def sub(a, b):
        return a - b

    @staticmethod
    def scale(a, c):
        return a * c

    @staticmethod
    def mul(a, b):
        return sp.expand(a * b)

    def diff(self, a, sym):
        return sp.diff(a, sym)

    def diff_scalar(self, c, sym):
        return sp.diff(c, sym)

    def _integrate(self, expr, lo, hi):
        res = sp.integrate(expr, (self.phi, lo, hi), conds="none")
        if res.has(sp.Integral):
            raise IntegrationFailed(f"sympy could not integrate {expr} over ({lo}, {hi})")
        return res

    def evaluate(self, a, pt):
        return sp.sympify(a).subs(self.phi, pt)

    def antiderivative(self, a, start):
        if a == 0:
            return sp.S.Zero
        eta = self._eta
        res = sp.integrate(sp.sympify(a).subs(self.phi, eta), (eta, start, self.phi), conds="none")
        if res.has(sp.Integral):
            raise IntegrationFailed(f"sympy could not integrate {a} from {start}")
        return sp.expand(res)

    def definite(self, a, lo, hi):
        if a == 0:
            return sp.S.Zero
        res = self._integrate(a, lo, hi)
        return sp.simplify(res) if self._simplify else res

    def scalar_expr(self, c):
        return sp.simplify(c) if self._simplify else c

    def piece_expr(self, a):
        return a

    def is_zero_scalar(self, c) -> bool:
        return c == 0
