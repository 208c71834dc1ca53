"""Exact, structured algebra of piecewise trigonometric polynomials.

On every interval between breakpoints (the jumps at ``phi0 + j*pi`` of Eq. (9)/(58) and the zeros
of the arguments of ``|.|`` and ``sgn(.)``) a term of a standard form of the paper is, typically, a
finite sum::

    sum_{p, m} phi**p * (a_pm(x) cos(m phi) + b_pm(x) sin(m phi))

with coefficients ``a_pm, b_pm`` rational functions of the state and of the parameters (Eqs. 19,
29, 72).  Powers of ``phi`` come in through the secular part ``-E_k phi`` of the near-identity
terms (Eq. 68, 78).  Such sums are closed under products, x-derivatives and phi-integration, and
the integrals are elementary: this module implements exactly that, with the coefficients held in a
sympy fraction field (``sympy.polys.fields``) so that every coefficient is kept in canonical,
cancelled form without ever calling ``simplify`` or ``integrate``.  This is what makes the second
and third order of Sec. 5.2 cheap (see ``benchmarks/bench_averaging.py``).

Anything outside the class (square roots of phi-dependent terms as in Eq. 54, rational functions of
``cos phi``, ...) raises :class:`NotTrigPolynomial`, and the caller falls back to generic symbolic
integration or to quadrature.
"""

from __future__ import annotations

from functools import cache

import sympy as sp
from sympy import QQ
from sympy.polys.fields import FracField

from ..errors import NotTrigPolynomial

__all__ = ["TrigBackend"]

PI_SYMBOL = sp.Symbol("_vi_pi", positive=True)
"""Placeholder generator for pi inside the fraction field (pi is transcendental, so exact)."""


# A trigonometric polynomial is a dict {(p, m, s): coeff}: phi**p * cos(m phi) (s = 0) or
# phi**p * sin(m phi) (s = 1), m >= 0, never (p, 0, 1).  Coefficients are FracField elements.


@cache
def _antiderivative_basis(p: int, m: int, s: int) -> tuple:
    """Antiderivative of phi**p cos/sin(m phi) as ((key, rational coefficient), ...).

    Integration by parts: int phi^p cos(m phi) = phi^p sin(m phi)/m - (p/m) int phi^(p-1) sin(m phi)
    and int phi^p sin(m phi) = -phi^p cos(m phi)/m + (p/m) int phi^(p-1) cos(m phi).
    """
    if m == 0:
        return (((p + 1, 0, 0), QQ(1, p + 1)),)
    out: dict[tuple[int, int, int], object] = {}
    if s == 0:
        out[(p, m, 1)] = QQ(1, m)
        if p > 0:
            for key, c in _antiderivative_basis(p - 1, m, 1):
                out[key] = out.get(key, QQ(0)) - QQ(p, m) * c
    else:
        out[(p, m, 0)] = -QQ(1, m)
        if p > 0:
            for key, c in _antiderivative_basis(p - 1, m, 0):
                out[key] = out.get(key, QQ(0)) + QQ(p, m) * c
    return tuple((k, c) for k, c in out.items() if c)


