r"""The ball on a vibrating table, averaged: period-n motions, their stability, transients.

The chain of :mod:`vibroimpact.transform.ballistic` (take-off speed ``V = V_r + xi`` and the
angle phi of each flight, slow phase ``chi = 2 n phi - Omega t``, impacts at phi = j pi)
averaged to order N by :func:`vibroimpact.average` (exact, structured backend)::

    dx1/dphi = E(x1) = mu E1(x1) + ... + mu^N E_N(x1),     x = x1 + mu u1(x1, phi) + ...

* **Stationary points** are the period-n motions (one impact every n forcing periods).  At
  first order ``E1[chi] = -(2 Omega/(pi G)) xi``, so xi = 0 and ``E1[xi](0, chi) = 0`` is
  scanned in chi; each root is corrected by Newton (:mod:`vibroimpact.analysis.newton`) on the
  flow of order N.
* **Observables** at phi = 0+ (just after an impact), the near-identity terms of order
  N - 1 included: the take-off speed relative to the table ``u'+ = V_r + xi(0+)``, the table
  phase at the impact ``theta = Omega t = -chi(0+)`` (mod 2 pi), and the impact speed
  ``|u'-| = V(pi-)``.
* **Stability**: the impact map (one flight, phi -> phi + pi) is conjugate, through the
  near-identity transformation at phi = 0, to the time-pi map of the averaged flow, so its
  multipliers are ``exp(pi lambda)`` with lambda the eigenvalues of ``dE/dx1`` at the point.
  At first order the flow is conservative (a centre or a saddle: ``|multiplier| = 1``); the
  loss at the impacts, ``|multipliers|^2 = R^2``, comes in at second order.
* **Transients**: the averaged flow integrated from the state after an impact, read at every
  impact phi = k pi: impact times ``t_k = (2 n k pi - chi)/Omega`` and take-off speeds.

Where the theory does not hold the results say so: a perturbation not small against G (the
table's acceleration a Omega^2/g), 1 - R not small, a state far from the resonance, no
stationary point (the forcing cannot make up the loss at the impacts: the ball chatters to
rest on the table).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp
from scipy.optimize import brentq

from ..averaging.core import average
from ..errors import ResponseError
from ..forms import safe_lambdify
from ..model import ImpactOscillator
from ..results import Provenance, Result, frame
from ..transform.ballistic import ZONE_LIMIT, is_ballistic
from ..transform.chain import transform
from .newton import jacobian_fd, newton

__all__ = ["BallisticSlowFlow", "BallOrbit", "BallisticStationary", "BallisticTransient",
           "ballistic_stationary", "ballistic_transient"]

#: points of the scan of E1[xi](0, chi) over one period of chi
_SCAN = 721
#: phi just after an impact and just before the next (the near-identity terms jump there)
_AFTER, _BEFORE = 1e-12, math.pi - 1e-12


class BallisticSlowFlow:
    """The averaged slow flow of order N of a ballistic flight at one stop, numerically.

    Parameters
    ----------
    model : ImpactOscillator
        A forced one-stop model with a ballistic flight (e.g. ``examples/bouncing_ball.toml``).
    n : int
        The flight time near n forcing periods.
    order : int
        Averaging order N (1..6; 1..3 take about a second).
    small : sequence of str, optional
        As in :func:`vibroimpact.transform`.

    Attributes
    ----------
    tr : Transformed
    averaged : SlowFlow
    G, omega, V_r, R : float
        The acceleration towards the stop, the forcing frequency, the resonance take-off speed
        ``n pi G/Omega`` and the restitution at the model's values.
    """

    def __init__(self, model: ImpactOscillator, n: int = 1, order: int = 1, small=None):
        if not isinstance(model, ImpactOscillator) or not is_ballistic(model, small):
            raise ResponseError(f"model {getattr(model, 'name', model)!r} is not a forced "
                                "one-stop model with a ballistic flight (constant acceleration "
                                "towards the stop, e.g. examples/bouncing_ball.toml)")
        self.tr = transform(model, n=n, order=order, small=small)
        self.model, self.n, self.order = model, int(n), int(order)
        self.averaged = average(self.tr.standard_form, self.order)
        d = self.tr.details
        vals = {p.symbol: float(model.values[p.name]) for p in model.parameters}
        self.G, self.omega, self.V_r = (float(sp.sympify(d[k]).xreplace(vals))
                                        for k in ("G", "omega", "V_r"))
        self.R = float(sp.sympify(model.stops[0].R).xreplace(vals))
        self.params = {s.name: model.values[s.name] for s in self.averaged.parameters}
        self._p = self.averaged.param_args(self.params)
        self._f = self.averaged.lambdify()
        self._E1 = self.averaged.memo(("ballistic-E1",), lambda: self._first())

    def _first(self):
        sl = self.averaged
        return safe_lambdify((*sl.x, *sl.parameters), list(sl.E[0]), "numpy")

    def rates(self, x1) -> np.ndarray:
        """The averaged ``(dxi/dphi, dchi/dphi)`` (mu = 1) at x1 = (xi, chi)."""
        return np.asarray(self._f(0.0, np.asarray(x1, float), 1.0, *self._p), float)

    def jacobian(self, x1) -> np.ndarray:
        """``dE/dx1`` at x1 by central differences."""
        return jacobian_fd(self.rates, np.asarray(x1, float))

    def multipliers(self, x1) -> np.ndarray:
        """The multipliers of the impact map at a stationary point, ``exp(pi lambda)``."""
        return np.exp(np.pi * np.linalg.eigvals(self.jacobian(x1)))

    def first_order_phases(self) -> list[float]:
        """The roots chi of ``E1[xi](0, chi)`` on [0, 2 pi) (the first-order stationary
        points, xi = 0)."""
        chi = np.linspace(0.0, 2 * np.pi, _SCAN)
        e = np.asarray(self._E1(0.0, chi, *self._p)[0], float) * np.ones_like(chi)
        out = []
        for i in np.nonzero(np.sign(e[:-1]) * np.sign(e[1:]) < 0)[0]:
            out.append(brentq(lambda c: float(self._E1(0.0, c, *self._p)[0]), chi[i],
                              chi[i + 1], xtol=1e-14))
        return out

    def points(self) -> list[np.ndarray]:
        """The stationary points x1 = (xi, chi) of the flow of order N, continued by Newton
        from the first-order ones (chi in [0, 2 pi))."""
        out = []
        for c in self.first_order_phases():
            y, ok = newton(self.rates, np.array([0.0, c]))
            if ok and self.V_r + y[0] > 0:
                y[1] %= 2 * np.pi
                if all(np.hypot(y[0] - z[0], math.remainder(y[1] - z[1], 2 * np.pi)) > 1e-8
                       for z in out):      # two starts may meet at one point
                    out.append(y)
        return out

    def state(self, x1, phi) -> np.ndarray:
        """x = (xi, chi) at phi from the slow x1 (near-identity terms of order N - 1)."""
        if self.order == 1:
            return np.asarray(x1, float)
        return self.averaged.to_x(np.asarray(x1, float), phi, params=self.params)

    def observables(self, x1) -> dict:
        """``take_off_speed`` u'+ (relative), ``impact_speed`` |u'-|, ``theta`` (the table
        phase Omega t at the impact, in [0, 2 pi)) and ``chi`` at phi = 0+, for a stationary
        x1."""
        a, b = self.state(x1, _AFTER), self.state(x1, _BEFORE)
        return {"take_off_speed": self.V_r + float(a[0]), "impact_speed": self.V_r + float(b[0]),
                "theta": float((-a[1]) % (2 * np.pi)), "chi": float(a[1])}


@dataclass(frozen=True)
class BallOrbit(Result):
    """One period-n motion of the averaged flow.

    Attributes
    ----------
    xi, chi : float
        The stationary point of the slow flow (V = V_r + xi).
    take_off_speed, impact_speed : float
        u'+ and |u'-| relative to the stop, near-identity terms included.
    absolute_take_off_speed : float
        ``u'+ + e'(t)`` in the absolute frame (the model's ``origin``; u'+ without one).
    theta : float
        Table phase ``Omega t`` at the impacts, in [0, 2 pi).
    multipliers : tuple of complex
        Of the impact map (one flight), ``exp(pi lambda)``.
    stability : str
        ``"stable"`` (every multiplier inside the unit circle), ``"unstable"``, or
        ``"neutral"``: a centre of the conservative first-order flow, whose stability the
        loss at the impacts decides at second order.
    stable : bool
        ``stability == "stable"``.
    conditions : tuple of str
        Where the theory's assumptions fail (empty: none).
    status, message, provenance
        ``"ok"`` or ``"warning"``.
    """

    xi: float
    chi: float
    take_off_speed: float
    impact_speed: float
    absolute_take_off_speed: float
    theta: float
    multipliers: tuple
    stability: str
    stable: bool
    conditions: tuple = ()
    status: str = "ok"
    message: str = "ok"
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(), **self._row(), "conditions": list(self.conditions)}

    def _row(self) -> dict:
        return {"xi": self.xi, "chi": self.chi, "take_off_speed": self.take_off_speed,
                "impact_speed": self.impact_speed,
                "absolute_take_off_speed": self.absolute_take_off_speed, "theta": self.theta,
                "multipliers": [[float(np.real(m)), float(np.imag(m))] for m in self.multipliers],
                "stability": self.stability, "stable": self.stable}

    def frame_row(self) -> dict:
        """The row of :meth:`to_frame`: one column per multiplier (complex)."""
        row = self._row()
        del row["multipliers"]
        row.update({f"multiplier{i + 1}": complex(m) for i, m in enumerate(self.multipliers)})
        return row

    def to_frame(self):
        return frame([self.frame_row()])


@dataclass(frozen=True)
class BallisticStationary(Result):
    """The period-n motions of a ballistic flight, averaged to one order.

    Attributes
    ----------
    n, order : int
    V_r : float
        The resonance take-off speed ``n pi G/Omega``.
    solutions : tuple of BallOrbit
        Sorted by theta.
    slow_flow : BallisticSlowFlow
        Not serialised.
    status : str
        ``"ok"``, ``"warning"`` (a condition of the theory fails) or ``"none"`` (no period-n
        motion: the ball loses energy to chatter on the table).
    message, provenance
    """

    n: int
    order: int
    V_r: float
    solutions: tuple
    slow_flow: object = field(repr=False, compare=False)
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "n": self.n, "order": self.order, "V_r": self.V_r,
                "solutions": [s.to_dict() for s in self.solutions]}

    def to_frame(self):
        return frame([s.frame_row() for s in self.solutions])


def ballistic_stationary(model: ImpactOscillator, n: int = 1, order: int = 1, *,
                         small=None) -> BallisticStationary:
    """The period-n motions of a ball on a vibrating table (any forced one-stop model with a
    ballistic flight), their multipliers and stability, from the averaged flow of ``order``.

    Parameters
    ----------
    model : ImpactOscillator
    n : int
        One impact every n forcing periods (the flight time near n T).
    order : int
        Averaging order (1: the conservative first-order flow, every stable motion a centre;
        2 and up: the loss at the impacts and the corrections of take-off speed and phase).
    small : sequence of str, optional
        As in :func:`vibroimpact.transform`.

    Returns
    -------
    BallisticStationary

    Examples
    --------
    >>> import vibroimpact as vi
    >>> m = vi.load_model("examples/bouncing_ball.toml").with_params(a=0.2, R=0.95)
    >>> st = ballistic_stationary(m, n=1, order=2)             # doctest: +SKIP
    >>> [round(s.theta, 3) for s in st.solutions if s.stable]  # doctest: +SKIP
    [1.167]
    """
    flow = BallisticSlowFlow(model, n, order, small)
    prov = Provenance.of(model, method="averaging (ballistic slow flow)", order=order,
                         options={"n": n})
    sols = []
    for x1 in flow.points():
        ob = flow.observables(x1)
        t_imp = ob["theta"] / flow.omega
        _, v_abs = model.absolute(np.array([t_imp]), np.array([0.0]),
                                  np.array([ob["take_off_speed"]]))
        mult = flow.multipliers(x1)
        conds = tuple(flow.tr.validity(np.array([x1[0], x1[1]])))
        stab = _stability(flow, x1, mult)
        if stab == "neutral":
            conds += ("first order: a centre of the conservative flow (|multipliers| = 1); the "
                      "loss at the impacts decides the stability at order 2",)
        sols.append(BallOrbit(
            xi=float(x1[0]), chi=ob["chi"], take_off_speed=ob["take_off_speed"],
            impact_speed=ob["impact_speed"], absolute_take_off_speed=float(v_abs[0]),
            theta=ob["theta"], multipliers=tuple(complex(m) for m in mult),
            stability=stab, stable=stab == "stable", conditions=conds,
            status="warning" if conds else "ok", message="; ".join(conds) or "ok",
            provenance=prov))
    sols.sort(key=lambda s: s.theta)
    notes = list(dict.fromkeys(flow.tr.validity(np.zeros((2, 1)))
                               + [c for s in sols for c in s.conditions]))
    if not sols:
        status = "none"
        message = "; ".join([
            f"no period-{n} motion: the averaged forcing cannot make up the energy lost at the "
            f"impacts (the table amplitude is below the existence amplitude of the period-{n} "
            "orbits); the ball loses energy and chatters to rest on the table", *notes])
    else:
        status = "warning" if notes else "ok"
        message = "; ".join(notes) or f"{len(sols)} period-{n} motion(s)"
    return BallisticStationary(n=int(n), order=int(order), V_r=flow.V_r, solutions=tuple(sols),
                               slow_flow=flow, status=status, message=message, provenance=prov)


def _stability(flow, x1, mult) -> str:
    """stable / unstable / neutral (first order: the trace of dE1/dx vanishes, a centre when
    the eigenvalues are imaginary)."""
    J = flow.jacobian(x1)
    if flow.order == 1 and np.linalg.det(J) > 0 and \
            abs(np.trace(J)) <= 1e-7 * np.max(np.abs(J)):
        return "neutral"
    return "stable" if np.max(np.abs(mult)) < 1 else "unstable"


@dataclass(frozen=True)
class BallisticTransient(Result):
    """The averaged prediction of a ball's impacts from a state after an impact.

    Attributes
    ----------
    t : ndarray
        The impact times t_1, t_2, ... (t_0 the start).
    take_off_speed : ndarray
        u'+ after each of those impacts (relative to the stop).
    xi, chi : ndarray
        The state x after each impact (near-identity terms of order N - 1 included).
    status : str
        ``"ok"``, or ``"left_resonance_zone"`` when the prediction leaves the zone
        (|V - V_r|/V_r > 0.3 or V <= 0: a ball losing its energy chatters on the table); the
        impacts after that are dropped.
    message, provenance
    """

    t: np.ndarray
    take_off_speed: np.ndarray
    xi: np.ndarray
    chi: np.ndarray
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "t": self.t.tolist(),
                "take_off_speed": self.take_off_speed.tolist(), "xi": self.xi.tolist(),
                "chi": self.chi.tolist()}

    def to_frame(self):
        return frame([{"t": a, "take_off_speed": b, "xi": c, "chi": d} for a, b, c, d in
                      zip(self.t, self.take_off_speed, self.xi, self.chi, strict=True)])


def ballistic_transient(model: ImpactOscillator, t0: float, v0: float, impacts: int, *,
                        n: int = 1, order: int = 1, small=None) -> BallisticTransient:
    """Predict the impacts of a ball leaving the stop at ``t0`` with relative speed ``v0``.

    Parameters
    ----------
    model : ImpactOscillator
    t0 : float
        Time of the start, just after an impact (u = 0).
    v0 : float
        Take-off speed u'+ > 0 relative to the stop.
    impacts : int
        Number of impacts to predict (1..100000).
    n, order, small
        As in :func:`ballistic_stationary`.

    Returns
    -------
    BallisticTransient
    """
    if isinstance(impacts, bool) or not isinstance(impacts, (int, np.integer)) or \
            not 1 <= impacts <= 100000:
        raise ResponseError(f"impacts must be an integer in 1..100000, got {impacts!r}")
    t0, v0 = float(t0), float(v0)
    if not (math.isfinite(t0) and math.isfinite(v0) and v0 > 0):
        raise ResponseError(f"t0 must be finite and v0 (the take-off speed) > 0, got t0 = {t0!r}, "
                            f"v0 = {v0!r}")
    flow = BallisticSlowFlow(model, n, order, small)
    x0 = np.array([v0 - flow.V_r, 2 * flow.n * _AFTER - flow.omega * t0])
    k = np.arange(impacts + 1)
    phi = k * np.pi + _AFTER
    sol = flow.averaged.integrate(x0, (_AFTER, phi[-1]), params=flow.params, t_eval=phi,
                                  x0_is_slow=flow.order == 1, rtol=1e-11, atol=1e-12)
    x = sol.x
    V = flow.V_r + x[0]
    t = (2 * flow.n * phi - x[1]) / flow.omega
    bad = np.nonzero((np.abs(V - flow.V_r) > ZONE_LIMIT * flow.V_r) | (V <= 0))[0]
    status, message = "ok", f"{impacts} impacts predicted"
    if flow.order == 1:
        message += (" (first order: a conservative flow, which shows no approach to a period-n "
                    "motion; the loss at the impacts enters at order 2)")
    if not sol.success:
        status, message = "integration_failed", sol.message
    elif bad.size:
        cut = int(bad[0])
        status = "left_resonance_zone"
        message = (f"the prediction leaves the resonance zone after {cut - 1} impacts (V = "
                   f"{V[cut]:.4g}, V_r = {flow.V_r:.4g}): outside |V - V_r| = O(sqrt(eps)) the "
                   "slow flow does not hold (a ball losing its energy chatters on the table)")
        x, V, t = x[:, :cut], V[:cut], t[:cut]
    prov = Provenance.of(model, method="averaging (ballistic slow flow)", order=order,
                         options={"n": n, "t0": t0, "v0": v0, "impacts": int(impacts)})
    return BallisticTransient(t=t[1:], take_off_speed=V[1:], xi=x[0][1:], chi=x[1][1:],
                              status=status, message=message, provenance=prov)
