"""A scipy ``solve_ivp`` backend: terminal events, restart after each impact (cross-checks only).

This is the textbook event-driven scheme (as MATLAB's ode23 with events in the paper, Sec. 4.1).
It inherits solve_ivp's event detection, which looks for sign changes at step ends only, so it
can miss a near-grazing impact inside a step; vibroimpact's own kernels do not.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import solve_ivp

from ..results import Provenance
from ._interp import Hermite
from .methods import Status
from .trajectory import Impacts, Trajectory


def _numeric_rhs(model):
    """A plain-Python F(t, s, v) for scipy (sympy lambdify on math; parameters bound)."""
    import sympy as sp

    from ..model import s_sym, t_sym, v_sym

    F = model.F.xreplace({p.symbol: model.values[p.name] for p in model.parameters})
    return sp.lambdify((t_sym, s_sym, v_sym), F, modules="math")


def simulate_scipy(model, s0, v0, t0, t_end, *, rtol: float, atol: float,
                   provenance: Provenance, method: str = "RK45",
                   max_impacts: int | None = None) -> Trajectory:
    """Event-driven simulation with ``scipy.integrate.solve_ivp`` (see module docstring)."""
    F = _numeric_rhs(model)
    pos = [model.stop_position(i) for i in range(len(model.stops))]
    sign = [st.sign for st in model.stops]
    R = [model.numeric_R(i) for i in range(len(model.stops))]
    vlim = model.numeric_v_limit()

    def fun(t, y):
        return (y[1], F(t, y[0], y[1]))

    events = []
    for i in range(len(pos)):
        def ev(t, y, i=i):
            return sign[i] * (y[0] - pos[i])
        ev.terminal = True
        ev.direction = -1
        events.append(ev)
    if vlim < np.inf:
        def slip(t, y):
            return y[1] - vlim
        slip.terminal = True
        slip.direction = 1
        events.append(slip)
    ts, ss, vs, imps = [], [], [], []
    t, y = t0, np.array([s0, v0])
    nfev = nsteps = 0
    status, message = Status.DONE, ""
    while t < t_end:
        sol = solve_ivp(fun, (t, t_end), y, method=method, rtol=rtol, atol=atol, events=events)
        nfev += sol.nfev
        nsteps += max(len(sol.t) - 1, 0)
        ts.append(sol.t)
        ss.append(sol.y[0])
        vs.append(sol.y[1])
        if sol.status != 1:
            if sol.status < 0:
                status, message = Status.FAILED, sol.message
            break
        hit = [k for k, te in enumerate(sol.t_events) if len(te)]
        k = hit[0]
        te, ye = sol.t_events[k][0], sol.y_events[k][0]
        if k == len(pos):
            status = Status.SLIP_LIMIT
            message = f"s' reached v_limit = {vlim:g} at t = {te:.10g}"
            break
        vp = -R[k] * ye[1]
        imps.append((te, ye[1], vp, k))
        ts.append(np.array([te]))
        ss.append(np.array([pos[k]]))
        vs.append(np.array([vp]))
        t, y = te, np.array([pos[k], vp])
        if max_impacts is not None and len(imps) >= max_impacts:
            status = Status.MAX_IMPACTS
            message = f"stopped after max_impacts = {len(imps)} impacts at t = {te:.6g}"
            break
        if abs(vp) < 1e-12:
            status = Status.STICKING
            message = f"impact velocity vanished at t = {te:.10g} (no chatter handling in scipy)"
            break
    t_arr, s_arr, v_arr = np.concatenate(ts), np.concatenate(ss), np.concatenate(vs)
    a_arr = np.array([F(a, b, c) for a, b, c in zip(t_arr, s_arr, v_arr, strict=True)])
    imp = np.array(imps, dtype=float).reshape(-1, 4)
    impacts = Impacts(imp[:, 0], imp[:, 1], imp[:, 2], imp[:, 3].astype(int))
    if not message:
        message = f"reached t_end = {t_end:g} with {len(impacts)} impacts (scipy {method})"
    rest = np.zeros_like(t_arr)
    return Trajectory(t_arr, s_arr, v_arr, a_arr, impacts, status.label, message, f"scipy-{method}",
                      {"steps": nsteps, "rejected": 0, "rhs_evaluations": nfev,
                       "impacts": len(impacts), "records": len(t_arr)},
                      provenance, [], Hermite(t_arr, s_arr, v_arr, a_arr, rest))
