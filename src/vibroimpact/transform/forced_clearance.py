r"""The slow phase of a forced clearance: action-angle variables, resonance zone.

A clearance with stops at distances ``d1`` (below) and ``d2`` (above) of the static equilibrium
``s = c`` of the flight, ``d1, d2 = O(1)``, the same R, and ``s'' = -(s - c) + h(s, s', t)``, h
small and harmonic in t (the gear rattle: c = f0, d1 = D1 + f0, d2 = D2 - f0).  In
``w = s - c`` the unperturbed motion (h = 0, R = 1) is an arc of ``w = a sin(theta)`` from the
lower stop (``theta = -alpha_1``) to the upper (``theta = alpha_2``), ``sin alpha_i = d_i/a``;
with elastic impacts the return leg is the mirror image w -> -w of an upward leg with d1 and d2
swapped, so both legs last ``alpha_1 + alpha_2 = 2 alpha`` and the frequency is
``omega = pi/(2 alpha)`` (>= 1: the clearance hardens).  The slow variable is the mean angle
``alpha = (alpha_1 + alpha_2)/2``; ``d2 sin alpha_1 = d1 sin alpha_2`` makes the stop angles
explicit, ``alpha_1,2 = alpha +- atan(k tan alpha)``, ``k = (d1 - d2)/(d1 + d2)``
(:func:`stop_angles`; both alpha when d1 = d2).  The action-angle variables, with the angle phi
uniform in time, 0 at the lower stop and pi at the upper one (piece sigma = +1 on (0, pi), -1 on
(pi, 2 pi), ``p = phi mod pi``, ``alpha_sigma`` the angle of the piece's start stop)::

    w = sigma a sin(theta),  s' = sigma a cos(theta),  a = d1/sin(alpha_1),
    theta = 2 alpha p/pi - alpha_sigma          (symmetric: alpha (2 p/pi - 1), a = Delta/sin alpha)

Exact in h, from ``a' = sigma cos(theta) h``, ``theta' = 1 - sigma sin(theta) h/a``,
``d alpha_i/da = -tan(alpha_i)/a`` and ``phi = p + pi (1 - sigma)/2``::

    alpha' = -T sigma cos(theta) h,      T = (tan alpha_1 + tan alpha_2)/(2 a)
    phi'   = omega [1 - sigma sin(theta) h/a - sigma cos(theta) h (tan(alpha_sigma)/a - (2p/pi) T)]
    cot(alpha_1+) = R cot(alpha_1-)      at phi = 2 j pi        (lower stop, s'+ = -R s'-)
    cot(alpha_2+) = R cot(alpha_2-)      at phi = (2 j + 1) pi  (upper stop)

the other stop angle following at fixed d (``alpha_2 = asin((d2/d1) sin alpha_1)``): the jumps
of alpha alternate between two laws (the standard form's ``g`` and ``g_odd``), one law when
d1 = d2 (then the expressions are those of the symmetric clearance).

The slow phase ``chi = n phi - Omega t`` (``Omega t = n phi - chi`` in h) has
``dchi/dphi = n - Omega/phi'``.  Its O(1) part ``n - Omega/omega(alpha)`` vanishes only on the
resonance manifold ``alpha = alpha_r = n pi/(2 Omega)`` (``Omega = n omega(alpha_r)``; the mass
reaches both stops for ``alpha < alpha_g = (pi/2 + asin(min d/max d))/2``, so it needs
``Omega > n pi/(2 alpha_g)``, i.e. Omega > n when symmetric): a *strongly nonlinear resonance*.
Its zone has the width sqrt(eps) (Sanders, Verhulst & Murdock, *Averaging methods in nonlinear
dynamical systems*, 2007, Ch. 7): with every small parameter p -> mu**2 p, R -> 1 - mu**2 r and
``alpha = alpha_r + mu xi``, the system in x = (xi, chi) is in the standard form (58) with the
small parameter mu = sqrt(eps)::

    dxi/dphi  = alpha'/(mu phi') = mu f1 + mu**2 f2 + ...
    dchi/dphi = n - Omega/phi'   = -mu (2 Omega/pi) xi + mu**2 ...
    xi+ - xi- = (alpha+ - alpha-)/mu,  alpha_i+ - alpha_i- = atan(r s c/(1 - r c**2)) at stop i

(s, c = sin, cos of alpha_i).  The series are composed from those of the elementary pieces
(:mod:`vibroimpact.transform.series`); those of ``alpha_i(alpha_r + mu xi)`` by Taylor's formula
with ``d alpha_i/d alpha = 2 tan alpha_i/(tan alpha_1 + tan alpha_2)``.  The averaged flow to
order N has errors O(mu**(N+1)): its stationary amplitudes converge as eps**((N+1)/2).  The f_k
hold sin(alpha_r (2 p/pi - 1)): non-integer frequencies in phi, outside the structured class, so
:func:`vibroimpact.average` takes the quadrature path.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..forms import StandardForm, chi_sym, eps_sym
from ..model import ImpactOscillator, forcing_frequency, s_sym, t_sym, v_sym
from ..results import Provenance, Result
from . import series as ser
from .ordering import model_key, ordering_of, small_key, zone_index
from .slow_variables import SlowForm

__all__ = ["ClearanceForm", "clearance_standard_form", "clearance_slow_form", "xi_sym",
           "phi_sym", "r_sym", "alpha_sym", "resonance_angle", "stop_angles", "grazing_angle"]

#: alpha = alpha_r + eps xi: the offset from the resonance manifold (eps = mu = sqrt(small))
xi_sym = sp.Symbol("xi", real=True)
#: the angle variable of the unfolded flight (0 at the lower stop, pi at the upper)
phi_sym = sp.Symbol("phi", real=True)
#: the mean arc angle of the exact system (rhs, jumps): (asin(d1/a) + asin(d2/a))/2
alpha_sym = sp.Symbol("alpha", positive=True)
#: inelasticity r = 1 - R
r_sym = sp.Symbol("r", real=True)
#: the highest expansion order (that of vibroimpact.averaging.MAX_ORDER)
MAX_ORDER = 6


def resonance_angle(n: int, omega) -> sp.Expr:
    """``alpha_r = n pi/(2 Omega)``: the mean arc angle on the resonance Omega = n omega(a)."""
    return n * sp.pi / (2 * omega)


@dataclass(frozen=True)
class ClearanceForm(Result):
    """The forced clearance in the standard form (58), resonance index ``n``.

    Attributes
    ----------
    model : ImpactOscillator
    n : int
        chi = n phi - Omega t; the form is for Omega near n omega(a), Omega > n.
    omega : sympy.Symbol
        The forcing-frequency parameter P (frequency ``c P``).
    omega_factor : sympy.Rational
        c.
    Delta : sympy.Expr
        The half clearance (d1 + d2)/2.
    h : sympy.Expr
        The perturbation ``s'' + (s - c)`` in w = s - c (written s), s', t.
    d1, d2, centre : sympy.Expr
        The distances of the lower and upper stop from the static equilibrium ``s = centre``
        of the unperturbed flight (d1 = d2 = Delta, centre = 0 for a symmetric clearance).
    standard_form : StandardForm
        In x = (xi, chi), phi independent; its eps is mu = sqrt of the small parameters.
    small : tuple of sympy.Symbol
        The model's small parameters (scaled by eps**2) and r.
    order : int
    rhs, jump, jump_odd : tuple of sympy.Expr
        The exact system in (alpha, chi) with phi independent: dx/dphi on the piece
        (0, pi) and (pi, 2 pi) as pairs, and the jumps of alpha at the lower stop
        (phi = 2 j pi) and at the upper stop (phi = (2 j + 1) pi); the same when d1 = d2.
    status, message, provenance
        The result convention.
    """

    model: ImpactOscillator
    n: int
    omega: sp.Symbol
    omega_factor: sp.Rational
    Delta: sp.Expr
    h: sp.Expr
    standard_form: StandardForm
    small: tuple
    order: int
    rhs: tuple = field(default=(), compare=False, repr=False)
    jump: tuple = field(default=(), compare=False, repr=False)
    jump_odd: tuple = field(default=(), compare=False, repr=False)
    d1: sp.Expr = field(default=sp.S.One, compare=False)
    d2: sp.Expr = field(default=sp.S.One, compare=False)
    centre: sp.Expr = field(default=sp.S.Zero, compare=False)
    status: str = field(default="ok", compare=False)
    message: str = field(default="", compare=False)
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    @property
    def chi_definition(self) -> str:
        return f"chi = {self.n}*phi - {self.omega_factor * self.omega}*t"

    @property
    def alpha_r(self) -> sp.Expr:
        """alpha_r = n pi/(2 Omega) in the model's symbols."""
        return resonance_angle(self.n, self.omega_factor * self.omega)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "n": self.n, "omega": str(self.omega_factor * self.omega),
                "slow_phase": self.chi_definition, "Delta": str(self.Delta), "h": str(self.h),
                "d1": str(self.d1), "d2": str(self.d2), "centre": str(self.centre),
                "order": self.order, "standard_form": self.standard_form.to_dict()}

    def to_frame(self):
        return self.standard_form.to_frame()

    def to_physical(self, expr: sp.Expr) -> sp.Expr:
        """Replace eps -> 1 and r -> 1 - R (the model's symbols)."""
        R = self.model.stops[0].R
        return sp.sympify(expr).xreplace({eps_sym: 1, r_sym: 1 - R})

    @property
    def symmetric(self) -> bool:
        return self.d1 == self.d2

    def text(self) -> str:
        if self.symmetric:
            head = (f"s = sigma {self.Delta} sin(theta)/sin(alpha), theta = alpha (2 (phi mod pi)"
                    "/pi - 1)")
        else:
            head = (f"s = {self.centre} + sigma a sin(theta), a = ({self.d1})/sin(alpha_1), "
                    "theta = 2 alpha (phi mod pi)/pi - alpha_1 (sigma = 1) or - alpha_2 "
                    f"(sigma = -1), alpha_1,2 = alpha +- atan(k tan(alpha)), k = "
                    f"({self.d1} - ({self.d2}))/({self.d1} + {self.d2})")
        return (f"{head}, alpha = alpha_r + xi, alpha_r = {self.alpha_r},  "
                f"{self.chi_definition}\ns'' + (s - c) = {self.h}\n" + str(self.standard_form))


