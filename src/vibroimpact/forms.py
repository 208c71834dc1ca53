"""The standard form with small jumps, paper Eq. (9) and its higher-order extension Eq. (58).

::

    dx/dphi = eps f1(x, phi) + eps**2 f2(x, phi) + ...          phi != phi0 + j pi
    x+ - x- = eps g1(x-)     + eps**2 g2(x-)     + ...          phi  = phi0 + j pi

``f_k`` are 2 pi-periodic in phi, bounded on the declared domain, and may be discontinuous in phi
(``|sin phi|``, ``sgn(sin phi)``, ``sgn(cos phi)``, ``Heaviside``, or explicit ``Piecewise``).
The paper always has phi0 = 0 except for the clearance problems (Eq. 29, 54), whose jumps sit at
z = pi/2 + j pi: there ``jump_phase=pi/2`` (or ``-pi/2``) states that directly, without a shift
of the independent variable.
"""

from __future__ import annotations

import random
from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
import sympy as sp

from vibroimpact.errors import AveragingError

from .results import Provenance, Result, frame

__all__ = ["StandardForm", "eps_sym", "A_sym", "theta_sym", "psi_sym", "chi_sym", "E_sym",
           "safe_lambdify"]

#: the bookkeeping small parameter of every standard form (Eqs. 9, 58)
eps_sym = sp.Symbol("epsilon", positive=True)
#: van der Pol amplitude and phase, z = A sin(psi), psi = t + theta (Eqs. 15-16)
A_sym = sp.Symbol("A", positive=True)
theta_sym = sp.Symbol("theta", real=True)
psi_sym = sp.Symbol("psi", real=True)
#: slow phase of a forced model, chi = n psi - Omega t (Sec. 6 of the docs)
chi_sym = sp.Symbol("chi", real=True)
#: energy of the unfolded flight (Eqs. 27, 52)
E_sym = sp.Symbol("E", positive=True)


def safe_lambdify(args, expr, modules="numpy"):
    """``sympy.lambdify(args, expr, modules)`` with every argument renamed first.

    lambdify puts the names of the symbols into the namespace of the generated function, so a
    parameter called ``sin``, ``cos``, ``exp`` or ``sqrt`` would shadow the function of that name
    (``dummify=True`` renames the arguments but not that namespace entry).  Here the arguments
    are replaced by Dummies in the expression itself; ``expr`` may be a list or tuple.
    """
    args = tuple(args)
    dummies = tuple(sp.Dummy(f"x{i}") for i in range(len(args)))
    rep = dict(zip(args, dummies, strict=True))

    def sub(e):
        if isinstance(e, (list, tuple)):
            return type(e)(sub(v) for v in e)
        return sp.sympify(e).xreplace(rep)

    return sp.lambdify(dummies, sub(expr), modules)


def _sympify(e):
    """sympy object or number; text is refused (sympify would execute it as Python code)."""
    if isinstance(e, str):
        raise AveragingError(
            f"text {e!r} is not accepted in a StandardForm (sympify would execute it): pass "
            "sympy expressions, e.g. from vibroimpact.expressions.parse_expression(text, "
            "symbols)")
    try:
        return sp.sympify(e, strict=True)
    except sp.SympifyError:
        raise AveragingError("a StandardForm needs sympy expressions or numbers, got "
                             f"{type(e).__name__}: {e!r}") from None


_DISCONTINUOUS = (sp.Abs, sp.sign, sp.Heaviside)


def _as_tuple(v) -> tuple:
    if isinstance(v, (list, tuple)):
        return tuple(v)
    return (v,)


def _component(expr, phi, phi0):
    """One component of f_k: an expression, a Piecewise, or a pair (on the two half periods)."""
    if isinstance(expr, (list, tuple)):
        if len(expr) != 2:
            raise AveragingError(
                "a piecewise term must be given as a pair (on (phi0, phi0+pi), on (phi0+pi, "
                f"phi0+2pi)), got {len(expr)} entries")
        a, b = (_sympify(e) for e in expr)
        return sp.Piecewise((a, phi < phi0 + sp.pi), (b, True))
    try:
        return _sympify(expr)
    except (sp.SympifyError, TypeError) as exc:
        raise AveragingError(f"cannot interpret {expr!r} as a sympy expression") from exc


