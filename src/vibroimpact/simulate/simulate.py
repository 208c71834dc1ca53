"""``simulate(model, s0, v0, t_end)``: the event-driven reference simulation."""

from __future__ import annotations

import math

import numpy as np

from ..errors import SimulationError, VibroImpactError, check_range
from ..model import ImpactOscillator
from ..results import Provenance
from . import _impact as K
from ._stitching import KIND_CONSTANT, KIND_OSCILLATOR
from ._stitching import stitch as stitch_kernel
from .trajectory import Impacts, Trajectory, _Hermite, _LinearFlight, _RKDense

METHODS = ("auto", "stitch", "dopri5", "dop853", "scipy")


def _stitch_kind(model: ImpactOscillator):
    """(kind, f0, k, c) if the flights have a closed form handled by stitching, else None."""
    lin = model.numeric.linear
    if lin is None:
        return None
    f0, k, c = lin
    if k == 0.0 and c == 0.0:
        return KIND_CONSTANT, f0, k, c
    if k > 0.0 and c * c < 4.0 * k * (1.0 - 1e-12):
        return KIND_OSCILLATOR, f0, k, c
    return None


def simulate(model: ImpactOscillator, s0: float, v0: float, t_end: float, *, t0: float = 0.0,
             rtol: float = 1e-10, atol: float | None = None, method: str = "auto",
             max_step: float | None = None, chatter_velocity: float | None = None,
             max_impacts: int | None = None, max_steps: int = 100_000_000,
             scipy_method: str = "RK45", dense_output: bool = True) -> Trajectory:
    """Simulate ``s'' = F(s, s', t)`` with impacts ``s'+ = -R s'-`` from (s0, v0) to t_end.

    Parameters
    ----------
    model : ImpactOscillator
        E.g. ``vibroimpact.model("oscillator-stop", beta=0.01)``.
    s0, v0 : float
        Initial displacement and velocity; ``s0`` must respect every stop. Starting on a stop
        and moving into it is an impact at ``t0``.
    t_end : float
        Final time, > t0.
    rtol, atol : float
        Local error tolerances of the integrator (``atol`` defaults to ``rtol``); ignored by
        exact stitching except for the chatter threshold.
    method : {"auto", "stitch", "dopri5", "dop853", "scipy"}
        ``"stitch"``: exact closed-form flights (models linear between impacts, e.g.
        oscillator-stop, mass-clearance, friction-clearance with h2 = h3 = 0);
        ``"dopri5"``: compiled adaptive Dormand-Prince 5(4) with dense output and grazing-safe
        event location; ``"dop853"``: the same with Dormand-Prince 8(5,3) and its 7th-order
        dense output, for tight tolerances and long runs; ``"scipy"``: ``solve_ivp`` with
        terminal events (cross-checks only); ``"auto"``: stitch where possible, else dop853
        for rtol < 1e-8 and dopri5 otherwise.
    max_step : float, optional
        Largest integrator step (default: none). Independently, every step is kept below
        2 / (sqrt|dF/ds| + |dF/dv|), 2 rad of the local motion (less than the pi between
        velocity zeros), because the grazing detection assumes the velocity changes sign at
        most once per step.
    chatter_velocity : float, optional
        Rebound speed below which a chatter sequence (flights shrinking geometrically towards
        the stop, force pushing into it) is summed in closed form and the mass put at rest on
        the stop (default ``max(1e-6 * scale, 10 * atol)``, scale = the initial |s|, |v|).
    max_impacts : int, optional
        Stop (status ``"max_impacts"``) after this many impacts.
    dense_output : bool
        Keep the integrator's own interpolant of every step (order 4 for dopri5, 7 for dop853),
        so that ``traj(t)`` is as accurate as the steps; ``False`` saves memory on very long
        runs and interpolates by quintic Hermite on (s, s', s'') instead.

    Returns
    -------
    Trajectory
    """
    if not isinstance(model, ImpactOscillator):
        raise SimulationError(f"model must be an ImpactOscillator (see vibroimpact.model), "
                              f"got {type(model).__name__}")
    if method not in METHODS:
        raise SimulationError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    s0 = check_range("s0", s0, error=SimulationError)
    v0 = check_range("v0", v0, error=SimulationError)
    t0 = check_range("t0", t0, error=SimulationError)
    t_end = check_range("t_end", t_end, error=SimulationError)
    if t_end <= t0:
        raise SimulationError(f"t_end = {t_end:g} must be greater than t0 = {t0:g}")
    rtol = check_range("rtol", rtol, 1e-14, 1e-2, error=SimulationError)
    atol = rtol if atol is None else check_range("atol", atol, 0.0, 1.0, low_open=True,
                                                 error=SimulationError)
    h_max = math.inf if max_step is None else check_range("max_step", max_step, 0.0, None,
                                                          low_open=True, error=SimulationError)
    try:
        model.check_state(s0, v0)
    except VibroImpactError as exc:
        raise SimulationError(str(exc)) from None
    num = model.numeric
    pos, sign, R = np.array(num.pos), np.array(num.sign), np.array(num.R)
    vlim = num.v_limit
    if v0 >= vlim:
        raise SimulationError(f"v0 = {v0:g} must be below v_limit = {vlim:g} (the model's law "
                              "holds only while s' < v_limit)")
    scale = max(abs(s0), abs(v0), *(abs(d) for d in num.pos), 1e-3)
    chatter_v = (max(1e-6 * scale, 10.0 * atol) if chatter_velocity is None
                 else check_range("chatter_velocity", chatter_velocity, 0.0, None,
                                  error=SimulationError))
    if max_impacts is not None and int(max_impacts) < 1:
        raise SimulationError(f"max_impacts = {max_impacts} must be a positive integer")

    kind = _stitch_kind(model)
    if method == "auto":
        method = "stitch" if kind is not None else ("dop853" if rtol < 1e-8 else "dopri5")
    if method == "stitch" and kind is None:
        raise SimulationError(f"method 'stitch' needs flights linear in (s, v) with constant "
                              f"coefficients (damped oscillator or free mass); model "
                              f"{model.name!r} has F = {model.F}; use method='dopri5'")
    options = {"rtol": rtol, "atol": atol, "method": method, "max_step": h_max,
               "chatter_velocity": chatter_v}
    provenance = Provenance.of(model, method=method,
                               options={**options, "s0": s0, "v0": v0, "t0": t0,
                                        "t_end": t_end})
    if method == "scipy":
        from .reference import simulate_scipy

        return simulate_scipy(model, s0, v0, t0, t_end, rtol=rtol, atol=atol,
                              method=scipy_method, max_impacts=max_impacts,
                              provenance=provenance)

    p = np.array(num.p, dtype=float)
    # an initial state on a stop, moving into it (or resting while pushed): impact / rest now
    state = np.array([t0, s0, v0, 0.0, -1.0])
    for i in range(len(pos)):
        if s0 == pos[i] and sign[i] * v0 <= 0.0:
            a_away = sign[i] * _force(model, p, t0, pos[i])
            if sign[i] * v0 < 0.0:
                state[2] = -R[i] * v0
                pre_impact = (t0, v0, state[2], i)
                break
            if a_away < 0.0:
                state[4] = i
    else:
        pre_impact = None
    imp_cap = max_impacts if max_impacts is not None else 1 << 62

    # one growing buffer per output, columns = records (rows contiguous: t, s, v, a, rest)
    if method == "stitch":
        n_cap = 1024
    else:
        q = 0.125 if method == "dop853" else 0.2  # step ~ tolerance^(1/(order+1))
        n_cap = int(min(1 << 22, (t_end - t0) / min(h_max, 1.0, 2.0 * rtol**q) + 64))
    rec = np.empty((5, n_cap))
    m_dense = 7 if method == "dop853" else 4
    # the kernel writes column n for every record n >= 1 it makes (columns 0, 1: set here)
    dco = np.empty((2 * m_dense, n_cap if dense_output and method != "stitch" else 0))
    dco[:, :2] = 0.0
    imp = np.empty((4, int(min(256, imp_cap))))
    cnt = np.zeros(K.N_COUNTERS, dtype=np.int64)
    rec[:, 0] = (t0, s0, v0, 0.0, 1.0 if state[4] >= 0 else 0.0)
    cnt[K.C_RECORDS] = 1
    if pre_impact is not None:
        rec[:, 1] = (t0, s0, state[2], 0.0, 0.0)
        imp[:, 0] = pre_impact
        cnt[K.C_RECORDS], cnt[K.C_IMPACTS] = 2, 1
    h = min(h_max, 0.5 * rtol ** (0.125 if method == "dop853" else 0.2))  # first trial step
    if method == "stitch":
        kd, f0, k, c = kind
    else:
        integrate = _kernels(model).integrate
    while True:
        state[3] = h
        if method == "stitch":
            status = stitch_kernel(state[0], state[1], state[2], t_end, kd, f0, k, c, pos, sign,
                                   R, chatter_v, vlim, rec, imp, cnt, state)
        else:
            status = integrate(state[0], state[1], state[2], state[3], t_end, p, pos, sign, R,
                               vlim, rtol, atol, h_max, num.autonomous, chatter_v,
                               max_steps, 8 if method == "dop853" else 5, rec, imp, cnt, state,
                               dco)
        h = state[3] if state[3] > 0 else h
        done = (state[0] - t0) / (t_end - t0)  # fraction of the run behind: size the buffers
        if status == K.RECORDS_FULL:
            cap = _capacity(rec.shape[1], cnt[K.C_RECORDS], done)
            if dco.shape[1]:
                dco = _grow(dco, cnt[K.C_RECORDS], cap)
            rec = _grow(rec, cnt[K.C_RECORDS], cap)
        elif status == K.IMPACTS_FULL:
            if cnt[K.C_IMPACTS] >= imp_cap:
                status = -1
                break
            imp = _grow(imp, cnt[K.C_IMPACTS],
                        int(min(_capacity(imp.shape[1], cnt[K.C_IMPACTS], done), imp_cap)))
        else:
            break
    n, m = int(cnt[K.C_RECORDS]), int(cnt[K.C_IMPACTS])
    rec = rec[:, :n].copy() if n < rec.shape[1] // 2 else rec[:, :n]
    dco = dco[:, :n].copy() if n < dco.shape[1] // 2 else dco[:, :n]
    # accelerations at the initial record(s), before and after an impact at t0
    for j in range(2 if pre_impact is not None else 1):
        if rec[4, j] == 0.0:
            rec[3, j] = _force(model, p, rec[0, j], rec[1, j], rec[2, j])
    impacts = Impacts(imp[0, :m].copy(), imp[1, :m].copy(), imp[2, :m].copy(),
                      imp[3, :m].astype(int))
    status_name, message, sticking = _describe(status, rec, impacts, model, t_end, vlim)
    cdict = {"steps": int(cnt[K.C_STEPS]), "rejected": int(cnt[K.C_REJECTED]),
             "rhs_evaluations": int(cnt[K.C_RHS]), "impacts": len(impacts),
             "records": n}
    t, s, v, a, rest = rec
    if method == "stitch":
        interp = _LinearFlight(t, s, v, rest, f0, k, c)
    else:
        interp = _RKDense(t, s, v, rest, dco) if dco.shape[1] else _Hermite(t, s, v, a, rest)
    return Trajectory(t, s, v, a, impacts, status_name, message, method, cdict, provenance,
                      sticking, interp)


