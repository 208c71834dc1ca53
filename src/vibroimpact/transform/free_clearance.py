r"""The slow phase of a forced free mass in a symmetric clearance (a moving clearance).

A clearance ``|s| <= Delta`` (stops at -Delta and +Delta, one R, Delta = O(1)) with a *free*
flight perturbed by a small harmonic force::

    s'' = h(s, s', t),   h -> 0 with the small parameters,   s'+ = -R s'-  at |s| = Delta,

e.g. a free mass between stops that move together with e(t) = X cos(Omega t), written in the
coordinate relative to the stops (:meth:`~vibroimpact.model.ImpactOscillator.with_moving_stops`:
``h = -e''(t)``, X small).  The chain, derived here from the model's own h:

* clearance unfolding ``s = k Pi(z)``, ``k = 2 Delta/pi`` (Eq. 25-27):
  ``z'' = M(z) h(k Pi(z), k M(z) z', t)/k``, ``z'+ = R z'-`` at z = pi/2 + j pi;
* velocity form with z independent (Eq. 28-29): ``w = z' > 0``, ``dw/dz = z''/w``,
  ``dt/dz = 1/w``, ``w+ - w- = -(1 - R) w-``;
* slow phase ``chi = n z - Omega t`` (``Omega t = n z - chi`` in h): ``dchi/dz = n - Omega/w``.

The O(1) part ``n - Omega/w`` vanishes on the resonance ``w = w_r = Omega/n`` (one period of z,
two impacts, in n forcing periods; odd n carry the forcing at first order, M(z) having odd
harmonics only).  As for the forced clearance with a restoring force
(:mod:`~vibroimpact.transform.forced_clearance`) its zone has the width sqrt(eps): with every
small parameter p -> mu**2 p, ``R -> 1 - mu**2 (1 - R)`` and ``w = w_r + mu xi``, the system in
x = (xi, chi) is the standard form (58) with the small parameter mu::

    dxi/dz  = z''/(mu w)       = mu f1 + mu**2 f2 + ...
    dchi/dz = n - Omega/w      = mu n xi/w_r - mu**2 n xi**2/w_r**2 + ...
    xi+ - xi- = -(1 - R)(w_r + mu xi)/mu = -mu (1 - R) w_r - mu**2 (1 - R) xi   (exact)

the coefficients written in the physical parameters (evaluate with mu = 1, xi = w - w_r).  The
system is invariant under (mu, xi) -> (-mu, -xi), so w = w_r + mu xi is even in mu: an order-N
slow flow gives w to O(mu**(N+1)) at least, and to the next even power where the odd term
vanishes by that symmetry.  The f_k are piecewise polynomials in z (Pi(z) = z or pi - z) times
cos and sin of ``k (n z - chi)``: :func:`vibroimpact.average` averages them exactly.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..forms import StandardForm, chi_sym, eps_sym
from ..model import ImpactOscillator, forcing_frequency, s_sym, t_sym, v_sym
from ..results import Provenance, Result
from . import series as ser
from .ordering import model_key, ordering_of, small_key, zone_index
from .slow_variables import SlowForm, velocity
from .unfold import unfold, z_sym, zdot_sym

__all__ = ["FreeClearanceForm", "free_clearance_standard_form", "free_clearance_slow_form",
           "is_free_flight", "xi_sym", "MAX_ORDER"]

#: w = w_r + eps xi: the offset of the unfolded velocity z' from the resonance w_r = Omega/n
xi_sym = sp.Symbol("xi", real=True)
#: the highest expansion order (that of vibroimpact.averaging.MAX_ORDER)
MAX_ORDER = 6
#: the two pieces of one period z in (-pi/2, 3pi/2): (M(z), Pi(z))
_PIECES = ((sp.Integer(1), z_sym), (sp.Integer(-1), sp.pi - z_sym))


def _unperturbed(model: ImpactOscillator, small) -> sp.Expr:
    """s'' with the small parameters (not the forcing frequency) set to 0."""
    ordering = ordering_of(model, small, eps_sym)
    P, _ = forcing_frequency(model)
    return sp.expand(model.F.xreplace({p: 0 for p in ordering.small if p != P}))


def is_free_flight(model: ImpactOscillator, small=None) -> bool:
    """True when the flight of a forced two-stop model is free at O(1): s'' with the small
    parameters set to 0 depends on neither s nor s' (the chain of this module, not the
    action-angle variables of a harmonic flight)."""
    return not _unperturbed(model, small).has(s_sym, v_sym)


@dataclass(frozen=True)
class FreeClearanceForm(Result):
    """The forced free mass in a clearance in the standard form (58), resonance index ``n``.

    Attributes
    ----------
    model : ImpactOscillator
    n : int
        chi = n z - Omega t; the form is for z' near w_r = Omega/n.
    omega : sympy.Symbol
        The forcing-frequency parameter P (frequency ``c P``).
    omega_factor : sympy.Rational
        c.
    Delta : sympy.Expr
        The half clearance.
    h : sympy.Expr
        The perturbation s'' = h(s, s', t).
    standard_form : StandardForm
        In x = (xi, chi), z independent, jumps at z = -pi/2 + j pi; its eps is mu = sqrt of the
        small parameters.
    small : tuple
        The model's small parameter symbols and 1 - R.
    order : int
    rhs, jump : tuple of sympy.Expr
        The exact system in (xi, chi) (eps = 1, w = w_r + xi): dx/dz with M(z), Pi(z) written
        ``sign(cos z)``, ``asin(sin z)``, and the jump x+ - x-.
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
    status: str = field(default="ok", compare=False)
    message: str = field(default="", compare=False)
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    @property
    def w_r(self) -> sp.Expr:
        """The resonance ``w_r = Omega/n`` of the unfolded velocity z'."""
        return self.omega_factor * self.omega / self.n

    @property
    def chi_definition(self) -> str:
        return f"chi = {self.n}*z - {self.omega_factor * self.omega}*t"

    def to_dict(self) -> dict:
        return {**self._base_dict(), "n": self.n, "omega": str(self.omega_factor * self.omega),
                "slow_phase": self.chi_definition, "w_r": str(self.w_r),
                "Delta": str(self.Delta), "h": str(self.h), "order": self.order,
                "standard_form": self.standard_form.to_dict()}

    def to_frame(self):
        return self.standard_form.to_frame()

    def text(self) -> str:
        return (f"s = (2 {self.Delta}/pi) asin(sin z), z' = w_r + xi, w_r = {self.w_r},  "
                f"{self.chi_definition}\ns'' = {self.h}\n" + str(self.standard_form))


_FORMS: dict = {}


def free_clearance_standard_form(model: ImpactOscillator, n: int, *, order: int = 1,
                                 small=None) -> FreeClearanceForm:
    """Transform a forced free mass in a symmetric clearance to the standard form (58) near
    ``z' = Omega/n`` (module docstring); :func:`vibroimpact.transform.transform` with ``n``
    gives the same standard form.

    Parameters
    ----------
    model : ImpactOscillator
        Stops at -Delta and +Delta with one R, ``s'' = h(s, s', t)`` polynomial in s and s',
        harmonic in t and vanishing with the small parameters.
    n : int
        Resonance index (>= 1; odd n carry the forcing at first order).
    order : int
        Expansion order in mu = sqrt(eps) (1..MAX_ORDER).
    small : sequence of str, optional
        As in :func:`vibroimpact.transform.transform`.

    Raises
    ------
    TransformError
        Not a symmetric clearance, Delta declared small, a flight that is not free at O(1), h
        not polynomial in s, s' or not vanishing with the small parameters.
    """
    n, order = zone_index(n, order, MAX_ORDER)
    small = small_key(small)
    key = (model_key(model), n, order, small)
    if key not in _FORMS:
        _FORMS[key] = _build(model, n, order, small)
    return _FORMS[key]


def _perturbation(model, ordering, P):
    """h = F, checked: free at O(1) and polynomial in s, s' with coefficients polynomial in
    the small parameters (so that the scaled series terminate)."""
    h = sp.expand(model.F)
    h0 = sp.expand(h.xreplace({p: 0 for p in ordering.small if p != P}))
    if h0 != 0:
        what = ("has a restoring or damping force " if h0.has(s_sym, v_sym) else
                "has an O(1) force ")
        raise TransformError(
            f"model {model.name!r}: with the small parameters {list(ordering.names)} set to 0 "
            f"the flight s'' = {h0} {what}(not a free flight); the velocity form of a free mass "
            "in a clearance needs s'' small: declare the forcing amplitude small (for a "
            "restoring force s'' = -s + ... the chain is the action-angle one)")
    try:
        poly = sp.Poly(h, s_sym, v_sym)
    except sp.PolynomialError:
        raise TransformError(f"model {model.name!r}: the flight s'' = {h} is not polynomial in "
                             "s and s'") from None
    return h, poly


def _build(model, n, order, small):
    P, c = forcing_frequency(model)
    ordering = ordering_of(model, small, eps_sym)
    u = unfold(model, "clearance")   # a symmetric clearance (transform centres one first)
    if u.rho_lower is not None:
        raise TransformError(f"model {model.name!r}: the free mass in a clearance needs the same "
                             "restitution at both stops")
    D, R = u.half_width, u.R
    if D.free_symbols & set(ordering.small):
        raise TransformError(f"model {model.name!r}: the half clearance {D} is declared small; "
                             "the free mass in a clearance needs Delta = O(1)")
    h, poly = _perturbation(model, ordering, P)
    k = u.scale
    W = c * P
    wr = W / n
    mu = eps_sym
    N = order + 1                                # z'' = O(mu**2) is divided by mu
    scaled = {p: mu**2 * p for p in ordering.small if p != P}
    on_phase = {t_sym: (n * z_sym - chi_sym) / W}
    w = [wr, xi_sym] + [sp.S.Zero] * (N - 1)     # w = w_r + mu xi
    inv_w = ser.inverse(w)
    small_names = tuple(p for p in ordering.small if p != P) + (1 - R,)
    rhs_xi = []
    for sigma, Pi in _PIECES:
        s_ser = [k * Pi] + [sp.S.Zero] * N
        v_ser = ser.scale(w, k * sigma)
        hs = [sp.S.Zero] * (N + 1)
        for (i, j), coef in poly.terms():
            cexp = sp.expand(coef.xreplace(on_phase).xreplace(scaled))
            if not cexp.is_polynomial(mu):
                raise TransformError(f"model {model.name!r}: the coefficient {coef} of s'' is not "
                                     f"polynomial in the small parameters {list(ordering.names)}")
            cs = ser.coeffs(cexp, mu, N)
            hs = ser.add(hs, ser.mul(cs, ser.mul(ser.power(s_ser, i), ser.power(v_ser, j))))
        if sp.expand(hs[0]) != 0 or sp.expand(hs[1]) != 0:
            raise TransformError(f"model {model.name!r}: the perturbation {h} is not O(eps) with "
                                 f"the small parameters {list(ordering.names)}")
        rx = ser.mul(ser.scale(hs, sigma / k), inv_w)          # z''/w
        rhs_xi.append([sp.expand(e) for e in rx[2:]])          # /mu: drop one power
    rc = ser.scale(inv_w, -W)
    rc[0] += n
    if sp.simplify(rc[0]) != 0:
        raise TransformError("the slow phase chi did not come out O(eps)")
    R1 = 1 - R
    jump_k = [-R1 * wr, -R1 * xi_sym] + [sp.S.Zero] * N
    f = []
    for m in range(order):
        fx = (rhs_xi[0][m], rhs_xi[1][m])
        if sp.expand(fx[0] - fx[1]) == 0:
            fx = fx[0]
        f.append([fx, sp.expand(rc[m + 1])])
    g = [[jump_k[m], sp.S.Zero] for m in range(order)]
    prov = Provenance.of(model, method="clearance -> velocity -> slow-phase", order=order,
                         options={"small": list(ordering.names), "n": n})
    # a domain free of the parameter values: one form per model structure
    dom = {xi_sym: (-0.05, 0.05), **{sym: (0.01, 100.0) for sym in (P, *D.free_symbols)}}
    sf = StandardForm(x=(xi_sym, chi_sym), phi=z_sym, f=f, g=g, eps=eps_sym, domain=dom,
                      small=small_names, names=("xi", "chi"), jump_phase=-sp.pi / 2,
                      provenance=prov)
    # the exact system in (xi, chi): dxi/dz = z''/w, dchi/dz = n - Omega/w, w = w_r + xi
    wx = wr + xi_sym
    zdd = u.display(u.Z).xreplace({zdot_sym: wx}).xreplace(on_phase)
    rhs = (sp.expand(zdd) / wx, n - W / wx)
    jump = (-R1 * wx, sp.S.Zero)
    return FreeClearanceForm(model=model, n=n, omega=P, omega_factor=c, Delta=D, h=h,
                             standard_form=sf, small=small_names, order=order, rhs=rhs,
                             jump=jump, provenance=prov)


def free_clearance_slow_form(ff: FreeClearanceForm, small=None) -> SlowForm:
    """The chain's last step for :class:`~vibroimpact.transform.Transformed`: the exact system in
    x = (xi, chi), the maps to and from (t, s, s') (those of the velocity form, Eq. 28-29, with
    xi = z' - w_r and chi = n z - Omega t) and the validity checks (z' > 0; z' in the resonance
    zone, |xi| < w_r/4)."""
    key = (id(ff), None if small is None else tuple([small] if isinstance(small, str)
                                                     else small))
    if key not in _SLOW:
        _SLOW[key] = (ff, _slow_form(ff, small))
    return _SLOW[key][1]


_SLOW: dict = {}


def _slow_form(ff: FreeClearanceForm, small) -> SlowForm:
    model = ff.model
    u = unfold(model, "clearance")
    vel = velocity(u, ordering_of(model, small, eps_sym), 1, model)
    n, W, wr = ff.n, ff.omega_factor * ff.omega, ff.w_r
    k = u.scale
    inverse = {"s": k * sp.asin(sp.sin(z_sym)),
               "v": k * sp.sign(sp.cos(z_sym)) * (wr + xi_sym)}
    t_of = (n * z_sym - chi_sym) / W

    def numbers(values):
        Wv = float(sp.sympify(W).xreplace(values))
        return Wv, Wv / n

    def forward(values, t, s, v, phi_ref):
        (wv,), z0 = vel.forward(values, t, s, v, phi_ref)
        Wv, wrv = numbers(values)
        return np.array([wv - wrv, n * z0 - Wv * np.asarray(t, dtype=float)]), z0

    def checks(values, x):
        Wv, wrv = numbers(values)
        xi = np.asarray(x[0], dtype=float)
        msgs = list(vel.checks(values, np.atleast_2d(wrv + xi)))
        if np.any(np.abs(xi) > wrv / 4):
            msgs.append(f"z' = w_r + xi = {wrv + xi.flat[np.argmax(np.abs(xi))]:.4g} is not near "
                        f"the resonance w_r = Omega/n = {wrv:.4g} (|xi| > w_r/4): the slow phase "
                        f"chi = {n} z - Omega t is not slow there")
        return msgs

    return SlowForm("slow-phase", (xi_sym, chi_sym), z_sym, ff.rhs, ff.jump, -sp.pi / 2,
                    ff.standard_form.f, ff.standard_form.g, inverse, ("explicit", t_of),
                    dict(ff.standard_form.domain), forward, checks,
                    {"omega": W, "w_r": wr, "h": ff.h,
                     "chi": sp.Eq(chi_sym, n * z_sym - W * t_sym)})
