r"""The slow phase of a ball bouncing on a vibrating table: ballistic action-angle variables.

One stop at s = d (in the frame of the table: a moving stop is written relative to it by
:meth:`~vibroimpact.model.ImpactOscillator.with_moving_stops`), the height above it
``u = sigma (s - d) >= 0`` (sigma = +1 for a lower stop, -1 for an upper one) and the flight::

    u'' = -G + h(u, u', t),      u'+ = -R u'-  at u = 0,

with G > 0 a constant acceleration towards the stop (gravity, G = O(1)) and h small and
harmonic in t (the table's acceleration a Omega^2 sin(Omega t) of the bouncing ball).  The
unperturbed flight (h = 0, R = 1), integrated here, is ``u = V tau - G tau^2/2``: take-off
speed V, duration 2V/G.  With the angle p in (0, pi) uniform in time over a flight::

    u = 2 V^2 p (pi - p)/(pi^2 G),    u' = V (1 - 2 p/pi)

and the variation of constants (solved by sympy, not typed in) gives, exactly in h::

    V' = (1 - 2 p/pi) h,    p' = pi G/(2 V) - 2 h p (pi - p)/(pi V),    V+ = R V-  at p = pi.

The angle ``phi = j pi + p`` on the j-th flight puts the impacts at phi = j pi (the standard
form's jumps; u = 0 only there, so no unfolding is needed: the unfolded z = +-u of the one-sided
unfolding alternates its sign from flight to flight).  A flight lasting n forcing periods
T = 2 pi/Omega advances Omega t by 2 pi n while phi advances by pi: the slow phase is
``chi = 2 n phi - Omega t``, with ``dchi/dphi = 2 n - Omega/phi'``.  Its O(1) part
``2 n - 2 Omega V/(pi G)`` vanishes on the resonance ``V = V_r = n pi G/Omega = G n T/2`` (the
period-n orbits), a strongly nonlinear resonance: with every small parameter p -> mu^2 p,
R -> 1 - mu^2 (1 - R) and ``V = V_r + mu xi`` (Sanders, Verhulst & Murdock, *Averaging methods
in nonlinear dynamical systems*, 2007, Ch. 7), x = (xi, chi) is in the standard form (58) with
the small parameter mu = sqrt(eps)::

    dxi/dphi  = V'/(mu phi')     = mu f1 + mu^2 f2 + ...
    dchi/dphi = 2 n - Omega/phi' = -mu (2 Omega/(pi G)) xi + mu^2 ...
    xi+ - xi- = -(1 - R)(V_r + mu xi)/mu = -mu r V_r - mu^2 r xi     (1 - R = mu^2 r)

(written, as every standard form here, in the physical parameters: evaluate with mu = 1).  The
series are composed from those of the pieces (:mod:`vibroimpact.transform.series`).  The f_k
are polynomials in phi times sines and cosines of integer multiples of phi and chi, so
:func:`vibroimpact.average` averages them exactly (the structured backend) at any order.  The
averaged flow to order N has errors O(mu^(N+1)): V of its stationary points converges as
eps^((N+1)/2), chi as eps^(N/2).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..forms import StandardForm, chi_sym, eps_sym, safe_lambdify
from ..model import ImpactOscillator, forcing_frequency, s_sym, t_sym, v_sym
from ..results import Provenance
from . import series as ser
from .forced_clearance import MAX_ORDER, phi_sym, r_sym, xi_sym
from .ordering import model_key, ordering_of, zone_index
from .slow_variables import SlowForm

__all__ = ["BallisticForm", "ballistic_form", "is_ballistic", "ballistic_flight",
           "V_sym", "BALLISTIC_CHAINS"]

#: the take-off speed of a flight (the action of the exact system); V = V_r + xi
V_sym = sp.Symbol("V", positive=True)
#: the angle on the current flight, p = phi mod pi in (0, pi)
p_sym = sp.Symbol("p", real=True)
#: the constant acceleration towards the stop and the perturbation, while deriving
G_sym = sp.Symbol("G", positive=True)
h_sym = sp.Symbol("h", real=True)

#: the chains of a ballistic flight at one stop: (unfolding, slow variables, slow phase)
BALLISTIC_CHAINS = {"lower": ("unfold-lower", "ballistic", "slow-phase"),
                    "upper": ("unfold-upper", "ballistic", "slow-phase")}

#: marginal sizes of the small quantities (1 - R, max |h|/G) reported by the checks
SMALL_LIMIT = 0.25
#: the relative offset |V - V_r|/V_r beyond which a state is far from the resonance
ZONE_LIMIT = 0.3


@lru_cache(maxsize=1)
def ballistic_flight() -> dict:
    """The unperturbed flight and its action-angle variables, derived symbolically.

    Returns
    -------
    dict
        ``"u"``, ``"w"``: u and u' as functions of (V, p); ``"Vdot"``, ``"pdot"``: V' and p'
        of the flight ``u'' = -G + h`` (variation of constants, exact in h); ``"duration"``:
        2V/G; ``"V_of"``, ``"p_of"``: V and p as functions of the state (u, w) (``u_sym``,
        ``w_sym`` are ``s_sym``, ``v_sym``).
    """
    tau = sp.Symbol("tau", nonnegative=True)
    w_tau = V_sym + sp.integrate(-G_sym, (tau, 0, tau))       # u'(0) = V, u'' = -G
    u_tau = sp.integrate(w_tau, tau)                          # u(0) = 0
    durations = [r for r in sp.solve(u_tau, tau) if r != 0]
    if len(durations) != 1:
        raise TransformError(f"the ballistic flight {u_tau} has no unique landing time")
    dur = sp.simplify(durations[0])
    on_p = {tau: dur * p_sym / sp.pi}                         # p uniform in time, pi at landing
    U, W = sp.expand(u_tau.xreplace(on_p)), sp.expand(w_tau.xreplace(on_p))
    # d/dt (U, W)(V, p) = (w, -G + h) along the perturbed motion: solve for V', p'
    Vd, pd = sp.symbols("Vdot pdot")
    eqs = [sp.diff(U, V_sym) * Vd + sp.diff(U, p_sym) * pd - W,
           sp.diff(W, V_sym) * Vd + sp.diff(W, p_sym) * pd - (-G_sym + h_sym)]
    sol = sp.solve(eqs, [Vd, pd], dict=True)[0]
    Vdot, pdot = sp.factor(sol[Vd]), sp.factor(sol[pd])
    if sp.simplify(Vdot.subs(h_sym, 0)) != 0 or \
            sp.simplify(pdot.subs(h_sym, 0) - sp.pi / dur) != 0:
        raise TransformError("the ballistic action-angle variables are not those of the flight")
    # the inverse map: the energy w^2/2 + G u = V^2/2 of the flight, then p from w
    if sp.simplify(W**2 / 2 + G_sym * U - V_sym**2 / 2) != 0:
        raise TransformError("the ballistic flight does not keep its energy V^2/2")
    V_of = sp.sqrt(v_sym**2 + 2 * G_sym * s_sym)
    p_of = sp.solve(sp.Eq(W, v_sym), p_sym)[0].xreplace({V_sym: V_of})
    return {"u": U, "w": W, "Vdot": Vdot, "pdot": pdot, "duration": dur, "V_of": V_of,
            "p_of": p_of}


def _series(expr, table: dict, N: int) -> list:
    """The truncated series of ``expr`` (sums, products and integer powers of the symbols of
    ``table``, whose series it holds, and of coefficients free of them)."""
    expr = sp.sympify(expr)
    if expr in table:
        return list(table[expr])
    if not expr.free_symbols & set(table):
        return [expr] + [sp.S.Zero] * N
    if expr.is_Add:
        return ser.add(*(_series(a, table, N) for a in expr.args))
    if expr.is_Mul:
        out = [sp.S.One] + [sp.S.Zero] * N
        for a in expr.args:
            out = ser.mul(out, _series(a, table, N))
        return out
    if expr.is_Pow and expr.exp.is_Integer:
        base = ser.power(_series(expr.base, table, N), abs(int(expr.exp)))
        return base if expr.exp >= 0 else ser.inverse(base)
    raise TransformError(f"cannot expand {expr} in the small parameters (only sums, products "
                         "and integer powers of the state)")


@dataclass(frozen=True)
class BallisticForm:
    """The ballistic flight at one stop in the standard form (58), resonance index ``n``.

    Attributes
    ----------
    model : ImpactOscillator
    n : int
        The flight lasts about n forcing periods: chi = 2 n phi - Omega t, V near V_r.
    chain : tuple of str
        :data:`BALLISTIC_CHAINS` of the stop's side.
    omega : sympy.Expr
        The forcing frequency ``c P``.
    G : sympy.Expr
        The acceleration towards the stop (``s'' = -sigma G`` with the small parameters 0).
    V_r : sympy.Expr
        The resonance take-off speed ``n pi G/Omega`` (the period-n orbit's, G n T/2).
    h : sympy.Expr
        The perturbation ``u'' + G`` in the height u (``s_sym``) and its rate (``v_sym``).
    sign, position : int, sympy.Expr
        sigma and d of ``u = sigma (s - d)``.
    standard_form : StandardForm
        In x = (xi, chi), phi independent, jumps at phi = j pi; its eps is mu.
    slow_form : SlowForm
        The exact system in (xi, chi) (mu = 1), the maps to and from (t, s, s'), the checks.
    order : int
    """

    model: ImpactOscillator
    n: int
    chain: tuple
    omega: sp.Expr
    G: sp.Expr
    V_r: sp.Expr
    h: sp.Expr
    sign: int
    position: sp.Expr
    standard_form: StandardForm
    slow_form: SlowForm
    order: int


_FORMS: dict = {}


def _flight_acceleration(model: ImpactOscillator, small) -> tuple:
    """``(ordering, F0)``: F with the small parameters (not the forcing frequency) set to 0."""
    P, _ = forcing_frequency(model)
    ordering = ordering_of(model, small, eps_sym)
    zero = {p: 0 for p in ordering.small if p != P}
    return ordering, sp.expand(model.F.xreplace(zero))


def is_ballistic(model: ImpactOscillator, small=None) -> bool:
    """Whether ``model`` is a forced one-stop model whose unperturbed flight (the small
    parameters set to 0) has no restoring force, i.e. is for :func:`ballistic_form`."""
    if len(model.stops) != 1 or not model.F.has(t_sym):
        return False
    _, F0 = _flight_acceleration(model, small)
    return not F0.has(s_sym)


def ballistic_form(model: ImpactOscillator, n: int, *, order: int = 1,
                   small=None) -> BallisticForm:
    """Transform a forced ballistic flight at one stop to the standard form (58) near its
    period-n resonance (the module docstring's chain);
    :func:`vibroimpact.transform.transform` with ``n`` returns the same standard form.

    Parameters
    ----------
    model : ImpactOscillator
        One stop (fixed in the model's coordinate; a moving table is made relative by
        :meth:`~vibroimpact.model.ImpactOscillator.with_moving_stops`) and ``s'' = -sigma G + h``
        with G > 0 constant and h harmonic in t, polynomial in s and s', vanishing with the
        small parameters.
    n : int
        The flight time 2V/G near n forcing periods (>= 1).
    order : int
        Expansion order in mu = sqrt(eps), 1..6.
    small : sequence of str, optional
        As in :func:`vibroimpact.transform.transform`.

    Raises
    ------
    TransformInputError
        A bad n, order or small.
    TransformError
        A flight that is not ballistic (a restoring force, a rate-dependent force or a forcing
        not declared small), no acceleration towards the stop (G = 0, G not O(1), or pointing
        away from the stop), a perturbation not polynomial in s, s'.
    """
    n, order = zone_index(n, order, MAX_ORDER,
                          " (the flight time 2V/g near n forcing periods)")
    names = ordering_of(model, small, eps_sym).names      # checks small
    key = (model_key(model), n, order, names)
    if key not in _FORMS:
        _FORMS[key] = _build(model, n, order, names)
    _check_towards_stop(model, _FORMS[key])
    return _FORMS[key]


def _acceleration(model, ordering, F0, sigma):
    """G of ``s'' = -sigma G`` (the unperturbed flight), or the reason it is not ballistic."""
    small = list(ordering.names)
    if F0.has(s_sym, v_sym, t_sym):
        what = ("depends on s' (a damping or friction not declared small)" if F0.has(v_sym)
                else "depends on s (a restoring force)" if F0.has(s_sym)
                else "depends on t (a forcing or table motion not declared small)")
        raise TransformError(
            f"model {model.name!r}: with {small} small the flight is s'' = {F0}, which {what}; "
            "the ballistic chain needs a constant acceleration towards the stop plus small "
            "terms (declare the forcing amplitude and the damping small)")
    G = sp.expand(-sigma * F0)
    const = sp.Add(*(a for a in sp.Add.make_args(sp.expand(model.F))
                     if not a.has(s_sym, v_sym, t_sym)))
    names = sorted(str(x) for x in const.free_symbols & set(ordering.small))
    if G == 0:
        raise TransformError(
            f"model {model.name!r}: with {small} small the flight s'' = 0 has no acceleration "
            "towards the stop (a gravity g = O(1) brings the ball back to the table"
            + (f"; do not declare {', '.join(names)} small" if names else "") + ")")
    return G


def _check_towards_stop(model: ImpactOscillator, bf: BallisticForm) -> None:
    """G > 0 at this model's values (the form is cached per structure, the values vary)."""
    vals = {p.symbol: model.values[p.name] for p in model.parameters}
    Gv = float(bf.G.xreplace(vals))
    if not Gv > 0:
        where = "vanishes" if Gv == 0 else f"points away from the {model.stops[0].side} stop"
        raise TransformError(
            f"model {model.name!r}: the constant acceleration s'' = {-bf.sign * bf.G} = "
            f"{-bf.sign * Gv:g} {where}: the flight never returns to the stop (the ballistic "
            "chain needs gravity towards the table)")


def _build(model, n, order, small):
    P, c = forcing_frequency(model)
    W = c * P
    ordering, F0 = _flight_acceleration(model, small)
    stop = model.stops[0]
    sigma = 1 if stop.side == "lower" else -1
    d = sp.sympify(stop.position)
    G = _acceleration(model, ordering, F0, sigma)
    fl = ballistic_flight()
    # h(u, u', t) = u'' + G with s = d + sigma u, s' = sigma u' (u, u' written s, v)
    h = sp.expand(sigma * model.F.xreplace({s_sym: d + sigma * s_sym, v_sym: sigma * v_sym}) + G)
    if not h.is_polynomial(s_sym, v_sym):
        raise TransformError(f"model {model.name!r}: the perturbation u'' + G = {h} is not "
                             "polynomial in the height u and its rate u'")
    mu = eps_sym
    N = order + 1                     # V' = O(mu**2) is divided by mu
    scaled = {p: mu**2 * p for p in ordering.small if p != P}
    Vr = sp.factor(n * sp.pi * G / W)
    R = stop.R
    on_G = {G_sym: G}
    U, Wv = fl["u"].xreplace(on_G), fl["w"].xreplace(on_G)
    Vdot, pdot = fl["Vdot"].xreplace(on_G), fl["pdot"].xreplace(on_G)
    Vs = [Vr, xi_sym] + [sp.S.Zero] * (N - 1)
    mus = [sp.S.Zero, sp.S.One] + [sp.S.Zero] * (N - 1)
    # h on the resonant flight, small parameters scaled: a polynomial in mu, u, u'
    h_mu = h.xreplace(scaled).xreplace({t_sym: (2 * n * phi_sym - chi_sym) / W})
    rhs_xi, rhs_chi = [], []
    for j in (0, 1):
        on_piece = {p_sym: phi_sym - j * sp.pi}
        us = _series(U.xreplace(on_piece), {V_sym: Vs}, N)
        ws = _series(Wv.xreplace(on_piece), {V_sym: Vs}, N)
        hs = _series(h_mu, {mu: mus, s_sym: us, v_sym: ws}, N)
        if hs[0] != 0:
            raise TransformError(f"model {model.name!r}: the perturbation {h} does not vanish "
                                 f"with the small parameters {list(ordering.names)}")
        table = {V_sym: Vs, h_sym: hs}
        vd = _series(Vdot.xreplace(on_piece), table, N)
        inv_pd = ser.inverse(_series(pdot.xreplace(on_piece), table, N))
        rx = ser.mul(vd, inv_pd)
        rc = ser.scale(inv_pd, -W)
        rc[0] += 2 * n
        if any(sp.simplify(e) != 0 for e in (rx[0], rx[1], rc[0])):
            raise TransformError("the ballistic slow phase did not come out O(mu)")
        rhs_xi.append(rx[2:])                    # V'/(mu phi'): drop one power of mu
        rhs_chi.append(rc[1:N])
    # the jump V+ - V- = (R - 1) V-, R = 1 - mu**2 r, divided by mu
    Rs = [sp.S.One, sp.S.Zero, -r_sym] + [sp.S.Zero] * (N - 2)
    jump_V = ser.mul(ser.add(Rs, [-sp.S.One] + [sp.S.Zero] * N), Vs)
    if jump_V[0] != 0 or jump_V[1] != 0:
        raise TransformError("the jump of the ballistic slow phase is not O(mu**2)")
    back = {r_sym: 1 - R}

    def fin(e):
        return sp.expand(sp.sympify(e).xreplace(back))

    f = [[(fin(rhs_xi[0][k]), fin(rhs_xi[1][k])), (fin(rhs_chi[0][k]), fin(rhs_chi[1][k]))]
         for k in range(order)]
    g = [[fin(jump_V[k + 2]), sp.S.Zero] for k in range(order)]
    chain = BALLISTIC_CHAINS[stop.side]
    prov = Provenance.of(model, method=" -> ".join(chain), order=order,
                         options={"small": list(ordering.names), "n": n})
    vals = {p.symbol: float(model.values[p.name]) for p in model.parameters}
    Vrv = abs(float(Vr.xreplace(vals))) or 1.0      # its sign is checked per model
    dom = {xi_sym: (-0.1 * Vrv, 0.1 * Vrv)}
    for sym in (Vr.free_symbols | sp.sympify(h).free_symbols) - {s_sym, v_sym, t_sym}:
        dom[sym] = (0.5 * vals[sym], 1.5 * vals[sym]) if vals.get(sym) else (0.5, 1.5)
    # not validated: periodic by construction (the same terms on both flights of a period)
    sf = StandardForm(x=(xi_sym, chi_sym), phi=phi_sym, f=f, g=g, eps=eps_sym, domain=dom,
                      small=tuple(p for p in ordering.small if p != P) + (1 - R,),
                      names=("xi", "chi"), validate=False, provenance=prov)
    slow = _slow_form(sf, fl, n, W, G, Vr, h, sigma, d, R)
    return BallisticForm(model=model, n=n, chain=chain, omega=W, G=G, V_r=Vr, h=h,
                         sign=sigma, position=d, standard_form=sf, slow_form=slow, order=order)


def _slow_form(sf, fl, n, W, G, Vr, h, sigma, d, R) -> SlowForm:
    """The chain's last step for :class:`~vibroimpact.transform.Transformed`: the exact system
    in x = (xi, chi) (mu = 1, V = V_r + xi, p = phi mod pi), the maps to and from (t, s, s')
    and the validity checks."""
    V = Vr + xi_sym
    p = sp.Mod(phi_sym, sp.pi)
    on = {G_sym: G, V_sym: V, p_sym: p}
    U, Wv = fl["u"].xreplace(on), fl["w"].xreplace(on)
    t_of = (2 * n * phi_sym - chi_sym) / W
    hx = h.xreplace({s_sym: U, v_sym: Wv, t_sym: t_of})
    Vdot = fl["Vdot"].xreplace(on).xreplace({h_sym: hx})
    pdot = fl["pdot"].xreplace(on).xreplace({h_sym: hx})
    rhs = (Vdot / pdot, 2 * n - W / pdot)
    jump = ((R - 1) * V, sp.S.Zero)
    inverse = {"s": d + sigma * U, "v": sigma * Wv}
    # compiled once: (u, u', G) -> V, p and (p, t, parameters) -> h on the resonant flight
    to_Vp = safe_lambdify((s_sym, v_sym, G_sym), [fl["V_of"], fl["p_of"]])
    params = sorted(hx.free_symbols - {xi_sym, phi_sym, chi_sym}, key=lambda x: x.name)
    h_on = safe_lambdify((p_sym, t_sym, *params), hx.xreplace(
        {xi_sym: 0, phi_sym: p_sym, chi_sym: 2 * n * p_sym - W * t_sym}))

    def numbers(values):
        return (float(sp.sympify(e).xreplace(values)) for e in (G, W, Vr, d, R))

    def forward(values, t, s, v, phi_ref):
        Gv, Wn, Vrv, dv, _ = numbers(values)
        u = np.maximum(sigma * (np.asarray(s, dtype=float) - dv), 0.0)
        w = sigma * np.asarray(v, dtype=float) + 0.0 * u
        Vv, phi = (np.asarray(e, dtype=float) + 0.0 * u for e in to_Vp(u, w, Gv))
        if phi_ref is not None:
            phi = phi + np.pi * np.round((np.asarray(phi_ref, dtype=float) - phi) / np.pi)
        chi = 2 * n * phi - Wn * np.asarray(t, dtype=float)
        return np.array([Vv - Vrv, chi]), phi

    grid_p, grid_t = np.meshgrid(np.linspace(0, np.pi, 41), np.linspace(0, 2 * np.pi, 64))

    def checks(values, x):
        Gv, Wn, Vrv, _, Rv = numbers(values)
        msgs = []
        Vv = Vrv + np.asarray(x[0], dtype=float)
        if np.any(Vv <= 0):
            msgs.append(f"take-off speed V = V_r + xi <= 0 (min {Vv.min():.4g}): no flight; the "
                        "ball rests or chatters on the table")
        off = np.max(np.abs(Vv - Vrv)) / Vrv
        if off > ZONE_LIMIT:
            msgs.append(f"V = {Vv[np.argmax(np.abs(Vv - Vrv))]:.4g} is far from the resonance "
                        f"V_r = {Vrv:.4g} (|V - V_r|/V_r = {off:.3g} > {ZONE_LIMIT}): the slow "
                        "flow holds in the resonance zone |V - V_r| = O(sqrt(eps))")
        if 1 - Rv > SMALL_LIMIT:
            msgs.append(f"1 - R = {1 - Rv:.3g} is not small (> {SMALL_LIMIT}): the impacts are "
                        "not near-elastic")
        hv = h_on(grid_p, grid_t / Wn, *(float(values[x]) for x in params))
        size = float(np.max(np.abs(np.broadcast_to(hv, grid_p.shape)))) / Gv
        if size > SMALL_LIMIT:
            msgs.append(f"the perturbation of the flight is not small against G = {Gv:.4g} "
                        f"(max |h|/G = {size:.3g} > {SMALL_LIMIT}; a Omega^2/g for the "
                        "table's motion): the orbits period-double near a Omega^2/g ~ 1")
        return msgs

    display = {"omega": W, "V_r": Vr, "G": G, "h": h, "Vdot": fl["Vdot"], "pdot": fl["pdot"],
               "chi": sp.Eq(chi_sym, 2 * n * phi_sym - W * t_sym)}
    return SlowForm("ballistic", (xi_sym, chi_sym), phi_sym, rhs, jump, sp.S.Zero, sf.f, sf.g,
                    inverse, ("explicit", t_of), dict(sf.domain), forward, checks, display)