def _capacity(cap, n, done):
    """New size of a full buffer of size cap holding n entries after a fraction done of the run:
    n / done projected to the end plus 1/8 (one growth, no final copy, for steady rates),
    at least doubled (geometric growth when the rate rises), at most x16."""
    want = 1.125 * n / done + 64 if done > 0.0 else math.inf
    return int(min(max(want, 2 * cap), 16 * cap))


def _grow(buf, n, cap):
    """A larger copy of buf with its first n columns."""
    new = np.empty((buf.shape[0], cap))
    new[:, :n] = buf[:, :n]
    return new


def _kernels(model):
    """The compiled kernel module of ``model``, memoised on the (immutable) instance."""
    mod = model.__dict__.get("_vi_kernels")
    if mod is None:
        from .codegen import kernel_module

        mod = kernel_module(model)
        model.__dict__["_vi_kernels"] = mod
    return mod


def _force(model, p, t, s, v=0.0):
    """F(t, s, v) of the model (the stitching kinds are linear: no compilation needed)."""
    lin = model.numeric.linear
    if lin is not None:
        return lin[0] - lin[1] * s - lin[2] * v
    return float(_kernels(model).rhs(t, s, v, p))


def _describe(status, rec, impacts, model, t_end, vlim):
    """Status name, message and sticking intervals from the kernel's status code."""
    t = rec[0]
    sticking = _rest_intervals(rec, model) if rec[4].any() else []
    if status == -1:
        return ("max_impacts", f"stopped after max_impacts = {len(impacts)} impacts at "
                f"t = {t[-1]:.6g}", sticking)
    name = K.STATUS_NAMES[status]
    if status == K.DONE:
        msg = f"reached t_end = {t_end:g} with {len(impacts)} impacts"
        if sticking:
            msg += f"; rested on a stop during {len(sticking)} interval(s)"
    elif status == K.STICKING:
        t0s, _, k = sticking[-1]
        msg = (f"chatter accumulated at t = {t0s:.10g}: the mass rests on stop {k} "
               f"(s = {rec[1, -1]:g}) from then until t_end = {t_end:g}, the force pressing it "
               "against the stop")
    elif status == K.SLIP_LIMIT:
        msg = (f"s' reached v_limit = {vlim:g} at t = {t[-1]:.10g}: the friction law of model "
               f"{model.name!r} holds only for pure slip (s' < v_b); stick-slip is not modelled, "
               "so the simulation ends here")
    elif status == K.MAX_STEPS:
        msg = f"step budget exhausted at t = {t[-1]:.6g}; raise max_steps or loosen rtol"
    elif status == K.STEP_TOO_SMALL:
        msg = (f"step size underflow at t = {t[-1]:.10g}: the equation is too stiff or singular "
               "there")
    else:
        msg = f"non-finite state at t = {t[-1]:.10g}: the solution blows up"
    return name, msg, sticking


def _rest_intervals(rec, model):
    """(t_start, t_end, stop) of each run of resting records (rest flag = rec[4])."""
    t = rec[0]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], (rec[4] > 0).astype(np.int8), [0]])))
    out = []
    for j, k in zip(edges[::2], edges[1::2] - 1, strict=True):
        end = t[k + 1] if k + 1 < t.shape[0] else t[k]
        out.append((float(t[j]), float(end), _nearest_stop(model, rec[1, j])))
    return out


def _nearest_stop(model, s):
    d = [abs(x - s) for x in model.numeric.pos]
    return int(np.argmin(d))


__all__ = ["simulate", "METHODS", "math"]
