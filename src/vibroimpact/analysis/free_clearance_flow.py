"""Stationary motions of a forced free mass in a clearance (a moving clearance), averaged.

The slow flow of order N is the average (:func:`vibroimpact.average`, exact) of the chain
clearance -> velocity -> slow phase (:mod:`vibroimpact.transform.free_clearance`): the state
``(xi, chi)`` with the unfolded velocity ``z' = w_r + xi``, ``w_r = Omega/n``, and the slow
phase ``chi = n z - Omega t`` (z = pi/2 at the upper stop).  At first order, for the stops
moving with e(t) = X cos(Omega t) (``s'' = X Omega**2 cos(Omega t)``, n = 1)::

    dxi/dz  = Omega (X cos(chi)/Delta - (1 - R)/pi),      dchi/dz = xi/Omega,

so the stationary bouncing has ``z' = Omega`` (the relative speed 2 Delta Omega/pi: one
crossing of the clearance per half forcing period) and ``cos chi = (1 - R) Delta/(pi X)``: it
exists for ``X >= (1 - R) Delta/pi``.  Its stability is decided at second order (the first-order
Jacobian has a zero trace): the root with sin chi > 0 is stable (for stops moving with
X cos(Omega t - phi_s): sin(chi + phi_s) > 0).

:class:`FreeClearanceSlowFlow` speaks the interface of the other forced slow flows
(:class:`vibroimpact.analysis.clearance_flow.ClearanceSlowFlowN`): ``points``, ``jacobian``
(similar to the one in (xi, chi): the same eigenvalues), ``observables``, in the amplitude
``a = k z'``, the relative speed of the flight (k = 2 Delta/pi).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from ..averaging.core import average
from ..errors import ResponseError
from ..forms import chi_sym, safe_lambdify
from ..model import ImpactOscillator, forcing_frequency
from ..transform.chain import transform
from ..transform.free_clearance import xi_sym
from ..transform.unfold import unfold
from .newton import jacobian_fd, newton

__all__ = ["FreeClearanceSlowFlow", "free_clearance_index", "free_clearance_flows"]

#: the grid of chi on which the first-order stationary phases are bracketed
_CHI_GRID = np.linspace(0.0, 2 * np.pi, 721)


class FreeClearanceSlowFlow:
    """Averaged slow flow of order N in (xi, chi) of a forced free mass in a clearance.

    Parameters
    ----------
    model : ImpactOscillator
        A forced free flight in a symmetric clearance (the chain of
        :mod:`vibroimpact.transform.free_clearance`).
    n : int
        Resonance index: z' near Omega/n.
    order : int
        1..3 (the averaging is exact; higher orders work but cost more).

    Attributes
    ----------
    transformed : Transformed
    averaged : SlowFlow
    first : FreeClearanceSlowFlow
        The first-order flow (itself at order 1), whose points the order-N ones continue.
    """

    def __init__(self, model: ImpactOscillator, n: int, order: int = 1):
        self.model, self.n, self.order = model, int(n), int(order)
        self.transformed = transform(model, n=self.n, order=self.order)
        self.averaged = average(self.transformed.standard_form, self.order)
        self.first = self if self.order == 1 else FreeClearanceSlowFlow(model, n, 1)
        D = unfold(model, "clearance").half_width
        vals = {p.symbol: model.values[p.name] for p in model.parameters}
        self.Delta = float(D.xreplace(vals))
        self.k = 2.0 * self.Delta / math.pi
        P, c = forcing_frequency(model)
        self.Wsym, self.c = P, float(c)
        names = [p.name for p in self.averaged.parameters]
        self._params = [float(model.values[k]) for k in names]
        self._iW = names.index(P.name) if P.name in names else None
        self._f = self.averaged.lambdify()
        self._J = None if self.averaged.numeric else self.averaged.memo("jacobian", self._jac)

    def _jac(self):
        """The Jacobian d(E_xi, E_chi)/d(xi, chi) at eps = 1, compiled (once per slow flow)."""
        sl = self.averaged
        rhs = [e.xreplace({sl.eps: 1}) for e in sl.rhs]
        return safe_lambdify((*sl.x, *sl.parameters), sp.Matrix(rhs).jacobian(sl.x).tolist())

    # ------------------------------------------------------------------ numbers
    def _p(self, W) -> list:
        p = list(self._params)
        if self._iW is not None:
            p[self._iW] = float(W) / self.c
        return p

    def w_r(self, W) -> float:
        """The resonance z' = Omega/n at the forcing frequency W."""
        return float(W) / self.n

    def rates(self, xi, chi, W) -> np.ndarray:
        """The averaged (dxi/dz, dchi/dz) at eps = 1."""
        return np.asarray(self._f(0.0, np.array([xi, chi], float), 1.0, *self._p(W)), float)

    def jacobian_xi(self, xi, chi, W) -> np.ndarray:
        """d(xi', chi')/d(xi, chi) (exact for the structured averages)."""
        if self._J is None:
            return jacobian_fd(lambda y: self.rates(y[0], y[1], W), np.array([xi, chi], float))
        return np.array(self._J(xi, chi, *self._p(W)), dtype=float)

    def xi(self, a, W) -> float:
        return a / self.k - self.w_r(W)

    def amplitude(self, xi, W) -> float:
        return self.k * (self.w_r(W) + xi)

    def jacobian(self, a, chi, W) -> np.ndarray:
        """d(a', chi')/d(a, chi) = T J T^-1, J in (xi, chi), T = diag(k, 1)."""
        T = np.diag([self.k, 1.0])
        return T @ self.jacobian_xi(self.xi(a, W), chi, W) @ np.linalg.inv(T)

    # ------------------------------------------------------------------ stationary points
    def first_phases(self, W) -> list:
        """chi of the first-order stationary points (xi = 0: dchi/dz = n xi/w_r at first
        order), bracketed on a grid of chi and refined by Brent's method."""
        fl = self.first
        vals = np.array([fl.rates(0.0, c, W)[0] for c in _CHI_GRID])
        out = []
        for i in np.nonzero(np.sign(vals[:-1]) * np.sign(vals[1:]) < 0)[0]:
            out.append(brentq(lambda c: fl.rates(0.0, c, W)[0], _CHI_GRID[i], _CHI_GRID[i + 1],
                              xtol=1e-14))
        return out

    def correct(self, xi, chi, W):
        """The stationary point (xi, chi) of this order near a start, by Newton, or None."""
        y, ok = newton(lambda y: self.rates(y[0], y[1], W), np.array([xi, chi], float),
                       jac=lambda y: self.jacobian_xi(y[0], y[1], W))
        if not ok or not self.w_r(W) + y[0] > 0:
            return None
        return float(y[0]), float(math.remainder(y[1], 2 * math.pi))

    def points(self, W, lo: float = 0.0, hi: float = math.inf) -> list:
        """[(a, chi)] of every stationary point at Omega = W with lo < a < hi (a = k z', the
        relative speed of the flight), continued from the first-order ones, sorted by chi."""
        out = []
        for chi in self.first_phases(W):
            c = self.correct(0.0, chi, W)
            if c is None:
                continue
            a = self.amplitude(c[0], W)
            if lo < a < hi and not any(abs(math.remainder(c[1] - o[1], 2 * math.pi)) < 1e-9
                                       for o in out):
                out.append((a, c[1]))
        return sorted(out, key=lambda p: p[1])

    def observables(self, a, chi, W) -> tuple[float, float]:
        """``(impact speed |s'-|, Delta)``: ``|s'-| = k z'(pi/2-)`` with the near-identity
        terms of the order (order - 1 of them) at the impact on the upper stop."""
        names = [p.name for p in self.averaged.parameters]
        x = self.averaged.to_x(np.array([self.xi(a, W), chi]), math.pi / 2 - 1e-12,
                               params=dict(zip(names, self._p(W), strict=True)))
        return self.k * (self.w_r(W) + float(x[0])), self.Delta

    def multipliers(self, a, chi, W) -> np.ndarray:
        """The multipliers over one forcing period T = 2 pi/W implied by the eigenvalues
        lambda (per unit z) of the Jacobian: ``exp(lambda w_r T) = exp(2 pi lambda/n)``."""
        lam = np.linalg.eigvals(self.jacobian_xi(self.xi(a, W), chi, W))
        return np.exp(lam * 2 * math.pi / self.n)


