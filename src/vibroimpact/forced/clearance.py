"""Forced oscillator in a clearance |s| <= Delta (Delta = O(1)): energy-angle slow form.

Unperturbed impacting motion (beta = q = 0, R = 1) with energy a^2/2 = (s^2 + s'^2)/2, a > Delta:
arcs of ``s = a sin u`` from stop to stop, ``u in (-alpha, alpha)``, ``alpha = arcsin(Delta/a)``,
mirrored at every impact; period ``T = 4 alpha``, frequency ``omega(a) = pi/(2 alpha)`` (>= 1,
hardening).  Angle ``phi = pi (u + alpha)/(2 alpha)`` on the upward arc (0 at the lower stop) and
``pi + ...`` on the downward one, so the impacts sit at phi = j pi.  Exact in the perturbation
``s'' = -s + f``::

    a' = v f / a,     phi' = omega(a) + phi_a v f / a,
    phi_a = (pi/(2 alpha)) (-tan(u)/a + alpha'(a) (1 - (u + alpha)/alpha)),
    a+ - a- = sqrt(Delta^2 + R^2 (a-^2 - Delta^2)) - a- = -(1 - R)(a^2 - Delta^2)/a + O(eps^2).

With the slow phase chi = n phi - Omega t and phi independent (standard form 58, jumps at j pi)::

    da/dphi   = v f/(a omega) + O(eps^2)
    dchi/dphi = (n - Omega/omega(a)) + (Omega/omega^2) phi_a v f/a + O(eps^2)

The detuning n - Omega/omega(a) is O(1) away from the backbone Omega = n omega(a): the first-order
averages are those of a strongly nonlinear resonance, valid in an O(eps) band around the
backbone (which is where the stationary motions lie).  The averages over phi are computed by
Gauss-Legendre quadrature on the two arcs (the terms contain arcsin, tan: outside the symbolic
class; this is the engine's numeric path, written here for the 2-stop angle).  The resonances
(odd n: v changes sign with the arc, so v f has only odd harmonics of phi) are found by
evaluating the averaged forcing, not assumed.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import brentq

from ..errors import TransformError
from ..model import ImpactOscillator
from ._common import check_int, check_model, stationary_points
from .periodic import LinearForcedFlight

__all__ = ["ClearanceFlow", "clearance_orbits", "clearance_resonances", "ClearanceOrbit"]

_XG, _WG = np.polynomial.legendre.leggauss(48)


def _clearance_data(model: ImpactOscillator):
    if len(model.stops) != 2:
        raise TransformError(f"model {model.name!r}: the clearance form needs two stops")
    lo = next(i for i, st in enumerate(model.stops) if st.side == "lower")
    hi = next(i for i, st in enumerate(model.stops) if st.side == "upper")
    d_lo, d_hi = model.stop_position(lo), model.stop_position(hi)
    if abs(d_lo + d_hi) > 1e-12 * max(1.0, abs(d_hi)):
        raise TransformError(f"model {model.name!r}: the clearance must be symmetric about "
                             f"s = 0, stops at {d_lo:g} and {d_hi:g}")
    R = model.numeric_R(lo)
    if abs(model.numeric_R(hi) - R) > 1e-15:
        raise TransformError(f"model {model.name!r}: both stops need the same R")
    fl = LinearForcedFlight.from_model(model)
    if abs(fl.k - 1.0) > 1e-12 or abs(fl.f0) > 1e-15:
        raise TransformError(f"model {model.name!r}: the clearance form needs s'' = -s + small "
                             f"terms (unit stiffness, no static force); got k = {fl.k:g}, "
                             f"f0 = {fl.f0:g}")
    return d_hi, R, fl


class ClearanceFlow:
    """First-order averaged slow flow (a, chi) of a forced clearance oscillator, numerically.

    Duck-types the closed-form flow of the one-stop case for the continuation in
    :mod:`vibroimpact.forced.response`: ``N(a, W) = 0`` is the eliminated stationary condition
    ``Sn^2 + Cn^2 - det^2`` (sin chi = Sn/det, cos chi = Cn/det).
    """

    def __init__(self, model: ImpactOscillator, n: int):
        self.Delta, self.R, fl = _clearance_data(model)
        self.c, self.qc, self.qs = fl.c, fl.qc, fl.qs
        self.n = int(n)
        self.r = 1.0 - self.R
        from ..model import forcing_frequency

        self.Wsym = forcing_frequency(model)[0]
        self.rate_expr = None
        self.closed_form = ("(numeric) [S_n(a,Omega)^2 + C_n(a,Omega)^2 - det^2] = 0 with "
                            "averages by quadrature")
        self.backbone_text = f"{self.Wsym} = {self.n}*pi/(2*asin(Delta/a))"
        self._cache = {}

    # ------------------------------------------------------------------ averages
    def omega(self, a):
        return math.pi / (2.0 * math.asin(self.Delta / a))

    def _coeffs_vec(self, a):
        """Averages entering E_a, E_chi for an array of amplitudes: shape (m, 6)."""
        a = np.asarray(a, float).reshape(-1, 1)
        D, n = self.Delta, self.n
        al = np.arcsin(D / a)
        dal = -D / (a * np.sqrt(a * a - D * D))
        u = al * _XG
        out = np.zeros((a.shape[0], 6))
        for half in (0, 1):
            sgn = 1.0 if half == 0 else -1.0
            phi = np.pi * (u + al) / (2 * al) + half * np.pi
            v_a = sgn * np.cos(u)                              # v / a
            phia = (np.pi / (2 * al)) * (-np.tan(u) / a + dal * (1 - (u + al) / al))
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
        om = np.pi / (2.0 * np.arcsin(self.Delta / np.asarray(a, float)))
        jump = -self.r * (a * a - self.Delta ** 2) / (np.pi * a)
        A = (k[..., 0] / om + jump, k[..., 2] / om, k[..., 1] / om)
        f = W / om ** 2
        B = (self.n - W / om + f * k[..., 3], f * k[..., 5], f * k[..., 4])
        return A, B

    def set_grid(self, W_lo, W_hi, lo, hi):
        """Precompute the averages on an amplitude grid dense near the backbone (roots)."""
        g = np.geomspace(lo, hi, 400)
        xs = [self.n * math.pi / (2 * W) for W in (W_lo, W_hi)]
        bb = [self.Delta / math.sin(x) for x in xs if x < math.pi / 2]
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

    # ------------------------------------------------------------------ duck-typed API
    def N(self, a, W):
        a, W = float(a), float(W)
        if a <= self.Delta:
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

    def jacobian(self, a, chi, W):
        h = 1e-6 * a
        Ja = (self.E(a + h, chi, W) - self.E(a - h, chi, W)) / (2 * h)
        (_, a1, a2), (_, b1, b2) = self.parts(a, W)
        s, c = math.sin(chi), math.cos(chi)
        Jc = np.array([a1 * c - a2 * s, b1 * c - b2 * s])
        return np.column_stack([Ja, Jc])

    def point(self, a, W):
        Sn, Cn, _ = self._SCd(a, W)
        chi = math.atan2(Sn, Cn) if self._SCd(a, W)[2] > 0 else math.atan2(-Sn, -Cn)
        J = self.jacobian(a, chi, W)
        return chi, np.linalg.eigvals(J), float(np.linalg.det(J)), float(np.trace(J))

    def roots(self, W, lo, hi):
        lo = max(lo, self.Delta * (1 + 1e-6))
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

    def predict(self, W, lo, hi):
        """[(a, chi, stable)] of every stationary point at one Omega."""
        return stationary_points(self, W, lo, hi)

    def forcing_strength(self, a=None):
        """|averaged forcing| in E_a at amplitude a (default 2 Delta)."""
        k = self._coeffs(a or 2 * self.Delta)
        return math.hypot(k[1], k[2])


def clearance_resonances(model: ImpactOscillator, *, max_index: int = 7,
                         tol: float = 1e-12) -> tuple[int, ...]:
    """Indices n (Omega ~ n omega(a)) whose averaged forcing does not vanish (odd n)."""
    out = []
    for n in range(1, max_index + 1):
        fl = ClearanceFlow(model, n)
        if fl.forcing_strength() > tol * max(1.0, math.hypot(fl.qc, fl.qs)):
            out.append(n)
    return tuple(out)


# ---------------------------------------------------------------------------------- exact
@dataclass(frozen=True)
class ClearanceOrbit:
    """A symmetric impacting orbit: lower stop at t0, upper stop at t0 + n pi/Omega, mirrored.

    ``amplitude``: time mean of sqrt(s^2 + s'^2) over a flight (the a of the averaged theory);
    ``phase``: Omega t0 mod 2 pi (chi = -Omega t0 at phi = 0); ``multipliers`` of the full
    period map (squares of the half-map eigenvalues)."""

    t0: float
    phase: float
    v_plus: float
    amplitude: float
    multipliers: np.ndarray
    stable: bool
    admissible: bool


def clearance_orbits(model: ImpactOscillator, n: int = 1, *, samples: int = 720):
    """All symmetric period-1 orbits of index n (odd) of a forced linear clearance oscillator."""
    check_model(model)
    n = check_int("n", n, 1)
    samples = check_int("samples", samples, 2)
    if n % 2 == 0:
        raise TransformError(f"symmetric clearance orbits need an odd index n, got {n}")
    D, R, _ = _clearance_data(model)
    fl = LinearForcedFlight.from_model(model)
    Th = n * math.pi / fl.W
    Tf = 2 * math.pi / fl.W

    def V_of(t0):
        s_a, _ = fl.state(t0, -D, 0.0, t0 + Th)
        s_b, _ = fl.state(t0, -D, 1.0, t0 + Th)
        return (D - s_a) / (s_b - s_a)

    def res(t0):
        V = V_of(t0)
        _, v1 = fl.state(t0, -D, V, t0 + Th)
        return R * v1 - V

    def half_map(t0, V, guess):
        t = guess
        for _ in range(50):
            s, v = fl.state(t0, -D, V, t)
            dt = -(s - D) / v
            t += dt
            if abs(dt) < 1e-15 * max(1.0, abs(t)):
                break
        _, v = fl.state(t0, -D, V, t)
        return t - Th, R * v          # mirrored: shift back by the half period

    grid = np.linspace(0.0, Tf, samples + 1)
    r = np.array([res(t) for t in grid])
    out = []
    for i in range(samples):
        if not (np.isfinite(r[i]) and np.isfinite(r[i + 1])) or r[i] * r[i + 1] > 0:
            continue
        t0 = brentq(res, grid[i], grid[i + 1], xtol=1e-14, rtol=1e-14)
        V = V_of(t0)
        if abs(res(t0)) > 1e-8 * (1 + abs(V)):
            continue
        tt = t0 + Th * np.linspace(0, 1, 2001)[1:-1]
        s, v = fl.state(t0, -D, V, tt)
        _, v1 = fl.state(t0, -D, V, t0 + Th)
        adm = bool(V > 0 and v1 > 0 and np.all(np.abs(s) < D))
        if not adm:
            continue
        h = 1e-6 * max(1.0, V)
        J = np.zeros((2, 2))
        for j, (dt, dv) in enumerate(((h, 0.0), (0.0, h))):
            p = half_map(t0 + dt, V + dv, t0 + dt + Th)
            m = half_map(t0 - dt, V - dv, t0 - dt + Th)
            J[:, j] = [(p[0] - m[0]) / (2 * h), (p[1] - m[1]) / (2 * h)]
        mu = np.linalg.eigvals(J) ** 2
        xg, wg = np.polynomial.legendre.leggauss(160)
        tq = t0 + 0.5 * Th * (xg + 1)
        sq, vq = fl.state(t0, -D, V, tq)
        amp = float(0.5 * np.sum(wg * np.hypot(sq, vq)))
        out.append(ClearanceOrbit(float(t0), float((fl.W * t0) % (2 * math.pi)), float(V), amp,
                                  mu, bool(np.max(np.abs(mu)) < 1), adm))
    return tuple(sorted(out, key=lambda o: o.amplitude))
