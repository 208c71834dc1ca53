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
class).  The resonances
(odd n: v changes sign with the arc, so v f has only odd harmonics of phi) are found by
evaluating the averaged forcing, not assumed.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.optimize import brentq

from ..model import ImpactOscillator, forcing_frequency
from .orbits import clearance_data

__all__ = ["ClearanceSlowFlow", "clearance_resonances"]

_XG, _WG = np.polynomial.legendre.leggauss(48)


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
        self.Delta, self.R, fl = clearance_data(model)
        self.c, self.qc, self.qs = fl.c, fl.qc, fl.qs
        self.n = int(n)
        self.r = 1.0 - self.R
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

    # ------------------------------------------------------------------ the flow interface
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

    def points(self, W, lo, hi) -> list:
        """[(a, chi)] of every stationary point at Omega = W with lo < a < hi."""
        return [(float(a), self.phase(a, W)) for a in self.roots(W, lo, hi)]

    def forcing_strength(self, a=None):
        """|averaged forcing| in E_a at amplitude a (default 2 Delta)."""
        k = self._coeffs(a or 2 * self.Delta)
        return math.hypot(k[1], k[2])


def clearance_resonances(model: ImpactOscillator, *, max_index: int = 7,
                         tol: float = 1e-12) -> tuple[int, ...]:
    """Indices n (Omega ~ n omega(a)) whose averaged forcing does not vanish (odd n)."""
    out = []
    for n in range(1, max_index + 1):
        fl = ClearanceSlowFlow(model, n)
        if fl.forcing_strength() > tol * max(1.0, math.hypot(fl.qc, fl.qs)):
            out.append(n)
    return tuple(out)