def free_clearance_index(model: ImpactOscillator, n: int | None, max_index: int = 7):
    """``(n, found, reason)``: the resonance index (``n``, or the first index <= max_index whose
    averaged forcing does not vanish: E1 of xi depends on chi), the indices ``found``, and why
    ``n`` cannot be used (empty when it can)."""
    vals = {p.symbol: model.values[p.name] for p in model.parameters}
    found = []
    for k in range(1, max_index + 1):
        E1 = average(transform(model, n=k, order=1).standard_form, 1).E[0][0]
        forcing = sp.diff(E1, chi_sym).xreplace({xi_sym: 0, **vals})
        if sp.simplify(forcing) != 0:
            found.append(k)
    if not found:
        return (1 if n is None else n), tuple(found), (
            f"model {model.name!r}: the averaged forcing of the free mass vanishes at every "
            f"n <= {max_index} (no harmonic forcing?): no bouncing locked to the forcing")
    n = found[0] if n is None else n
    if n not in found:
        return n, tuple(found), (f"n = {n} is not a first-order resonance of {model.name!r} "
                                 f"(z' near Omega/n for n in {found})")
    return n, tuple(found), ""


def free_clearance_flows(model: ImpactOscillator, n: int | None, order: int, W: float):
    """``(first, flow, impact, flags)`` for the stationary points of a forced free mass in a
    clearance at Omega = W (the tuple of
    :func:`vibroimpact.analysis.clearance_flow.clearance_flows`): the first-order flow, the flow
    of ``order``, ``impact(a, chi)`` (|s'-| at the order of the flow) and ``flags(a)``
    ("non-resonant" when z' = a/k is farther than 15 % from Omega/n)."""
    n, _, reason = free_clearance_index(model, n)
    if reason:
        raise ResponseError(reason)
    flow = FreeClearanceSlowFlow(model, n, order)
    first = flow.first

    def impact(a, chi):
        return flow.observables(a, chi, W)[0], None   # a symmetric clearance: one speed

    def flags(a):
        return "non-resonant" if abs(flow.xi(a, W)) > 0.15 * flow.w_r(W) else ""

    return first, flow, impact, flags


