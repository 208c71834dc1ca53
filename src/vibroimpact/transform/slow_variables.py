"""Slow-variable transformations of an unfolded system into the standard form (9)/(58).

* **van der Pol** (Eq. 15-19, 37, 71-73), after a one-sided unfolding whose flight is
  quasi-linear, ``z'' = -omega**2 z + G`` with G small::

      z = A sin psi,   z' = A omega cos psi,   psi = omega t + theta,
      A' = G cos psi / omega,   A theta' = -G sin psi / omega          (solved, not typed in)
      dA/dpsi = A'/(omega + theta'),   dtheta/dpsi = theta'/(omega + theta')   (exact; Eq. 71)

  expanded in the declared small parameters (1/(1 + theta') kept to the requested order,
  Eq. 72); jumps at psi = j pi: ``A+ = rho A-``, ``theta+ = theta-`` (Eq. 17, 73).
* **velocity** (Eq. 28-29), after the clearance unfolding with a free flight (z'' small):
  ``v = z' > 0``, ``dv/dz = z''/v``, jumps ``v+ = rho v-`` at z = pi/2 + j pi.
* **energy** (Eq. 47-54), after the clearance unfolding with a quasi-conservative flight
  ``z'' = -V'(z) + G``: ``E = z'**2/2 + V(z)``, ``dE/dz = G`` at ``z' = sqrt(2(E - V))``,
  jumps ``E+ - E- = (rho**2 - 1)(E- - V(z_j))`` at each stop z_j = +-pi/2; they alternate
  when V(pi/2) != V(-pi/2) (a potential asymmetric about the centre, e.g. a static force).

The ordering: every declared small parameter p is replaced by ``eps*p``; a restitution R by
``1 - eps*(1 - R)`` (van der Pol, velocity) or ``sqrt(1 - eps*(1 - R**2))`` (energy, whose jump is
exactly proportional to 1 - R**2, Eq. 53), and the exact right-hand sides are Taylor-expanded in
eps.  The coefficient of eps**k is f_k, written again in the physical parameters (the paper's
convention "eps f1 = (Delta + ...)": evaluate with eps = 1).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..forms import A_sym, E_sym, StandardForm, psi_sym, safe_lambdify, theta_sym
from .unfold import Pi_sym, Unfolded, branch_reduce, sigma_sym, z_sym, zdot_sym

#: the velocity z' of the velocity form (Eq. 28); positive by convention (z increases)
w_sym = sp.Symbol("v", positive=True)

SLOW_FORMS = ("van-der-pol", "velocity", "energy")


@dataclass(frozen=True)
class Ordering:
    """The eps-ordering: which symbols are scaled, and how the restitution is."""

    eps: sp.Symbol
    small: tuple          # parameter symbols scaled by eps (not restitution)
    restitution: sp.Expr  # R of the stops
    restitution_small: bool  # R is a parameter declared small (1 - R << 1)
    names: tuple          # names as declared

    def subs(self, power: int) -> tuple[dict, dict]:
        """(forward, backward) substitutions; the restitution measure is 1 - R**power."""
        fwd = {p: self.eps * p for p in self.small}
        back = {}
        R = self.restitution
        if self.restitution_small:
            q = sp.Dummy("q")
            fwd[R] = (1 - self.eps * q) if power == 1 else sp.sqrt(1 - self.eps * q)
            back[q] = 1 - R**power
        return fwd, back


def series(expr: sp.Expr, ordering: Ordering, order: int, power: int, what: str,
           exact_jump: bool = False, expand: bool = True) -> list:
    """Coefficients f_1..f_order of eps in ``expr`` after the scaling (f_0 must vanish)."""
    eps = ordering.eps
    fwd, back = ordering.subs(power)
    e = sp.sympify(expr).subs(fwd, simultaneous=True)
    if exact_jump and not ordering.restitution_small:
        e = eps * e  # a numeric (non-parameter) restitution: the whole jump is first order
    out = []
    d = e
    for k in range(order + 1):
        c = d.subs(eps, 0) / math.factorial(k)
        c = c.subs(back, simultaneous=True)
        c = sp.expand(sp.cancel(sp.expand(c))) if expand else c
        if k == 0:
            if branch_reduce(c) != 0 and sp.simplify(c) != 0:
                raise TransformError(
                    f"{what} has the O(1) part {c} with {list(ordering.names)} small; the "
                    "standard form (9) needs it to vanish (declare more parameters small)")
        else:
            out.append(c)
        if k < order:
            d = sp.diff(d, eps)
    return out


def _clean_vdp(e: sp.Expr) -> sp.Expr:
    """sigma -> sgn(sin psi), with sgn(sin psi) sin psi written |sin psi|."""
    e = sp.expand(branch_reduce(sp.expand(e)))
    sg = sp.sign(sp.sin(psi_sym))
    e = e.xreplace({sigma_sym: sg})
    return sp.expand(e).subs(sg * sp.sin(psi_sym), sp.Abs(sp.sin(psi_sym)))


@dataclass(frozen=True)
class SlowForm:
    """Everything the :class:`~vibroimpact.transform.Transformed` needs from the last step."""

    name: str
    x: tuple
    phi: sp.Symbol
    rhs: tuple        # exact dx/dphi between jumps
    jump: tuple       # exact x+ - x- as a function of x-
    jump_phase: sp.Expr
    f: tuple          # f_k (orders 1..N)
    g: tuple          # g_k
    inverse: dict     # "s", "v" in x, phi
    time: tuple       # ("explicit", t(x, phi)) or ("rate", dt/dphi)
    domain: dict
    forward: Callable  # numeric (values, t, s, v, phi_ref) -> (x, phi)
    checks: Callable   # numeric (values, x) -> list[str]
    display: dict      # extra derived expressions (A', theta', V(z), ...)
    # alternating jumps: then jump, g hold the jump at jump_phase + 2 j pi and these the one at
    # jump_phase + (2 j + 1) pi (None: every jump the same)
    jump_odd: tuple | None = None
    g_odd: tuple | None = None
    # the symbolic checks of StandardForm (periodicity, boundedness on a box domain); off where
    # the domain depends on the parameters, which a box cannot express (``checks`` holds)
    validate: bool = True


_LAMBDA_CACHE: dict = {}


def _numeric(expr, syms, values: Mapping):
    """lambdify(syms, expr with values bound), cached on (expr, syms, values)."""
    key = (sp.sympify(expr), tuple(syms), tuple(sorted((str(k), float(v))
                                                       for k, v in values.items())))
    fn = _LAMBDA_CACHE.get(key)
    if fn is None:
        if len(_LAMBDA_CACHE) > 512:
            _LAMBDA_CACHE.clear()
        e = key[0].xreplace(dict(values))
        fn = _LAMBDA_CACHE[key] = safe_lambdify(syms, e, modules=["numpy"])
    return fn


# ---------------------------------------------------------------------------------- vdP
def van_der_pol(u: Unfolded, ordering: Ordering, order: int, model) -> SlowForm:
    """Van der Pol transformation after a one-sided unfolding (Eq. 15-19, 71-73)."""
    if u.kind == "clearance":
        raise TransformError("the van der Pol transformation (Eq. 15) needs a one-sided unfolding "
                             "(unfold-lower or unfold-upper); a clearance needs 'velocity' or "
                             "'energy'")
    eps = ordering.eps
    fwd, _ = ordering.subs(1)
    Z0 = sp.expand(u.Z.subs(fwd, simultaneous=True).subs(eps, 0))
    c = sp.diff(Z0, z_sym).xreplace({z_sym: 0, zdot_sym: 0, sigma_sym: 1})
    residual = branch_reduce(sp.expand(Z0 - c * z_sym))
    small = list(ordering.names)
    if residual != 0:
        disp = u.display(residual)
        if residual.has(sigma_sym) and not (residual.has(z_sym) or residual.has(zdot_sym)):
            names = sorted(str(s) for s in u.offset.free_symbols)
            fix = (f"declare {', '.join(names)} small" if names else
                   "write its position with a parameter declared small (e.g. position = "
                   "\"-Delta\" with Delta small)")
            raise TransformError(
                f"model {model.name!r}: the stop at s = {u.offset} is far from the equilibrium "
                f"relative to the declared small parameters {small}: the unfolding leaves the "
                f"O(1) term {disp} in z'' (Eq. 14 needs it small); {fix}, or use a "
                "clearance/another model")
        raise TransformError(
            f"model {model.name!r}: the flight between impacts is not quasi-linear with "
            f"{small} small: z'' = {u.display(Z0)} + (small terms) is not z'' = -omega**2 z "
            f"(the O(1) remainder is {disp}); declare the damping/nonlinear coefficients small")
    vals = {p.symbol: model.values[p.name] for p in model.parameters}
    cval = float(sp.sympify(c).xreplace(vals))
    if not cval < 0:
        raise TransformError(f"model {model.name!r}: the unperturbed flight z'' = {Z0} has no "
                             f"restoring force (omega**2 = {-cval:g} <= 0); the van der Pol form "
                             "(Eq. 15) needs an oscillator")
    omega = sp.sqrt(-c)
    G = sp.expand(u.Z - c * z_sym)  # exact perturbation z'' + omega**2 z
    # Differentiate the ansatz: z = A sin psi, z' = A omega cos psi, psi' = omega + theta'
    Ad, thd, Gs = sp.symbols("Adot thetadot G")
    A, psi = A_sym, psi_sym
    eqs = [Ad * sp.sin(psi) + A * sp.cos(psi) * (omega + thd) - A * omega * sp.cos(psi),
           Ad * omega * sp.cos(psi) - A * omega * sp.sin(psi) * (omega + thd)
           - (-omega**2 * A * sp.sin(psi) + Gs)]
    sol = sp.solve(eqs, [Ad, thd], dict=True)[0]
    on_orbit = {z_sym: A * sp.sin(psi), zdot_sym: A * omega * sp.cos(psi)}
    Gpsi = G.xreplace(on_orbit)
    Adot = sp.simplify(sol[Ad]).subs(Gs, Gpsi)
    thdot = sp.simplify(sol[thd]).subs(Gs, Gpsi)
    rhs = (Adot / (omega + thdot), thdot / (omega + thdot))
    # the jump: z = 0 and z'+ = rho z'- at psi = j pi; A+ = |z'+|/omega, psi (and theta) kept
    rpos = sp.Symbol("rho", positive=True)
    for ps in (0, sp.pi):
        zd_plus = rpos * A * omega * sp.cos(ps)
        Aplus = sp.sqrt(sp.Integer(0)**2 + (zd_plus / omega) ** 2)
        assert sp.simplify(Aplus - rpos * A) == 0
    jump = ((u.rho - 1) * A, sp.Integer(0))
    fA = series(rhs[0], ordering, order, 1, "dA/dpsi")
    fth = series(rhs[1], ordering, order, 1, "dtheta/dpsi")
    gA = series(jump[0], ordering, order, 1, "the jump A+ - A-", exact_jump=True,
                expand=False)
    f = tuple((_clean_vdp(a), _clean_vdp(b)) for a, b in zip(fA, fth, strict=True))
    g = tuple((a, sp.Integer(0)) for a in gA)
    sg = sp.sign(sp.sin(psi))
    s_inv = sp.expand(u.s_of.xreplace(on_orbit).xreplace({sigma_sym: sg})).subs(
        sg * sp.sin(psi), sp.Abs(sp.sin(psi)))
    v_inv = sp.expand(u.v_of.xreplace(on_orbit).xreplace({sigma_sym: sg}))
    rhs_clean = tuple(r.xreplace({sigma_sym: sg}) for r in rhs)
    time = ("explicit", (psi - theta_sym) / omega)
    # numeric forward map: z >= 0 branch first (sigma = +1), then psi0 + k pi
    s_, v_ = sp.symbols("s_ v_", real=True)
    zf = sp.solve(sp.Eq(u.s_of.xreplace({sigma_sym: 1}), s_), z_sym)[0]
    zdf = sp.solve(sp.Eq(u.v_of.xreplace({sigma_sym: 1}), v_), zdot_sym)[0]
    offset = u.offset
    v_limit = u.v_limit

    def forward(values, t, s, v, phi_ref):
        zz = np.asarray(_numeric(zf, (s_,), values)(s), dtype=float) + 0.0 * s
        zd = np.asarray(_numeric(zdf, (v_,), values)(v), dtype=float) + 0.0 * v
        om = float(omega.xreplace(values))
        Aval = np.hypot(zz, zd / om)
        psi0 = np.arctan2(zz, zd / om)
        if phi_ref is not None:
            k = np.round((np.asarray(phi_ref, dtype=float) - psi0) / np.pi)
            psi0 = psi0 + k * np.pi
        th = psi0 - om * np.asarray(t, dtype=float)
        return np.array([Aval, th]), psi0

    def checks(values, x):
        msgs = []
        Aval = np.asarray(x[0], dtype=float)
        d = abs(float(sp.sympify(offset).xreplace(values)))
        if np.any(Aval <= 0):
            msgs.append(f"amplitude A <= 0 (min {Aval.min():.4g}): the van der Pol variables "
                        "need A > 0")
        if d > 0 and np.any(Aval <= d):
            msgs.append(f"amplitude A = {Aval.min():.4g} <= |Delta| = {d:.4g}: the mass no "
                        "longer reaches (or leaves) the stop; the averaged system is invalid "
                        "(Eq. 19 needs A > |Delta|)")
        elif d > 0 and np.any(Aval < 5 * d):
            msgs.append(f"amplitude A = {Aval.min():.4g} is not >> |Delta| = {d:.4g} "
                        f"(A/|Delta| = {Aval.min() / d:.3g} < 5): accuracy of Eq. (19)-(20) lost")
        if v_limit is not None:
            vb = float(sp.sympify(v_limit).xreplace(values))
            om = float(omega.xreplace(values))
            if np.any(Aval * om >= vb):
                msgs.append(f"speed A omega = {np.max(Aval) * om:.4g} reaches the slip limit "
                            f"v_b = {vb:.4g}: s' < v_b (pure slip, Eq. 33) fails")
        return msgs

    display = {"Adot": _clean_vdp(Adot), "thetadot": _clean_vdp(thdot), "omega": omega,
               "G": u.display(G)}
    return SlowForm("van-der-pol", (A, theta_sym), psi, rhs_clean, jump, sp.Integer(0), f, g,
                    {"s": s_inv, "v": v_inv}, time, {A: (0.01, 100.0)}, forward, checks,
                    display)


# ------------------------------------------------------------------------------ clearance
#: the two pieces of one period z in (-pi/2, 3pi/2): (M, Pi(z))
_PIECES = ((sp.Integer(1), z_sym), (sp.Integer(-1), sp.pi - z_sym))
_JUMP_PHASE = -sp.pi / 2


def _clearance_common(u: Unfolded, model, what):
    if u.kind != "clearance":
        raise TransformError(f"the {what} form (z as independent variable) needs the clearance "
                             "unfolding s = (2 Delta/pi) Pi(z) (chain ('clearance', ...))")
    vals = {p.symbol: model.values[p.name] for p in model.parameters}
    return vals


def _clearance_forward(u: Unfolded, x_of):
    k_expr = u.scale

    def forward(values, t, s, v, phi_ref):
        k = float(k_expr.xreplace(values))
        s = np.asarray(s, dtype=float)
        v = np.asarray(v, dtype=float) + 0.0 * s
        y = np.clip(s / k, -np.pi / 2, np.pi / 2)
        up = v >= 0
        z0 = np.where(up, y, np.pi - y)
        zd = np.abs(v) / k
        if phi_ref is not None:
            m = np.round((np.asarray(phi_ref, dtype=float) - z0) / (2 * np.pi))
            z0 = z0 + 2 * np.pi * m
        return x_of(values, z0, zd), z0

    return forward


def _pieces(expr):
    """The pair (on (-pi/2, pi/2), on (pi/2, 3pi/2)) of an expression in sigma, Pi."""
    return tuple(sp.expand(expr.xreplace({sigma_sym: M, Pi_sym: P})) for M, P in _PIECES)


def _exact(expr):
    return expr.xreplace({sigma_sym: sp.sign(sp.cos(z_sym)), Pi_sym: sp.asin(sp.sin(z_sym))})


def velocity(u: Unfolded, ordering: Ordering, order: int, model) -> SlowForm:
    """Velocity form with z independent (Eq. 28-29): dv/dz = z''/v, v+ = rho v-."""
    _clearance_common(u, model, "velocity")
    eps = ordering.eps
    fwd, _ = ordering.subs(1)
    Z0 = sp.expand(u.Z.subs(fwd, simultaneous=True).subs(eps, 0))
    if Z0 != 0:
        raise TransformError(
            f"model {model.name!r}: the flight in the clearance is not free with "
            f"{list(ordering.names)} small (z'' = {u.display(Z0)} + small terms); the velocity "
            "form (Eq. 29) needs z'' small; for a restoring force use chain=('clearance', "
            "'energy')")
    w = w_sym
    rhs_sym = u.Z.xreplace({zdot_sym: w}) / w
    fk = series(rhs_sym, ordering, order, 1, "dv/dz")
    f = tuple(((_pieces(c)),) for c in fk)
    jump = ((u.rho - 1) * w,)
    g = tuple((c,) for c in series(jump[0], ordering, order, 1, "the jump v+ - v-",
                                              exact_jump=True, expand=False))
    k = u.scale
    inverse = {"s": k * sp.asin(sp.sin(z_sym)), "v": k * sp.sign(sp.cos(z_sym)) * w}
    v_limit = u.v_limit

    def x_of(values, z0, zd):
        return np.array([zd])

    def checks(values, x):
        msgs = []
        wv = np.asarray(x[0], dtype=float)
        if np.any(wv <= 0):
            msgs.append(f"v = z' <= 0 (min {wv.min():.4g}): the velocity form needs z' > 0 "
                        "(z as a monotone independent variable, Eq. 29)")
        if v_limit is not None:
            kk = float(k.xreplace(values))
            vb = float(sp.sympify(v_limit).xreplace(values))
            if np.any(kk * wv >= vb):
                msgs.append(f"speed |s'| = {kk * np.max(wv):.4g} reaches the slip limit v_b = "
                            f"{vb:.4g}")
        return msgs

    return SlowForm("velocity", (w,), z_sym, (_exact(rhs_sym),), jump, _JUMP_PHASE, f, g,
                    inverse, ("rate", 1 / w), {w: (0.01, 100.0)},
                    _clearance_forward(u, x_of), checks, {})


def energy(u: Unfolded, ordering: Ordering, order: int, model) -> SlowForm:
    """Energy form with z independent (Eq. 47-54)."""
    vals = _clearance_common(u, model, "energy")
    eps = ordering.eps
    fwd, _ = ordering.subs(2)
    Z0 = sp.expand(u.Z.subs(fwd, simultaneous=True).subs(eps, 0))
    if Z0.has(zdot_sym):
        raise TransformError(
            f"model {model.name!r}: the unperturbed flight z'' = {u.display(Z0)} depends on z' "
            f"with {list(ordering.names)} small; the energy form (Eq. 47) needs a conservative "
            "unperturbed flight (declare the damping/friction coefficients small)")
    eta = sp.Symbol("eta", real=True)
    Z01 = Z0.xreplace({sigma_sym: 1, Pi_sym: eta, z_sym: eta})
    W = -sp.integrate(Z01, (eta, 0, z_sym))
    if W.has(sp.Integral):
        raise TransformError(f"model {model.name!r}: cannot integrate the potential "
                             f"V = -int {Z01} d eta in closed form")
    W = sp.expand(W)
    # V at the upper stop (z = pi/2) and at the lower one (z = -pi/2 = jump_phase); where they
    # differ (a potential asymmetric about the centre, e.g. a static force), the jumps of E
    # alternate: Eq. (53) at each stop with its own V
    Wb, Wlo = sp.simplify(W.subs(z_sym, sp.pi / 2)), sp.simplify(W.subs(z_sym, -sp.pi / 2))
    alternating = sp.simplify(Wb - Wlo) != 0
    E = E_sym
    G = sp.expand(u.Z - Z0)  # dE/dt = z'(z'' + V'(z)) = z' G  =>  dE/dz = G
    V_exact = W.xreplace({z_sym: sp.asin(sp.sin(z_sym))})
    zd_of_E = {M: sp.sqrt(2 * (E - W.xreplace({z_sym: P}))) for M, P in _PIECES}
    f_pieces_exact = []
    for M, P in _PIECES:
        f_pieces_exact.append(G.xreplace({sigma_sym: M, Pi_sym: P})
                              .xreplace({zdot_sym: zd_of_E[M]}))
    rhs_exact = _exact(G).xreplace({zdot_sym: sp.sqrt(2 * (E - V_exact))})
    # series per piece (the pieces do not contain eps-dependent V: Z0 is eps-free)
    fk_pieces = [series(fp, ordering, order, 2, "dE/dz", expand=False)
                 for fp in f_pieces_exact]
    f = tuple(((fk_pieces[0][k], fk_pieces[1][k]),) for k in range(order))
    def jump_at(V_stop):
        jump = ((u.rho**2 - 1) * (E - V_stop),)
        return jump, tuple((c,) for c in series(jump[0], ordering, order, 2, "the jump E+ - E-",
                                                exact_jump=True, expand=False))

    # the jump at jump_phase + 2 j pi (z = -pi/2, the lower stop), then at the upper one
    jump, g = jump_at(Wlo if alternating else Wb)
    jump_odd, g_odd = jump_at(Wb) if alternating else (None, None)
    # the mass reaches both stops above the grazing energy, the larger of the two
    Wg = sp.Max(Wb, Wlo) if alternating else Wb
    k = u.scale
    inverse = {"s": k * sp.asin(sp.sin(z_sym)),
               "v": k * sp.sign(sp.cos(z_sym)) * sp.sqrt(2 * (E - V_exact))}
    grid = np.linspace(-np.pi / 2, np.pi / 2, 2001)
    v_limit = u.v_limit
    Wfun = W

    def x_of(values, z0, zd):
        Wv = _numeric(Wfun, (z_sym,), values)
        return np.array([zd**2 / 2 + Wv(np.arcsin(np.sin(z0)))])

    def checks(values, x):
        msgs = []
        Ev = np.asarray(x[0], dtype=float)
        Wv = _numeric(Wfun, (z_sym,), values)
        wg = np.broadcast_to(Wv(grid), grid.shape)
        vmax, vmin = float(np.max(wg)), float(np.min(wg))
        if np.any(Ev <= vmax):
            msgs.append(f"energy E = {Ev.min():.6g} <= max V = {vmax:.6g} (pi**2/8 for a linear "
                        "spring, Eq. 49): the mass does not reach the stops")
        if v_limit is not None:
            kk = float(k.xreplace(values))
            vb = float(sp.sympify(v_limit).xreplace(values))
            vmax_s = kk * np.sqrt(2 * np.clip(np.max(Ev) - vmin, 0, None))
            if vmax_s >= vb:
                msgs.append(f"largest speed s' = (2 Delta/pi) sqrt(2 (E - min V)) = {vmax_s:.6g} "
                            f"reaches the slip limit v_b = {vb:.6g} (s' < v_b needs "
                            "8 E/pi**2 < (v_b/Delta)**2 for a linear spring)")
        return msgs

    Eb = float(Wg.xreplace(vals))
    return SlowForm("energy", (E,), z_sym, (rhs_exact,), jump, _JUMP_PHASE, f, g, inverse,
                    ("rate", 1 / sp.sqrt(2 * (E - V_exact))),
                    {E: (1.05 * Eb + 0.05, 10 * (Eb + 1))}, _clearance_forward(u, x_of),
                    checks, {"V": W, "V_stop": Wg, "V_stops": (Wlo, Wb), "G": u.display(G)},
                    jump_odd=jump_odd, g_odd=g_odd,
                    # E > V(stops) depends on the parameters when the stops' potential does
                    validate=not Wg.free_symbols)


BUILDERS = {"van-der-pol": van_der_pol, "velocity": velocity, "energy": energy}


def make_standard_form(form: SlowForm, ordering: Ordering, provenance=None) -> StandardForm:
    small = tuple(ordering.small)
    if ordering.restitution_small:
        small = small + (1 - ordering.restitution,)
    extra = {} if provenance is None else {"provenance": provenance}
    return StandardForm(x=form.x, phi=form.phi, f=form.f, g=form.g, g_odd=form.g_odd,
                        eps=ordering.eps, validate=form.validate,
                        domain=form.domain, small=small, jump_phase=form.jump_phase, **extra)