_FORMS: dict = {}

#: the arc angles at the two stops on the resonance manifold, kept as symbols while deriving
_A1, _A2 = sp.symbols("alpha_1r alpha_2r", positive=True)
_ALR = sp.Symbol("alpha_r", positive=True)


def stop_angles(alpha, d1, d2) -> tuple[sp.Expr, sp.Expr]:
    """``(alpha_1, alpha_2)``, ``sin alpha_i = d_i/a``, of the mean angle ``alpha``.

    ``alpha_{1,2} = alpha +- delta`` with ``d2 sin(alpha + delta) = d1 sin(alpha - delta)``,
    i.e. ``tan delta = k tan alpha``, ``k = (d1 - d2)/(d1 + d2)``; both are alpha when d1 = d2.
    """
    k = sp.simplify((d1 - d2) / (d1 + d2))
    dl = sp.atan(k * sp.tan(alpha))
    return alpha + dl, alpha - dl


def grazing_angle(d1: float, d2: float) -> float:
    """The mean angle at which the arc grazes the farther stop: a = max(d1, d2)."""
    lo, hi = sorted((float(d1), float(d2)))
    return 0.5 * (0.5 * math.pi + math.asin(lo / hi))


def clearance_standard_form(model: ImpactOscillator, n: int, *, order: int = 1,
                            small=None) -> ClearanceForm:
    """Transform a forced clearance to the standard form (58) near Omega = n omega(a).

    The chain clearance unfolding -> action-angle -> slow phase of the module docstring,
    derived from the model's own F and stops; :func:`vibroimpact.transform.transform` with ``n``
    gives the same standard form.

    Parameters
    ----------
    model : ImpactOscillator
        Two stops with one R, ``s'' = -(s - c) + h`` (c constant, the static equilibrium,
        anywhere inside the clearance), h harmonic in t and vanishing with the small
        parameters, polynomial in s and s'.
    n : int
        Resonance index (>= 1; in a symmetric clearance odd n carry the forcing at first
        order).
    order : int
        Expansion order in mu = sqrt(eps) (>= 1).
    small : sequence of str, optional
        As in :func:`vibroimpact.transform.transform`.
    """
    n, order = zone_index(n, order, MAX_ORDER)
    small = small_key(small)
    key = (model_key(model), n, order, small)
    if key not in _FORMS:
        _FORMS[key] = _build(model, n, order, small)
    return _FORMS[key]


