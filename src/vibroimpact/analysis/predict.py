"""Approximate time histories: slow flow integrated and back-transformed (Eq. 22, 32, 39/42).

``predict(model, s0, v0, t, order=...)`` runs the pipeline of the paper from a model:

1. transformation to a standard form (unfolding + slow variables; :func:`transformed`),
2. averaging to the requested order (:func:`vibroimpact.averaging.average`),
3. integration of the slow flow from the fair initial value (the near-identity map (59) inverted at
   the initial phase),
4. back-transformation x = x1 + eps x2 + ... -> (t, s, s').

The transformation comes from ``vibroimpact.transform`` (issue 4) when it is importable; until then
an equivalent private derivation from the model's equation of motion is used (:class:`_Bridge`):
nothing of the paper's results is typed in, everything is derived symbolically from ``model.F`` and
``model.stops``.

Ordering convention (the paper's, Eq. 12, 34, 46 and 73): every parameter flagged ``small`` in the
catalogue is O(eps), and so is 1 - R; the jump map at an impact is taken exactly as eps g1 (g2 = 0,
as in Eq. 73), the equations between impacts are expanded in eps to the order of the averaging.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Any

import numpy as np
import sympy as sp

from ..errors import VibroImpactError

__all__ = ["Prediction", "predict", "transformed"]

_EPS = sp.Symbol("epsilon")


# ---------------------------------------------------------------------------- the transformation
@dataclass(frozen=True, eq=False)
class _Bridge:
    """A transformed model (the interface of issue 4's ``Transformed``), derived from the model.

    kind ``"vdp"``: one stop at s = d on side sigma (+1 lower, -1 upper): unfolding
    s = d + sigma |z| (Eq. 13, 35), van der Pol z = A sin psi, z' = A cos psi, psi = t + theta
    (Eq. 15); state (A, theta), independent variable psi, jumps at psi = j pi, t = psi - theta.

    kind ``"energy"``: two symmetric stops at s = -D, D: unfolding s = (2D/pi) Pi(z) (Eq. 25, 44),
    energy E = z'^2/2 + V(z) of the unperturbed part (Eq. 47-48, 51), z the independent variable,
    jumps at z = pi/2 + j pi, dt/dz = 1/sqrt(2(E - V(z))).
    """

    model: Any
    kind: str
    chain: tuple
    standard_form: Any
    eps: sp.Symbol
    small: tuple
    inverse: dict
    time: tuple
    extra: dict = field(default_factory=dict)

    # -- numeric maps ------------------------------------------------------------------------
    def _pvals(self):
        return {p.name: float(self.model.values[p.name]) for p in self.model.parameters}

    def to_original(self, x, phi, t0: float = 0.0):
        """(x, phi) -> (t, s, v); for ``kind == "vdp"`` t = psi - theta (t0 ignored)."""
        x = np.asarray(x, dtype=float)
        phi = np.asarray(phi, dtype=float)
        pv = self._pvals()
        if self.kind == "vdp":
            A, th = x[0], x[1]
            d, sig = self.extra["d"], self.extra["sigma"]
            sn = np.sin(phi)
            s = d + sig * A * np.abs(sn)
            v = sig * A * np.cos(phi) * np.sign(sn)
            return phi - th, s, v
        E = 0.5 * x[0] ** 2 if self.kind == "speed" else x[0]
        D = pv["Delta"]
        z, M, Pi = _fold(phi)
        V = self.extra["V"](Pi)
        s = 2 * D / np.pi * Pi
        v = 2 * D / np.pi * M * np.sqrt(np.maximum(2 * (E - V), 0.0))
        return np.full_like(s, np.nan) if t0 is None else np.asarray(t0) + 0 * s, s, v

    def from_original(self, t, s, v):
        """(t, s, v) -> (x, phi) on the branch z >= 0 (vdp) or z in [-pi/2, 3pi/2) (energy)."""
        pv = self._pvals()
        if self.kind == "vdp":
            d, sig = self.extra["d"], self.extra["sigma"]
            z = sig * (s - d)
            zd = sig * v
            if z < -1e-12:
                raise VibroImpactError(f"s = {s} is beyond the stop at {d}")
            z = max(z, 0.0)
            A = math.hypot(z, zd)
            psi = math.atan2(z, zd)
            return np.array([A, psi - t]), psi
        D = pv["Delta"]
        if abs(s) > D + 1e-12:
            raise VibroImpactError(f"|s| = {abs(s)} is beyond the stops at +-{D}")
        zeta = math.pi * max(-D, min(D, s)) / (2 * D)
        z = zeta if v >= 0 else math.pi - zeta
        zd = math.pi * abs(v) / (2 * D)
        E = 0.5 * zd * zd + float(self.extra["V"](np.asarray(zeta)))
        if self.kind == "speed":
            return np.array([zd]), z
        return np.array([E]), z

    def rate(self, x, phi):
        """dt/dphi at (x, phi) for the energy form."""
        E = np.asarray(x, dtype=float)[0]
        if self.kind == "speed":
            E = 0.5 * E**2
        _, _, Pi = _fold(np.asarray(phi, dtype=float))
        return 1.0 / np.sqrt(np.maximum(2 * (E - self.extra["V"](Pi)), 1e-300))

    def validity(self, x) -> list[str]:
        """Conditions of the averaging theorem that fail or are marginal at state x."""
        pv = self._pvals()
        out = []
        for name in self.extra["small_names"]:
            if abs(pv[name]) > 0.2:
                out.append(f"small parameter {name} = {pv[name]:g} is not small (|{name}| > 0.2)")
        R = min(self.model.numeric_R(i) for i in range(len(self.model.stops)))
        if 1 - R > 0.2:
            out.append(f"1 - R = {1 - R:g} is not small (> 0.2)")
        x = np.asarray(x, dtype=float)
        if self.kind == "vdp":
            A = float(np.min(x[0]))
            D = abs(pv.get("Delta", 0.0))
            if A <= D:
                out.append(f"amplitude A = {A:.3g} <= |Delta| = {D:g}: the condition A >> |Delta|"
                           " (boundedness of Delta/A, below Eq. 19) fails; the prediction does not"
                           " hold (grazing or no impacts)")
            elif A < 5 * D:
                out.append(f"amplitude A = {A:.3g} is not >> |Delta| = {D:g} (A < 5|Delta|)")
        else:
            E = float(np.min(x[0]))
            if self.kind == "speed":
                E = 0.5 * E**2
            vmax = float(self.extra["V"](np.asarray(np.pi / 2)))
            if E <= vmax * (1 + 1e-9):
                out.append(f"energy E = {E:.4g} <= V(pi/2) = {vmax:.4g}: the mass no longer "
                           "reaches the stops (Eq. 49), no impacts")
        return out


def _fold(phi):
    """z reduced to [-pi/2, 3pi/2), M = sgn(cos z), Pi(z) = arcsin(sin z) (Eq. 24)."""
    z = np.mod(np.asarray(phi, dtype=float) + np.pi / 2, 2 * np.pi) - np.pi / 2
    first = z < np.pi / 2
    M = np.where(first, 1.0, -1.0)
    Pi = np.where(first, z, np.pi - z)
    return z, M, Pi


def _scaled(model, expr):
    """Substitute p -> eps p for the small parameters and R -> 1 - eps (1 - R)."""
    sub = {p.symbol: _EPS * p.symbol for p in model.parameters if p.small}
    return sp.sympify(expr).subs(sub, simultaneous=True)


@lru_cache(maxsize=32)
def _bridge_cached(model_name, F, stops, params, order):
    from ..averaging import StandardForm
    from ..model import s_sym, t_sym, v_sym

    if F.has(t_sym):
        raise VibroImpactError("predictions need an autonomous model (no explicit t in F)")
    small = tuple(p.symbol for p in params if p.small)
    small_names = tuple(p.name for p in params if p.small)

    class _M:  # minimal stand-in for scaling
        parameters = params

    if len(stops) == 1:
        (st,) = stops
        d, sig = st.position, st.sign
        A = sp.Symbol("A", positive=True)
        th, psi = sp.Symbol("theta", real=True), sp.Symbol("psi", real=True)
        sn, cs = sp.sin(psi), sp.cos(psi)
        z, zd = A * sn, A * cs
        # s = d + sig |z|, s' = sig sgn(z) z', s'' = sig sgn(z) z''  =>  z'' = sig sgn(z) F
        # sgn(z) = S = sign(sin psi), |z| = S A sin psi, S**2 = 1 (reduced before the expansion)
        S = sp.Symbol("S_sign")
        zdd = sig * S * F.subs({s_sym: d + sig * S * z, v_sym: sig * S * zd}, simultaneous=True)
        G = sp.expand(zdd + z)  # z'' + z = G: the perturbation of the unperturbed oscillator
        G = G.replace(lambda e: e.is_Pow and e.base == S, lambda e: S ** (e.exp % 2))
        G = G.subs(S, sp.sign(sn))
        Adot = G * cs
        thdot = -G * sn / A
        rhs = [_scaled(_M, Adot / (1 + thdot)), _scaled(_M, thdot / (1 + thdot))]
        # the jump A+ = R A- (z' -> R z' at z = 0, psi continuous) is taken exactly as eps g1
        sf = StandardForm.from_series(x=(A, th), phi=psi, rhs=rhs,
                                      jump=[-_EPS * (1 - st.R) * A, 0], eps=_EPS, order=order,
                                      domain={A: (1e-3, 1e3)}, small=small,
                                      names=("A", "theta"))
        chain = (f"unfold s = {d} {'+' if sig > 0 else '-'} |z|", "van der Pol z = A sin psi")
        inverse = {"s": d + sig * A * sp.Abs(sn), "v": sig * A * cs * sp.sign(sn)}
        return dict(kind="vdp", chain=chain, standard_form=sf, small=small, inverse=inverse,
                    time=("explicit", psi - th), extra={"sigma": sig, "small_names": small_names,
                                                        "d_expr": d})
    # two stops: symmetric clearance |s| <= Delta
    pos = sorted(stops, key=lambda s: s.sign, reverse=True)  # lower first
    D = pos[1].position
    if sp.simplify(pos[0].position + D) != 0 or sp.simplify(pos[0].R - pos[1].R) != 0:
        raise VibroImpactError("two-stop predictions need a symmetric clearance |s| <= Delta "
                               "with equal restitution at both stops")
    Rs = pos[0].R
    E = sp.Symbol("E", positive=True)
    z = sp.Symbol("z", real=True)
    zeta = sp.Symbol("zeta", real=True)
    zero = {p: 0 for p in small}
    F0 = sp.expand(F.subs(zero))
    if F0.has(v_sym):
        raise VibroImpactError("the energy transformation needs an unperturbed part F0(s) "
                               "without velocity dependence")
    if F0 == 0:
        # free flight between the stops (Eq. 27-29): the state is the unfolded speed v = z',
        # dv/dz = z''/z' = (pi/2D) M F / v, jump v+ - v- = -(1 - R) v-
        vz = sp.Symbol("v_z", positive=True)
        pieces = []
        for Pi_z, M in ((z, 1), (sp.pi - z, -1)):
            dv = (sp.pi / (2 * D)) * M * F.subs({s_sym: 2 * D / sp.pi * Pi_z,
                                                 v_sym: 2 * D / sp.pi * M * vz},
                                                simultaneous=True) / vz
            pieces.append(sp.expand(_scaled(_M, dv)))
        f = [[tuple(p.coeff(_EPS, k) for p in pieces)] for k in range(1, order + 1)]
        g = [[-(1 - Rs) * vz]] + [[0]] * (order - 1)
        sf = StandardForm(x=(vz,), phi=z, f=f, g=g, eps=_EPS, jump_phase=-sp.pi / 2,
                          small=small, names=("v",))
        chain = (f"unfold s = (2 {D}/pi) Pi(z)", "velocity v = z', z independent")
        return dict(kind="speed", chain=chain, standard_form=sf, small=small,
                    inverse={"s": 2 * D / sp.pi * sp.asin(sp.sin(z)),
                             "v": 2 * D / sp.pi * sp.sign(sp.cos(z)) * vz},
                    time=("rate", 1 / vz), extra={"V1": sp.S.Zero, "zsym": z,
                                                  "small_names": small_names, "speed": True})
    # V'(z) = -(pi/2D) M F0(s(z)); on (-pi/2, pi/2) M = 1, Pi = z
    V1 = sp.integrate(-(sp.pi / (2 * D)) * F0.subs(s_sym, 2 * D * zeta / sp.pi), (zeta, 0, z))
    V1 = sp.simplify(V1)
    pieces = []
    for Pi_z, M in ((z, 1), (sp.pi - z, -1)):
        Vz = V1.subs(z, Pi_z)
        zdot = sp.sqrt(2 * (E - Vz))
        s_z = 2 * D / sp.pi * Pi_z
        v_z = 2 * D / sp.pi * M * zdot
        dE = (sp.pi / (2 * D)) * M * (F - F0).subs({s_sym: s_z, v_sym: v_z}, simultaneous=True)
        pieces.append(sp.expand(_scaled(_M, dE)))
    f = []
    for k in range(1, order + 1):
        f.append([tuple(p.coeff(_EPS, k) for p in pieces)])
    Vmax = V1.subs(z, sp.pi / 2)
    g = [[-(1 - Rs**2) * (E - Vmax)]] + [[0]] * (order - 1)
    sf = StandardForm(x=(E,), phi=z, f=f, g=g, eps=_EPS, jump_phase=-sp.pi / 2,
                      domain={E: (Vmax * 1.0001 if Vmax.is_number else None, None)}
                      if Vmax.is_number else (), small=small, names=("E",))
    chain = (f"unfold s = (2 {D}/pi) Pi(z)", "energy E = z'^2/2 + V(z), z independent")
    inverse = {"s": sp.Symbol("s_of_z"), "v": sp.Symbol("v_of_z")}
    return dict(kind="energy", chain=chain, standard_form=sf, small=small, inverse=inverse,
                time=("rate", 1 / sp.sqrt(2 * (E - V1))), extra={"V1": V1, "zsym": z,
                                                                   "small_names": small_names})


def transformed(model, order: int = 1):
    """The model transformed to a standard form of ``order`` (issue 4's ``transform`` if present).

    Returns an object with ``standard_form``, ``eps``, ``to_original``, ``from_original``,
    ``validity`` and ``time``.
    """
    data = _bridge_cached(model.name, model.F, model.stops, model.parameters, int(order))
    extra = dict(data["extra"])
    pv = {p.symbol: float(model.values[p.name]) for p in model.parameters}
    if data["kind"] == "vdp":
        extra["d"] = float(sp.sympify(extra.pop("d_expr")).subs(pv))
    else:
        V1 = data["extra"]["V1"].subs(pv)
        extra["V"] = sp.lambdify(data["extra"]["zsym"], V1, "numpy")
        if not V1.has(data["extra"]["zsym"]):
            c = float(V1)
            extra["V"] = lambda Pi, _c=c: _c + 0 * np.asarray(Pi, dtype=float)
    return _Bridge(model=model, kind=data["kind"], chain=data["chain"],
                   standard_form=data["standard_form"], eps=_EPS, small=data["small"],
                   inverse=data["inverse"], time=data["time"], extra=extra)


# ---------------------------------------------------------------------------- prediction
@dataclass(frozen=True)
class Prediction:
    """An approximate time history s(t), s'(t) from the slow flow of a given order.

    Attributes
    ----------
    t, s, v : ndarray
        The requested times and the predicted displacement and velocity.
    x1 : ndarray, shape (n, m)
        Slow variables at t (A1, theta1 or E1).
    x : ndarray, shape (n, m)
        x1 + eps x2 + ... (Eq. 59) with ``order - 1`` near-identity terms.
    phi : ndarray
        The independent variable of the standard form at t (psi or z).
    order : int
    model : str
    params : dict
    t_star : float
        Horizon of validity O(1/eps): 1/max(|small parameters|, 1 - R) (and, for the van der Pol
        models, the time where A1 reaches |Delta|, Eq. 22).
    validity : tuple of str
        Conditions that fail or are marginal (empty when all hold).
    status : str
        ``"ok"`` or ``"warning"``.
    message : str
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    x1: np.ndarray
    x: np.ndarray
    phi: np.ndarray
    order: int
    model: str
    params: dict
    t_star: float
    validity: tuple
    status: str
    message: str
    s0: float = 0.0
    v0: float = 0.0


def _t_star(model, x1_path, t_path, kind) -> float:
    pv = model.values
    sizes = [abs(pv[p.name]) for p in model.parameters if p.small and pv[p.name] != 0]
    sizes += [1 - model.numeric_R(i) for i in range(len(model.stops))]
    sizes = [x for x in sizes if x > 0]
    ts = 1.0 / max(sizes) if sizes else math.inf
    if kind == "vdp" and "Delta" in pv and pv["Delta"] != 0:
        below = np.nonzero(x1_path[0] <= abs(pv["Delta"]))[0]
        if below.size:
            ts = min(ts, float(t_path[below[0]]))
    return ts


def predict(model, s0: float, v0: float, t, order: int = 1, *, t0: float = 0.0,
            rtol: float = 1e-10) -> Prediction:
    """Approximate motion from (s0, v0) at t0, evaluated at the times ``t`` (Eq. 22, 32, 39/42).

    Parameters
    ----------
    model : ImpactOscillator
        With its parameter values bound (``vibroimpact.model(name, **params)``).
    s0, v0 : float
        Initial state at ``t0``.
    t : array_like
        Output times (>= t0, increasing).
    order : int
        Averaging order (1: Eq. 10; 2: Sec. 5.1 with the near-identity term x2).

    Returns
    -------
    Prediction
    """
    from ..averaging import average

    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size == 0 or np.any(np.diff(t) < 0) or t[0] < t0 - 1e-12:
        raise VibroImpactError("t must be a non-empty increasing 1-d array with t[0] >= t0")
    tr = transformed(model, order)
    sf = tr.standard_form
    sl = average(sf, order)
    params = {s.name: float(model.values[s.name]) for s in sl.parameters}
    x0, phi0 = tr.from_original(t0, s0, v0)
    x10 = sl.initial_condition(x0, phi0, params=params) if order > 1 and sl.u else x0
    fn = sl.lambdify()
    pvec = sl._param_args(params)
    from scipy.integrate import solve_ivp

    T = float(t[-1]) - t0
    if getattr(tr, "kind", "vdp") == "vdp":
        # psi runs at ~unit speed; integrate slow flow in psi over [phi0, phi0 + 1.3 T + 2 pi]
        span = (phi0, phi0 + 1.3 * T + 2 * np.pi)
        sol = solve_ivp(lambda p, y: fn(p, y, 1.0, *pvec), span, x10, method="DOP853",
                        rtol=rtol, atol=1e-12, dense_output=True)

        def x_of(psi):
            x1 = sol.sol(psi)
            return x1, (sl.to_x(x1, psi, params=params) if order > 1 else x1)

        psi = t + x0[1]  # t = psi - theta (theta0 = phi0 - t0); fixed point psi = t + theta(psi)
        for _ in range(30):
            x1, x = x_of(psi)
            new = t + x[1]
            if np.max(np.abs(new - psi)) < 1e-13:
                psi = new
                break
            psi = new
        x1, x = x_of(psi)
        _, s, v = tr.to_original(x, psi)
        t_path = sol.t - sol.y[1]
        ts = _t_star(model, sol.y, t_path, "vdp")
        valid = tr.validity(x1)
    else:
        # energy form: integrate (E1, t) in z, interval by interval (jumps at pi/2 + j pi)
        def rhs(z, y):
            dx = fn(z, y[:-1], 1.0, *pvec)
            xx = sl.to_x(y[:-1], z, params=params) if order > 1 and sl.u else y[:-1]
            return np.concatenate([dx, np.atleast_1d(tr.rate(xx, z))])

        zs, ys = [], []
        y = np.concatenate([x10, [t0]])
        z = phi0
        edge = -np.pi / 2 + np.pi * (np.floor((z + np.pi / 2) / np.pi) + 1)
        while y[-1] < t[-1]:
            sol = solve_ivp(rhs, (z, edge), y, method="DOP853", rtol=rtol, atol=1e-12,
                            dense_output=True)
            if not sol.success:
                raise VibroImpactError(f"slow-flow integration failed: {sol.message}")
            zz = np.linspace(z, edge, 65)
            zs.append(zz)
            ys.append(sol.sol(zz))
            y = sol.y[:, -1]
            z = edge
            edge = z + np.pi
            if len(zs) > 200000:
                raise VibroImpactError("prediction did not reach t_end")
        zz = np.concatenate(zs)
        yy = np.concatenate(ys, axis=1)
        tt = yy[-1]
        zq = np.interp(t, tt, zz)
        x1 = np.vstack([np.interp(t, tt, yy[i]) for i in range(len(x10))])
        x = sl.to_x(x1, zq, params=params) if order > 1 and sl.u else x1
        _, s, v = tr.to_original(x, zq)
        psi = zq
        ts = _t_star(model, yy[:-1], tt, "energy")
        valid = tr.validity(x1)
    if t[-1] > ts:
        valid = [*valid, f"horizon t = {t[-1]:.4g} exceeds t* = {ts:.4g} = O(1/eps): errors may "
                 "exceed O(eps)"]
    status = "warning" if valid else "ok"
    msg = "; ".join(valid) if valid else "all validity conditions hold"
    return Prediction(t=t, s=np.asarray(s, dtype=float), v=np.asarray(v, dtype=float),
                      x1=np.asarray(x1), x=np.asarray(x), phi=np.asarray(psi), order=order,
                      model=model.name, params=dict(model.values), t_star=ts,
                      validity=tuple(valid), status=status, message=msg, s0=s0, v0=v0)
