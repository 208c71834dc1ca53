r"""Quadrature fallback: averages of terms with no usable closed form (e.g. Eq. 54).

When neither the structured backend nor ``sympy.integrate`` produce a closed form, the E_k are
returned as sympy *implemented functions* of the slow variables and the parameters: they print as
``E1_E(E, R, h1, ...)``, ``E2_E(...)``, and :meth:`SlowFlow.lambdify` evaluates them by quadrature
at the requested point.

Order 1 (:func:`numeric_first_order`): ``E_1 = (sum_pieces int f1 + 2 g1) / (2 pi)`` by adaptive
Gauss-Kronrod (``scipy.integrate.quad``) on every smooth piece; no near-identity terms.

Order N >= 2 (:func:`numeric_average`): the *same* recursion as the exact backends,
:func:`vibroimpact.averaging.nth_order.average_recursion` (Eqs. A1-A4 of ``docs/averaging.md``;
Eq. 67 at k = 2), run at one point ``(x1, parameters)`` with a numeric backend:

* a *piece* is the vector of its values at the quadrature nodes of one period (composite
  Chebyshev-Lobatto panels on every smooth interval, refined until the Chebyshev coefficients of
  every f_k piece have decayed to ~1e-13 of its size); ``antiderivative`` is cumulative
  (Clenshaw-Curtis) quadrature panel by panel, ``definite`` the full-interval quadrature;
* the x1-derivatives the recursion takes (``du_j/dx1``, ``d^alpha f_m``, ``dg_m/dx``) are carried
  as truncated Taylor coefficients in x1 (jets of degree N - 1): the jets of f_m and g_m are the
  *symbolic* derivatives ``d^alpha f_m / alpha!`` (sympy ``diff``, closed form) evaluated at the
  nodes; products truncate, and ``d/dx_i`` shifts the coefficients.  The degree-0 part of E_k and
  u_k is exact to quadrature accuracy (each ``d/dx`` consumes one degree and E_N needs N - 1).

So E_k are evaluated without numerical differentiation, and the near-identity terms u_k(x1, phi)
come with them (implemented functions ``u1_E(z, E, ...)``, interpolated in phi on the panels), in
the gauge asked for.  One evaluation at a point runs the recursion once (~1 ms for a scalar form at
order 2) and is memoised, so ``E1_E`` and ``E2_E`` at the same point share it.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from math import factorial

import numpy as np
import sympy as sp
from scipy import integrate as _integrate
from sympy.utilities.lambdify import implemented_function

from vibroimpact.errors import AveragingError

from ..forms import safe_lambdify
from .nth_order import average_recursion, multi_indices

__all__ = ["numeric_average", "numeric_first_order"]


def numeric_first_order(sf, order: int):
    """Numeric E_1 as implemented sympy functions; no near-identity terms.

    Parameters
    ----------
    sf : StandardForm
    order : int
        Must be 1 (higher orders: :func:`numeric_average`).

    Returns
    -------
    E : list of list of sympy expressions (calls of implemented functions)
    """
    if order != 1:
        raise AveragingError(f"numeric_first_order is for order 1, got order={order}; use "
                             "numeric_average")
    phi = sf.phi
    args = tuple(sf.x) + tuple(sf.parameters)
    pieces = sf.pieces(1)
    intervals = [(float(lo), float(hi)) for lo, hi in sf.intervals]
    g1, g1_odd = sf.g_k(1), sf.g_odd_k(1)
    E = []
    for i, name in enumerate(sf.names):
        fns = [safe_lambdify((phi, *args), pc[i], "math") for pc in pieces]
        # the two jumps of a period (at phi0 and phi0 + pi)
        gfn = safe_lambdify(args, g1[i] + g1_odd[i], "math")

        def scalar(*vals, _fns=fns, _gfn=gfn):
            tot = float(_gfn(*vals))
            for fn, (lo, hi) in zip(_fns, intervals, strict=True):
                val, _err = _integrate.quad(lambda p, _fn=fn: _fn(p, *vals), lo, hi,
                                            epsabs=1e-13, epsrel=1e-12, limit=200)
                tot += val
            return tot / (2.0 * np.pi)

        vec = np.vectorize(scalar, otypes=[float])

        def impl(*vals, _vec=vec, _scalar=scalar):
            if all(np.ndim(v) == 0 for v in vals):
                return _scalar(*(float(v) for v in vals))
            return _vec(*vals)

        fn = implemented_function(sp.Function(f"E1_{name}"), impl)
        E.append(fn(*args))
    return [E]


# ---------------------------------------------------------------------- Chebyshev panels
_Q = 16          # polynomial degree per panel (17 Chebyshev-Lobatto nodes)
_TOL = 1e-13     # relative size of the last Chebyshev coefficients of every f_k piece
_MAX_DEPTH = 40  # bisections of one panel at most
_MAX_PANELS = 4000
_CACHE_SIZE = 4096


def _chebyshev(q):
    """Nodes on [-1, 1] (ascending), values->coefficients, cumulative integration, weights."""
    j = np.arange(q + 1)
    t = -np.cos(np.pi * j / q)
    theta = np.arccos(t)
    V = np.cos(np.outer(theta, np.arange(q + 1)))
    Vinv = np.linalg.inv(V)
    # antiderivative of sum c_k T_k as Chebyshev coefficients of degree q + 1
    integ = np.zeros((q + 2, q + 1))
    integ[1, 0] = 1.0
    if q >= 1:
        integ[2, 1] = 0.25
    for k in range(2, q + 1):
        integ[k + 1, k] = 1.0 / (2 * (k + 1))
        integ[k - 1, k] = -1.0 / (2 * (k - 1))
    V2 = np.cos(np.outer(theta, np.arange(q + 2)))
    at_minus1 = (-1.0) ** np.arange(q + 2)
    S = (V2 - at_minus1) @ integ @ Vinv  # S @ f = int_{-1}^{t_j} f
    weights = S[-1].copy()
    bary = (-1.0) ** j
    bary[0] *= 0.5
    bary[-1] *= 0.5
    return t, Vinv, S, weights, bary


_T, _VINV, _S, _W, _BARY = _chebyshev(_Q)


class _JetAlgebra:
    """Truncated multivariate Taylor arithmetic of degree D in n variables."""

    def __init__(self, n: int, degree: int):
        self.n = n
        self.mis = multi_indices(n, degree)
        self.C = len(self.mis)
        index = {a: k for k, a in enumerate(self.mis)}
        self.table = []
        for ia, a in enumerate(self.mis):
            for ib, b in enumerate(self.mis):
                s = tuple(p + q for p, q in zip(a, b, strict=True))
                if s in index:
                    self.table.append((ia, ib, index[s]))
        # d/dx_i: coefficient of beta <- (beta_i + 1) * coefficient of beta + e_i
        self.dtable = []
        for i in range(n):
            rows = []
            for ib, b in enumerate(self.mis):
                up = b[:i] + (b[i] + 1,) + b[i + 1:]
                if up in index:
                    rows.append((index[up], ib, float(b[i] + 1)))
            self.dtable.append(rows)
        self._one = np.zeros(self.C)
        self._one[0] = 1.0

    def constant(self, v: float):
        return self._one * v

    def mul(self, x, y):
        out = np.zeros(np.broadcast_shapes(x.shape, y.shape))
        for ia, ib, r in self.table:
            out[r] += x[ia] * y[ib]
        return out

    def diff(self, x, i):
        out = np.zeros_like(x)
        for src, dst, fac in self.dtable[i]:
            out[dst] = fac * x[src]
        return out


class _Grid:
    """Composite Chebyshev-Lobatto panels on every interval of one period."""

    def __init__(self, panels):
        self.panels = panels  # per interval: (a, b) arrays of the panel ends
        self.slices = []
        start = 0
        nodes = []
        for a, b in panels:
            m = len(a)
            nodes.append((((a + b) / 2)[:, None] + ((b - a) / 2)[:, None] * _T).ravel())
            self.slices.append(slice(start, start + m * (_Q + 1)))
            start += m * (_Q + 1)
        self.nodes = np.concatenate(nodes)
        self.N = start


class _Node:
    """A recorded scalar or piece of the traced recursion (python operators for scalars)."""

    __slots__ = ("tape", "id", "zero")

    def __init__(self, tape, ident, zero):
        self.tape = tape
        self.id = ident
        self.zero = zero

    def __add__(self, other):
        return self.tape.sop("sadd", self, other)

    __radd__ = __add__

    def __sub__(self, other):
        return self.tape.sop("sadd", self, -other)

    def __rsub__(self, other):
        return self.tape.sop("sadd", -self, other)

    def __neg__(self):
        return self.tape.sop("sneg", self)

    def __mul__(self, other):
        return self.tape.sop("smul", self, other)

    __rmul__ = __mul__


class _Tape:
    """The operations of one run of ``average_recursion`` (replayed at every point)."""

    def __init__(self):
        self.ops: list = []
        self.pzero = self.new(("pzero",), True)

    def new(self, op, zero=False) -> _Node:
        self.ops.append(op)
        return _Node(self, len(self.ops) - 1, zero)

    def num(self, v: float) -> _Node:
        return self.new(("num", float(v)), v == 0)

    def sop(self, code, a, b=None):
        a = a if isinstance(a, _Node) else self.num(a)
        if code == "sneg":
            return a if a.zero else self.new(("sneg", a.id), False)
        b = b if isinstance(b, _Node) else self.num(b)
        if code == "sadd":
            if a.zero:
                return b
            if b.zero:
                return a
            return self.new(("sadd", a.id, b.id))
        if a.zero or b.zero:
            return self.num(0.0)
        return self.new(("smul", a.id, b.id))


# positions of node ids in every recorded operation (the others are data)
_ID_POSITIONS = {"pzero": (), "num": (), "fpiece": (), "gscalar": (), "const": (1,),
                 "padd": (1, 2), "psub": (1, 2), "scale": (1, 2), "pmul": (1, 2), "pdiff": (1,),
                 "sdiff": (1,), "definite": (1,), "anti": (1,), "end": (1,), "sadd": (1, 2),
                 "smul": (1, 2), "sneg": (1,)}


class _TraceBackend:
    """The backend interface of ``average_recursion``, recording instead of computing.

    The recursion's control flow does not depend on values (``is_zero_scalar`` only skips
    structurally zero terms), so one trace serves every point (x1, parameters).
    """

    name = "numeric"
    exact = False

    def __init__(self, owner):
        self.o = owner
        self.t = _Tape()

    def scalar(self, expr):
        expr = sp.sympify(expr)
        if not expr.free_symbols:
            return self.t.num(float(expr))
        self.o.scalar_exprs.add(expr)
        return self.t.new(("gscalar", expr))

    def piece(self, expr):
        expr = sp.sympify(expr)
        if expr == 0:
            return self.t.pzero
        self.o.piece_exprs.add(expr)
        return self.t.new(("fpiece", expr))

    def const(self, c):
        return self.t.pzero if c.zero else self.t.new(("const", c.id))

    def add(self, a, b):
        if a.zero:
            return b
        if b.zero:
            return a
        return self.t.new(("padd", a.id, b.id))

    def sub(self, a, b):
        if b.zero:
            return a
        return self.t.new(("psub", a.id, b.id))

    def scale(self, a, c):
        if a.zero or c.zero:
            return self.t.pzero
        return self.t.new(("scale", a.id, c.id))

    def mul(self, a, b):
        if a.zero or b.zero:
            return self.t.pzero
        return self.t.new(("pmul", a.id, b.id))

    def diff(self, a, sym):
        return self.t.pzero if a.zero else self.t.new(("pdiff", a.id, self.o.xindex[sym]))

    def diff_scalar(self, c, sym):
        return self.t.num(0.0) if c.zero else self.t.new(("sdiff", c.id, self.o.xindex[sym]))

    def definite(self, a, lo, hi):
        p = self.o.lo_index[lo]
        if self.o.hi_index.get(hi) != p:
            raise AveragingError(f"numeric backend: ({lo}, {hi}) is not one interval")
        return self.t.num(0.0) if a.zero else self.t.new(("definite", a.id, p))

    def antiderivative(self, a, start):
        p = self.o.lo_index[start]
        return self.t.pzero if a.zero else self.t.new(("anti", a.id, p))

    def evaluate(self, a, pt):
        # the recursion evaluates a piece at the right end of its own interval
        p = self.o.hi_index[pt]
        return self.t.num(0.0) if a.zero else self.t.new(("end", a.id, p))

    @staticmethod
    def is_zero_scalar(c) -> bool:
        return c.zero


class _PointResult:
    __slots__ = ("E", "grid", "u")

    def __init__(self, E, grid, u):
        self.E = E
        self.grid = grid
        self.u = u


class _NumericAverager:
    """Compiled pieces of one standard form; runs the recursion at points, memoised."""

    def __init__(self, sf, order: int, gauge: str):
        self.sf = sf
        self.order = order
        self.gauge = gauge
        self.xs = tuple(sf.x)
        self.params = tuple(sf.parameters)
        self.xindex = {x: i for i, x in enumerate(self.xs)}
        self.alg = _JetAlgebra(sf.n, order - 1)
        self.phi0 = float(sf.jump_phase)
        self.ivs = [(float(lo), float(hi)) for lo, hi in sf.intervals]
        self.lo_index = {lo: p for p, (lo, _) in enumerate(sf.intervals)}
        self.hi_index = {hi: p for p, (_, hi) in enumerate(sf.intervals)}
        self.edges = np.array([hi for _, hi in self.ivs])
        self._piece_fns: dict = {}
        self._scalar_fns: dict = {}
        self.interval_exprs = []
        for p in range(len(self.ivs)):
            exprs = []
            for m in range(1, order + 1):
                for e in sf.pieces(m)[p]:
                    e = sp.sympify(e)
                    if e not in exprs:
                        exprs.append(e)
            self.interval_exprs.append(exprs)
        self._cache: OrderedDict = OrderedDict()
        # one symbolic pass of the recursion, recorded; replayed numerically at every point

        self.piece_exprs: set = set()
        self.scalar_exprs: set = set()
        tracer = _TraceBackend(self)
        E, u = average_recursion(sf, order, tracer, gauge=gauge)
        self.ops = tracer.t.ops
        self.E_ids = [[c.id for c in row] for row in E]
        self.u_ids = [[[pc.id for pc in comp] for comp in uk] for uk in u]
        live = np.zeros(len(self.ops), dtype=bool)
        for j in [i for row in self.E_ids for i in row] + [
                i for uk in self.u_ids for comp in uk for i in comp]:
            live[j] = True
        for j in range(len(self.ops) - 1, -1, -1):
            if live[j]:
                for pos in _ID_POSITIONS[self.ops[j][0]]:
                    live[self.ops[j][pos]] = True
        self.live = np.flatnonzero(live).tolist()

    # ------------------------------------------------------------------ compiled jets
    def _jet_exprs(self, expr):
        out = []
        for alpha in self.alg.mis:
            d = expr
            for x, a in zip(self.xs, alpha, strict=True):
                if a:
                    d = sp.diff(d, x, a)
            w = 1
            for a in alpha:
                w *= factorial(a)
            out.append(d / w)
        return out

    def piece_jet(self, expr, nodes, args):
        fn = self._piece_fns.get(expr)
        if fn is None:
            fn = safe_lambdify((self.sf.phi, *self.xs, *self.params), self._jet_exprs(expr),
                               "numpy")
            self._piece_fns[expr] = fn
        out = np.empty((self.alg.C, nodes.size))
        with np.errstate(all="ignore"):
            try:
                vals = fn(nodes, *args)
            except (ValueError, ZeroDivisionError, OverflowError):
                # Python-float parts (functions of x only) out of range: undefined here, as
                # in scalar_jet
                out.fill(np.nan)
                return out
        for k, v in enumerate(vals):
            out[k] = v
        return out

    def scalar_jet(self, expr, args):
        fn = self._scalar_fns.get(expr)
        if fn is None:
            if not expr.free_symbols:
                val = self.alg.constant(float(expr))
                self._scalar_fns[expr] = val
                return val
            fn = safe_lambdify((*self.xs, *self.params), self._jet_exprs(expr), "math")
            self._scalar_fns[expr] = fn
        if isinstance(fn, np.ndarray):
            return fn
        with np.errstate(all="ignore"):
            try:
                vals = fn(*args)
            except (ValueError, ZeroDivisionError, OverflowError):
                vals = [np.nan] * self.alg.C
        return np.array([float(v) for v in vals])

    # ------------------------------------------------------------------ panels
    def _partition(self, p, args):
        lo, hi = self.ivs[p]
        exprs = self.interval_exprs[p]
        edges = np.linspace(lo, hi, 5)
        a, b = edges[:-1], edges[1:]
        if not exprs:
            return np.array([lo]), np.array([hi])
        done_a, done_b = [], []
        scale = None
        for _depth in range(_MAX_DEPTH):
            nodes = (((a + b) / 2)[:, None] + ((b - a) / 2)[:, None] * _T).ravel()
            vals = np.concatenate([self.piece_jet(e, nodes, args) for e in exprs])
            vals = vals.reshape(len(vals), len(a), _Q + 1)
            if scale is None:
                with np.errstate(all="ignore"):
                    scale = np.nanmax(np.where(np.isfinite(vals), np.abs(vals), np.nan),
                                      axis=(1, 2), initial=0.0)
                scale = np.where(np.isfinite(scale), scale, 0.0)
            coef = vals @ _VINV.T
            tail = np.maximum(np.abs(coef[..., -1]), np.abs(coef[..., -2]))
            bad = ~np.isfinite(vals).all(axis=2)
            ok = np.all((tail <= _TOL * scale[:, None]) | bad, axis=0)
            done_a.append(a[ok])
            done_b.append(b[ok])
            a, b = a[~ok], b[~ok]
            if not a.size:
                break
            mid = (a + b) / 2
            a, b = np.concatenate([a, mid]), np.concatenate([mid, b])
            if sum(len(x) for x in done_a) + a.size > _MAX_PANELS:
                break
        done_a.append(a)
        done_b.append(b)
        pa, pb = np.concatenate(done_a), np.concatenate(done_b)
        order = np.argsort(pa)
        return pa[order], pb[order]

    # ------------------------------------------------------------------ evaluation
    def _inside(self, key) -> bool:
        """Whether every piece of f is finite on its whole interval at ``key`` (a coarse probe,
        end points included): below the grazing energy of Eq. 54, say, it is not."""
        if not all(math.isfinite(v) for v in key):
            return False
        for p, (lo, hi) in enumerate(self.ivs):
            nodes = np.linspace(lo, hi, 9)
            for e in self.interval_exprs[p]:
                with np.errstate(all="ignore"):
                    if not np.all(np.isfinite(self.piece_jet(e, nodes, key))):
                        return False
        return True

    def at(self, args) -> _PointResult:
        key = tuple(float(v) for v in args)
        hit = self._cache.get(key)
        if hit is not None:
            self._cache.move_to_end(key)
            return hit
        if not self._inside(key):
            # the terms are undefined or singular somewhere in the period (e.g. at or below
            # the grazing energy of Eq. 54): the panels would refine without end
            nan = np.full((self.order, len(self.xs)), np.nan)
            return _PointResult(nan, None, None)
        grid = _Grid([self._partition(p, key) for p in range(len(self.ivs))])
        with np.errstate(all="ignore"):
            vals = self._replay(grid, key)
        Ev = np.array([[float(vals[j][0]) for j in row] for row in self.E_ids])
        uv = [[[np.array(vals[j][0, grid.slices[p]]).reshape(len(grid.panels[p][0]), _Q + 1)
                for p, j in enumerate(comp)] for comp in uk] for uk in self.u_ids]
        res = _PointResult(Ev, grid, uv)
        self._cache[key] = res
        if len(self._cache) > _CACHE_SIZE:
            self._cache.popitem(last=False)
        return res

    def _replay(self, grid, args):
        alg = self.alg
        C, N = alg.C, grid.N
        ops = self.ops
        vals: list = [None] * len(ops)

        def panels(a, p):
            pa, pb = grid.panels[p]
            return a[:, grid.slices[p]].reshape(C, len(pa), _Q + 1), (pb - pa) / 2

        for j in self.live:
            op = ops[j]
            code = op[0]
            if code == "pmul":
                v = alg.mul(vals[op[1]], vals[op[2]])
            elif code == "padd":
                v = vals[op[1]] + vals[op[2]]
            elif code == "psub":
                v = vals[op[1]] - vals[op[2]]
            elif code == "scale":
                v = alg.mul(vals[op[1]], vals[op[2]][:, None])
            elif code == "const":
                v = np.broadcast_to(vals[op[1]][:, None], (C, N))
            elif code == "pdiff" or code == "sdiff":
                v = alg.diff(vals[op[1]], op[2])
            elif code == "sadd":
                v = vals[op[1]] + vals[op[2]]
            elif code == "smul":
                v = alg.mul(vals[op[1]], vals[op[2]])
            elif code == "sneg":
                v = -vals[op[1]]
            elif code == "num":
                v = alg.constant(op[1])
            elif code == "definite":
                pv, h = panels(vals[op[1]], op[2])
                v = (pv @ _W) @ h
            elif code == "anti":
                p = op[2]
                pv, h = panels(vals[op[1]], p)
                cum = (pv @ _S.T) * h[None, :, None]
                offs = np.cumsum(cum[:, :, -1], axis=1) - cum[:, :, -1]
                cum += offs[:, :, None]
                v = np.zeros((C, N))
                v[:, grid.slices[p]] = cum.reshape(C, -1)
            elif code == "end":
                v = np.array(vals[op[1]][:, grid.slices[op[2]].stop - 1])
            elif code == "fpiece":
                v = self.piece_jet(op[1], grid.nodes, args)
            elif code == "gscalar":
                v = self.scalar_jet(op[1], args)
            elif code == "pzero":
                v = np.zeros((C, N))
            else:  # pragma: no cover - the tape has only the codes above
                raise AveragingError(f"numeric backend: unknown operation {code}")
            vals[j] = v
        return vals

    def E_value(self, k, i, args):
        return float(self.at(args).E[k - 1, i])

    def u_values(self, k, i, phi, args):
        """u_k of component i at the points phi (array), right limits at the jumps."""
        res = self.at(args)
        phi = np.asarray(phi, dtype=float)
        if res.grid is None:  # outside the domain
            return np.full(phi.shape, np.nan)
        red = self.phi0 + np.mod(phi - self.phi0, 2 * np.pi)
        pidx = np.minimum(np.searchsorted(self.edges, red, side="right"), len(self.edges) - 1)
        out = np.empty(red.shape)
        for p in np.unique(pidx):
            mask = pidx == p
            pa, pb = res.grid.panels[p]
            vals = res.u[k - 1][i][p]
            r = red[mask]
            m = np.clip(np.searchsorted(pa, r, side="right") - 1, 0, len(pa) - 1)
            t = np.clip((2 * r - pa[m] - pb[m]) / (pb[m] - pa[m]), -1.0, 1.0)
            diff = t[:, None] - _T[None, :]
            exact = diff == 0.0
            with np.errstate(all="ignore"):
                w = _BARY[None, :] / diff
                val = (w * vals[m]).sum(axis=1) / w.sum(axis=1)
            hitrow = exact.any(axis=1)
            if np.any(hitrow):
                val[hitrow] = vals[m[hitrow], exact[hitrow].argmax(axis=1)]
            out[mask] = val
        return out


def _pointwise(scalar_fn, nargs_phi: bool):
    """Implemented-function body: scalars, or arrays broadcast and evaluated point by point."""

    def impl(*vals):
        if all(np.ndim(v) == 0 for v in vals):
            if nargs_phi:
                return float(scalar_fn(np.array([float(vals[0])]), vals[1:])[0])
            return scalar_fn(vals)
        arrs = np.broadcast_arrays(*[np.asarray(v, dtype=float) for v in vals])
        shape = arrs[0].shape
        flat = [a.ravel() for a in arrs]
        out = np.empty(flat[0].size)
        if nargs_phi:
            keys = np.stack(flat[1:], axis=1) if len(flat) > 1 else np.zeros((flat[0].size, 0))
            uniq, inv = np.unique(keys, axis=0, return_inverse=True)
            inv = np.ravel(inv)
            for g, key in enumerate(uniq):
                sel = inv == g
                out[sel] = scalar_fn(flat[0][sel], tuple(key))
        else:
            for j in range(out.size):
                out[j] = scalar_fn(tuple(a[j] for a in flat))
        return out.reshape(shape)

    return impl


def numeric_average(sf, order: int, gauge: str = "zero-mean"):
    """E_1..E_N and u_1..u_N by quadrature, as implemented sympy functions (order N >= 2).

    Parameters
    ----------
    sf : StandardForm
    order : int
        N >= 1.
    gauge : str
        One of :data:`vibroimpact.averaging.nth_order.GAUGES`.

    Returns
    -------
    E : list of list of sympy expressions
        ``E[k-1][i] = Ek_<name>(x..., parameters...)``.
    u : list of list of list of sympy expressions
        ``u[k-1][i][p] = uk_<name>(phi, x..., parameters...)`` (the same function on every
        interval p: it locates phi itself, right limits at the jumps).
    """
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise AveragingError(f"order must be an integer >= 1, got {order!r}")
    avg = _NumericAverager(sf, order, gauge)
    args = tuple(sf.x) + tuple(sf.parameters)
    npieces = len(sf.intervals)
    E, U = [], []
    for k in range(1, order + 1):
        Ek, Uk = [], []
        for i, name in enumerate(sf.names):
            fE = implemented_function(
                sp.Function(f"E{k}_{name}"),
                _pointwise(lambda a, _k=k, _i=i: avg.E_value(_k, _i, a), False))
            Ek.append(fE(*args))
            fU = implemented_function(
                sp.Function(f"u{k}_{name}"),
                _pointwise(lambda ph, a, _k=k, _i=i: avg.u_values(_k, _i, ph, a), True))
            Uk.append([fU(sf.phi, *args)] * npieces)
        E.append(Ek)
        U.append(Uk)
    return E, U
