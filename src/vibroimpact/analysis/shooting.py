"""Periodic impacting orbits of any model by multiple shooting on the impact Poincare map.

An orbit with K impacts is a closed chain of flights: flight i leaves stop ``j_i`` at time
``t_i`` with the rebound velocity ``V_i`` and reaches stop ``j_{i+1}`` after ``tau_i``
(indices mod K).  The unknowns are ``y = (t_0, V_0..V_{K-1}, tau_0..tau_{K-1})`` for a forced
model (``t_i = t_0 + tau_0 + ... + tau_{i-1}``) and ``(V_0..V_{K-1}, tau_0..tau_{K-1})`` for an
autonomous one (the section s = d fixes the phase, t_0 = 0); the residuals, per flight,

    s(t_i + tau_i) - d_{j_{i+1}} = 0,     -R_{j_{i+1}} s'(t_i + tau_i) - V_{i+1} = 0,

and, forced, ``tau_0 + ... + tau_{K-1} = n 2 pi / Omega`` (a (K, n) orbit: K impacts in n
forcing periods).  The system is square; Newton (:func:`vibroimpact.analysis.newton.newton`)
uses the exact Jacobian assembled from the flight sensitivities
(:mod:`vibroimpact.analysis.flights`).

Stability.  Across an impact on ``s = d`` with the reset ``(s, v) -> (s, -R v)`` the
variations jump by the saltation matrix (Leine & Nijmeijer 2004; di Bernardo et al.
2008) ``S = G + (f+ - G f-) n^T / (n^T f-)`` with ``G = diag(1, -R)``,
``n = (1, 0)``, ``f- = (v-, a-)``, ``f+ = (v+, a+)``, ``a+- = F(d, v+-, t)``; worked out,

    S = [[-R, 0], [(a+ + R a-) / v-, -R]],         det S = R^2.

The monodromy matrix ``M = S_0 Phi_{K-1} S_{K-1} ... S_1 Phi_0`` (Phi_i the flights'
transition matrices) maps a variation just after impact 0 to one just after it a period
later.  Its eigenvalues are the Floquet multipliers: for a forced model both, for an autonomous
one the nontrivial multiplier ``det M`` (the other is 1, along the flow).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import OrbitError, TransformError
from ..model import ImpactOscillator, forcing_frequency
from ..results import Provenance, Result, frame
from .flights import flight_of, turning_points
from .newton import newton
from .orbits import OrbitBase, PeriodicOrbit, periodic_orbits
from .validity import check_model

__all__ = ["ImpactOrbit", "find_orbit", "Shooting"]

#: the most forcing periods of one orbit (its simulated start runs over them)
MAX_PERIODS = 1000
#: forcing periods searched for the period of the simulated start when n is not given
DETECT_PERIODS = 24


@dataclass(frozen=True)
class ImpactOrbit(OrbitBase, Result):
    """A periodic impacting orbit found by shooting.

    Attributes
    ----------
    t, v_minus, v_plus : ndarray
        Impact times (the first in one forcing period for a forced model, 0 for an autonomous
        one) and the velocities just before and after each impact.
    stop : ndarray of int
        The stop hit at each impact.
    period : float
        Sum of the flight times.
    n : int or None
        Forcing periods per orbit period (None: autonomous model).
    impacts : int
        K, impacts per period.
    multipliers : ndarray
        Nontrivial Floquet multipliers (two for a forced model, one for an autonomous one).
    monodromy : ndarray
        The 2 x 2 monodromy matrix of (s, s') from just after the first impact.
    stable, admissible : bool
        All multipliers inside the unit circle; the motion respects every stop, leaves and
        reaches each stop the right way, and stays below the slip limit of the model.
    min_gap : float
        Smallest distance to a stop at a turning point inside a flight (grazing at 0, through
        the stop below 0; inf if no flight turns).
    s_max : float
        Largest distance from the first impact's stop.
    v_max : float
        Largest velocity along the orbit, sampled (65 points, the ends and the turning points of
        each flight); compared with the slip limit ``v_b`` of a friction model.
    residual : float
        Largest residual of the shooting equations at the returned point.
    status : str
        ``"ok"``; ``"not_converged"`` (Newton failed: the numbers are its last iterate, not an
        orbit); ``"not_admissible"`` (a solution of the equations that crosses a stop or leaves
        it the wrong way); ``"slip_limit"`` (the velocity reaches the model's ``v_limit``).
    model : ImpactOscillator
        The model (with its parameter values) the orbit belongs to.
    """

    t: np.ndarray
    v_minus: np.ndarray
    v_plus: np.ndarray
    stop: np.ndarray
    period: float
    n: int | None
    impacts: int
    multipliers: np.ndarray
    monodromy: np.ndarray
    stable: bool
    admissible: bool
    min_gap: float
    s_max: float
    v_max: float
    residual: float
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)
    model: ImpactOscillator | None = field(default=None, compare=False, repr=False)

    KEYS = ("t", "v_minus", "v_plus", "stop", "period", "n", "impacts", "multipliers",
            "stable", "admissible", "min_gap", "s_max", "v_max", "residual")

    @property
    def converged(self) -> bool:
        return self.status != "not_converged"

    @property
    def impact_speed(self) -> float:
        """Largest impact speed |v-|."""
        return float(np.max(np.abs(self.v_minus)))

    def to_frame(self):
        """One row per impact: t, stop, v_minus, v_plus."""
        return frame({"t": self.t, "stop": self.stop, "v_minus": self.v_minus,
                      "v_plus": self.v_plus})

    def path(self, points: int = 400):
        """``(t, s, v)`` sampled along one period (each flight by its own flight law)."""
        sh = Shooting.of_orbit(self)
        return sh.sample(sh.unknowns(self), points)

    def plot(self, ax=None, *, time: bool = False, **kwargs):
        """The orbit in the phase plane (or s(t), ``time=True``); returns the Axes."""
        from .orbit_plot import plot_orbit

        return plot_orbit(self, ax, time=time, **kwargs)



def _forcing_period(model: ImpactOscillator) -> float:
    P, fac = forcing_frequency(model)
    return 2 * math.pi / float((fac * P).xreplace({p.symbol: model.values[p.name]
                                                   for p in model.parameters}))


class Shooting:
    """The shooting equations of (K, n) orbits of one model with a given stop sequence."""

    def __init__(self, model: ImpactOscillator, stops, n: int | None, rtol: float = 1e-12,
                 flight=None):
        self.model = model
        self.stops = np.asarray(stops, int)
        self.K = len(self.stops)
        self.forced = not model.is_autonomous
        self.n = n if self.forced else None
        num = model.numeric
        self.pos, self.sign, self.R = (np.asarray(x, float) for x in (num.pos, num.sign, num.R))
        self.v_limit = num.v_limit
        self.flight = flight_of(model, rtol) if flight is None else flight
        self.rtol = rtol
        if self.forced:
            W = getattr(getattr(self.flight, "fl", None), "W", None)
            self.Tf = _forcing_period(model) if W is None else 2 * math.pi / W
            self.T = n * self.Tf

    @classmethod
    def of_orbit(cls, orbit: ImpactOrbit, model: ImpactOscillator | None = None):
        """The shooting of ``orbit``'s model (or of ``model``, e.g. at another parameter)."""
        model = orbit.model if model is None else model
        return cls(model, orbit.stop, orbit.n, orbit.provenance.options.get("rtol", 1e-12))

    # ---------------------------------------------------------------- unknowns <-> impacts
    def unknowns(self, orbit: ImpactOrbit) -> np.ndarray:
        tau = np.diff(np.append(orbit.t, orbit.t[0] + orbit.period))
        head = [orbit.t[0]] if self.forced else []
        return np.concatenate([head, orbit.v_plus, tau])

    def split(self, y):
        y = np.asarray(y, float)
        K = self.K
        t0 = y[0] if self.forced else 0.0
        V, tau = y[-2 * K:-K], y[-K:]
        t = t0 + np.concatenate([[0.0], np.cumsum(tau)[:-1]])
        return t, V, tau

    def flights(self, y):
        """``(x1, J)`` of every flight (see :meth:`flights.LinearFlight.end`)."""
        t, V, tau = self.split(y)
        return [self.flight.end(t[i], self.pos[self.stops[i]], V[i], tau[i])
                for i in range(self.K)]

    def residual(self, y, ends=None):
        t, V, tau = self.split(y)
        ends = self.flights(y) if ends is None else ends
        r = []
        for i, (x1, _) in enumerate(ends):
            j = self.stops[(i + 1) % self.K]
            r += [x1[0] - self.pos[j], -self.R[j] * x1[1] - V[(i + 1) % self.K]]
        if self.forced:
            r.append(float(np.sum(tau)) - self.T)
        return np.array(r)

    def jacobian(self, y, ends=None):
        K, f = self.K, int(self.forced)
        ends = self.flights(y) if ends is None else ends
        m = 2 * K + f
        out = np.zeros((m, m))
        for i, (_, J) in enumerate(ends):
            j = self.stops[(i + 1) % K]
            rows = slice(2 * i, 2 * i + 2)
            scale = np.array([1.0, -self.R[j]])
            if f:
                out[rows, 0] = scale * J[:, 0]
                for k in range(i):          # t_i = t_0 + tau_0 + ... + tau_{i-1}
                    out[rows, f + K + k] += scale * J[:, 0]
            out[rows, f + i] = scale * J[:, 2]
            out[rows, f + K + i] += scale * J[:, 3]
            out[2 * i + 1, f + (i + 1) % K] -= 1.0
        if f:
            out[-1, f + K:] = 1.0
        return out

    def monodromy(self, y, ends=None) -> np.ndarray:
        t, V, tau = self.split(y)
        ends = self.flights(y) if ends is None else ends
        M = np.eye(2)
        for i, (x1, J) in enumerate(ends):
            j = self.stops[(i + 1) % self.K]
            t1, R, vm = t[i] + tau[i], self.R[j], x1[1]
            am = float(self.flight.accel(t1, x1[0], vm))
            ap = float(self.flight.accel(t1, x1[0], -R * vm))
            S = np.array([[-R, 0.0], [(ap + R * am) / vm, -R]])
            M = S @ J[:, 1:3] @ M
        return M

    def multipliers(self, M) -> np.ndarray:
        if self.forced:
            return np.linalg.eigvals(M)
        return np.array([np.linalg.det(M)])

    # ------------------------------------------------------------------------ the orbit
    def sample(self, y, points: int = 400):
        t, V, tau = self.split(y)
        out = []
        for i in range(self.K):
            path = self.flight.path(t[i], self.pos[self.stops[i]], V[i], tau[i])
            m = max(8, int(points * tau[i] / np.sum(tau)))
            tt = t[i] + tau[i] * np.linspace(0.0, 1.0, m + 1)
            s, v = path(tt)
            out.append(np.vstack([tt, s, v]))
        return np.hstack(out)

    def gaps(self, y):
        """``(min_gap, s_max, v_max, directions_ok)`` over the flights of ``y``."""
        t, V, tau = self.split(y)
        min_gap, s_max, v_max, ok = math.inf, 0.0, -math.inf, True
        d0 = self.pos[self.stops[0]]
        for i in range(self.K):
            j0, j1 = self.stops[i], self.stops[(i + 1) % self.K]
            path = self.flight.path(t[i], self.pos[j0], V[i], tau[i])
            times, s = turning_points(path, t[i], t[i] + tau[i],
                                      self.flight.grid_step(t[i], self.pos[j0], V[i]))
            for sj, dj in zip(self.sign, self.pos, strict=True):
                if len(s):
                    min_gap = min(min_gap, float(np.min(sj * (s - dj))))
            tt = t[i] + tau[i] * np.linspace(0.0, 1.0, 65)
            ss, vv = path(np.concatenate([tt, times]))
            s_max = max(s_max, float(np.max(np.abs(ss - d0))))
            v_max = max(v_max, float(np.max(vv)))
            _, v1 = path(t[i] + tau[i])
            ok = ok and self.sign[j0] * V[i] > 0 and self.sign[j1] * float(v1) < 0
        return min_gap, s_max, v_max, ok

    def orbit(self, y, converged: bool, provenance: Provenance) -> ImpactOrbit:
        y = np.array(y, float)
        if self.forced:             # the first impact in [0, Tf)
            y[0] = y[0] % self.Tf
        t, V, tau = self.split(y)
        finite = bool(np.all(np.isfinite(y))) and bool(np.all(tau > 0))
        try:
            ends = self.flights(y) if finite else None
        except (FloatingPointError, ValueError):
            finite, ends = False, None
        if ends is not None:
            res = float(np.max(np.abs(self.residual(y, ends))))
            vm = np.array([x1[1] for x1, _ in ends])
            vm = np.roll(vm, 1)             # v- of impact i ends flight i - 1
        else:
            res, vm = math.nan, np.full(self.K, math.nan)
        scale = 1.0 + float(np.max(np.abs(V))) if finite else 1.0
        converged = converged and finite and res <= 1e-8 * scale
        nan2 = np.full((2, 2), math.nan)
        common = dict(t=t, v_minus=vm, v_plus=V, stop=self.stops.copy(),
                      period=float(np.sum(tau)), n=self.n, impacts=self.K, residual=res,
                      provenance=provenance, model=self.model)
        label = self.label()
        if not converged:
            mu = np.full(2 if self.forced else 1, math.nan)
            hint = ""
            if ends is not None and np.linalg.cond(self.jacobian(y, ends)) > 1e12:
                hint = ("; the shooting Jacobian is singular there: no isolated orbit (a "
                        "conservative model has families of them, a decaying one none)")
            return ImpactOrbit(multipliers=mu, monodromy=nan2, stable=False, admissible=False,
                               min_gap=math.nan, s_max=math.nan, v_max=math.nan,
                               status="not_converged",
                               message=f"the shooting for a {label} did not converge (largest "
                               f"residual {res:.3g}); start nearer an orbit (guess=, s0=, v0=, "
                               f"a longer transient=) or change impacts=/n={hint}", **common)
        M = self.monodromy(y, ends)
        mu = self.multipliers(M)
        min_gap, s_max, v_max, ok = self.gaps(y)
        stable = bool(np.max(np.abs(mu)) < 1.0)
        status, why = "ok", ""
        if not (ok and min_gap > 0):
            status = "not_admissible"
            why = (" crosses a stop between impacts" if min_gap <= 0 else
                   " leaves or reaches a stop the wrong way")
        elif v_max >= self.v_limit:
            status = "slip_limit"
            why = f" reaches the slip limit v = {self.v_limit:g} (the flight law no longer holds)"
        msg = (f"{'stable' if stable else 'unstable'} {label}, period {np.sum(tau):.6g}, "
               f"largest multiplier modulus {np.max(np.abs(mu)):.6g}")
        if status != "ok":
            msg = f"a solution of the shooting equations that{why}: not a motion of the model"
        return ImpactOrbit(multipliers=mu, monodromy=M, stable=stable,
                           admissible=status == "ok", min_gap=min_gap, s_max=s_max,
                           v_max=v_max, status=status, message=msg, **common)

    def label(self) -> str:
        return (f"({self.K}, {self.n}) orbit" if self.forced else
                f"periodic orbit with {self.K} impact{'s' if self.K > 1 else ''}")

    def solve(self, y0, *, tol: float = 1e-11, maxit: int = 30):
        """Newton from ``y0``; returns ``(y, converged)`` (on failure the iterate with the
        smallest residual)."""
        cache = {}

        def ends(y):
            key = y.tobytes()
            if key not in cache:
                cache.clear()
                cache[key] = self.flights(y)
            return cache[key]

        best = [math.inf, np.asarray(y0, float)]

        def F(y):
            try:
                r = self.residual(y, ends(y))
            except (FloatingPointError, ValueError):
                return np.full(len(y), math.nan)
            size = float(np.max(np.abs(r)))
            if size < best[0] and np.all(self.split(y)[2] > 0):
                best[:] = [size, np.array(y, float)]
            return r

        def J(y):
            try:
                return self.jacobian(y, ends(y))
            except (FloatingPointError, ValueError):
                return np.full((len(y), len(y)), math.nan)

        try:
            y, ok = newton(F, y0, J, tol=tol, maxit=maxit, floor=1e-8)
        except (FloatingPointError, ValueError):
            ok = False
        # a failed iteration reports its best iterate (smallest residual, flight times > 0)
        return (y, True) if ok else (best[1], False)


def _check_count(name, value, low, high=None):
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low or \
            (high is not None and value > high):
        rng = f">= {low}" if high is None else f"in {low}..{high}"
        raise OrbitError(f"{name} must be an integer {rng}, got {value!r}")
    return int(value)


def _settled(model, s0, v0, transient):
    """The state ``(s0, v0)`` at t = ``transient`` of the motion simulated from it (default
    start: between the stops, or just off the one stop, at v0 = 0.1)."""
    from ..simulate.simulate import simulate

    if s0 is None:
        lo = [d for d, st in zip(model.numeric.pos, model.stops, strict=True) if st.sign > 0]
        hi = [d for d, st in zip(model.numeric.pos, model.stops, strict=True) if st.sign < 0]
        s0 = 0.5 * (max(lo) + min(hi)) if lo and hi else (
            max(0.0, max(lo) + 0.01) if lo else min(0.0, min(hi) - 0.01))
    v0 = 0.1 if v0 is None else v0
    if transient > 0:
        tr = simulate(model, s0, v0, transient, rtol=1e-10)
        if tr.status != "done":
            raise OrbitError(f"the simulation from s0 = {s0:g}, v0 = {v0:g} ended with status "
                             f"{tr.status!r} before t = {transient:g}; {tr.message}")
        s0, v0 = float(tr.s[-1]), float(tr.v[-1])
    return s0, v0


def _detected_period(model, s0, v0, transient, Tf) -> int | None:
    """The least p <= DETECT_PERIODS forcing periods after which the simulated impacts repeat
    (times shifted by p Tf and speeds to 1e-3 relative: a start for the shooting, which refines
    it), or None (not settled, chaotic, longer)."""
    from ..simulate.simulate import simulate

    s0, v0 = _settled(model, s0, v0, transient)
    # two windows of up to DETECT_PERIODS periods from the first impact (within a period)
    run = simulate(model, s0, v0, transient + (2 * DETECT_PERIODS + 1) * Tf, t0=transient,
                   rtol=1e-10)
    t, v = np.asarray(run.impacts.t, float), np.asarray(run.impacts.v_minus, float)
    if t.size < 2:
        return None
    start = t[0] - 1e-3 * Tf
    tol = 1e-3 * float(np.max(np.abs(v))) + 1e-12
    for p in range(1, DETECT_PERIODS + 1):
        w = p * Tf
        a = (t >= start) & (t < start + w)
        b = (t >= start + w) & (t < start + 2 * w)
        if a.sum() and a.sum() == b.sum() and np.allclose(t[b] - w, t[a], rtol=0, atol=1e-3 * Tf) \
                and np.allclose(v[b], v[a], rtol=0, atol=tol):
            return p
    return None


def _initial_impacts(model, n, K, s0, v0, transient, forced, Tf):
    """Impacts ``(t, v_plus, stop)`` of one period of the simulated motion after a
    transient, as the starting point of the shooting."""
    from ..simulate.simulate import simulate

    s0, v0 = _settled(model, s0, v0, transient)
    horizon = (n * Tf) if forced and K is None else 1e4
    run = simulate(model, s0, v0, transient + horizon + 1e-9, t0=transient, rtol=1e-10,
                   max_impacts=None if K is None else K + 1)
    imp = run.impacts
    want = f"{K} impact(s)" if K is not None else "an impact"
    K = len(imp) if K is None else K
    if len(imp) < K + (0 if forced else 1) or K == 0:
        raise OrbitError(f"the simulated motion has {len(imp)} impact(s) after the transient, "
                         f"not enough for an orbit with {want}; try other s0, v0, "
                         "transient= or impacts=")
    t = np.asarray(imp.t[:K + 1], float)
    return t, np.asarray(imp.v_plus[:K], float), np.asarray(imp.stop[:K], int)


def _from_periodic(orbit: PeriodicOrbit) -> ImpactOrbit:
    """The one-impact orbit of the closed-form finder as a shooting guess."""
    nan = math.nan
    return ImpactOrbit(t=np.array([orbit.t0]), v_minus=np.array([orbit.v_minus]),
                       v_plus=np.array([orbit.v_plus]), stop=np.array([0]),
                       period=orbit.period, n=None, impacts=1,
                       multipliers=np.asarray(orbit.multipliers), monodromy=np.full((2, 2), nan),
                       stable=orbit.stable, admissible=orbit.admissible, min_gap=nan,
                       s_max=orbit.s_max, v_max=nan, residual=0.0)


def _closed_form_start(model, n):
    """A (1, n) orbit of the closed-form finder (linear forced flights, one stop), the stable
    one first, or None."""
    if model.is_autonomous or len(model.stops) != 1:
        return None
    try:
        orbits = periodic_orbits(model, 2 * n)
    except TransformError:
        return None
    return next((o for o in orbits if o.stable), orbits[0] if orbits else None)


def find_orbit(model: ImpactOscillator, *, n: int | None = None, impacts: int | None = None,
               guess: ImpactOrbit | None = None, s0: float | None = None,
               v0: float | None = None, transient: float = 1000.0, rtol: float = 1e-12,
               maxit: int = 30) -> ImpactOrbit:
    """A periodic impacting orbit of ``model`` by multiple shooting (module docstring).

    Parameters
    ----------
    model : ImpactOscillator
        Any model: forced (its orbits are (K, n) orbits) or autonomous (the period unknown).
    n : int, optional
        Forcing periods per orbit period (forced models). Default: 1, or, where that shooting
        does not converge, the least number of forcing periods (up to :data:`DETECT_PERIODS`)
        after which the impacts of the simulated start repeat. Refused for an autonomous
        model.
    impacts : int, optional
        K, impacts per period; default: the number of impacts the simulated motion makes in n
        forcing periods (forced), the number of stops (autonomous).
    guess : ImpactOrbit or PeriodicOrbit, optional
        Start from this orbit's impacts (e.g. the orbit at a nearby parameter value, or one of
        :func:`~vibroimpact.analysis.orbits.periodic_orbits`); its stops, K and n are kept
        (``n`` and ``impacts`` are then not used), its times scaled to the model's forcing
        period.
    s0, v0, transient : float
        Without a guess: the motion simulated from (s0, v0) (default: between the stops, at
        v0 = 0.1) for ``transient`` time units gives the starting impacts.  Where it makes none
        (e.g. the forced stop's non-impacting motion) and the model is linear with one stop, the
        (1, n) orbit of :func:`~vibroimpact.analysis.orbits.periodic_orbits` (the stable one
        first) is the start.
    rtol : float
        Tolerance of the numerical flights (closed-form flights are exact).
    maxit : int
        Newton steps.

    Returns
    -------
    ImpactOrbit
        ``status`` says whether it converged (``"not_converged"`` with its ``residual``
        otherwise) and whether it is a motion of the model.
    """
    check_model(model)
    forced = not model.is_autonomous
    if not forced and n is not None:
        raise OrbitError(f"n (forcing periods) is given, but model {model.name!r} is "
                         "autonomous: its period is an unknown; leave n out")
    detect = forced and n is None and guess is None and impacts is None
    n = _check_count("n", 1 if n is None else n, 1, MAX_PERIODS) if forced else None
    if impacts is not None:
        impacts = _check_count("impacts", impacts, 1)
    maxit = _check_count("maxit", maxit, 1)
    if not (isinstance(transient, (int, float)) and 0 <= transient < math.inf):
        raise OrbitError(f"transient must be a finite number >= 0, got {transient!r}")
    if detect:
        # n = 1 first; where that fails, the period of the simulated start (a (K, n) motion
        # is not a (K, 1) orbit)
        kw = {"s0": s0, "v0": v0, "transient": transient, "rtol": rtol, "maxit": maxit}
        first = find_orbit(model, n=1, **kw)
        if first.converged:
            return first
        p = _detected_period(model, s0, v0, float(transient), _forcing_period(model))
        if p is None or p == 1:
            return first
        other = find_orbit(model, n=p, **kw)
        return other if other.converged else first
    if not (isinstance(rtol, float) and 1e-14 <= rtol <= 1e-6):
        raise OrbitError(f"rtol must be a float in [1e-14, 1e-6], got {rtol!r}")
    if isinstance(guess, PeriodicOrbit):
        guess = _from_periodic(guess)
    if guess is not None:
        if not isinstance(guess, ImpactOrbit) or not guess.converged:
            raise OrbitError("guess must be a converged ImpactOrbit (from find_orbit) or a "
                             "PeriodicOrbit (from periodic_orbits)")
        if int(np.max(guess.stop)) >= len(model.stops):
            raise OrbitError(f"guess hits stop {int(np.max(guess.stop))}, but model "
                             f"{model.name!r} has {len(model.stops)} stop(s)")
        if forced and guess.n is None:      # a PeriodicOrbit: n from its period
            guess = replace(guess, n=max(1, round(guess.period / _forcing_period(model))))
        sh = Shooting(model, guess.stop, guess.n if forced else None, rtol)
        y0 = sh.unknowns(guess)
        if forced:
            # the guess's times belong to its own forcing frequency: rescale them (the phases
            # Omega t are kept)
            y0[0] *= sh.T / guess.period
            y0[-sh.K:] *= sh.T / guess.period
    else:
        Tf = _forcing_period(model) if forced else math.nan
        K = impacts if impacts is not None or forced else len(model.stops)
        try:
            t, V, stops = _initial_impacts(model, n, K, s0, v0, float(transient), forced, Tf)
        except OrbitError:
            closed = _closed_form_start(model, n) if K in (None, 1) else None
            if closed is None:
                raise
            return find_orbit(model, n=n, guess=closed, rtol=rtol, maxit=maxit)
        sh = Shooting(model, stops, n, rtol)
        t_next = t[0] + sh.T if forced else t[sh.K]
        tau = np.diff(np.append(t[:sh.K], t_next))
        y0 = np.concatenate([[t[0]] if forced else [], V, tau])
    y, ok = sh.solve(y0, maxit=maxit)
    prov = Provenance.of(model, method=f"shooting-{sh.flight.kind}",
                         options={"n": n, "impacts": sh.K, "rtol": rtol})
    return sh.orbit(y, ok, prov)