class TrigBackend:
    """Arithmetic of piecewise trigonometric polynomials over a fraction field.

    Parameters
    ----------
    phi : sympy.Symbol
        The independent variable.
    symbols : sequence of sympy.Symbol
        All symbols the coefficients may contain (state and parameters).
    angles : sequence of sympy.Symbol, optional
        State variables that enter only through ``cos``/``sin`` of integer multiples (a slow
        phase such as chi of the forced form): coefficients are then rational in
        ``C = cos(angle)``, ``S = sin(angle)`` (after ``expand_trig``) and
        ``d/d angle = -S d/dC + C d/dS``.  The output is written back with cos and sin.

    Notes
    -----
    The backend interface (shared with :class:`~vibroimpact.averaging.generic.GenericBackend`) has
    *pieces* (functions of phi on one interval) and *scalars* (functions of x only).  Here a piece
    is a dict as described in the module docstring and a scalar is a fraction-field element.
    """

    name = "structured"
    exact = True

    def __init__(self, phi: sp.Symbol, symbols, angles=()):
        self.phi = phi
        self.angles = {a: (sp.Dummy(f"cos_{a}"), sp.Dummy(f"sin_{a}")) for a in angles}
        cs = [c for pair in self.angles.values() for c in pair]
        syms = sorted(set(symbols) - {phi} - set(self.angles), key=lambda s: s.name)
        self.symbols = tuple(syms) + tuple(cs) + (PI_SYMBOL,)
        self.K = FracField(self.symbols, QQ)
        self.gens = dict(zip(self.symbols, self.K.gens, strict=True))
        self._to_cs = {}
        self._back = {PI_SYMBOL: sp.pi}
        for a, (C, S) in self.angles.items():
            self._to_cs.update({sp.cos(a): C, sp.sin(a): S})
            self._back.update({C: sp.cos(a), S: sp.sin(a)})
        self._point_cache: dict = {}
        self._scalar_cache: dict = {}

    # ---------------------------------------------------------------- conversion
    def scalar(self, expr) -> object:
        """Convert a phi-free sympy expression to a field element (or raise NotTrigPolynomial)."""
        expr = sp.sympify(expr)
        hit = self._scalar_cache.get(expr)
        if hit is not None:
            return hit
        if expr.has(self.phi):
            raise NotTrigPolynomial(f"{expr} depends on {self.phi}")
        e = expr
        if self.angles and e.has(*self.angles):
            e = sp.expand_trig(sp.expand(e)).xreplace(self._to_cs)
            if e.has(*self.angles):
                raise NotTrigPolynomial(f"coefficient {expr} is not rational in cos and sin of "
                                        f"{tuple(self.angles)}")
        try:
            val = self.K.from_expr(e.subs(sp.pi, PI_SYMBOL))
        except (ValueError, TypeError, sp.PolynomialError, sp.CoercionFailed) as exc:
            raise NotTrigPolynomial(
                f"coefficient {expr} is not rational in {self.symbols}") from exc
        self._scalar_cache[expr] = val
        return val

    def piece(self, expr) -> dict:
        """Convert a sympy expression, smooth on one interval, to a trigonometric polynomial."""
        return self._conv(sp.sympify(expr))

    def _conv(self, e) -> dict:
        phi = self.phi
        if not e.has(phi):
            c = self.scalar(e)
            return {(0, 0, 0): c} if c else {}
        if e == phi:
            return {(1, 0, 0): self.K.one}
        if e.is_Add:
            out: dict = {}
            for a in e.args:
                out = self.add(out, self._conv(a))
            return out
        if e.is_Mul:
            const = [a for a in e.args if not a.has(phi)]
            var = [a for a in e.args if a.has(phi)]
            out = {(0, 0, 0): self.scalar(sp.Mul(*const))} if const else {(0, 0, 0): self.K.one}
            for a in var:
                out = self.mul(out, self._conv(a))
            return out
        if e.is_Pow:
            base, ex = e.args
            if ex.is_Integer and ex >= 0 and not ex.has(phi):
                return self.power(self._conv(base), int(ex))
            raise NotTrigPolynomial(f"{e} is not a polynomial power")
        if isinstance(e, (sp.sin, sp.cos)):
            arg = sp.expand(e.args[0])
            a = arg.coeff(phi)
            b = sp.expand(arg - a * phi)
            if b.has(phi) or not a.is_Rational:
                raise NotTrigPolynomial(f"argument of {e} is not linear in {phi}")
            if not a.is_Integer:
                raise NotTrigPolynomial(f"{e} is not 2*pi-periodic in {phi}")
            m = int(a)
            sign = 1
            if m < 0:  # sin(-m phi + b) = -sin(m phi - b), cos(-m phi + b) = cos(m phi - b)
                m = -m
                sign = -1
            cb, sb = self.scalar(sp.cos(b)), self.scalar(sp.sin(b))
            if isinstance(e, sp.sin):  # sin(m phi + b) = sin(m phi) cos b + cos(m phi) sin b
                terms = {(0, m, 1): sign * cb, (0, m, 0): sb} if m else {(0, 0, 0): sb}
            else:  # cos(m phi + b) = cos(m phi) cos b - sin(m phi) sin b
                terms = {(0, m, 0): cb, (0, m, 1): -sign * sb} if m else {(0, 0, 0): cb}
            return {k: v for k, v in terms.items() if v}
        raise NotTrigPolynomial(f"{e} is not a trigonometric polynomial in {phi}")

    # ---------------------------------------------------------------- arithmetic
    def const(self, c) -> dict:
        return {(0, 0, 0): c} if c else {}

    @staticmethod
    def add(a: dict, b: dict) -> dict:
        if not a:
            return dict(b)
        out = dict(a)
        for k, v in b.items():
            w = out.get(k)
            w = v if w is None else w + v
            if w:
                out[k] = w
            else:
                out.pop(k, None)
        return out

    def sub(self, a: dict, b: dict) -> dict:
        return self.add(a, {k: -v for k, v in b.items()})

    @staticmethod
    def scale(a: dict, c) -> dict:
        if not c:
            return {}
        return {k: v * c for k, v in a.items()}

    def mul(self, a: dict, b: dict) -> dict:
        if not a or not b:
            return {}
        if len(a) < len(b):
            a, b = b, a
        half = self.K(QQ(1, 2))
        acc: dict = {}

        def put(key, val):
            w = acc.get(key)
            acc[key] = val if w is None else w + val

        for (p, m, s), u in b.items():
            for (q, n, t), v in a.items():
                c = u * v
                r = p + q
                if m == 0 or n == 0:
                    # cos(0) = 1: the product is the other factor
                    if m == 0 and n == 0:
                        put((r, 0, 0), c)
                    elif m == 0:
                        put((r, n, t), c)
                    else:
                        put((r, m, s), c)
                    continue
                c = c * half
                lo, hi = m - n, m + n
                if s == 0 and t == 0:  # cos m cos n = (cos(m-n) + cos(m+n))/2
                    put((r, abs(lo), 0), c)
                    put((r, hi, 0), c)
                elif s == 1 and t == 1:  # sin m sin n = (cos(m-n) - cos(m+n))/2
                    put((r, abs(lo), 0), c)
                    put((r, hi, 0), -c)
                else:
                    # sin m cos n = (sin(m+n) + sin(m-n))/2, with (m, s=1) the sine factor
                    if s == 0:
                        lo = -lo  # the sine is the n factor: sin n cos m = (sin(n+m) + sin(n-m))/2
                    put((r, hi, 1), c)
                    if lo > 0:
                        put((r, lo, 1), c)
                    elif lo < 0:
                        put((r, -lo, 1), -c)
        return {k: v for k, v in acc.items() if v}

    def power(self, a: dict, n: int) -> dict:
        result = {(0, 0, 0): self.K.one}
        base = a
        while n:
            if n & 1:
                result = self.mul(result, base)
            n >>= 1
            if n:
                base = self.mul(base, base)
        return result

    def diff(self, a: dict, sym: sp.Symbol) -> dict:
        out = {}
        for k, v in a.items():
            d = self.diff_scalar(v, sym)
            if d:
                out[k] = d
        return out

    def diff_scalar(self, c, sym: sp.Symbol):
        pair = self.angles.get(sym)
        if pair is None:
            return c.diff(self.gens[sym])
        C, S = (self.gens[v] for v in pair)
        return C * c.diff(S) - S * c.diff(C)

    # ---------------------------------------------------------------- calculus
    def _point(self, pt):
        """Values of phi, cos(m phi), sin(m phi) at a sympy point, memoised."""
        hit = self._point_cache.get(pt)
        if hit is None:
            hit = {"phi": self.scalar(pt), "pow": {}, "trig": {}}
            self._point_cache[pt] = hit
        return hit

    def _basis_at(self, key, pt):
        p, m, s = key
        info = self._point(pt)
        pw = info["pow"].get(p)
        if pw is None:
            pw = self.K.one if p == 0 else info["phi"] ** p
            info["pow"][p] = pw
        tr = info["trig"].get((m, s))
        if tr is None:
            tr = self.scalar(sp.cos(m * pt) if s == 0 else sp.sin(m * pt))
            info["trig"][(m, s)] = tr
        return pw * tr

    def evaluate(self, a: dict, pt):
        """Value of the piece at phi = pt (a scalar)."""
        total = self.K.zero
        for k, v in a.items():
            b = self._basis_at(k, pt)
            if b:
                total += v * b
        return total

    def antiderivative(self, a: dict, start) -> dict:
        """The piece ``phi -> int_start^phi a(eta) d eta``."""
        out: dict = {}
        for key, v in a.items():
            for k2, c in _antiderivative_basis(*key):
                w = out.get(k2)
                val = v * self.K(c)
                out[k2] = val if w is None else w + val
        out = {k: v for k, v in out.items() if v}
        f0 = self.evaluate(out, start)
        return self.add(out, self.const(-f0))

    def definite(self, a: dict, lo, hi):
        """``int_lo^hi a(phi) d phi`` (a scalar)."""
        return self.evaluate(self.antiderivative(a, lo), hi)

    # ---------------------------------------------------------------- output
    def scalar_expr(self, c) -> sp.Expr:
        return sp.sympify(c.as_expr()).xreplace(self._back)

    def piece_expr(self, a: dict) -> sp.Expr:
        phi = self.phi
        terms = []
        for (p, m, s), v in sorted(a.items()):
            basis = phi**p * (sp.cos(m * phi) if s == 0 else sp.sin(m * phi))
            terms.append(self.scalar_expr(v) * basis)
        return sp.Add(*terms)

    def is_zero_scalar(self, c) -> bool:
        return not c