@dataclass(frozen=True)
class StandardForm(Result):
    r"""A standard form with small jumps, Eq. (9) (first order) and Eq. (58) (any order).

    Parameters
    ----------
    x : sympy.Symbol or sequence of sympy.Symbol
        The state (e.g. ``(A, theta)`` of Eq. 19).  The slow variable x1 of Eq. (59) is written
        with the same symbols.
    phi : sympy.Symbol
        The independent variable (``psi`` in Eq. 19, ``z`` in Eq. 29 and 54).
    f : sequence
        ``f[k-1]`` is f_k, the coefficient of ``eps**k`` between jumps: a sequence of ``len(x)``
        expressions (a bare expression is accepted when ``len(x) == 1``).  A component may
        contain ``Abs``, ``sign``, ``Heaviside`` of phi-dependent arguments, be a ``Piecewise``
        in phi on one period ``[phi0, phi0 + 2 pi)``, or be a pair ``(on (phi0, phi0 + pi), on
        (phi0 + pi, phi0 + 2 pi))``.  The engine splits the period at every zero of those
        arguments itself.
    g : sequence, optional
        ``g[k-1]`` is g_k(x-), the coefficient of ``eps**k`` of the jump ``x+ - x-`` at
        ``phi = phi0 + j pi``, same shape as ``f``; functions of the state only.  Default: no
        jumps (standard averaging, Eq. 6).
    g_odd : sequence, optional
        Alternating jumps: then ``g`` holds the jumps at ``phi0 + 2 j pi`` and ``g_odd`` those at
        ``phi0 + (2 j + 1) pi`` (e.g. the two stops of a clearance whose potential differs at
        them).  Default None: every jump is ``g``.  The averages take both,
        ``E_1 = <f_1> + (g_1 + g_odd_1)/(2 pi)``.
    eps : sympy.Symbol, optional
        Bookkeeping parameter (default ``Symbol('epsilon')``).  It must not appear inside f and g:
        the ordering is carried by the index k.  To start from an expression with eps (or with
        scaled small parameters) inside, use :meth:`from_series`.
    domain : mapping, optional
        ``{symbol: (low, high)}`` for state variables and parameters (``None`` for an open end).
        Boundedness is checked on it (e.g. ``Delta/A`` in Eq. 19 needs ``A >= A_min > 0``,
        the paper's ``A >= |Delta|``); parameter values used by the checks are drawn from it.
    small : sequence of sympy.Symbol, optional
        The physical small parameters (e.g. ``beta, Delta``): documentation and provenance only,
        they remain ordinary symbols.
    names : sequence of str, optional
        Display names of the state variables (default: the symbol names).
    jump_phase : sympy expression, optional
        phi0, the jumps occur at ``phi0 + j pi`` (default 0; ``pi/2`` for Eq. 29 and 54).
    validate : bool, optional
        Check periodicity and boundedness (default True).
    status, message : str, optional
        The result convention (``"ok"``); not part of equality or the hash (a standard form is
        a cache key of the averaging).
    provenance : Provenance, optional
        Where the form came from (:func:`vibroimpact.transform.transform` fills the model, the
        chain as ``method`` and the order); not part of equality or the hash.

    Raises
    ------
    AveragingError
        Shapes do not match, eps appears inside a term, a term is not 2 pi-periodic in phi, a
        discontinuity cannot be located, a term is unbounded on the domain, or a jump depends on
        phi.  The message names the term.

    Examples
    --------
    Eq. (19), the damped oscillator with a stop (all small parameters at order eps):

    >>> import sympy as sp
    >>> A, th, psi, beta, Delta, R = sp.symbols("A theta psi beta Delta R")
    >>> sf = StandardForm(x=(A, th), phi=psi,
    ...     f=[[-2*beta*A*sp.cos(psi)**2 + Delta*sp.cos(psi)*sp.sign(sp.sin(psi)),
    ...         2*beta*sp.sin(psi)*sp.cos(psi) - Delta/A*sp.Abs(sp.sin(psi))]],
    ...     g=[[-(1 - R)*A, 0]], domain={A: (0.1, 10)}, small=(beta, Delta))
    """

    x: tuple
    phi: sp.Symbol
    f: tuple
    g: tuple = ()
    g_odd: tuple | None = None
    eps: sp.Symbol = eps_sym
    domain: tuple = ()
    small: tuple = ()
    names: tuple = ()
    jump_phase: sp.Expr = sp.S.Zero
    validate: bool = field(default=True, compare=False)
    status: str = field(default="ok", compare=False)
    message: str = field(default="", compare=False)
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def __post_init__(self):
        x = tuple(_sympify(v) for v in _as_tuple(self.x))
        if not x or not all(isinstance(v, sp.Symbol) for v in x):
            raise AveragingError(f"x must be sympy Symbols, got {self.x!r}")
        if len(set(x)) != len(x):
            raise AveragingError(f"x has repeated symbols: {x}")
        phi = _sympify(self.phi)
        if not isinstance(phi, sp.Symbol) or phi in x:
            raise AveragingError(f"phi must be a sympy Symbol distinct from x, got {self.phi!r}")
        eps = _sympify(self.eps)
        if not isinstance(eps, sp.Symbol) or eps in x or eps == phi:
            raise AveragingError(f"eps must be a sympy Symbol distinct from x and phi, got {eps!r}")
        phi0 = _sympify(self.jump_phase)
        if phi0.free_symbols or phi0.is_real is not True:
            raise AveragingError(f"jump_phase must be a real number (e.g. 0 or pi/2), got "
                                 f"{phi0}")
        n = len(x)

        def norm(terms, what, allow_phi):
            terms = tuple(terms) if terms is not None else ()
            if terms and not isinstance(terms[0], (list, tuple)) and n == 1:
                terms = tuple((t,) for t in terms)
            out = []
            for k, comp in enumerate(terms, start=1):
                comp = _as_tuple(comp)
                pair = len(comp) == 2 and not isinstance(comp[0], (list, tuple))
                if n == 1 and pair and allow_phi:
                    # ambiguous for n == 1: a pair is one piecewise component
                    comp = (comp,)
                if len(comp) != n:
                    raise AveragingError(
                        f"{what}{k} has {len(comp)} components but x has {n} ({x})")
                row = []
                for i, c in enumerate(comp):
                    e = _component(c, phi, phi0) if allow_phi else _sympify(c)
                    if e.has(eps):
                        raise AveragingError(
                            f"{what}{k}[{x[i]}] = {e} contains the bookkeeping parameter {eps}; "
                            f"give each order separately or use StandardForm.from_series")
                    if not allow_phi and e.has(phi):
                        raise AveragingError(
                            f"jump {what}{k}[{x[i]}] = {e} depends on {phi}; jumps are functions "
                            "of the state before the jump only (Eq. 9)")
                    row.append(e)
                out.append(tuple(row))
            while out and all(e == 0 for e in out[-1]):
                out.pop()
            return tuple(out)

        f = norm(self.f, "f", True)
        g = norm(self.g, "g", False)
        g_odd = None if self.g_odd is None else norm(self.g_odd, "g_odd", False)
        if g_odd == g:
            g_odd = None
        if self.domain is None:
            dom = ()
        elif isinstance(self.domain, Mapping):
            dom = self.domain.items()
        else:
            try:
                dom = tuple(self.domain)
            except TypeError:
                raise AveragingError("domain must be a mapping {symbol: (low, high)}, got "
                                     f"{self.domain!r}") from None
        domain = []
        for item in dom:
            try:
                sym, (lo, hi) = item
                lo = None if lo is None else float(lo)
                hi = None if hi is None else float(hi)
            except (TypeError, ValueError):
                raise AveragingError("domain must be a mapping {symbol: (low, high)} with "
                                     f"numbers or None as bounds, got the entry {item!r}") from None
            if lo is not None and hi is not None and not lo < hi:
                raise AveragingError(f"domain of {sym}: low {lo} must be below high {hi}")
            domain.append((_sympify(sym), (lo, hi)))
        domain = tuple(sorted(domain, key=lambda t: t[0].name))
        names = tuple(self.names) if self.names else tuple(v.name for v in x)
        if len(names) != n:
            raise AveragingError(f"names has {len(names)} entries but x has {n}")
        object.__setattr__(self, "x", x)
        object.__setattr__(self, "phi", phi)
        object.__setattr__(self, "eps", eps)
        object.__setattr__(self, "f", f)
        object.__setattr__(self, "g", g)
        object.__setattr__(self, "g_odd", g_odd)
        object.__setattr__(self, "domain", domain)
        object.__setattr__(self, "small", tuple(_sympify(s) for s in _as_tuple(self.small))
                           if self.small else ())
        object.__setattr__(self, "names", names)
        object.__setattr__(self, "jump_phase", phi0)
        if self.validate:
            self._check()

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_series(cls, x, phi, rhs, jump=None, *, eps, order, scaling=None, jump_odd=None,
                    **kwargs):
        r"""Build a standard form by expanding exact right-hand sides in powers of eps.

        Parameters
        ----------
        x, phi
            As in the class.
        rhs : sequence of sympy expressions
            ``dx/dphi`` between jumps, containing ``eps`` explicitly (e.g. the quotient
            ``Adot/psidot`` of Eq. 71 with small parameters written as ``eps*h1``), or containing
            the small parameters listed in ``scaling``.
        jump : sequence of sympy expressions, optional
            ``x+ - x-`` as a function of ``x-``.
        eps : sympy.Symbol
            The bookkeeping parameter.
        order : int
            Highest power of eps kept.
        scaling : mapping, optional
            ``{symbol: k}``: substitute ``symbol -> eps**k * symbol`` before expanding, a way to
            declare ``beta = O(eps)`` without rewriting the expressions.
        jump_odd : sequence of sympy expressions, optional
            The jump at ``phi0 + (2 j + 1) pi`` when it differs from ``jump`` (alternating
            jumps; ``jump`` is then the one at ``phi0 + 2 j pi``).
        **kwargs
            Passed to the class (domain, small, names, jump_phase, validate).

        Notes
        -----
        Terms of order ``eps**0`` must vanish (the form is a perturbation of dx/dphi = 0).
        """
        xs = _as_tuple(x)
        rhs = [_sympify(r) for r in _as_tuple(rhs)]
        jump = [_sympify(j) for j in _as_tuple(jump)] if jump is not None else [0] * len(xs)
        subs = {s: eps**k * s for s, k in (scaling or {}).items()}

        def coeffs(expr, what):
            e = _sympify(expr).subs(subs, simultaneous=True)
            ser = sp.series(e, eps, 0, order + 1).removeO() if e.has(eps) else e
            ser = sp.expand(ser)
            c0 = ser.coeff(eps, 0)
            if sp.simplify(c0) != 0:
                raise AveragingError(
                    f"{what} has an eps**0 term {c0}; the standard form (58) needs dx/dphi and "
                    "the jump to be O(eps)")
            return [ser.coeff(eps, k) for k in range(1, order + 1)]

        fc = [coeffs(r, f"rhs[{i}]") for i, r in enumerate(rhs)]
        gc = [coeffs(j, f"jump[{i}]") for i, j in enumerate(jump)]
        f = [[fc[i][k] for i in range(len(xs))] for k in range(order)]
        g = [[gc[i][k] for i in range(len(xs))] for k in range(order)]
        oc = [coeffs(j, f"jump_odd[{i}]") for i, j in enumerate(_as_tuple(jump_odd or ()))]
        g_odd = [[oc[i][k] for i in range(len(xs))] for k in range(order)] if oc else None
        small = kwargs.pop("small", tuple((scaling or {}).keys()))
        return cls(x=xs, phi=phi, f=f, g=g, g_odd=g_odd, eps=eps, small=small, **kwargs)

    # ------------------------------------------------------------------ properties
    @property
    def n(self) -> int:
        """Dimension of the state."""
        return len(self.x)

    @property
    def max_order(self) -> int:
        """Highest power of eps present in f or the jumps."""
        return max(len(self.f), len(self.g), len(self.g_odd or ()))

    @property
    def alternating(self) -> bool:
        """True when the jumps at ``phi0 + 2 j pi`` and ``phi0 + (2 j + 1) pi`` differ."""
        return self.g_odd is not None

    def f_k(self, k: int) -> tuple:
        """f_k (zeros beyond the given orders)."""
        return self.f[k - 1] if k <= len(self.f) else (sp.S.Zero,) * self.n

    def g_k(self, k: int) -> tuple:
        """g_k, the jump at ``phi0 + 2 j pi`` (at every ``phi0 + j pi`` unless
        :attr:`alternating`; zeros beyond the given orders)."""
        return self.g[k - 1] if k <= len(self.g) else (sp.S.Zero,) * self.n

    def g_odd_k(self, k: int) -> tuple:
        """The jump at ``phi0 + (2 j + 1) pi``: ``g_odd[k-1]``, or g_k unless alternating."""
        g = self.g if self.g_odd is None else self.g_odd
        return g[k - 1] if k <= len(g) else (sp.S.Zero,) * self.n

    @property
    def jump_terms(self) -> tuple:
        """Every jump row, both parities (g, then g_odd when alternating)."""
        return self.g + (self.g_odd or ())

    @cached_property
    def parameters(self) -> tuple:
        """All free symbols other than x, phi and eps, sorted by name."""
        syms = set()
        for row in self.f + self.jump_terms:
            for e in row:
                syms |= e.free_symbols
        syms -= set(self.x) | {self.phi, self.eps}
        return tuple(sorted(syms, key=lambda s: s.name))

    @property
    def domain_map(self) -> dict:
        return dict(self.domain)

    def __str__(self):
        lines = []
        for i, name in enumerate(self.names):
            rhs = " + ".join(f"{self.eps}**{k}*({self.f_k(k)[i]})"
                             for k in range(1, len(self.f) + 1))
            lines.append(f"d{name}/d{self.phi} = {rhs or 0}")
        parities = (((self.g, "2*j*pi"), (self.g_odd, "(2*j + 1)*pi")) if self.alternating
                    else ((self.g, "j*pi"),))
        for terms, where in parities:
            for i, name in enumerate(self.names):
                rhs = " + ".join(f"{self.eps}**{k}*({row[i]})"
                                 for k, row in enumerate(terms, start=1))
                lines.append(f"{name}+ - {name}- = {rhs or 0}   at {self.phi} = "
                             f"{self.jump_phase} + {where}")
        return "\n".join(lines)

    def to_dict(self) -> dict:
        """Plain JSON: the terms as text, with the state, phi, eps and the jumps' phase."""
        return {**self._base_dict(),
                "x": [str(v) for v in self.x], "names": list(self.names), "phi": str(self.phi),
                "eps": str(self.eps),
                "f": [[str(e) for e in row] for row in self.f],
                "g": [[str(e) for e in row] for row in self.g],
                "g_odd": self.g_odd and [[str(e) for e in row] for row in self.g_odd],
                "jump_phase": str(self.jump_phase),
                "small": [str(v) for v in self.small],
                "parameters": [str(v) for v in self.parameters],
                "domain": {str(k): list(v) for k, v in self.domain}}

    def to_frame(self):
        """One row per term: order k, kind (``f`` between jumps, ``g`` the jump, ``g_odd`` the
        jump at the odd multiples of pi when alternating), variable, expression (text)."""
        rows = [{"order": k, "kind": kind, "variable": name, "expression": str(e)}
                for kind, terms in (("f", self.f), ("g", self.g), ("g_odd", self.g_odd or ()))
                for k, row in enumerate(terms, start=1)
                for name, e in zip(self.names, row, strict=True)]
        return frame(rows)

    def _repr_latex_(self) -> str:
        r"""Eq. (58) in LaTeX (:meth:`latex_rows` in an ``aligned`` block)."""
        return "$\\begin{aligned}" + " \\\\ ".join(self.latex_rows()) + "\\end{aligned}$"

    def latex_rows(self) -> list[str]:
        r"""The rows of Eq. (58) in LaTeX, aligned at ``&=``: each state's rate, one line per
        order, then its jump at ``phi = jump_phase + j pi`` (per parity when alternating)."""
        phi, eps = sp.latex(self.phi), (r"\varepsilon" if self.eps.name == "epsilon"
                                        else sp.latex(self.eps))

        def series(terms):
            out = [f"{eps}{f'^{{{k}}}' if k > 1 else ''} \\left({sp.latex(e)}\\right)"
                   for k, e in enumerate(terms, start=1) if e != 0]
            return " \\\\ &\\quad + ".join(out) or "0"

        rows = [f"\\frac{{d{sp.latex(x)}}}{{d{phi}}} &= " + series([row[i] for row in self.f])
                for i, x in enumerate(self.x)]
        j = sp.Symbol("j")
        before = {x: sp.Symbol(f"{sp.latex(x)}^{{-}}") for x in self.x}  # jumps act on x^-
        parities = (((self.g, 2 * j), (self.g_odd, 2 * j + 1)) if self.alternating
                    else ((self.g, j),))
        for terms, mult in parities:
            where = (f"{sp.latex(mult) if mult == j else f'({sp.latex(mult)})'}\\pi"
                     if self.jump_phase == 0 else sp.latex(self.jump_phase + mult * sp.pi))
            rows += [f"{sp.latex(x)}^{{+}} - {sp.latex(x)}^{{-}} &= "
                     + series([row[i].xreplace(before) for row in terms])
                     + (f" \\qquad ({phi} = {where})" if i == 0 else "")
                     for i, x in enumerate(self.x)]
        return rows

    # ------------------------------------------------------------------ pieces
    @cached_property
    def breakpoints(self) -> tuple:
        """Sorted points of ``[phi0, phi0 + 2 pi]`` bounding the smooth pieces.

        Always contains the jump points phi0 and phi0 + pi, plus every zero of the argument of
        an ``Abs``/``sign``/``Heaviside`` and every boundary of a ``Piecewise`` condition.
        """
        phi, phi0 = self.phi, self.jump_phase
        period = sp.Interval(phi0, phi0 + 2 * sp.pi)
        pts = {phi0, phi0 + sp.pi, phi0 + 2 * sp.pi}
        for k, row in enumerate(self.f, start=1):
            for i, e in enumerate(row):
                for arg in _switch_arguments(e, phi):
                    if arg.free_symbols - {phi}:
                        raise AveragingError(
                            f"f{k}[{self.x[i]}]: cannot locate the discontinuity of {arg} in "
                            f"{phi} because it also depends on {arg.free_symbols - {phi}}; write "
                            "the sign-defining factor as a function of phi alone")
                    sol = sp.solveset(arg, phi, period)
                    if not isinstance(sol, sp.FiniteSet):
                        raise AveragingError(
                            f"f{k}[{self.x[i]}]: zeros of {arg} on {period} are {sol}, not a "
                            "finite set of points")
                    pts |= set(sol)
        return tuple(sorted(pts, key=lambda p: float(p)))

    @cached_property
    def intervals(self) -> tuple:
        """Consecutive pairs of :attr:`breakpoints`."""
        b = self.breakpoints
        return tuple(zip(b[:-1], b[1:], strict=True))

    def pieces(self, k: int) -> tuple:
        """f_k resolved on every interval: ``pieces(k)[interval][component]`` smooth expressions."""
        row = self.f_k(k)
        out = []
        for lo, hi in self.intervals:
            mid = (lo + hi) / 2
            out.append(tuple(_resolve(e, self.phi, mid) for e in row))
        return tuple(out)

    # ------------------------------------------------------------------ validation
    def _samples(self, count=4, seed=1234):
        rnd = random.Random(seed)
        dom = self.domain_map
        syms = list(self.x) + list(self.parameters)
        rows = []
        for _ in range(count):
            vals = {}
            for s in syms:
                lo, hi = dom.get(s, (None, None))
                if lo is None and hi is None:
                    lo, hi = (0.1, 0.9)
                elif lo is None:
                    lo = hi - 1.0
                elif hi is None:
                    hi = lo + 1.0
                vals[s] = lo + (hi - lo) * rnd.uniform(0.05, 0.95)
            rows.append(vals)
        return rows

    def _check(self):
        phi = self.phi
        _ = self.breakpoints  # locates discontinuities or raises
        samples = self._samples()
        rnd = random.Random(99)
        for k, row in enumerate(self.f, start=1):
            for i, e in enumerate(row):
                label = f"f{k}[{self.x[i]}]"
                # a Piecewise term is given on one period (its periodic extension is meant);
                # every other term must be 2 pi-periodic itself
                for term in sp.Add.make_args(sp.expand(e, trig=False)):
                    if not term.has(phi) or term.has(sp.Piecewise):
                        continue
                    for vals in samples[:2]:
                        p = rnd.uniform(0.1, 6.0)
                        a = complex(term.subs(vals).subs(phi, p).evalf())
                        b = complex(term.subs(vals).subs(phi, p + 2 * sp.pi).evalf())
                        if not abs(a - b) <= 1e-9 * (1 + abs(a)):
                            raise AveragingError(
                                f"{label}: term {term} is not 2*pi-periodic in {phi} "
                                f"(value {a.real:.6g} at {phi}={p:.3f}, {b.real:.6g} one "
                                "period later); the standard form (9) needs 2*pi-periodic f")
                self._check_bounded(e, label, skip_piecewise=True)
            # then on every smooth piece (switches, Piecewise included, resolved per interval)
            if any(e.has(sp.Piecewise) for e in row):
                for (lo, hi), piece in zip(self.intervals, self.pieces(k), strict=True):
                    for i, e in enumerate(piece):
                        self._check_bounded(e, f"f{k}[{self.x[i]}] on ({lo}, {hi})",
                                            (float(lo), float(hi)))
        for name, terms in (("g", self.g), ("g_odd", self.g_odd or ())):
            for k, row in enumerate(terms, start=1):
                for i, e in enumerate(row):
                    self._check_bounded(e, f"{name}{k}[{self.x[i]}]")

    def _check_bounded(self, e, label, phi_range=None, skip_piecewise=False):
        """Refuse a term with a pole (a vanishing denominator, tan/cot/sec/csc, log of 0) or
        with values that are not real (sqrt of a negative number) on the declared domain."""
        dom = self.domain_map
        xs = set(self.x)
        live = xs | {self.phi}
        e = e.replace(sp.tan, lambda a: sp.sin(a) / sp.cos(a)).replace(
            sp.cot, lambda a: sp.cos(a) / sp.sin(a)).replace(
            sp.sec, lambda a: 1 / sp.cos(a)).replace(sp.csc, lambda a: 1 / sp.sin(a))
        for term in sp.Add.make_args(sp.expand(e, trig=False)):
            if not (term.free_symbols & live) or (skip_piecewise and term.has(sp.Piecewise)):
                continue
            bases = []
            den = sp.fraction(sp.together(term))[1]
            if den.free_symbols & live:
                for fac in sp.Mul.make_args(sp.factor(den)):
                    base = fac.base if fac.is_Pow else fac
                    if base.free_symbols & live:
                        bases.append(("denominator", base))
            bases += [("logarithm argument", lg.args[0]) for lg in term.atoms(sp.log)
                      if lg.args[0].free_symbols & live]
            for what, base in bases:
                bad = self._vanishes(base, dom, phi_range)
                if bad is not None:
                    where = ", ".join(f"{s} = {v:.4g}" for s, v in bad.items())
                    hint = ""
                    if len(base.free_symbols & xs) == 1:
                        (s,) = base.free_symbols & xs
                        hint = (f"; restrict the domain of {s} (domain={{{s}: (low, high)}}) "
                                f"so that {base} stays away from 0")
                    raise AveragingError(
                        f"{label}: term {term} is unbounded on the declared domain, its "
                        f"{what} {base} vanishes near {where}{hint}")
            bad = self._not_real(term, dom, phi_range)
            if bad is not None:
                where = ", ".join(f"{s} = {v:.4g}" for s, v in bad.items())
                raise AveragingError(
                    f"{label}: term {term} is not real (or undefined) on the declared domain, "
                    f"e.g. at {where}; restrict the domain (domain={{x: (low, high)}})")

    def _grids(self, syms, dom, phi_range, n=9):
        grids = []
        for s in syms:
            if s == self.phi:
                lo, hi = (phi_range if phi_range is not None else
                          (float(self.jump_phase), float(self.jump_phase) + 2 * np.pi))
                grids.append(np.linspace(lo, hi, 25))
                continue
            lo, hi = dom.get(s, (None, None))
            if s not in self.x and lo is None and hi is None:
                lo, hi = 0.1, 0.9
            lo = -1e3 if lo is None else lo
            hi = 1e3 if hi is None else hi
            grid = np.linspace(lo, hi, n)
            if lo < 0 < hi:
                grid = np.union1d(grid, [0.0])
            grids.append(grid)
        return grids

    def _not_real(self, term, dom, phi_range):
        """A point strictly inside the domain where ``term`` is NaN or complex, else None."""
        if not term.has(sp.Pow, sp.log, sp.asin, sp.acos, sp.atanh, sp.acosh):
            return None
        syms = sorted(term.free_symbols, key=lambda s: s.name)
        grids = [g[1:-1] if len(g) > 2 else g for g in self._grids(syms, dom, phi_range)]
        fn = safe_lambdify(syms, term, "numpy")
        mesh = np.meshgrid(*grids, indexing="ij")
        with np.errstate(all="ignore"):
            vals = np.broadcast_to(np.asarray(fn(*mesh), dtype=complex), mesh[0].shape)
        flat = vals.ravel()
        scale = np.nanmax(np.abs(flat)) if flat.size and np.any(np.isfinite(flat)) else 1.0
        bad = np.isnan(flat) | (np.abs(flat.imag) > 1e-12 * max(scale, 1.0))
        if not np.any(bad):
            return None
        idx = int(np.argmax(bad))
        return {s: float(m.ravel()[idx]) for s, m in zip(syms, mesh, strict=True)}

    def _vanishes(self, base, dom, phi_range=None):
        """A point of the domain where ``base`` is (nearly) zero or changes sign, else None."""
        syms = sorted(base.free_symbols, key=lambda s: s.name)
        grids = self._grids(syms, dom, phi_range)
        fn = safe_lambdify(syms, base, "numpy")
        mesh = np.meshgrid(*grids, indexing="ij")
        with np.errstate(all="ignore"):
            vals = np.broadcast_to(np.asarray(fn(*mesh), dtype=float), mesh[0].shape)
        scale = np.nanmax(np.abs(vals)) if vals.size else 1.0
        flat = vals.ravel()
        tiny = np.abs(flat) <= 1e-12 * max(scale, 1.0)
        idx = None
        if np.any(tiny) or np.any(~np.isfinite(flat)):
            idx = int(np.argmax(tiny | ~np.isfinite(flat)))
        elif np.nanmin(flat) < 0 < np.nanmax(flat):
            idx = int(np.argmin(np.abs(flat)))
        if idx is None:
            return None
        return {s: float(m.ravel()[idx]) for s, m in zip(syms, mesh, strict=True)}


