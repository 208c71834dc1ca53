"""A scipy backend: terminal events, restart after each impact (cross-checks only).

This is the textbook event-driven scheme (as MATLAB's ode23 with events in the paper, Sec. 4.1),
stepped with scipy's own solvers (``scipy.integrate.RK45``, ``DOP853``, ...) and located as
``solve_ivp`` locates terminal events: a sign change of the event function at a step end, then
``brentq`` on the step's dense output. So it can miss a near-grazing impact inside a step;
vibroimpact's own kernels do not. The loop is ``solve_ivp``'s, written out so that the records
are counted and bounded by ``max_records`` as in the compiled backends.
"""

from __future__ import annotations

import numpy as np
import scipy.integrate
from scipy.optimize import brentq

from ..errors import SimulationError
from ._interp import Hermite
from .methods import Status
from .trajectory import Impacts, Trajectory

#: the ``scipy_method`` values: scipy's explicit and implicit OdeSolver classes
SCIPY_METHODS = ("RK45", "RK23", "DOP853", "Radau", "BDF", "LSODA")

#: bytes per record kept: t, s, v, a and the rest flag
REC_BYTES = 5 * 8

EPS = float(np.finfo(float).eps)


def _numeric_rhs(model):
    """A plain-Python F(t, s, v) for scipy (sympy lambdify on math; parameters bound)."""
    import sympy as sp

    from ..model import s_sym, t_sym, v_sym

    F = model.F.xreplace({p.symbol: model.values[p.name] for p in model.parameters})
    return sp.lambdify((t_sym, s_sym, v_sym), F, modules="math")


def simulate_scipy(pb, provenance, describe) -> Trajectory:
    """Event-driven simulation of the problem ``pb`` with scipy's ``pb.scipy_method``.

    Parameters
    ----------
    pb : vibroimpact.simulate._backends.Problem
        The validated request (model, initial state, horizon, tolerances, ``max_impacts``,
        ``max_records``).
    provenance : Provenance
    describe : callable
        The backends' message of a status, ``describe(status, rec, impacts, model, pb,
        bytes_per_record) -> (message, sticking)``: the same text for the same outcome (passed
        in, as the backends module imports this one).
    """
    model, method = pb.model, pb.scipy_method
    if method not in SCIPY_METHODS:
        raise SimulationError(f"scipy_method = {method!r} is not one of "
                              f"{', '.join(SCIPY_METHODS)}")
    solver_class = getattr(scipy.integrate, method)
    F = _numeric_rhs(model)
    pos = [model.stop_position(i) for i in range(len(model.stops))]
    sign = [st.sign for st in model.stops]
    R = [model.numeric_R(i) for i in range(len(model.stops))]
    vlim = model.numeric_v_limit()

    def fun(t, y):
        return (y[1], F(t, y[0], y[1]))

    # event values g (terminal, crossing direction): a stop reached moving into it (g falls
    # through 0), then the slip limit (g = s' - v_limit rises through 0)
    def events(y):
        g = [sign[i] * (y[0] - pos[i]) for i in range(len(pos))]
        return g + [y[1] - vlim] if vlim < np.inf else g

    direction = np.array([-1.0] * len(pos) + ([1.0] if vlim < np.inf else []))

    max_rec, max_imp = pb.max_records, pb.max_impacts
    rec = np.empty((3, min(4096, max_rec)))  # t, s, v per record (a is added at the end)
    n = 0

    def put(t, y):
        nonlocal rec, n
        if n == rec.shape[1]:
            grown = np.empty((3, min(2 * n, max_rec)))
            grown[:, :n] = rec
            rec = grown
        rec[:, n] = (t, y[0], y[1])
        n += 1

    t, y, t_end = pb.t0, np.array([pb.s0, pb.v0]), pb.t_end
    put(t, y)
    imps = []
    nfev = nsteps = 0
    status, message = Status.DONE, ""
    while status == Status.DONE and t < t_end:
        solver = solver_class(fun, t, y, t_end, rtol=pb.rtol, atol=pb.atol)
        g = np.array(events(y))
        active = np.empty(0, dtype=int)
        while True:
            if n >= max_rec:
                status = Status.MAX_RECORDS
                break
            step_message = solver.step()
            nsteps += 1
            if solver.status == "failed":
                status, message = Status.FAILED, f"scipy {method}: {step_message}"
                break
            t_old, t, y = solver.t_old, solver.t, solver.y
            g_new = np.array(events(y))
            # solve_ivp's find_active_events: a crossing in the event's direction
            up, down = (g <= 0) & (g_new >= 0), (g >= 0) & (g_new <= 0)
            active = np.flatnonzero((up & (direction > 0)) | (down & (direction < 0)))
            if active.size:
                sol = solver.dense_output()
                roots = [brentq(lambda tt, k=k, sol=sol: events(sol(tt))[k], t_old, t,
                                xtol=4 * EPS, rtol=4 * EPS) for k in active]
                j = int(np.argmin(roots))
                k, te = int(active[j]), roots[j]
                ye = sol(te)
                break
            g = g_new
            put(t, y)
            if solver.status == "finished":
                break
        nfev += solver.nfev
        if status != Status.DONE or not active.size:
            break
        if k == len(pos):
            put(te, ye)
            t = te
            status = Status.SLIP_LIMIT
            break
        if n + 2 > max_rec:
            status = Status.MAX_RECORDS
            break
        # the impact: both sides recorded at te, the mass restarted from the stop
        vp = -R[k] * ye[1]
        imps.append((te, ye[1], vp, k))
        put(te, ye)
        t, y = te, np.array([pos[k], vp])
        put(t, y)
        if max_imp is not None and len(imps) >= max_imp:
            status = Status.MAX_IMPACTS
        elif abs(vp) < 1e-12:
            status = Status.STICKING
            message = f"impact velocity vanished at t = {te:.10g} (no chatter handling in scipy)"
    t_arr, s_arr, v_arr = rec[:, :n]
    a_arr = np.array([F(a, b, c) for a, b, c in zip(t_arr, s_arr, v_arr, strict=True)])
    imp = np.array(imps, dtype=float).reshape(-1, 4)
    impacts = Impacts(imp[:, 0], imp[:, 1], imp[:, 2], imp[:, 3].astype(int))
    rest = np.zeros_like(t_arr)
    if not message:
        full = np.array([t_arr, s_arr, v_arr, a_arr, rest])
        message = describe(status, full, impacts, model, pb, REC_BYTES)[0]
    return Trajectory(t_arr, s_arr, v_arr, a_arr, impacts, status.label, message, f"scipy-{method}",
                      {"steps": nsteps, "rejected": 0, "rhs_evaluations": nfev,
                       "impacts": len(impacts), "records": n},
                      provenance, [], Hermite(t_arr, s_arr, v_arr, a_arr, rest))