class CoupledDamperSlowFlow:
    """The impact damper's averaged slow flow in (a, phi, xi, chi): the impulses of the free
    mass fed back on the primary (:mod:`vibroimpact.transform.impact_damper`).

    ``x = a cos(Omega t + phi)`` for the primary, ``z' = Omega + xi`` and ``chi = z - Omega t``
    for the bouncing locked 1:1 to the forcing.  At first order, averaged by the engine::

        da/dz   = -zeta a/Omega - f sin(phi)/(2 Omega**2) - 4 Delta mu cos(chi - phi)/pi**2
        dphi/dz = -(Omega**2 - 1)/(2 Omega**2) - f cos(phi)/(2 Omega**2 a)
                  - 4 Delta mu sin(chi - phi)/(pi**2 a)
        dxi/dz  = a cos(chi - phi)/(Delta Omega) - (1 - R) Omega/pi,     dchi/dz = xi/Omega

    (with mu = 0 the primary's steady response and the light-mass flow).

    Parameters
    ----------
    model : MultibodyOscillator
        A damper (:func:`~vibroimpact.transform.impact_damper.damper_values`).
    order : int
        1..3.
    """

    def __init__(self, model, order: int = 1):
        from ..transform.impact_damper import coupled_damper_form, damper_values

        self.model, self.order = model, int(order)
        self.form = coupled_damper_form(self.order)
        self.averaged = average(self.form.standard_form, self.order)
        self.values = damper_values(model)
        self._p = [self.values[s.name] for s in self.averaged.parameters]
        self._f = self.averaged.lambdify()
        self.first = self if self.order == 1 else CoupledDamperSlowFlow(model, 1)
        self.Omega, self.Delta = self.values["Omega"], self.values["Delta"]

    def rates(self, y) -> np.ndarray:
        """The averaged d(a, phi, xi, chi)/dz at eps = 1."""
        return np.asarray(self._f(0.0, np.asarray(y, float), 1.0, *self._p), float)

    def jacobian(self, y) -> np.ndarray:
        return jacobian_fd(self.rates, np.asarray(y, float))

    def _start(self):
        """The light-mass start: the primary's steady response, xi = 0."""
        v = self.values
        W, zeta, f = v["Omega"], v["zeta"], v["f"]
        a0 = abs(f) / math.hypot(W**2 - 1, 2 * zeta * W)
        ph0 = -math.atan2(2 * zeta * W, 1 - W**2) + (0.0 if f >= 0 else math.pi)
        return a0, ph0

    def points(self) -> list:
        """[(a, phi, xi, chi)] of the stationary points: order 1 by damped Newton from the
        light-mass start with chi - phi on a grid, order N from those."""
        a0, ph0 = self._start()
        out = []
        for d in np.linspace(0.0, 2 * np.pi, 12, endpoint=False):
            y, ok = newton(self.first.rates, np.array([a0, ph0, 0.0, ph0 + d]), damped=True,
                           jac=self.first.jacobian)
            if self.order > 1 and ok:
                y, ok = newton(self.rates, y, damped=True, jac=self.jacobian)
            if not ok or not y[0] > 0:
                continue
            y = np.array([y[0], math.remainder(y[1], 2 * math.pi), y[2],
                          math.remainder(y[3], 2 * math.pi)])
            if not any(np.max(np.abs(np.r_[y[0] - o[0], y[2] - o[2],
                                           math.remainder(y[1] - o[1], 2 * math.pi),
                                           math.remainder(y[3] - o[3], 2 * math.pi)])) < 1e-8
                       for o in out):
                out.append(y)
        return out

    def stable(self, y) -> bool:
        """Every eigenvalue of the Jacobian with a negative real part (order >= 2: at first
        order the bouncing's pair has a zero trace)."""
        return bool(np.max(np.linalg.eigvals(self.jacobian(y)).real) < 0)

    def impact_speed(self, y) -> float:
        """|r'-| = (2 Delta/pi) z'(pi/2-), with the near-identity terms of the order."""
        names = [p.name for p in self.averaged.parameters]
        x = self.averaged.to_x(np.asarray(y, float), math.pi / 2 - 1e-12,
                               params=dict(zip(names, self._p, strict=True)))
        return 2 * self.Delta / math.pi * (self.Omega + float(x[2]))