def _switch_arguments(e, phi):
    """Arguments whose sign switches a branch of ``e`` (Abs, sign, Heaviside, Piecewise)."""
    args = []
    for a in e.atoms(*_DISCONTINUOUS):
        if a.args[0].has(phi):
            args.append(a.args[0])
    for pw in e.atoms(sp.Piecewise):
        for _, cond in pw.args:
            if cond in (sp.true, sp.false):
                continue
            for rel in cond.atoms(sp.core.relational.Relational):
                if rel.has(phi):
                    args.append(rel.lhs - rel.rhs)
    return args


def _resolve(e, phi, mid):
    """Replace every phi-switch in ``e`` by its branch on the interval containing ``mid``."""

    def sgn(arg):
        v = float(arg.subs(phi, mid))
        return 1 if v > 0 else -1

    def rep(node):
        if isinstance(node, sp.Piecewise):
            for val, cond in node.args:
                c = cond.subs(phi, mid)
                if c == sp.true or bool(c):
                    return val
            raise AveragingError(f"{node} is undefined at {phi} = {mid}")
        arg = node.args[0]
        s = sgn(arg)
        if isinstance(node, sp.Abs):
            return s * arg
        if isinstance(node, sp.sign):
            return sp.Integer(s)
        return sp.Integer(1 if s > 0 else 0)  # Heaviside

    def pred(node):
        return isinstance(node, (*_DISCONTINUOUS, sp.Piecewise)) and node.has(phi)

    out = e
    # innermost first: repeat until no switch is left
    for _ in range(20):
        if not out.has(*_DISCONTINUOUS, sp.Piecewise):
            break
        new = out.replace(pred, rep)
        if new == out:
            break
        out = new
    return out
