"""Unfolding transformations: large velocity jumps of s become small jumps of z (Sec. 2, 4.1-4.4).

Three unfoldings, each with a branch variable sigma = +-1::

    lower stop at s = d:   s = |z| + d = sigma z + d,      sigma = sgn z,      jump at z = 0
    upper stop at s = d:   s = d - |z| = d - sigma z,      sigma = sgn z,      jump at z = 0
    clearance |s| <= D:    s = (2D/pi) Pi(z),              sigma = M(z),   jump at z = pi/2 + j pi

with Pi(z) = arcsin(sin z) and M(z) = dPi/dz = sgn(cos z) (Eq. 24-26). z changes branch at every
impact (z- z+ < 0 for the one-sided unfoldings, Eq. 3, 13, 35; M- M+ < 0 for the clearance).

Between impacts ``s'' = F(s, s', t)`` becomes ``z'' = Z(z, z', sigma, t)``; e.g. for the lower stop
``s' = sigma z'``, ``s'' = sigma z''`` (sigma constant off z = 0), so ``z'' = sigma F(sigma z + d,
sigma z')`` (Eq. 14).  At an impact s and the branch law give ``z'+ = rho z'-``; with the
kinematic law ``s'+ = -R s'-`` one finds ``rho = R`` in all three cases, i.e.
``z'+ - z'- = -(1 - R) z'-`` (Eq. 14, 27, 36, 45).  All of this is derived here symbolically
from the model's own F and stops, never typed in.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..errors import TransformError
from ..model import ImpactOscillator, s_sym, t_sym, v_sym

#: unfolded coordinate and its time derivative
z_sym = sp.Symbol("z", real=True)
zdot_sym = sp.Symbol("zdot", real=True)
#: the branch variable: sgn z (one-sided) or M(z) = sgn(cos z) (clearance); sigma**2 = 1
sigma_sym = sp.Symbol("sigma")
#: Pi(z) = arcsin(sin z) of the clearance unfolding, kept as a symbol while deriving
Pi_sym = sp.Symbol("Pi")

UNFOLDINGS = ("unfold-lower", "unfold-upper", "clearance")


def branch_reduce(expr: sp.Expr, sigma: sp.Symbol = sigma_sym) -> sp.Expr:
    """Write ``expr(sigma)`` as ``a + sigma b`` (exact for sigma in {-1, +1}).

    Works for any dependence on sigma (not only polynomials), since a function on two points
    is affine: ``a = (e(1) + e(-1))/2``, ``b = (e(1) - e(-1))/2``.
    """
    expr = sp.sympify(expr)
    if not expr.has(sigma):
        return expr
    ep = expr.xreplace({sigma: sp.Integer(1)})
    em = expr.xreplace({sigma: sp.Integer(-1)})
    a = sp.cancel(sp.expand((ep + em) / 2))
    b = sp.cancel(sp.expand((ep - em) / 2))
    return a + sigma * b


@dataclass(frozen=True)
class Unfolded:
    """The model in the unfolded coordinate z (for display, tests and the next step).

    Attributes
    ----------
    kind : {"unfold-lower", "unfold-upper", "clearance"}
    s_of, v_of : sympy.Expr
        s and s' in terms of z, zdot, sigma (and Pi for the clearance).
    Z : sympy.Expr
        z'' between impacts, in z, zdot, sigma (, Pi) and the parameters, reduced to
        ``a + sigma b``.
    rho : sympy.Expr
        ``z'+ = rho z'-`` at an impact (rho = R).
    jump : sympy.Expr
        ``z'+ - z'-`` as a function of ``zdot`` (= z'-), e.g. ``-(1 - R) zdot``.
    scale : sympy.Expr
        ``2 Delta/pi`` for the clearance, 1 otherwise.
    offset : sympy.Expr
        d, the stop position of a one-sided unfolding; for the clearance its centre (0 unless
        ``transform`` centred an asymmetric one).
    half_width : sympy.Expr or None
        Delta of the clearance.
    R : sympy.Expr
        The coefficient of restitution (of the upper stop of a clearance).
    v_limit : sympy.Expr or None
        The model's slip limit (s' < v_limit).
    rho_lower : sympy.Expr or None
        A clearance whose stops differ in restitution: rho at the lower stop (z = -pi/2),
        ``rho`` being the upper one's (z = pi/2); None when they are the same.
    """

    kind: str
    s_of: sp.Expr
    v_of: sp.Expr
    Z: sp.Expr
    rho: sp.Expr
    jump: sp.Expr
    scale: sp.Expr
    offset: sp.Expr
    half_width: sp.Expr | None
    R: sp.Expr
    v_limit: sp.Expr | None
    rho_lower: sp.Expr | None = None

    @property
    def branch_function(self) -> sp.Expr:
        """sigma as a function of z: sgn z, or M(z) = sgn(cos z)."""
        return sp.sign(sp.cos(z_sym)) if self.kind == "clearance" else sp.sign(z_sym)

    @property
    def where(self) -> str:
        return "z = pi/2 + j*pi" if self.kind == "clearance" else "z = 0"

    def display(self, expr: sp.Expr) -> sp.Expr:
        """sigma, Pi as functions of z: sgn z, or M(z) = sgn(cos z) and Pi(z) = asin(sin z)."""
        rep = {sigma_sym: self.branch_function}
        if self.kind == "clearance":
            rep[Pi_sym] = sp.asin(sp.sin(z_sym))
        return sp.sympify(expr).xreplace(rep)

    @property
    def unfolding(self) -> sp.Eq:
        """``s = ...(z)``, e.g. ``s = |z| - Delta``."""
        if self.kind == "clearance":   # offset: the centre of an asymmetric clearance
            return sp.Eq(sp.Symbol("s", real=True),
                         self.offset + self.scale * sp.asin(sp.sin(z_sym)), evaluate=False)
        return sp.Eq(sp.Symbol("s", real=True),
                     self.s_of.xreplace({sigma_sym * z_sym: sp.Abs(z_sym)})
                     .subs(sigma_sym * z_sym, sp.Abs(z_sym)), evaluate=False)

    @property
    def equation(self) -> sp.Expr:
        """z'' between impacts with sigma, Pi written as functions of z."""
        return self.display(self.Z)

    def text(self) -> str:
        jump = self.jump.subs(zdot_sym, sp.Symbol("zdot-"))
        return (f"{self.unfolding.lhs} = {self.unfolding.rhs}\n"
                f"z'' = {self.equation}    (z != {self.where[4:]})\n"
                f"z'+ - z'- = {jump}    at {self.where}")


def _jump_ratio(m: ImpactOscillator, s_of, v_of, at: dict, R) -> sp.Expr:
    """rho with z'+ = rho z'- from s'+ = -R s'- and the branch switch sigma+ = -sigma-."""
    zm, zp = sp.symbols("zdot_minus zdot_plus", real=True)
    vm = v_of.xreplace({**at, zdot_sym: zm})
    vp = v_of.xreplace({**at, zdot_sym: zp, sigma_sym: -sigma_sym})
    # position continuity across the branch switch (z- = z+ at the impact)
    sm = s_of.xreplace(at)
    sp_ = s_of.xreplace({**at, sigma_sym: -sigma_sym})
    if sp.simplify(sm - sp_) != 0:
        raise TransformError(f"model {m.name!r}: the unfolding is not continuous at the impact "
                             f"({sm} != {sp_})")
    sol = sp.solve(sp.Eq(vp, -R * vm), zp, dict=True)
    if len(sol) != 1:
        raise TransformError(f"model {m.name!r}: cannot solve the impact law for z'+")
    rho = sp.simplify(sol[0][zp] / zm)
    if rho.has(zm, sigma_sym):
        raise TransformError(f"model {m.name!r}: the unfolded impact law z'+ = {rho} z'- is not "
                             "linear in z'- (R must not depend on the state)")
    return rho


def centre_clearance(m: ImpactOscillator) -> ImpactOscillator:
    """``m.centred()`` for an asymmetric clearance (stops at d_lo, d_hi with d_lo + d_hi != 0),
    else ``m`` itself: the exact shift u = s - (d_lo + d_hi)/2 that brings the stops to +-D
    (:meth:`~vibroimpact.model.ImpactOscillator.centred`; ``model.absolute`` maps back)."""
    if sorted(st.side for st in m.stops) != ["lower", "upper"]:
        return m
    if sp.simplify(sum((st.position for st in m.stops), sp.Integer(0))) == 0:
        return m
    return m.centred()


def unfold(m: ImpactOscillator, kind: str) -> Unfolded:
    """Unfold the model ``m`` with ``kind`` in :data:`UNFOLDINGS` (checks the stop layout).

    A forced model (t in F) is unfolded by the same substitution; t stays in ``Z``.
    """
    if kind not in UNFOLDINGS:
        raise TransformError(f"unknown unfolding {kind!r}; choose one of {UNFOLDINGS}")
    for i, st in enumerate(m.stops):
        if st.R.has(s_sym, v_sym, t_sym):
            raise TransformError(f"model {m.name!r}: R of stop {i} is not constant")
    F = m.F
    if kind in ("unfold-lower", "unfold-upper"):
        side = "lower" if kind == "unfold-lower" else "upper"
        if len(m.stops) != 1 or m.stops[0].side != side:
            raise TransformError(
                f"model {m.name!r}: {kind} needs exactly one {side} stop, the model has "
                + ", ".join(f"{st.side} stop at {st.position}" for st in m.stops)
                + ("; use chain=('clearance', ...) for two stops" if len(m.stops) == 2 else ""))
        d = m.stops[0].position
        sg = 1 if side == "lower" else -1
        s_of = d + sg * sigma_sym * z_sym
        v_of = sg * sigma_sym * zdot_sym
        Z = sg * sigma_sym * F.xreplace({s_sym: s_of, v_sym: v_of})
        Z = branch_reduce(Z)
        rho = _jump_ratio(m, s_of, v_of, {z_sym: sp.Integer(0)}, m.stops[0].R)
        return Unfolded(kind, s_of, v_of, Z, rho, -(1 - rho) * zdot_sym, sp.Integer(1),
                        d, None, m.stops[0].R, m.v_limit)
    # clearance
    sides = sorted(st.side for st in m.stops)
    if len(m.stops) != 2 or sides != ["lower", "upper"]:
        raise TransformError(f"model {m.name!r}: the clearance unfolding needs one lower and one "
                             f"upper stop, the model has {[st.side for st in m.stops]}")
    lo = next(st for st in m.stops if st.side == "lower")
    hi = next(st for st in m.stops if st.side == "upper")
    if sp.simplify(lo.position + hi.position) != 0:
        c = sp.simplify((lo.position + hi.position) / 2)
        raise TransformError(
            f"model {m.name!r}: asymmetric clearance, stops at {lo.position} and {hi.position}; "
            "s = (2 Delta/pi) Pi(z) (Eq. 25, 44) needs stops at -Delta and +Delta; the shift "
            f"u = s - ({c}) to the centre is exact (model.centred(); transform applies it "
            "itself)")
    D = hi.position
    k = 2 * D / sp.pi
    s_of = k * Pi_sym
    v_of = k * sigma_sym * zdot_sym
    Z = sigma_sym / k * F.xreplace({s_sym: s_of, v_sym: v_of})
    Z = branch_reduce(sp.expand(Z))
    rho = _jump_ratio(m, s_of, v_of, {Pi_sym: sp.pi / 2}, hi.R)
    # stops of different restitution: the jumps alternate (each stop its own rho)
    rho_lower = (_jump_ratio(m, s_of, v_of, {Pi_sym: -sp.pi / 2}, lo.R)
                 if sp.simplify(lo.R - hi.R) != 0 else None)
    return Unfolded(kind, s_of, v_of, Z, rho, -(1 - rho) * zdot_sym, k, sp.Integer(0),
                    D, hi.R, m.v_limit, rho_lower)
