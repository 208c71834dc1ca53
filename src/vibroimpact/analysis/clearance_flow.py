"""Forced oscillator in a clearance (stop distances O(1)): energy-angle slow form.

The flight ``s'' = -(s - c) + f`` about its static equilibrium c (the mean force of the gear
rattle), stops at ``w = s - c = -d1`` and ``+d2`` (d1 = d2 = Delta for a symmetric clearance
with c = 0).  Unperturbed impacting motion (f = 0, R = 1) with energy a^2/2 = (w^2 + s'^2)/2,
a > max(d1, d2): arcs of ``w = a sin u`` from stop to stop, ``u in (-alpha_1, alpha_2)``,
``sin alpha_i = d_i/a``; with elastic impacts the return leg is the mirror image (w -> -w,
u in (-alpha_2, alpha_1)), so each leg lasts ``2 alpha = alpha_1 + alpha_2`` and the frequency is
``omega(a) = pi/(2 alpha)`` (hardening).  Angle ``phi = pi (u + alpha_1)/(2 alpha)`` on the
upward arc (0 at the lower stop) and ``pi + pi (u + alpha_2)/(2 alpha)`` on the downward one, so
the impacts sit at phi = j pi, the lower stop at even j.  Exact in the perturbation::

    a' = v f / a,     phi' = omega(a) + phi_a v f / a,
    phi_a = (pi/(2 alpha)) (-tan(u)/a + alpha_lo'(a) - (u + alpha_lo) alpha'(a)/alpha),
    a+ - a- = sqrt(d_i^2 + R^2 (a-^2 - d_i^2)) - a- = -(1 - R)(a^2 - d_i^2)/a + O(eps^2)

(alpha_lo = alpha_1 on the upward arc, alpha_2 on the downward one; the jumps alternate between
the stops i = 1, 2).  With the slow phase chi = n phi - Omega t and phi independent (standard
form 58)::

    da/dphi   = v f/(a omega) + O(eps^2)
    dchi/dphi = (n - Omega/omega(a)) + (Omega/omega^2) phi_a v f/a + O(eps^2)

The detuning n - Omega/omega(a) is O(1) away from the backbone Omega = n omega(a): the first-order
averages are those of a strongly nonlinear resonance, valid in an O(eps) band around the
backbone (which is where the stationary motions lie).  The averages over phi are computed by
Gauss-Legendre quadrature on the two arcs (the terms contain arcsin, tan: outside the symbolic
class).  The resonances (odd n for a symmetric clearance: v changes sign with the arc, so v f
has only odd harmonics of phi; any n once d1 != d2) are found by evaluating the averaged
forcing, not assumed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from ..averaging.core import average
from ..errors import ResponseError, TransformError
from ..forms import A_sym
from ..model import ImpactOscillator, forcing_frequency
from ..transform.chain import transform
from ..transform.forced_clearance import grazing_angle, r_sym
from .forced_flow import continued_points
from .newton import jacobian_fd, newton
from .orbits import LinearForcedFlight

__all__ = ["ClearanceGeometry", "clearance_geometry", "ClearanceSlowFlow", "ClearanceSlowFlowN",
           "clearance_resonances", "clearance_index", "clearance_flows"]

_XG, _WG = np.polynomial.legendre.leggauss(48)


@dataclass(frozen=True)
class ClearanceGeometry:
    """A forced linear clearance about its static equilibrium ``s = centre``: the stop
    distances ``d1`` (lower) and ``d2`` (upper), one restitution ``R`` and the flight."""

    d1: float
    d2: float
    centre: float
    R: float
    flight: LinearForcedFlight

    @property
    def symmetric(self) -> bool:
        return self.d1 == self.d2

    @property
    def a_min(self) -> float:
        """The amplitude that grazes the farther stop."""
        return max(self.d1, self.d2)

    @property
    def alpha_max(self) -> float:
        """The mean arc angle at grazing (pi/2 for a symmetric clearance)."""
        return grazing_angle(self.d1, self.d2)

    def omega_min(self, n: int) -> float:
        """The lowest Omega = n omega(a) of an orbit that reaches both stops."""
        return n * math.pi / (2 * self.alpha_max)

    def alpha(self, a):
        """The mean arc angle (asin(d1/a) + asin(d2/a))/2."""
        return 0.5 * (np.arcsin(self.d1 / a) + np.arcsin(self.d2 / a))

    def amplitude(self, alpha):
        """a of the mean angle alpha: a = d1/sin(alpha + atan(k tan alpha)),
        k = (d1 - d2)/(d1 + d2) (:func:`vibroimpact.transform.forced_clearance.stop_angles`)."""
        k = (self.d1 - self.d2) / (self.d1 + self.d2)
        return self.d1 / np.sin(alpha + np.arctan(k * np.tan(alpha)))


def clearance_geometry(model: ImpactOscillator) -> ClearanceGeometry:
    """The :class:`ClearanceGeometry` of a forced linear clearance ``s'' + c s' + s = f0 +
    q(t)`` with the static equilibrium f0 inside the clearance, or a one-line error."""
    if len(model.stops) != 2 or sorted(st.side for st in model.stops) != ["lower", "upper"]:
        raise TransformError(f"model {model.name!r}: the clearance form needs a lower and an "
                             "upper stop")
    lo = next(i for i, st in enumerate(model.stops) if st.side == "lower")
    hi = next(i for i, st in enumerate(model.stops) if st.side == "upper")
    R = model.numeric_R(lo)
    if abs(model.numeric_R(hi) - R) > 1e-15:
        raise TransformError(f"model {model.name!r}: both stops need the same R")
    fl = LinearForcedFlight.from_model(model)
    if abs(fl.k - 1.0) > 1e-12:
        raise TransformError(f"model {model.name!r}: the clearance form needs s'' = -(s - c) + "
                             f"small terms (unit stiffness); got k = {fl.k:g}")
    c = fl.f0 / fl.k
    d_lo, d_hi = model.stop_position(lo), model.stop_position(hi)
    d1, d2 = c - d_lo, d_hi - c
    if not (d1 > 0 and d2 > 0):
        raise ResponseError(f"model {model.name!r}: the static equilibrium is not inside the "
                            f"clearance (the stops lie {d1:g} below and {d2:g} above it: the "
                            "mean force pushes the mass onto a stop); no flight from stop to "
                            "stop about it")
    if abs(d1 - d2) <= 1e-12 * max(d1, d2):
        d2 = d1
    return ClearanceGeometry(float(d1), float(d2), float(c), float(R), fl)


class ClearanceSlowFlow:
    """First-order averaged slow flow (a, chi) of a forced clearance oscillator, numerically.

    The same interface as the closed-form flow of the one stop
    (:class:`vibroimpact.analysis.forced_flow.ForcedSlowFlow`): ``N(a, W) = 0`` is the
    eliminated stationary condition ``Sn^2 + Cn^2 - det^2`` (sin chi = Sn/det,
    cos chi = Cn/det), ``points``, ``phase`` and ``jacobian`` give the stationary points.
    """

    order = 1

    def __init__(self, model: ImpactOscillator, n: int):
        self.model = model
        self.geometry = geo = clearance_geometry(model)
        fl = geo.flight
        self.d1, self.d2, self.R = geo.d1, geo.d2, geo.R
        self.Delta = 0.5 * (geo.d1 + geo.d2)          # the half clearance
        self.a_min = geo.a_min
        self.c, self.qc, self.qs = fl.c, fl.qc, fl.qs
        self.n = int(n)
        self.r = 1.0 - self.R
        self.Wsym = forcing_frequency(model)[0]
        self.rate_expr = None
        self.closed_form = ("(numeric) [S_n(a,Omega)^2 + C_n(a,Omega)^2 - det^2] = 0 with "
                            "averages by quadrature")
        self.backbone_text = (f"{self.Wsym} = {self.n}*pi/(2*asin(Delta/a))" if geo.symmetric
                              else f"{self.Wsym} = {self.n}*pi/(asin(d1/a) + asin(d2/a))")
        self._cache = {}

    # ------------------------------------------------------------------ averages
    def omega(self, a):
        return math.pi / (2.0 * float(self.geometry.alpha(a)))

    def _coeffs_vec(self, a):
        """Averages entering E_a, E_chi for an array of amplitudes: shape (m, 6)."""
        a = np.asarray(a, float).reshape(-1, 1)
        n = self.n
        al1, al2 = np.arcsin(self.d1 / a), np.arcsin(self.d2 / a)
        al = 0.5 * (al1 + al2)
        dal1 = -self.d1 / (a * np.sqrt(a * a - self.d1 ** 2))
        dal2 = -self.d2 / (a * np.sqrt(a * a - self.d2 ** 2))
        dal = 0.5 * (dal1 + dal2)
        out = np.zeros((a.shape[0], 6))
        for half, (a_lo, a_hi, d_lo) in enumerate(((al1, al2, dal1), (al2, al1, dal2))):
            sgn = 1.0 if half == 0 else -1.0
            u = 0.5 * (a_hi - a_lo) + al * _XG             # u in (-alpha_lo, alpha_hi)
            phi = np.pi * (u + a_lo) / (2 * al) + half * np.pi
            v_a = sgn * np.cos(u)                              # v / a
            phia = (np.pi / (2 * al)) * (-np.tan(u) / a + d_lo - (u + a_lo) * dal / al)
            Pc = self.qc * np.cos(n * phi) + self.qs * np.sin(n * phi)
            Ps = self.qc * np.sin(n * phi) - self.qs * np.cos(n * phi)
            damp = -self.c * a * v_a
            for j, g in enumerate((v_a * damp, v_a * Pc, v_a * Ps,
                                   phia * v_a * damp, phia * v_a * Pc, phia * v_a * Ps)):
                out[:, j] += 0.25 * (g @ _WG)
        return out

    def _coeffs(self, a):
        key = float(a)
        if key not in self._cache:
            if len(self._cache) > 20000:
                self._cache.clear()
            self._cache[key] = self._coeffs_vec([key])[0]
        return self._cache[key]

    def parts(self, a, W, k=None):
        """(a0, a_sin, a_cos), (b0, b_sin, b_cos): E = x0 + x_sin sin chi + x_cos cos chi."""
        if k is None:
            k = self._coeffs(a)
        k = np.asarray(k)
        a = np.asarray(a, float)
        om = np.pi / (2.0 * self.geometry.alpha(a))
        # the two stops' jumps -(1 - R)(a^2 - d_i^2)/a over the period 2 pi
        jump = -self.r * (2 * a * a - self.d1 ** 2 - self.d2 ** 2) / (2 * np.pi * a)
        A = (k[..., 0] / om + jump, k[..., 2] / om, k[..., 1] / om)
        f = W / om ** 2
        B = (self.n - W / om + f * k[..., 3], f * k[..., 5], f * k[..., 4])
        return A, B

    def set_grid(self, W_lo, W_hi, lo, hi):
        """Precompute the averages on an amplitude grid dense near the backbone (roots)."""
        g = np.geomspace(lo, hi, 400)
        xs = [self.n * math.pi / (2 * W) for W in (W_lo, W_hi)]
        bb = [float(self.geometry.amplitude(x)) for x in xs if x < self.geometry.alpha_max]
        if bb:
            g = np.union1d(g, np.linspace(0.8 * min(bb), 1.25 * max(bb), 6000))
        g = g[(g >= lo) & (g <= hi)]
        self._grid = (lo, hi, g, self._coeffs_vec(g))

    def E(self, a, chi, W):
        (a0, a1, a2), (b0, b1, b2) = self.parts(a, W)
        s, c = math.sin(chi), math.cos(chi)
        return np.array([a0 + a1 * s + a2 * c, b0 + b1 * s + b2 * c])

    def _SCd(self, a, W):
        (a0, a1, a2), (b0, b1, b2) = self.parts(a, W)
        det = a1 * b2 - a2 * b1
        return (-a0 * b2 + a2 * b0), (-a1 * b0 + a0 * b1), det

    # ------------------------------------------------------------------ the flow interface
    def N(self, a, W):
        a, W = float(a), float(W)
        if a <= self.a_min:
            return math.nan
        Sn, Cn, det = self._SCd(a, W)
        return Sn * Sn + Cn * Cn - det * det

    def _d(self, f, a, W, which):
        h = 1e-6 * (abs(a) if which == "a" else abs(W))
        if which == "a":
            return (f(a + h, W) - f(a - h, W)) / (2 * h)
        return (f(a, W + h) - f(a, W - h)) / (2 * h)

    def NA(self, a, W):
        return self._d(self.N, a, W, "a")

    def NW(self, a, W):
        return self._d(self.N, a, W, "W")

    def NAA(self, a, W):
        return self._d(self.NA, a, W, "a")

    def NAW(self, a, W):
        return self._d(self.NA, a, W, "W")

    def NWW(self, a, W):
        return self._d(self.NW, a, W, "W")

    def S(self, a, W):
        Sn, _, det = self._SCd(a, W)
        return Sn / det

    def C(self, a, W):
        _, Cn, det = self._SCd(a, W)
        return Cn / det

    def jacobian(self, a, chi, W) -> np.ndarray:
        """d(E_a, E_chi)/d(a, chi): the a-column by central differences."""
        h = 1e-6 * a
        Ja = (self.E(a + h, chi, W) - self.E(a - h, chi, W)) / (2 * h)
        (_, a1, a2), (_, b1, b2) = self.parts(a, W)
        s, c = math.sin(chi), math.cos(chi)
        Jc = np.array([a1 * c - a2 * s, b1 * c - b2 * s])
        return np.column_stack([Ja, Jc])

    def phase(self, a, W) -> float:
        """chi of the stationary point with amplitude a (on N(a, W) = 0)."""
        Sn, Cn, det = self._SCd(a, W)
        return math.atan2(Sn, Cn) if det > 0 else math.atan2(-Sn, -Cn)

    def roots(self, W, lo, hi):
        lo = max(lo, self.a_min * (1 + 1e-6))
        if not lo < hi:
            return np.array([])
        grid = getattr(self, "_grid", None)
        if grid is None or grid[0] > lo or grid[1] < hi:
            self.set_grid(W, W, lo, hi)
            grid = self._grid
        _, _, g, K = grid
        sel = (g >= lo) & (g <= hi)
        g, K = g[sel], K[sel]
        (a0, a1, a2), (b0, b1, b2) = self.parts(g, W, K)
        det = a1 * b2 - a2 * b1
        Sn, Cn = -a0 * b2 + a2 * b0, -a1 * b0 + a0 * b1
        v = Sn * Sn + Cn * Cn - det * det
        out = []
        for i in np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]:
            out.append(brentq(lambda a: self.N(a, W), g[i], g[i + 1], xtol=1e-14))
        return np.array(out)

    def points(self, W, lo, hi) -> list:
        """[(a, chi)] of every stationary point at Omega = W with lo < a < hi."""
        return [(float(a), self.phase(a, W)) for a in self.roots(W, lo, hi)]

    def forcing_strength(self, a=None):
        """|averaged forcing| in E_a at amplitude a (default twice the larger stop distance)."""
        k = self._coeffs(a or 2 * self.a_min)
        return math.hypot(k[1], k[2])


class ClearanceSlowFlowN:
    """Slow flow of order N of a forced clearance, Omega free: the chain's standard form.

    The transformation ``transform(model, n=n, order=N)`` (chain clearance -> action-angle ->
    slow phase, :mod:`vibroimpact.transform.forced_clearance`) averaged to order N by the
    quadrature path of :func:`vibroimpact.average` (alternating jumps off-centre).  Its state
    is ``(xi, chi)`` with the mean arc angle ``alpha = alpha_r(Omega) + xi``; here it speaks in
    the amplitude ``a`` of :class:`ClearanceSlowFlow`, ``a = Delta/sin(alpha)`` (symmetric) or
    :meth:`ClearanceGeometry.amplitude` (the interface of
    :class:`vibroimpact.analysis.forced_flow.ForcedSlowFlowN`): ``H(a, chi, W)`` are the
    averaged rates of (xi, chi), zero at the same points; ``jacobian`` is d(a', chi')/d(a, chi)
    (the similar matrix: the same eigenvalues).  Its small parameter is sqrt of the model's
    (the resonance zone), and its stationary amplitudes converge as eps**((N+1)/2).
    """

    def __init__(self, model: ImpactOscillator, n: int, order: int, first: ClearanceSlowFlow):
        self.model, self.n, self.order, self.first = model, int(n), int(order), first
        self.tr = transform(model, n=self.n, order=self.order)
        self.averaged = average(self.tr.standard_form, self.order, method="numeric")
        self.Delta = first.Delta
        self.Wsym = first.Wsym
        self._f = self.averaged.lambdify()
        names = [p.name for p in self.averaged.parameters]
        vals = {k: float(v) for k, v in model.values.items()}
        vals[str(r_sym)] = 1.0 - first.R
        self._params = [vals[k] for k in names]
        self._iW = names.index(self.Wsym.name)
        self.E = tuple(sp.Add(*[row[i] for row in self.averaged.E]) for i in range(2))
        self.rate_expr = None
        self.closed_form = "(numeric) E(xi, chi; Omega) = 0 by quadrature"
        self.backbone_text = first.backbone_text
        self.geometry = geo = first.geometry
        self.backbone_sol = [self.n * sp.pi / (sp.asin(sp.Float(geo.d1) / A_sym)
                                               + sp.asin(sp.Float(geo.d2) / A_sym))]

    def _p(self, W):
        p = list(self._params)
        p[self._iW] = float(W)
        return p

    def alpha_r(self, W) -> float:
        return self.n * math.pi / (2.0 * W)

    def xi(self, a, W) -> float:
        if self.geometry.symmetric:
            return math.asin(min(self.Delta / a, 1.0)) - self.alpha_r(W)
        return float(self.geometry.alpha(max(a, self.geometry.a_min))) - self.alpha_r(W)

    def amplitude(self, xi, W) -> float:
        if self.geometry.symmetric:
            return self.Delta / math.sin(self.alpha_r(W) + xi)
        return float(self.geometry.amplitude(self.alpha_r(W) + xi))

    def rates(self, xi, chi, W) -> np.ndarray:
        """The averaged (dxi/dphi, dchi/dphi) at eps = 1."""
        return np.asarray(self._f(0.0, np.array([xi, chi], float), 1.0, *self._p(W)), float)

    def H(self, a, chi, W):
        return self.rates(self.xi(a, W), chi, W)

    def jac(self, a, chi, W) -> np.ndarray:
        """d(H_xi, H_chi)/d(a, chi, Omega) by central differences: 2 x 3."""
        return jacobian_fd(lambda y: self.H(y[0], y[1], y[2]), np.array([a, chi, W], float))

    def jacobian(self, a, chi, W) -> np.ndarray:
        """d(a', chi')/d(a, chi): T J T^-1 with J = d(xi', chi')/d(xi, chi), T = diag(da/dxi, 1)."""
        xi = self.xi(a, W)
        J = jacobian_fd(lambda y: self.rates(y[0], y[1], W), np.array([xi, chi], float))
        al = self.alpha_r(W) + xi
        if self.geometry.symmetric:
            dadxi = -self.Delta * math.cos(al) / math.sin(al) ** 2
        else:   # d alpha/da = -(tan alpha_1 + tan alpha_2)/(2 a)
            t1, t2 = (d / math.sqrt(a * a - d * d) for d in (self.geometry.d1, self.geometry.d2))
            dadxi = -2 * a / (t1 + t2)
        T = np.diag([dadxi, 1.0])
        return T @ J @ np.linalg.inv(T)

    def correct(self, a, chi, W):
        """The stationary point (a, chi) at Omega = W by Newton in (xi, chi), or None."""
        y, ok = newton(lambda y: self.rates(y[0], y[1], W), np.array([self.xi(a, W), chi]))
        al = self.alpha_r(W) + y[0]
        if not ok or not 0.0 < al < self.geometry.alpha_max:
            return None
        return self.amplitude(y[0], W), float(y[1])

    def observables(self, a, chi, W, stop: str = "upper") -> tuple[float, float]:
        """``(impact speed |s'-|, half clearance Delta)``: with the near-identity part at the
        impact, ``|s'-| = Delta cot(alpha(pi-))`` (symmetric), else the speed at the upper stop
        (``stop="upper"``, just before phi = pi) or at the lower one (``"lower"``, 2 pi-),
        ``sqrt(a^2 - d_i^2)`` with a the amplitude of alpha there."""
        x1 = np.array([self.xi(a, W), chi])
        names = [p.name for p in self.averaged.parameters]
        sym = self.geometry.symmetric
        x = self.averaged.to_x(x1, (2 if stop == "lower" and not sym else 1) * math.pi - 1e-9,
                               params=dict(zip(names, self._p(W), strict=True)))
        al = self.alpha_r(W) + float(x[0])
        if sym:
            return self.Delta / math.tan(al), self.Delta
        d = self.geometry.d1 if stop == "lower" else self.geometry.d2
        a_imp = float(self.geometry.amplitude(al))
        return math.sqrt(max(a_imp * a_imp - d * d, 0.0)), self.Delta

    def points(self, W, lo, hi) -> list:
        """[(a, chi)] of every stationary point at Omega = W with lo < a < hi, continued from
        the first-order ones (sorted by a)."""
        return continued_points(self, W, lo, hi)


def clearance_resonances(model: ImpactOscillator, *, max_index: int = 7,
                         tol: float = 1e-12) -> tuple[int, ...]:
    """Indices n (Omega ~ n omega(a)) whose averaged forcing does not vanish (odd n for a
    symmetric clearance)."""
    out = []
    for n in range(1, max_index + 1):
        fl = ClearanceSlowFlow(model, n)
        if fl.forcing_strength() > tol * max(1.0, math.hypot(fl.qc, fl.qs)):
            out.append(n)
    return tuple(out)


def clearance_index(model: ImpactOscillator, n: int | None, max_index: int = 7):
    """``(n, found, reason)``: the resonance index (``n``, or the first of the indices
    ``found`` whose averaged forcing does not vanish), and why it cannot be used (``reason``,
    empty when it can)."""
    found = clearance_resonances(model, max_index=max_index)
    if not found:
        return (1 if n is None else n), found, (
            f"model {model.name!r}: the averaged forcing of the clearance vanishes at every "
            f"n <= {max_index} (no harmonic forcing, e.g. q = 0?): no resonance to average at")
    n = found[0] if n is None else n
    if n not in found:
        which = "odd n only" if clearance_geometry(model).symmetric else "only"
        return n, found, (f"n = {n} is not a first-order resonance of {model.name!r} ({which}: "
                          f"{list(found)})")
    return n, found, ""


def clearance_flows(model: ImpactOscillator, n: int | None, order: int, W: float):
    """``(first, flow, impact, flags)`` for the stationary points of a forced clearance at
    Omega = W: the first-order flow, the flow of ``order``, ``impact(a, chi)`` (|s'-| at the
    order of the flow: ``(upper stop, lower stop)``, the second None when they are the same)
    and ``flags(a)`` ("near-grazing" when |s'| at the stop < a/4)."""
    n, _, reason = clearance_index(model, n)
    if reason:
        raise ResponseError(reason)
    first = ClearanceSlowFlow(model, n)
    geo = first.geometry
    d1, dmax = geo.d1, geo.a_min
    if order == 1:
        flow = first

        def impact(a, chi):
            # a^2 = w^2 + s'^2 at each stop, w = d2 (upper) and -d1 (lower)
            up = math.sqrt(max(a * a - geo.d2 * geo.d2, 0.0))
            return up, (None if geo.symmetric else math.sqrt(max(a * a - d1 * d1, 0.0)))
    else:
        wmin = geo.omega_min(n)
        if W <= wmin:
            raise ResponseError(
                f"Omega = {W:g} <= n = {n}: the resonance Omega = n omega(a) of the clearance "
                "needs Omega > n (omega(a) = pi/(2 asin(Delta/a)) > 1); the order-N slow flow "
                "lives in its resonance zone" if geo.symmetric else
                f"Omega = {W:g} <= {wmin:.6g}: the resonance Omega = n omega(a) (n = {n}) of "
                "an orbit reaching both stops needs Omega > n pi/(2 alpha_g) (alpha_g = "
                "(pi/2 + asin(min(d1, d2)/max(d1, d2)))/2, the grazing arc); the order-N slow "
                "flow lives in its resonance zone")
        flow = ClearanceSlowFlowN(model, n, order, first)

        def impact(a, chi):
            return (flow.observables(a, chi, W)[0],
                    None if geo.symmetric else flow.observables(a, chi, W, "lower")[0])

    def flags(a):
        # the farther stop grazed: |s'| there small against a
        return "near-grazing" if math.sqrt(max(a * a - dmax * dmax, 0.0)) / a < 0.25 else ""

    return first, flow, impact, flags