def _geometry(model, ordering, P):
    """``(d1, d2, c, R, h, poly)``: the stop distances from the static equilibrium s = c of the
    unperturbed flight ``s'' = -(s - c)``, one restitution, and the perturbation ``h`` in
    ``w = s - c`` (written in s_sym), with its polynomial in (w, s')."""
    if len(model.stops) != 2:
        raise TransformError(f"model {model.name!r}: the clearance slow phase needs two stops")
    lo = next((st for st in model.stops if st.side == "lower"), None)
    hi = next((st for st in model.stops if st.side == "upper"), None)
    if lo is None or hi is None:
        raise TransformError(f"model {model.name!r}: a clearance needs a lower and an upper stop")
    if sp.simplify(lo.R - hi.R) != 0:
        raise TransformError(f"model {model.name!r}: both stops need the same R "
                             f"({lo.R} and {hi.R})")
    F = sp.expand(model.F)
    zero = {p: 0 for p in ordering.small if p != P}
    c = sp.expand(F.xreplace(zero) + s_sym)
    if c.has(s_sym, v_sym, t_sym):
        raise TransformError(
            f"model {model.name!r}: with the small parameters {list(ordering.names)} set to 0 "
            f"the flight is s'' = {sp.expand(c - s_sym)}, not s'' = -(s - c) with a constant c; "
            "the clearance slow phase needs the unperturbed flight of a unit linear spring about "
            "a static equilibrium (rescale s and t)")
    d1 = sp.simplify(c - sp.sympify(lo.position))
    d2 = sp.simplify(sp.sympify(hi.position) - c)
    if (d1 + d2).free_symbols & set(ordering.small):
        raise TransformError(f"model {model.name!r}: the half clearance {(d1 + d2) / 2} is "
                             "declared small; the clearance slow phase is for Delta = O(1) (a "
                             "small stop distance is the one-stop unfolding's case)")
    h = sp.expand(F.xreplace({s_sym: s_sym + c}) + s_sym)
    try:
        poly = sp.Poly(h, s_sym, v_sym)
    except sp.PolynomialError:
        raise TransformError(f"model {model.name!r}: the perturbation s'' + (s - c) = {h} is not"
                             " polynomial in s and s'") from None
    return d1, d2, c, lo.R, h, poly


