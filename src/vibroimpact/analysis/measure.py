"""What a simulated stationary motion measures: impact speed, frequency, peak, drift.

The quantities are chosen so that they compare *like with like* with the slow variables of the
theory (Thomsen & Fidlin 2008):

* **impact speed** ``|v-|``, the mean speed just before impact over the last ``window`` impacts.
  After unfolding (Eq. 13/35, ``s = |z| - Delta`` or ``s = Delta - |z|``) and the van der Pol
  transformation (Eq. 15-16), ``z = A sin(psi)``, ``z' = A cos(psi)``, and the impacts happen at
  ``z = 0``, i.e. at ``psi = j pi``. There ``|z'| = A``, and ``|z'| = |s'|``, so

      |v-| = A(psi = j pi -)      exactly,

  the slow amplitude of the theory evaluated just before an impact is the measured impact speed
  (the stationary ``A1inf`` of Eq. 40 is a prediction of this quantity, up to the near-identity
  part of the averaging transformation). For the clearance forms with the energy variable
  (Eq. 47-54, ``s = (2 Delta / pi) Pi(z)``), likewise ``E- = (pi / (2 Delta))^2 v-^2 / 2 + pi^2/8``
  is the slow energy just before an impact.
* **frequency** ``omega = pi / <dt>``, ``<dt>`` the mean time between successive impacts. A
  one-sided stop is hit once per period ``pi / omega`` (Eq. 42); a clearance twice per period
  ``2 pi / omega`` (Eq. 56-57): both give ``omega = pi / <dt>``.
* **peak distance** ``max |s - stop|`` between the first and the last impact of the window, the
  distance from the nearest stop: the peak of the motion (for a one-sided stop at ``-Delta``,
  ``max s + Delta``). It is *not* the slow amplitude: for ``s = |z| - Delta`` the peak is
  ``A(psi = pi/2)``, which differs from ``A(j pi)`` by the oscillating part of ``A``. For a
  clearance it is at most half the clearance.
* **drift**: the relative change of the impact speed across the window, second half against first
  half, ``(mean_2 - mean_1) / mean``. The motion is called *stationary* when ``|drift| < tol``.
  For an exponential approach ``A = Ainf + d exp(-lambda t)`` the distance still left to go is
  ``|drift| / (1 - exp(-lambda T / 2))`` (``T`` the window's duration); it exceeds ``tol`` when the
  approach is slow compared with the window (``lambda T << 1``): widen the window then.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import SimulationError, check_range
from ..results import Provenance, Result, frame
from ..simulate import Impacts, Trajectory, simulate

#: trajectory statuses that end the motion (no further measurement makes sense after them)
_TERMINAL = ("sticking", "slip_limit", "max_steps", "step_too_small", "nonfinite")

#: impacts have ceased when the last one is this many mean intervals before the end
_CEASED_FACTOR = 3.0


@dataclass(frozen=True)
class Measurement(Result):
    """The measured stationary (or not yet stationary) motion of a :class:`Trajectory`.

    Attributes
    ----------
    impact_speed : float
        Mean ``|v-|`` over the last ``n_impacts`` impacts (= the slow amplitude ``A`` at
        ``psi = j pi-``, see the module docstring); ``nan`` without impacts.
    frequency : float
        ``pi / <dt>`` of the impact intervals in the window (one impact per period ``pi/omega``
        at a one-sided stop, two per period ``2 pi/omega`` in a clearance: the same formula);
        ``nan`` below two impacts.
    peak_distance : float
        Largest distance from the nearest stop reached between the first and last impact of the
        window (the peak of the motion); ``nan`` below two impacts.
    drift : float
        ``(mean_2 - mean_1) / mean`` of the impact speed, halves of the window; ``nan`` below
        four impacts.
    stationary : bool
        ``|drift| < tol`` over a full window of impacts that still continue.
    n_impacts : int
        Impacts used (``min(window, impacts available)``).
    status : str
        ``"stationary"``, ``"not_stationary"``, ``"too_few_impacts"``, ``"no_impacts"``
        (none at all, or they ceased), or the trajectory's terminal status (``"sticking"``,
        ``"slip_limit"``, ``"max_steps"``, ``"step_too_small"``, ``"nonfinite"``).
    message : str
        What was measured, or why the motion is not (yet) stationary, in words.
    provenance : Provenance
        The trajectory's (model, parameters, its options), with ``method="measure"`` and the
        options ``window``, ``tol`` and ``simulation_method``.
    t_first, t_last : float
        Times of the first and last impact of the window (``nan`` without impacts).
    t_end : float
        End of the measured trajectory.
    """

    impact_speed: float
    frequency: float
    peak_distance: float
    drift: float
    stationary: bool
    n_impacts: int
    status: str
    message: str
    provenance: Provenance
    t_first: float = math.nan
    t_last: float = math.nan
    t_end: float = math.nan

    @property
    def window(self) -> int:
        return self.provenance.options["window"]

    @property
    def tol(self) -> float:
        return self.provenance.options["tol"]

    def _numbers(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("impact_speed", "frequency", "peak_distance",
                                              "drift", "stationary", "n_impacts", "t_first",
                                              "t_last", "t_end")}

    def to_dict(self) -> dict[str, Any]:
        """Status, message, provenance and the measured numbers (JSON- and CSV-friendly)."""
        return {**self._base_dict(), **self._numbers()}

    def to_frame(self):
        """One row: the measured numbers, the window and the tolerance."""
        return frame([{**self._numbers(), "window": self.window, "tol": self.tol,
                       "status": self.status}])


def measure(traj: Trajectory, *, window: int = 50, tol: float = 1e-4) -> Measurement:
    """Measure the motion of ``traj`` over its last ``window`` impacts.

    Parameters
    ----------
    traj : Trajectory
        From :func:`vibroimpact.simulate` (or :func:`simulate_to_stationarity`).
    window : int
        Number of trailing impacts to average over (>= 4). Choose it to hold several periods of
        the slowest oscillation of the impact speed (period-k motions need ``window >> k``).
    tol : float
        Drift below which the motion counts as stationary.

    Returns
    -------
    Measurement
        Never raises for a motion that is not stationary: the status and message say why.
    """
    if not isinstance(traj, Trajectory):
        raise SimulationError(f"traj must be a Trajectory (from vibroimpact.simulate), "
                              f"got {type(traj).__name__}")
    window = _check_window(window)
    tol = check_range("tol", tol, 0.0, None, low_open=True, error=SimulationError)
    imp = traj.impacts
    n_all = len(imp)
    t_end = float(traj.t[-1])
    prov = traj.provenance.replace(method="measure",
                                   options={"window": window, "tol": tol,
                                            "simulation_method": traj.provenance.method})
    base = {"provenance": prov, "t_end": t_end}
    if n_all == 0:
        status = traj.status if traj.status in _TERMINAL else "no_impacts"
        msg = (traj.message if status != "no_impacts" else
               f"no impacts until t = {t_end:g}: the motion does not reach a stop")
        return Measurement(math.nan, math.nan, math.nan, math.nan, False, 0, status, msg,
                           **base)

    n = min(window, n_all)
    t_imp = imp.t[n_all - n:]
    speed = np.abs(imp.v_minus[n_all - n:])
    impact_speed = float(np.mean(speed))
    dt = np.diff(t_imp)
    frequency = math.pi / float(np.mean(dt)) if n >= 2 else math.nan
    peak = _peak_distance(traj, t_imp[0], t_imp[-1]) if n >= 2 else math.nan
    drift = _drift(speed, n_stops=len(traj.provenance.stops) or 1)
    base |= {"t_first": float(t_imp[0]), "t_last": float(t_imp[-1])}
    values = (impact_speed, frequency, peak, drift)

    if traj.status in _TERMINAL:
        return Measurement(*values, False, n, traj.status, traj.message, **base)
    gap = t_end - float(t_imp[-1])
    mean_dt = float(np.mean(dt)) if n >= 2 else math.inf
    if n >= 2 and gap > _CEASED_FACTOR * mean_dt:
        msg = (f"no impacts since t = {t_imp[-1]:.6g} (the motion no longer reaches a stop; "
               f"{n_all} impacts before, the last at speed {speed[-1]:.4g})")
        return Measurement(*values, False, n, "no_impacts", msg, **base)
    if n < window:
        msg = (f"too few impacts: {n_all} < window = {window}; simulate longer "
               f"(until t > {t_end:g}) or reduce the window")
        return Measurement(*values, False, n, "too_few_impacts", msg, **base)
    if abs(drift) < tol:
        msg = (f"stationary: impact speed {impact_speed:.6g} (drift {drift:.2g} < tol {tol:g} "
               f"over the last {n} impacts), frequency {frequency:.6g}")
        return Measurement(*values, True, n, "stationary", msg, **base)
    word = "growing" if drift > 0 else "decaying"
    msg = (f"not stationary: impact speed still changing by {_percent(drift)} over the window "
           f"of {n} impacts ({word}; tol {tol:g}); simulate longer")
    return Measurement(*values, False, n, "not_stationary", msg, **base)


def simulate_to_stationarity(model, s0: float, v0: float, *, t_chunk: float, t_max: float,
                             tol: float = 1e-4, window: int = 50, t0: float = 0.0,
                             **simulate_kwargs) -> tuple[Trajectory, Measurement]:
    """Simulate in chunks of ``t_chunk`` until the motion is stationary or ``t = t_max``.

    Each chunk continues from the last state of the previous one (``vibroimpact.simulate``
    with ``t0`` = the previous end); after each chunk the last ``window`` impacts are measured
    with :func:`measure`. The loop stops when the motion is stationary, when the trajectory ends
    (sticking, slip limit, failure) or at ``t_max``; the measurement says which.

    Parameters
    ----------
    model : ImpactOscillator
    s0, v0 : float
        Initial state at ``t0``.
    t_chunk : float
        Length of one chunk (> 0); a chunk should hold at least ``window`` impacts.
    t_max : float
        Latest end time (> t0).
    tol, window
        As in :func:`measure`.
    **simulate_kwargs
        Passed to :func:`vibroimpact.simulate` (``rtol``, ``method``, ...).

    Returns
    -------
    (Trajectory, Measurement)
        The whole simulated motion (chunks joined into one trajectory, ``traj(t)`` dense on all
        of it) and the measurement of its last window.
    """
    t_chunk = check_range("t_chunk", t_chunk, 0.0, None, low_open=True, error=SimulationError)
    t_max = check_range("t_max", t_max, error=SimulationError)
    if t_max <= t0:
        raise SimulationError(f"t_max = {t_max:g} must be greater than t0 = {t0:g}")
    window = _check_window(window)
    for key in ("t_end", "t0"):
        if key in simulate_kwargs:
            raise SimulationError(f"{key} is set by simulate_to_stationarity (use t_max, t0)")
    chunks: list[Trajectory] = []
    t, s, v = float(t0), float(s0), float(v0)
    while True:
        t_next = min(t + t_chunk, t_max)
        if t_max - t_next < 1e-9 * max(1.0, abs(t_max)):
            t_next = t_max
        tr = simulate(model, s, v, t_next, t0=t, **simulate_kwargs)
        chunks.append(tr)
        m = measure(_join(_tail(chunks, window)), window=window, tol=tol)
        t = float(tr.t[-1])
        if m.stationary or tr.status != "done" or t >= t_max:
            break
        s, v = float(tr.s[-1]), float(tr.v[-1])
    full = _join(chunks)
    if not m.stationary and m.status not in _TERMINAL and t >= t_max:
        m = replace(m, message=m.message + f" (reached t_max = {t_max:g})")
    return full, m


# ------------------------------------------------------------------------------- helpers
def _check_window(window) -> int:
    try:
        w = int(window)
    except (TypeError, ValueError):
        raise SimulationError(f"window must be an integer >= 4, got {window!r}") from None
    if w != window or w < 4:
        raise SimulationError(f"window = {window!r} must be an integer >= 4 (impacts)")
    return w


def _percent(x: float) -> str:
    p = abs(x) * 100
    return f"{p:.2g}%" if p < 10 else f"{p:.0f}%"


def _drift(speed: np.ndarray, *, n_stops: int) -> float:
    """(mean of the last h - mean of the first h) / mean, h = n // 2 (even with two stops).

    With two stops the speeds may alternate (asymmetric motion); equal, even half lengths
    cancel that alternation instead of reading it as a drift.
    """
    n = speed.shape[0]
    h = n // 2
    if n_stops > 1 and h % 2 and h > 1:
        h -= 1
    if h < 2:
        return math.nan
    mean = float(np.mean(speed))
    if mean == 0.0:
        return math.nan
    return float((np.mean(speed[n - h:]) - np.mean(speed[:h])) / mean)


def _peak_distance(traj: Trajectory, ta: float, tb: float) -> float:
    """max over [ta, tb] of the distance from the nearest stop, turning points located on the
    dense output (``v = 0`` bracketed between records, bisection on ``traj(t)``)."""
    stops = np.array([st["position"] for st in traj.provenance.stops], dtype=float)
    t, s, v = traj.t, traj.s, traj.v
    i0 = int(np.searchsorted(t, ta, side="left"))
    i1 = int(np.searchsorted(t, tb, side="right"))
    ts, ss, vs = t[i0:i1], s[i0:i1], v[i0:i1]
    cand = [ss]
    # a turning point between two records: v changes sign over a flight (not across an
    # impact, whose two records share the same t)
    lo, hi = ts[:-1], ts[1:]
    sel = (vs[:-1] * vs[1:] < 0.0) & (hi > lo)
    if sel.any():
        a, b = lo[sel].copy(), hi[sel].copy()
        va = vs[:-1][sel]
        for _ in range(60):
            mid = 0.5 * (a + b)
            _, vm = traj(mid)
            left = np.sign(vm) == np.sign(va)
            a = np.where(left, mid, a)
            b = np.where(left, b, mid)
            if np.max(b - a) <= 1e-15 * max(1.0, abs(tb)):
                break
        sm, _ = traj(0.5 * (a + b))
        cand.append(np.asarray(sm))
    pts = np.concatenate(cand)
    if stops.size == 0:
        return float(np.max(np.abs(pts)))
    dist = np.min(np.abs(pts[:, None] - stops[None, :]), axis=1)
    peak = float(np.max(dist))
    # between two stops the distance from the nearer one is largest at their midpoint, which
    # a flight may cross without turning: count it when s passes it
    pos = np.unique(stops)
    for lo_stop, hi_stop in zip(pos[:-1], pos[1:], strict=True):
        mid = 0.5 * (lo_stop + hi_stop)
        side = np.sign(ss - mid)
        if side.size and (np.any(side == 0.0) or np.any(side[:-1] * side[1:] < 0.0)):
            peak = max(peak, float(0.5 * (hi_stop - lo_stop)))
    return peak


def _tail(chunks: list[Trajectory], window: int) -> list[Trajectory]:
    """The trailing chunks that together hold at least ``window + 1`` impacts (or all)."""
    count = 0
    for k in range(len(chunks) - 1, -1, -1):
        count += len(chunks[k].impacts)
        if count > window:
            return chunks[k:]
    return chunks


class _Chunked:
    """Dense output of joined chunks: each query goes to the chunk that holds it (the later
    one at a shared boundary: right-continuous, as a single trajectory)."""

    def __init__(self, chunks: list[Trajectory]):
        self.chunks = chunks
        self.starts = np.array([c.t[0] for c in chunks[1:]])

    def __call__(self, tq):
        tq = np.asarray(tq, dtype=float)
        k = np.searchsorted(self.starts, tq, side="right")
        s = np.empty(tq.shape)
        v = np.empty(tq.shape)
        for j in np.unique(k):
            sel = k == j
            c = self.chunks[int(j)]
            sj, vj = c(np.clip(tq[sel], c.t[0], c.t[-1]))
            s[sel], v[sel] = sj, vj
        return s, v


def _join(chunks: list[Trajectory]) -> Trajectory:
    """One Trajectory from consecutive chunks (each starting at the previous one's end)."""
    if len(chunks) == 1:
        return chunks[0]
    first, last = chunks[0], chunks[-1]

    def cat(name):
        # the first record of a later chunk repeats the last record of the one before
        return np.concatenate([getattr(first, name)] + [getattr(c, name)[1:] for c in chunks[1:]])

    imps = [c.impacts for c in chunks]
    impacts = Impacts(np.concatenate([i.t for i in imps]),
                      np.concatenate([i.v_minus for i in imps]),
                      np.concatenate([i.v_plus for i in imps]),
                      np.concatenate([i.stop for i in imps]))
    counters: dict[str, int] = {}
    for c in chunks:
        for key, val in c.counters.items():
            counters[key] = counters.get(key, 0) + int(val)
    counters["impacts"] = len(impacts)
    t = cat("t")
    counters["records"] = int(t.shape[0])
    prov = first.provenance.replace(options={"t_end": float(last.t[-1]),
                                             "chunks": len(chunks)})
    message = last.message
    if last.status == "done":
        message = (f"reached t_end = {last.t[-1]:g} with {len(impacts)} impacts "
                   f"({len(chunks)} chunks)")
    sticking = [x for c in chunks for x in c.sticking]
    return Trajectory(t, cat("s"), cat("v"), cat("a"), impacts, last.status, message,
                      last.method, counters, prov, sticking, _Chunked(chunks))


__all__ = ["Measurement", "measure", "simulate_to_stationarity"]
