"""Approximate time histories: slow flow integrated and back-transformed (Eq. 22, 32, 39/42).

``predict(model, s0, v0, t, order=...)`` runs the pipeline of the paper from a model:

1. transformation to a standard form (unfolding + slow variables; :func:`transformed`),
2. averaging to the requested order (:func:`vibroimpact.averaging.average`),
3. integration of the slow flow from the fair initial value (the near-identity map (59) inverted at
   the initial phase),
4. back-transformation x = x1 + eps x2 + ... -> (t, s, s').

The transformation is :func:`vibroimpact.transform` (default chain and ordering: the parameters
the catalogue marks small and 1 - R; the jump map at an impact taken exactly as eps g1, g2 = 0, as
in Eq. 73). Nothing of the paper's results is typed in: everything is derived from ``model.F`` and
``model.stops``.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any

import numpy as np
import sympy as sp
from scipy.integrate import IntegrationWarning

from ..errors import LeftDomain, OutOfRange, SimulationError, VibroImpactError, check_range
from ..results import Provenance, Result, frame
from .validity import (
    check_model,
    horizon_of_validity,
    no_impact_conditions,
    small_parameter_conditions,
)

__all__ = ["Prediction", "predict", "predict_stationary", "transformed"]


#: horizons beyond this many t* = O(1/eps) are refused (the slow flow has long left its domain)
MAX_HORIZON_T_STAR = 1000.0


#: Chebyshev-Lobatto nodes per half period for the time integral of the energy form
N_CHEB = 33


# ---------------------------------------------------------------------------- the transformation
_KINDS = {"van-der-pol": "vdp", "velocity": "speed", "energy": "energy"}


_TRANSFORMS: dict = {}


def transformed(model, order: int = 1):
    """The model transformed to a standard form of ``order`` (:func:`vibroimpact.transform`).

    The symbolic part (standard form, inverse maps, time) does not depend on the parameter
    values, so it is computed once per model structure and order and rebound to ``model``'s
    values (a sweep over Delta costs one transformation, not one per point).
    """
    import dataclasses

    from ..transform import transform

    key = (model.name, model.F, model.stops, model.parameters, model.v_limit, int(order))
    tr = _TRANSFORMS.get(key)
    if tr is None:
        tr = _TRANSFORMS[key] = transform(model, order=order)
    if tr.model is model:
        return tr
    # the compiled functions take the parameters as arguments: the rebound copy shares them
    return dataclasses.replace(tr, model=model)


def kind_of(tr) -> str:
    """``"vdp"`` (van der Pol, psi independent), ``"speed"`` or ``"energy"`` (z independent)."""
    return _KINDS[tr.chain[1]]


# ---------------------------------------------------------------------------- prediction
#: trailing Chebyshev coefficients of a :class:`_ScalarFlow` below this (relative) are round-off
CHEB_TOL = 1e-13

#: degrees tried for a :class:`_ScalarFlow` (Lobatto nodes of one are among the next one's)
CHEB_DEGREES = (8, 16, 32, 64, 128)


class _ScalarFlow:
    """A numeric slow flow of one slow variable (the energy form) as Chebyshev interpolants
    in that variable on ``[lo, hi]``: the rate E' = sum_k E_k(E) and the near-identity part
    u(E, z) of the map x = x1 + u (Eq. 59), from Lobatto nodes in E.

    Each value of E costs the numeric backend a quadrature over the whole period; both E' and
    u (at every z) are analytic in E above the grazing energy, so a few nodes, the degree
    doubled until the trailing coefficients are round-off, replace one quadrature per
    evaluation (thousands per prediction) by one per node. ``ok`` is False when no degree up
    to the last of :data:`CHEB_DEGREES` reaches :data:`CHEB_TOL` (near grazing, where E' has
    a square-root singularity) or a node is outside the domain (NaN): use the flow directly.
    """

    def __init__(self, sl, fn, pvec, params, lo: float, hi: float, order: int):
        self.sl, self.params, self.lo, self.hi = sl, params, float(lo), float(hi)
        self.near = order > 1 and bool(sl.u)
        probe = np.linspace(-np.pi / 2, 3 * np.pi / 2, 41)[:-1]  # z over one period
        self.ok = False
        self._rows: dict = {}
        for n in CHEB_DEGREES:
            y = np.cos(np.pi * (np.arange(n + 1) / n))  # Lobatto nodes in [-1, 1], nested
            e = 0.5 * (self.lo + self.hi) + 0.5 * (self.hi - self.lo) * y
            f = np.array([np.ravel(fn(0.0, np.array([ej]), 1.0, *pvec))[0] for ej in e])
            cols = [f]
            if self.near:
                cols += list(self._u_rows(e, probe).T)
            vals = np.array(cols).T  # (n + 1, columns)
            if not np.all(np.isfinite(vals)):
                return
            c = np.polynomial.chebyshev.chebfit(y, vals, n)
            scale = np.maximum(np.max(np.abs(vals), axis=0), abs(self.hi))
            scale[0] = max(np.max(np.abs(f)), 1e-300)
            if np.all(np.max(np.abs(c[-4:]), axis=0) <= CHEB_TOL * scale):
                break
        else:
            return
        self.ok = True
        self.nodes, self.f = e, f
        w = np.ones(n + 1)
        w[1::2] = -1.0
        w[0] *= 0.5
        w[-1] *= 0.5
        self.w = w

    def _u_rows(self, e, z):
        """u(e_j, z) for every node e_j: shape (len(e), len(z))."""
        z = np.asarray(z, dtype=float)
        x1 = np.repeat(e, z.size)[None, :]  # one to_x call: its fixed cost once
        x = self.sl.to_x(x1, np.tile(z, len(e)), params=self.params)
        return (x - x1).reshape(len(e), z.size)

    def _weights(self, x):
        """Barycentric weights (rows: points x) of the interpolant in E (Berrut & Trefethen)."""
        x = np.atleast_1d(np.asarray(x, dtype=float))
        if not np.all(np.isfinite(x)):
            raise LeftDomain
        slack = 1e-12 * abs(self.hi)
        if np.any(x < self.lo - slack) or np.any(x > self.hi + slack):
            raise OutOfRange(float(np.min(x)), float(np.max(x)))
        d = x[:, None] - self.nodes[None, :]
        hit = d == 0.0
        with np.errstate(divide="ignore", invalid="ignore"):
            W = self.w[None, :] / d
        rows = hit.any(axis=1)
        W[rows] = hit[rows].astype(float)
        return W / W.sum(axis=1, keepdims=True)

    def rate(self, y):
        """dE/dz at E = y[0] (shape (1,), as the slow flow's right-hand side)."""
        e = float(y[0])
        if not math.isfinite(e):
            raise LeftDomain
        if not self.lo - 1e-12 * abs(self.hi) <= e <= self.hi + 1e-12 * abs(self.hi):
            raise OutOfRange(e, e)
        d = e - self.nodes
        hit = np.flatnonzero(d == 0.0)
        if hit.size:
            return self.f[hit[:1]]
        q = self.w / d
        return np.array([q @ self.f / q.sum()])

    def to_x(self, x1, z, key=None):
        """x = x1 + u(x1, z) at the points (x1[0, k], z[k]).

        u is 2 pi-periodic in z: points z that are the same modulo 2 pi as at an earlier call
        with the same ``key`` reuse its values u(e_j, z) at the nodes (the Lobatto nodes of
        the half periods between impacts)."""
        x1 = np.asarray(x1, dtype=float)
        if not self.near:
            return x1
        W = self._weights(x1[0])  # (points, nodes)
        U = self._rows.get(key) if key is not None else None
        if U is None:
            U = self._u_rows(self.nodes, z)  # (nodes, points)
            if key is not None:
                self._rows[key] = U
        return x1 + np.einsum("pj,jp->p", W, U)[None, :]


@dataclass(frozen=True)
class Prediction(Result):
    """An approximate time history s(t), s'(t) from the slow flow of a given order.

    Attributes
    ----------
    t, s, v : ndarray
        The requested times and the predicted displacement and velocity.
    x1 : ndarray, shape (m, n)
        Slow variables at t (A1, theta1 or E1).
    x : ndarray, shape (m, n)
        x1 + eps x2 + ... (Eq. 59) with ``order - 1`` near-identity terms.
    phi : ndarray
        The independent variable of the standard form at t (psi or z).
    t_star : float
        Horizon of validity O(1/eps): 1/max(|small parameters|, 1 - R) (and, for the van der Pol
        models, the time where A1 reaches |Delta|, Eq. 22).
    validity : tuple of str
        Conditions that fail or are marginal (empty when all hold).
    status : str
        ``"ok"`` or ``"warning"`` (a validity condition fails).
    message : str
    provenance : Provenance
        Model, parameters, ``method="averaging"``, ``order``, and the options ``s0``, ``v0``,
        ``t0`` (the initial state, which ``compare`` checks against the trajectory's), ``t_end``,
        ``rtol``, ``form`` (``"vdp"``, ``"speed"`` or ``"energy"``).
    variables : tuple of str
        Names of the slow variables (the rows of ``x1`` and ``x``).
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    x1: np.ndarray
    x: np.ndarray
    phi: np.ndarray
    t_star: float
    validity: tuple
    status: str
    message: str
    provenance: Provenance
    variables: tuple = ()

    @property
    def model(self) -> str | None:
        return self.provenance.model

    @property
    def parameters(self) -> dict:
        return self.provenance.parameters

    @property
    def order(self) -> int:
        return self.provenance.order

    @property
    def s0(self) -> float:
        return self.provenance.options["s0"]

    @property
    def v0(self) -> float:
        return self.provenance.options["v0"]

    @property
    def t0(self) -> float:
        return self.provenance.options["t0"]

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def to_dict(self) -> dict[str, Any]:
        """Status, message, provenance, the horizon of validity and the final state (no
        arrays: those are in :meth:`to_frame`)."""
        return {**self._base_dict(), "t_end": self.t_end, "t_star": self.t_star,
                "n_points": int(self.t.size), "validity": list(self.validity),
                "variables": list(self.variables),
                "final_state": {"s": float(self.s[-1]), "v": float(self.v[-1])}}

    def to_frame(self):
        """Columns t, s, v, phi, then ``x1_<name>`` and ``x_<name>`` per slow variable."""
        cols = {"t": self.t, "s": self.s, "v": self.v, "phi": self.phi}
        names = self.variables or tuple(f"x{i}" for i in range(np.shape(self.x1)[0]))
        for i, name in enumerate(names):
            cols[f"x1_{name}"] = np.atleast_2d(self.x1)[i]
        for i, name in enumerate(names):
            cols[f"x_{name}"] = np.atleast_2d(self.x)[i]
        return frame(cols)


def _flow_around(sl, fn, pvec, params, e, direction, width, floor, order):
    """A :class:`_ScalarFlow` from ``e`` over ``width`` in the ``direction`` the energy
    drifts (a margin of 5 % behind), kept above halfway from ``floor`` (the grazing energy,
    where the flow has a square-root singularity: the degree stays moderate); None where it
    cannot be built."""
    if direction >= 0:
        lo, hi = e - 0.05 * width, e + width
    else:
        lo, hi = e - width, e + 0.05 * width
    lo = max(lo, 0.5 * (e + floor))
    flow = _ScalarFlow(sl, fn, pvec, params, lo, hi, order)
    return flow if flow.ok else None


def _initial_flow(sl, fn, pvec, params, tr, x0, phi0, e0, floor, horizon, order):
    """The flow (:func:`_flow_around`) from the initial energy ``e0``, as wide as the drift
    over ``horizon`` at the initial rates (dE/dz at e0 times the phase span horizon / dt/dz)."""
    try:
        f0 = float(np.ravel(fn(phi0, np.array([e0]), 1.0, *pvec))[0])
        dz = horizon / float(np.ravel(tr.rate(np.reshape(x0, (-1, 1)), np.array([phi0])))[0])
    except (ValueError, ZeroDivisionError):
        return None
    if not (math.isfinite(f0) and math.isfinite(dz)):
        return None
    width = max(abs(f0 * dz), 1e-6 * abs(e0))
    return _flow_around(sl, fn, pvec, params, e0, f0, width, floor, order)


def _t_star(model, x1_path, t_path, kind) -> float:
    """t* = 1/max(small sizes) (:func:`horizon_of_validity`), and for the van der Pol form the
    first time A1 reaches |Delta| on the slow path."""
    ts = horizon_of_validity(model)
    pv = model.values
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

    check_model(model)
    s0 = check_range("s0", s0, error=SimulationError)
    v0 = check_range("v0", v0, error=SimulationError)
    t0 = check_range("t0", t0, error=SimulationError)
    if isinstance(order, bool) or order not in (1, 2):
        raise SimulationError(f"order must be 1 or 2, got {order!r}")
    try:
        t = np.asarray(t, dtype=float)
    except (TypeError, ValueError):
        raise SimulationError(f"t must be a 1-d array of real times, got {t!r}") from None
    if t.ndim != 1 or t.size == 0 or not np.all(np.isfinite(t)):
        raise SimulationError("t must be a non-empty 1-d array of finite times (>= t0, "
                              f"increasing), got {t.tolist() if t.size < 6 else t!r}")
    if np.any(np.diff(t) < 0) or t[0] < t0 - 1e-12:
        raise SimulationError(f"t must be a non-empty increasing 1-d array with t[0] >= t0 = "
                              f"{t0:g}")
    try:
        model.check_state(s0, v0)
    except VibroImpactError as exc:
        raise SimulationError(str(exc)) from None
    ts0 = horizon_of_validity(model)
    if float(t[-1]) - t0 > MAX_HORIZON_T_STAR * ts0:
        raise SimulationError(
            f"t[-1] - t0 = {float(t[-1]) - t0:g} is far beyond the horizon of validity "
            f"t* = {ts0:.4g} = O(1/eps) of the averaged prediction (at most "
            f"{MAX_HORIZON_T_STAR:g} t* = {MAX_HORIZON_T_STAR * ts0:.4g} accepted): the slow "
            "flow has long left its domain and s, v are not defined there; use "
            "vibroimpact.simulate for long horizons")
    tr = transformed(model, order)
    sf = tr.standard_form
    sl = average(sf, order)
    params = {s.name: float(model.values[s.name]) for s in sl.parameters}
    x0, phi0 = tr.from_original(t0, s0, v0)
    v_stop = -math.inf
    if kind_of(tr) == "energy":
        v_stop = float(sp.sympify(tr.details["V_stop"]).xreplace(
            {p.symbol: float(model.values[p.name]) for p in model.parameters}))
        if float(np.ravel(x0)[0]) <= v_stop:
            raise SimulationError(
                f"the initial state (s0, v0) = ({s0:g}, {v0:g}) gives E = "
                f"{float(np.ravel(x0)[0]):.6g}, not above the grazing energy V(stop) = "
                f"{v_stop:.6g}: the motion does not reach the stops (no impacts), where the "
                "energy slow flow (Eq. 54) does not apply; use vibroimpact.simulate")
    x10 = sl.initial_condition(x0, phi0, params=params) if order > 1 and sl.u else x0
    fn = sl.lambdify()
    pvec = sl.param_args(params)
    from scipy.integrate import solve_ivp

    # beyond t* the slow flow may leave its domain (A1 -> 0, NaN): that is detected and
    # reported below as a validity condition, not as numpy floating-point warnings
    with np.errstate(invalid="ignore", over="ignore", divide="ignore"), \
            warnings.catch_warnings():
        # near the edge of the domain the quadratures of a numeric slow flow lose accuracy;
        # leaving the domain is reported as a validity condition
        warnings.simplefilter("ignore", IntegrationWarning)
        T = float(t[-1]) - t0
        if kind_of(tr) == "vdp":
            # psi runs at ~unit speed; integrate slow flow in psi over [phi0, phi0 + 1.3 T + 2 pi]
            span = (phi0, phi0 + 1.3 * T + 2 * np.pi)
            sol = solve_ivp(lambda p, y: fn(p, y, 1.0, *pvec), span, x10, method="DOP853",
                            rtol=rtol, atol=1e-12, dense_output=True)

            def x_of(psi):
                x1 = sol.sol(psi)
                return x1, (sl.to_x(x1, psi, params=params) if order > 1 else x1)

            # t = psi - theta (theta0 = phi0 - t0); fixed point psi = t + theta(psi)
            psi = t + x0[1]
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
            # energy form, interval by interval (jumps at pi/2 + j pi): the slow flow x1(z)
            # (autonomous, smooth: few steps), then the time t(z) = int rate(x(z), z) dz
            # from a Chebyshev interpolant of the rate at Lobatto nodes (exact to round-off
            # for the smooth rate between impacts; one to_x evaluation per node)
            nodes = (1.0 - np.cos(np.pi * np.arange(N_CHEB) / (N_CHEB - 1))) / 2.0
            pieces = []  # (z_lo, z_hi, t_lo, t_hi, slow-flow dense output, T(z), rate(z))
            zs, ys = [], []
            y, tc, z = np.asarray(x10, dtype=float), t0, phi0
            edge = -np.pi / 2 + np.pi * (np.floor((z + np.pi / 2) / np.pi) + 1)
            # a numeric flow of one slow variable: Chebyshev interpolants in E (one
            # quadrature per node), else every evaluation a quadrature
            flow = None
            if order > 1 and sl.numeric and kind_of(tr) == "energy" and len(x10) == 1:
                flow = _initial_flow(sl, fn, pvec, params, tr, x0, phi0, x10[0], v_stop,
                                     float(t[-1]) - t0, order)

            def slow(zz, yy):
                # below the grazing energy the slow flow is undefined (NaN, or an error from a
                # closed form); a step that reaches there ends the prediction at once, instead
                # of solve_ivp shrinking its step against NaN (each evaluation of a numeric
                # flow near grazing is a costly quadrature)
                if flow is not None:
                    return flow.rate(yy)
                try:
                    out = fn(zz, yy, 1.0, *pvec)
                except (ValueError, ZeroDivisionError):
                    raise LeftDomain from None
                if not np.all(np.isfinite(out)):
                    raise LeftDomain
                return out

            def to_x(x1, zz, key=None):
                if flow is not None:
                    return flow.to_x(x1, zz, key)
                return sl.to_x(x1, zz, params=params) if order > 1 and sl.u else x1

            left_domain = False
            while tc < t[-1]:
                try:
                    slow(z, y)  # finite at the start of the segment, else solve_ivp stalls
                    sol = solve_ivp(slow, (z, edge), y, method="DOP853", rtol=rtol,
                                    atol=1e-12, dense_output=True)
                    if not sol.success or not np.all(np.isfinite(sol.y[:, -1])):
                        raise LeftDomain
                    # the end nodes sit on the jumps, where to_x takes u on the far side of
                    # the rounded jump phase (phi reduced modulo 2 pi): evaluate the rate a
                    # few ulps inside, the one-sided limits of this segment (the shift changes
                    # the rate by O(1e-14), far below the accuracy of the interpolant)
                    zn = z + (edge - z) * nodes
                    inside = 64 * np.spacing(max(abs(edge), 2 * np.pi))
                    zn[0], zn[-1] = z + inside, edge - inside
                    x1n = sol.sol(zn)
                    # a whole half period has the nodes of the one two before it, modulo 2 pi:
                    # key the parity of the impact at its start
                    full = abs(edge - z - np.pi) < 1e-9
                    xn = to_x(x1n, zn, round((z + np.pi / 2) / np.pi) % 2 if full else None)
                except OutOfRange as out:
                    # a new interpolant from this segment's start, towards the value that left
                    # the old one and twice as wide; where it cannot reach that value (near
                    # grazing) the flow itself from here on
                    e = float(y[0])
                    far = out.args[1] if out.args[1] > flow.hi else out.args[0]
                    width = max(2 * (flow.hi - flow.lo), 2 * abs(far - e))
                    flow = _flow_around(sl, fn, pvec, params, e, far - e, width, v_stop, order)
                    if flow is not None and not flow.lo <= far <= flow.hi:
                        flow = None
                    continue  # the segment again
                except LeftDomain:
                    left_domain = True  # the slow flow left its domain: NaN from here on
                    break
                rn = np.asarray(tr.rate(xn, zn), dtype=float).reshape(-1)
                rate_c = np.polynomial.Chebyshev.fit(zn, rn, N_CHEB - 1, domain=[z, edge])
                T_c = rate_c.integ(lbnd=z)
                t_hi = tc + float(T_c(edge))
                # with the interpolated flow, x(z) between impacts is as smooth as the rate:
                # its interpolant at the same nodes gives x at the output times
                x_c = ([np.polynomial.Chebyshev.fit(zn, xi, N_CHEB - 1, domain=[z, edge])
                        for xi in xn] if flow is not None and flow.near else None)
                pieces.append((z, edge, tc, t_hi, sol.sol, T_c, rate_c, x_c))
                zz = np.linspace(z, edge, 65)
                zs.append(zz)
                ys.append(np.vstack([sol.sol(zz), tc + T_c(zz)]))
                y, tc, z = sol.y[:, -1], t_hi, edge
                edge = z + np.pi
                if not np.isfinite(tc):
                    break  # the slow flow left its domain: NaN reported below
                if len(pieces) > 200000:
                    raise VibroImpactError("prediction did not reach t_end")
            if not pieces:
                raise VibroImpactError(
                    "the energy slow flow leaves its domain (no impacts: E below the grazing "
                    "energy) within the first half period; nothing to predict")
            zz = np.concatenate(zs)
            yy = np.concatenate(ys, axis=1)
            tt = yy[-1]
            # invert t(z) on each piece by Newton (dt/dz = rate), from linear interpolation
            t_his = np.array([pc[3] for pc in pieces])
            # (an output time on an impact: the piece after it, right-continuous as to_x)
            which = np.minimum(np.searchsorted(t_his, t, side="right"), len(pieces) - 1)
            zq = np.interp(t, tt, zz)
            x1 = np.empty((len(x10), len(t)))
            x = np.empty_like(x1) if all(pc[7] is not None for pc in pieces) else None
            for k in np.unique(which):
                z_lo, z_hi, t_lo, _, dense, T_c, rate_c, x_c = pieces[k]
                sel = which == k
                zk = np.clip(zq[sel], z_lo, z_hi)
                for _ in range(8):
                    zk = np.clip(zk - (t_lo + T_c(zk) - t[sel]) / rate_c(zk), z_lo, z_hi)
                zq[sel] = zk
                x1[:, sel] = dense(zk)
                if x is not None:
                    x[:, sel] = np.array([xc(zk) for xc in x_c])
            if x is None:
                x = sl.to_x(x1, zq, params=params) if order > 1 and sl.u else x1
            _, s, v = tr.to_original(x, zq)
            if left_domain:
                beyond = t > tc
                s, v = np.where(beyond, np.nan, s), np.where(beyond, np.nan, v)
                x1[:, beyond] = np.nan
            psi = zq
            ts = _t_star(model, yy[:-1], tt, "energy")
            valid = tr.validity(x1)
    no_impacts = no_impact_conditions(model, s0, v0) if kind_of(tr) == "vdp" else []
    valid = [*valid, *no_impacts, *small_parameter_conditions(model)]
    s = np.asarray(s, dtype=float)
    v = np.asarray(v, dtype=float)
    bad = ~(np.isfinite(s) & np.isfinite(v))
    if np.any(bad):
        t_bad = float(t[np.argmax(bad)])
        why = ("the energy fell to the grazing energy: no more impacts"
               if kind_of(tr) != "vdp" else "the amplitude reached 0")
        when = (f"beyond t* = {ts:.4g} = O(1/eps)" if t_bad > ts else
                f"before t* = {ts:.4g}")
        valid.append(f"s, v are not defined (NaN) from t = {t_bad:.4g} on: the slow flow left "
                     f"its domain ({why}) {when}")
    if t[-1] > ts:
        valid = [*valid, f"horizon t = {t[-1]:.4g} exceeds t* = {ts:.4g} = O(1/eps): errors may "
                 "exceed O(eps)"]
    status = "warning" if valid else "ok"
    msg = "; ".join(valid) if valid else "all validity conditions hold"
    prov = Provenance.of(model, method="averaging", order=order,
                         options={"s0": s0, "v0": v0, "t0": t0, "t_end": float(t[-1]),
                                  "rtol": rtol, "form": kind_of(tr)})
    return Prediction(t=t, s=s, v=v, x1=np.asarray(x1), x=np.asarray(x), phi=np.asarray(psi),
                      t_star=ts, validity=tuple(valid), status=status, message=msg,
                      provenance=prov, variables=tuple(sf.names))


def predict_stationary(model, result, t, *, t_impact: float = 0.0, which: int = -1):
    """The stationary motion s(t), s'(t) of a :func:`stationary` result (Eq. 39, 42; Sec. 5.2).

    Van der Pol form only: the slow amplitude is the stationary x1, the phase theta1 drifts at
    the slow rate sum_k eps^k E_k[theta](x1), the state is x = x1 + eps x2(x1, psi) + ... (order 2)
    and t = psi - theta. The free phase constant (theta0 of Eq. 42) is fixed by putting an impact
    (psi = j pi) at ``t_impact``.

    Returns
    -------
    (s, v) : ndarrays
    """
    from ..averaging import average  # noqa: F401 - the slow flow is carried by the result

    t = np.asarray(t, dtype=float)
    sl = result.slow_flow
    tr = transformed(model, result.order)
    if kind_of(tr) != "vdp":
        raise VibroImpactError("predict_stationary() needs the van der Pol form (one stop)")
    sol = result.nontrivial[which]
    params = {s.name: float(model.values[s.name]) for s in sl.parameters}
    pv = sl.param_args(params)
    fn = sl.lambdify()
    A = sol.x["A"]
    rate = float(fn(0.0, np.array([A, 0.0]), 1.0, *pv)[1])
    k = math.ceil(t_impact / math.pi) + 1
    psi_k = k * math.pi

    def theta_of(psi, th_a):
        x1 = np.vstack([np.full_like(psi, A), th_a + rate * (psi - psi_k)])
        x = sl.to_x(x1, psi, params=params) if result.order > 1 else x1
        return x

    # theta at the impact psi_k (right limit; theta has no jump): t_impact = psi_k - theta
    th_a = psi_k - t_impact
    for _ in range(50):
        th = theta_of(np.array([psi_k + 1e-12]), th_a)[1, 0]
        new = th_a + (psi_k - t_impact - th)
        if abs(new - th_a) < 1e-14:
            break
        th_a = new
    psi = t + th_a + rate * (t - t_impact)
    for _ in range(60):
        x = theta_of(psi, th_a)
        new = t + x[1]
        if np.max(np.abs(new - psi)) < 1e-13:
            psi = new
            break
        psi = new
    x = theta_of(psi, th_a)
    _, s, v = tr.to_original(x, psi)
    return np.asarray(s), np.asarray(v)