def _d_alpha(e):
    """d/d alpha of an expression in (alpha_1r, alpha_2r): d alpha_i/d alpha =
    2 tan alpha_i/(tan alpha_1 + tan alpha_2) (from sin alpha_i = d_i/a)."""
    den = sp.sin(_A1 + _A2)
    return (sp.diff(e, _A1) * 2 * sp.sin(_A1) * sp.cos(_A2) / den
            + sp.diff(e, _A2) * 2 * sp.sin(_A2) * sp.cos(_A1) / den)


def _taylor(e, N):
    """The mu-series of e(alpha_r + mu xi) for e in (alpha_1r, alpha_2r)."""
    out, dk = [], e
    for k in range(N + 1):
        out.append(dk * xi_sym**k / sp.factorial(k))
        if k < N:
            dk = _d_alpha(dk)
    return out


def _stop_jump(sc, i, N, symmetric):
    """alpha+ - alpha- at stop i (1 lower, 2 upper) as a mu-series: cot alpha_i+ =
    R cot alpha_i- gives alpha_i+ - alpha_i- = atan(r s c/(1 - r c**2)) (r = 1 - R -> mu**2 r);
    the other angle follows at fixed d: alpha_o = G(alpha_i), G' = tan alpha_o/tan alpha_i,
    and alpha = (alpha_1 + alpha_2)/2."""
    s_i, c_i = sc[i]
    r_scale = [sp.S.Zero, sp.S.Zero, r_sym] + [sp.S.Zero] * (N - 2)
    num = ser.mul(r_scale, ser.mul(s_i, c_i))
    den = ser.add([sp.S.One] + [sp.S.Zero] * N, ser.scale(ser.mul(r_scale, ser.mul(c_i, c_i)), -1))
    da = ser.atan0(ser.mul(num, ser.inverse(den)))
    if da[0] != 0 or da[1] != 0:
        raise TransformError("the jump of the clearance slow phase is not O(eps**2)")
    if symmetric:
        return da
    Ai, Ao = (_A1, _A2) if i == 1 else (_A2, _A1)
    G1 = sp.sin(Ao) * sp.cos(Ai) / (sp.sin(Ai) * sp.cos(Ao))
    total, p, Gk = list(da), list(da), G1
    for k in range(1, N // 2 + 1):
        # da**k = O(mu**(2k)): G_k is needed to mu**(N - 2k) only
        Gs = _taylor(Gk, N - 2 * k) + [sp.S.Zero] * (2 * k)
        total = ser.add(total, ser.mul(Gs, p))
        p = ser.mul(p, da)
        Gk = (sp.diff(Gk, Ai) + sp.diff(Gk, Ao) * G1) / (k + 1)
    return ser.scale(total, sp.Rational(1, 2))


def _exact_jump(alpha, d1, d2, R, i, symmetric):
    """The exact alpha+ - alpha- at stop i of the mean angle alpha-."""
    a1, a2 = stop_angles(alpha, d1, d2)
    ai, ao, di, do = (a1, a2, d1, d2) if i == 1 else (a2, a1, d2, d1)
    Rx = sp.sympify(R)
    da = sp.atan((1 - Rx) * sp.sin(ai) * sp.cos(ai) / (1 - (1 - Rx) * sp.cos(ai)**2))
    if symmetric:
        return da
    return (da + sp.asin(do * sp.sin(ai + da) / di) - ao) / 2


def _build(model, n, order, small):
    P, cW = forcing_frequency(model)
    ordering = ordering_of(model, small, eps_sym)
    d1, d2, cs, R, h, poly = _geometry(model, ordering, P)
    symmetric = sp.simplify(d1 - d2) == 0
    if symmetric:
        d2 = d1
    W = cW * P
    mu = eps_sym
    N = order + 1                       # alpha' = O(mu**2) is divided by mu
    scaled = {p: mu**2 * p for p in ordering.small if p != P}
    alr = _ALR
    alpha = [alr, xi_sym] + [sp.S.Zero] * (N - 1)
    al = {1: alpha, 2: alpha} if symmetric else {1: _taylor(_A1, N), 2: _taylor(_A2, N)}
    dd = {1: d1, 2: d2}
    sc = {i: ser.sin_cos(al[i]) for i in (1, 2)}
    inv_s1 = ser.inverse(sc[1][0])                                  # 1/a = sin(alpha_1)/d1
    # T_i = tan(alpha_i)/a; d alpha/da = -(T_1 + T_2)/2
    T = {i: ser.scale(ser.mul(ser.mul(sc[i][0], sc[i][0]), ser.inverse(sc[i][1])), 1 / dd[i])
         for i in (1, 2)}
    Tm = T[1] if symmetric else ser.scale(ser.add(T[1], T[2]), sp.Rational(1, 2))
    omega = ser.scale(ser.inverse(alpha), sp.pi / 2)
    a1e, a2e = stop_angles(alpha_sym, d1, d2)
    Te = {1: sp.sin(a1e)**2 / (d1 * sp.cos(a1e)), 2: sp.sin(a2e)**2 / (d2 * sp.cos(a2e))}
    Tme = Te[1] if symmetric else (Te[1] + Te[2]) / 2
    rhs_xi, rhs_chi, exact_xi, exact_chi = [], [], [], []
    for j, sigma in ((0, 1), (1, -1)):
        # the piece starts at the stop ilo: theta = -alpha_ilo + alpha (kappa + 1)
        ilo = 1 if sigma == 1 else 2
        kappa = 2 * (phi_sym - j * sp.pi) / sp.pi - 1
        theta = ser.scale(alpha, kappa) if symmetric else \
            ser.add(ser.scale(alpha, kappa + 1), ser.scale(al[ilo], -1))
        st, ct = ser.sin_cos(theta)
        s = ser.scale(ser.mul(st, inv_s1), sigma * d1)
        v = ser.scale(ser.mul(ct, inv_s1), sigma * d1)
        on_phase = {t_sym: (n * phi_sym - chi_sym) / W}
        hs = [sp.S.Zero] * (N + 1)
        for (i, k), coef in poly.terms():
            cs_ = ser.coeffs(coef.xreplace(scaled).xreplace(on_phase), mu, N)
            hs = ser.add(hs, ser.mul(cs_, ser.mul(ser.power(s, i), ser.power(v, k))))
        if hs[0] != 0:
            raise TransformError(f"model {model.name!r}: the perturbation {h} does not vanish "
                                 f"with the small parameters {list(ordering.names)}")
        # a' = sigma cos(theta) h, alpha' = -Tm a', alpha_ilo' = -T_ilo a',
        # theta' = 1 - sigma sin(theta) h/a, phi' = omega (theta' + alpha_ilo' - (kappa+1) alpha')
        adot = ser.scale(ser.mul(ser.mul(Tm, ct), hs), -sigma)
        Q = ser.scale(Tm, kappa) if symmetric else \
            ser.add(ser.scale(Tm, kappa + 1), ser.scale(T[ilo], -1))
        corr = ser.add(ser.scale(ser.mul(ser.mul(st, hs), sc[1][0]), -sigma / d1),
                       ser.scale(ser.mul(ser.mul(ct, hs), Q), sigma))
        corr[0] += 1
        phidot = ser.mul(omega, corr)
        inv_phidot = ser.inverse(phidot)
        rx = ser.mul(adot, inv_phidot)
        rc = ser.scale(inv_phidot, -n * sp.pi / (2 * alr))     # -Omega/phi', Omega = n pi/(2 alr)
        rc[0] += n
        if sp.simplify(rx[0]) != 0 or sp.simplify(rx[1]) != 0 or sp.simplify(rc[0]) != 0:
            raise TransformError("the clearance slow phase did not come out O(eps)")
        rhs_xi.append(rx[2:])                    # alpha'/(mu phi'): drop one power of mu
        rhs_chi.append(rc[1:N])
        # the exact system in (alpha, chi) (eps = 1, alpha symbolic)
        a_lo = a1e if ilo == 1 else a2e
        th = alpha_sym * kappa if symmetric else alpha_sym * (kappa + 1) - a_lo
        hx = h.xreplace({s_sym: sigma * d1 * sp.sin(th) / sp.sin(a1e),
                         v_sym: sigma * d1 * sp.cos(th) / sp.sin(a1e)}).xreplace(on_phase)
        ad = -sigma * Tme * sp.cos(th) * hx
        Qe = kappa * sigma * sp.cos(th) * hx * Tme if symmetric else \
            sigma * sp.cos(th) * hx * ((kappa + 1) * Tme - Te[ilo])
        pd = sp.pi / (2 * alpha_sym) * (1 - sigma * sp.sin(th) * hx * sp.sin(a1e) / d1 + Qe)
        exact_xi.append(ad / pd)
        exact_chi.append(n - W / pd)
    jumps = [_stop_jump(sc, i, N, symmetric)[2:] for i in (1, 2)]
    r1, r2 = stop_angles(alr, d1, d2)
    back = {alr: resonance_angle(n, W)}
    angles = {} if symmetric else {_A1: r1, _A2: r2}

    def fin(e):
        e = sp.sympify(e)
        return sp.expand(e.xreplace(back)) if symmetric else e.xreplace(angles).xreplace(back)

    f = [[(fin(rhs_xi[0][k]), fin(rhs_xi[1][k])), (fin(rhs_chi[0][k]), fin(rhs_chi[1][k]))]
         for k in range(order)]
    g = [[fin(jumps[0][k]), sp.S.Zero] for k in range(order)]
    g_odd = None if symmetric else [[fin(jumps[1][k]), sp.S.Zero] for k in range(order)]
    names = tuple(p for p in ordering.small if p != P) + (r_sym,)
    prov = Provenance.of(model, method="clearance -> action-angle -> slow-phase", order=order,
                         options={"small": list(ordering.names), "n": n})
    values = {p.symbol: model.values[p.name] for p in model.parameters}
    om_lo = 1.05 * n / float(cW)
    dom = {xi_sym: (-0.05, 0.05), P: (om_lo, 3 * om_lo)}
    for sym in (d1 + d2).free_symbols:
        v0 = float(values[sym])
        dom[sym] = (v0 - 0.5 * abs(v0), v0 + 0.5 * abs(v0)) if v0 != 0 else (-0.5, 0.5)
    # not validated: periodic by construction (pairs on the two half periods) and bounded for
    # alpha_r in (0, the grazing angle) (the sampling check costs ~1 s per order and term)
    sf = StandardForm(x=(xi_sym, chi_sym), phi=phi_sym, f=f, g=g, g_odd=g_odd, eps=eps_sym,
                      domain=dom, small=names, names=("xi", "chi"), validate=False,
                      provenance=prov)
    return ClearanceForm(model=model, n=n, omega=P, omega_factor=cW, Delta=(d1 + d2) / 2, h=h,
                         standard_form=sf, small=names, order=order,
                         rhs=(tuple(exact_xi), tuple(exact_chi)),
                         jump=(_exact_jump(alpha_sym, d1, d2, R, 1, symmetric), sp.S.Zero),
                         jump_odd=(_exact_jump(alpha_sym, d1, d2, R, 2, symmetric), sp.S.Zero),
                         d1=d1, d2=d2, centre=cs, provenance=prov)


def clearance_slow_form(cf: ClearanceForm) -> SlowForm:
    """The chain's last step for :class:`~vibroimpact.transform.Transformed`: the exact system
    in x = (xi, chi) (eps = 1, alpha = alpha_r + xi), the maps to and from (t, s, s') and the
    validity checks (alpha in (0, the grazing angle): the mass reaches both stops; the static
    equilibrium inside the clearance).  With unequal stop distances the jumps alternate: the
    lower stop's at phi = 2 j pi (``jump``, ``g``), the upper stop's at (2 j + 1) pi
    (``jump_odd``, ``g_odd``)."""
    al = cf.alpha_r + xi_sym
    W = cf.omega_factor * cf.omega
    n, d1, d2, c = cf.n, cf.d1, cf.d2, cf.centre
    ph = sp.Mod(phi_sym, 2 * sp.pi)
    first = ph < sp.pi

    def pw(pair):
        return sp.Piecewise((pair[0], first), (pair[1], True))

    rhs = tuple(pw(tuple(e.xreplace({alpha_sym: al}) for e in pair)) for pair in cf.rhs)
    rhs = (rhs[0].xreplace({phi_sym: ph}), rhs[1].xreplace({phi_sym: ph}))
    jump = (cf.jump[0].xreplace({alpha_sym: al}), sp.S.Zero)
    jump_odd = None if cf.symmetric else (cf.jump_odd[0].xreplace({alpha_sym: al}), sp.S.Zero)
    sigma = sp.Piecewise((1, first), (-1, True))
    a1, a2 = stop_angles(al, d1, d2)
    # theta = alpha (kappa + 1) - alpha_lo, kappa + 1 = 2 (phi mod pi)/pi
    theta = al * 2 * (ph - sp.pi * (1 - sigma) / 2) / sp.pi - sp.Piecewise((a1, first), (a2, True))
    inverse = {"s": c + sigma * d1 * sp.sin(theta) / sp.sin(a1),
               "v": sigma * d1 * sp.cos(theta) / sp.sin(a1)}
    t_of = (n * phi_sym - chi_sym) / W

    def numbers(values):
        d = [float(sp.sympify(e).xreplace(values)) for e in (d1, d2, c)]
        Wv = float(sp.sympify(W).xreplace(values))
        return d, Wv, n * np.pi / (2 * Wv)

    def forward(values, t, s, v, phi_ref):
        (d1v, d2v, cv), Wv, alr = numbers(values)
        w = np.asarray(s, dtype=float) - cv
        v = np.asarray(v, dtype=float) + 0.0 * w
        a = np.hypot(w, v)
        al1 = np.arcsin(np.clip(d1v / a, -1.0, 1.0))
        al2 = np.arcsin(np.clip(d2v / a, -1.0, 1.0))
        alpha = 0.5 * (al1 + al2)
        up = v >= 0
        sg = np.where(up, 1.0, -1.0)
        th = np.arctan2(sg * w, sg * v)
        phi = 0.5 * np.pi * (th + np.where(up, al1, al2)) / alpha + np.where(up, 0.0, np.pi)
        if phi_ref is not None:
            phi = phi + 2 * np.pi * np.round((np.asarray(phi_ref, dtype=float) - phi)
                                             / (2 * np.pi))
        chi = n * phi - Wv * np.asarray(t, dtype=float)
        return np.array([alpha - alr, chi]), phi

    def checks(values, x):
        (d1v, d2v, cv), Wv, alr = numbers(values)
        if d1v <= 0 or d2v <= 0:
            return [f"the static equilibrium is not inside the clearance (the stops lie "
                    f"{d1v:.6g} below and {d2v:.6g} above it): no flight from stop to stop "
                    "about it"]
        msgs = []
        ag = grazing_angle(d1v, d2v)
        if d1v == d2v and Wv <= n:
            msgs.append(f"Omega = {Wv:.6g} <= n = {n}: no resonance Omega = n omega(a) (the "
                        "clearance frequency omega(a) = pi/(2 asin(Delta/a)) exceeds 1)")
        elif alr >= ag:
            wmin = n * np.pi / (2 * ag)
            msgs.append(f"Omega = {Wv:.6g} <= {wmin:.6g}: no resonance Omega = n omega(a) with "
                        f"n = {n} (the clearance frequency omega(a) = pi/(alpha_1 + alpha_2) "
                        f"exceeds {wmin / n:.6g} while the mass reaches both stops)")
        alpha = alr + np.asarray(x[0], dtype=float)
        if np.any(alpha <= 0) or np.any(alpha >= ag):
            msgs.append(f"alpha = alpha_r + xi outside (0, {ag:.4g}) (range {alpha.min():.4g}.."
                        f"{alpha.max():.4g}): the mass does not reach both stops")
        return msgs

    return SlowForm("slow-phase", (xi_sym, chi_sym), phi_sym, rhs, jump, sp.S.Zero,
                    cf.standard_form.f, cf.standard_form.g, inverse, ("explicit", t_of),
                    dict(cf.standard_form.domain), forward, checks,
                    {"omega": W, "alpha_r": cf.alpha_r, "h": cf.h,
                     "chi": sp.Eq(chi_sym, n * phi_sym - W * t_sym)},
                    jump_odd=jump_odd, g_odd=cf.standard_form.g_odd)
