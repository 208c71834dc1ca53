"""Exact closed-form stitching for flights that are linear: ``s'' = f0 - k s - c s'`` (numba only).

Two flight kinds have closed forms here: the under-damped oscillator (k > 0, c^2 < 4k; the
oscillator-stop of Eq. 11 and the linear friction-clearance of Eq. 43 with h2 = h3 = 0) and the
constant-acceleration flight (k = c = 0; the mass in a clearance of Eq. 23). The first impact of a
flight is found by bracketing on the monotone pieces of s(t) (between consecutive zeros of the
velocity, known in closed form) and a safeguarded Newton iteration on the closed form, so no impact
can be missed, grazing ones included.
"""

import math

import numpy as np
from numba import njit

from vibroimpact.simulate._impact import (
    capacity,
    chatter_accumulation_time,
    grow,
    record,
    record_impact,
)
from vibroimpact.simulate._layout import (
    C_IMPACTS,
    C_RECORDS,
    C_STEPS,
    DONE,
    I_KIND,
    IMPACTS_FULL,
    KIND_CONSTANT,
    KIND_OSCILLATOR,
    MAX_IMPACTS,
    MAX_RECORDS,
    O_CHATTER,
    O_T_END,
    O_VLIM,
    P_POS,
    P_R,
    P_SIGN,
    RECORDS_FULL,
    S_H,
    S_S,
    S_STUCK,
    S_T,
    S_V,
    SLIP_LIMIT,
    STICKING,
)


@njit(cache=True, error_model="numpy")
def flight(kind, x0, v0, tau, beta, wd, f0):
    """State after a flight of duration tau. For the oscillator, x0 is s - s_eq."""
    if kind == KIND_CONSTANT:
        return x0 + v0 * tau + 0.5 * f0 * tau * tau, v0 + f0 * tau
    e = math.exp(-beta * tau)
    c = math.cos(wd * tau)
    s = math.sin(wd * tau)
    k = beta * beta + wd * wd
    x = e * (x0 * c + (v0 + beta * x0) / wd * s)
    v = e * (v0 * c - (k * x0 + beta * v0) / wd * s)
    return x, v


@njit(cache=True, error_model="numpy")
def _guess(x0, v0, beta, wd, g_off, a, b):
    """Start for Newton in [a, b]: x = X exp(-beta tau) sin(wd tau + phi) = g_off with the
    decay frozen at the middle of the bracket (exact for beta = 0)."""
    B = (v0 + beta * x0) / wd
    X = math.hypot(x0, B)
    phi = math.atan2(x0, B)
    y = g_off * math.exp(beta * 0.5 * (a + b)) / X
    y = min(1.0, max(-1.0, y))
    c1 = math.asin(y)
    for c in (c1, math.pi - c1):
        n = math.ceil((a * wd - (c - phi)) / (2.0 * math.pi))
        tau = (c - phi + 2.0 * math.pi * n) / wd
        if a < tau < b:
            return tau
    return 0.5 * (a + b)


@njit(cache=True, error_model="numpy")
def _impact_time_oscillator(x0, v0, beta, wd, g_off, sign, tmax):
    """First tau in (0, tmax] with sign*(x(tau) - g_off) = 0, or -1.

    g_off = pos - s_eq. The velocity vanishes at wd*tau = pi/2 - phi + n*pi, phi =
    atan2(q, v0), q = (k x0 + beta v0)/wd: between those zeros x is monotone.
    """
    k = beta * beta + wd * wd
    q = (k * x0 + beta * v0) / wd
    phi = math.atan2(q, v0)
    th1 = (0.5 * math.pi - phi) % math.pi
    half = math.pi / wd
    t_lo = 0.0
    t_hi = th1 / wd
    if t_hi <= 1e-15 * half:
        t_hi += half
    g_lo = sign * (x0 - g_off)
    # envelope: |x| <= X exp(-beta tau); once the stop is out of reach it stays so (beta >= 0)
    X = math.sqrt(x0 * x0 + ((v0 + beta * x0) / wd) ** 2)
    if X == 0.0:
        return -1.0  # at rest in the equilibrium: no motion, no impact (even on the stop)
    reach = sign * g_off  # g = sign*x - reach; g < 0 needs sign*x < reach
    while t_lo < tmax:
        if beta >= 0.0 and -X * math.exp(-beta * t_lo) > reach:
            return -1.0
        th = min(t_hi, tmax)
        xh, _ = flight(KIND_OSCILLATOR, x0, v0, th, beta, wd, 0.0)
        g_hi = sign * (xh - g_off)
        if g_hi <= 0.0 and (g_lo > 0.0 or t_lo > 0.0):
            # safeguarded Newton on the monotone piece [t_lo, th]
            a, b = t_lo, th
            t = b if g_hi == 0.0 else _guess(x0, v0, beta, wd, g_off, a, b)
            for _ in range(100):
                x, v = flight(KIND_OSCILLATOR, x0, v0, t, beta, wd, 0.0)
                g = sign * (x - g_off)
                if g > 0.0:
                    a = t
                else:
                    b = t
                dg = sign * v
                if dg != 0.0:
                    step = g / dg
                    if abs(step) <= 2e-16 * max(1.0, t):
                        # converged: the Newton correction is below round-off. Test it before
                        # the bracket safeguard: at a root hit to the last bit, t is itself a
                        # bracket end and t - step rounds to it, which the safeguard would
                        # replace by the midpoint, ~50 bisections (this was 2x the time/impact)
                        t = min(max(t - step, a), b)
                        break
                    tn = t - step
                else:
                    tn = 0.5 * (a + b)
                if not (a < tn < b):
                    tn = 0.5 * (a + b)
                if abs(tn - t) <= 2e-16 * max(1.0, t) or b - a <= 4e-16 * max(1.0, b):
                    t = tn
                    break
                t = tn
            return t
        t_lo = th
        g_lo = g_hi
        t_hi = th + half
    return -1.0


@njit(cache=True, error_model="numpy")
def _impact_time_constant(d, v0, a, sign):
    """First tau > 0 with sign*(d + v0 tau + a tau^2/2) = 0 (d = s0 - pos), or -1."""
    if d == 0.0:
        # leaving the stop: the other root of the parabola
        if a != 0.0:
            tau = -2.0 * v0 / a
            if tau > 0.0:
                return tau
        return -1.0
    if a == 0.0:
        if v0 != 0.0 and -d / v0 > 0.0:
            return -d / v0
        return -1.0
    disc = v0 * v0 - 2.0 * a * d
    if disc < 0.0:
        return -1.0
    sq = math.sqrt(disc)
    qq = -0.5 * (v0 + (sq if v0 >= 0.0 else -sq))
    best = -1.0
    for r in ((qq / (0.5 * a)) if qq != 0.0 else -1.0, (d / qq) if qq != 0.0 else -1.0):
        if r > 0.0 and (best < 0.0 or r < best):
            best = r
    return best


@njit(cache=True, error_model="numpy")
def stitch(state, lin, stops, fopt, iopt, rec, imp, cnt, dco):
    """Stitch exact flights from ``state`` to t_end; the arguments of ``_kernels.integrate``.

    ``lin`` = (f0, k, c) of the flight ``s'' = f0 - k s - c s'``, ``iopt[I_KIND]`` its kind;
    ``dco`` is unused (the flights are evaluated in closed form). The law holds only while
    v < v_limit (friction models); the first time v reaches it ends the run with status
    SLIP_LIMIT. The velocity of a linear flight obeys the same oscillator equation as
    x = s - s_eq, with initial values (v, a), so its first passage through v_limit is found
    exactly like an impact.
    """
    t, s, v = state[S_T], state[S_S], state[S_V]
    f0, k, c = lin[0], lin[1], lin[2]
    kind = iopt[I_KIND]
    stop_pos, stop_sign, stop_R = stops[P_POS], stops[P_SIGN], stops[P_R]
    t_end, chatter_v, vlim = fopt[O_T_END], fopt[O_CHATTER], fopt[O_VLIM]
    nstop = stop_pos.shape[0]
    beta = 0.5 * c
    wd = math.sqrt(k - beta * beta) if kind == KIND_OSCILLATOR else 0.0
    seq = f0 / k if kind == KIND_OSCILLATOR else 0.0
    nrec_max = rec.shape[1]
    nimp_max = imp.shape[1]
    stuck = int(state[S_STUCK])
    status = DONE
    while True:
        if cnt[C_RECORDS] + 4 > nrec_max:
            status = RECORDS_FULL
            break
        if stuck >= 0:
            # autonomous linear force: resting on the stop lasts for ever
            t = t_end
            s = stop_pos[stuck]
            v = 0.0
            record(rec, cnt[C_RECORDS], t, s, 0.0, 0.0, 1.0)
            cnt[C_RECORDS] += 1
            status = STICKING
            break
        if t >= t_end:
            break
        cnt[C_STEPS] += 1
        tmax = t_end - t
        best = -1.0
        which = -1
        for i in range(nstop):
            if kind == KIND_OSCILLATOR:
                tau = _impact_time_oscillator(s - seq, v, beta, wd, stop_pos[i] - seq,
                                              stop_sign[i], tmax)
            else:
                tau = _impact_time_constant(s - stop_pos[i], v, f0, stop_sign[i])
            if tau > 0.0 and tau <= tmax and (which < 0 or tau < best):
                best = tau
                which = i
        if vlim < math.inf and v < vlim:
            horizon = best if which >= 0 else tmax
            if kind == KIND_OSCILLATOR:
                a0 = f0 - k * s - c * v
                tau_s = _impact_time_oscillator(v, a0, beta, wd, vlim, -1.0, horizon)
            else:
                tau_s = (vlim - v) / f0 if f0 > 0.0 else -1.0
            if 0.0 < tau_s <= horizon:
                if kind == KIND_OSCILLATOR:
                    x, _ = flight(kind, s - seq, v, tau_s, beta, wd, f0)
                    s = x + seq
                else:
                    s, _ = flight(kind, s, v, tau_s, beta, wd, f0)
                t += tau_s
                v = vlim
                record(rec, cnt[C_RECORDS], t, s, v, f0 - k * s - c * v, 0.0)
                cnt[C_RECORDS] += 1
                status = SLIP_LIMIT
                break
        if which < 0:
            if kind == KIND_OSCILLATOR:
                x, v = flight(kind, s - seq, v, tmax, beta, wd, f0)
                s = x + seq
            else:
                s, v = flight(kind, s, v, tmax, beta, wd, f0)
            t = t_end
            record(rec, cnt[C_RECORDS], t, s, v, f0 - k * s - c * v, 0.0)
            cnt[C_RECORDS] += 1
            break
        if cnt[C_IMPACTS] >= nimp_max:
            status = IMPACTS_FULL  # resume from this state with a larger buffer
            break
        if kind == KIND_OSCILLATOR:
            _, vm = flight(kind, s - seq, v, best, beta, wd, f0)
        else:
            _, vm = flight(kind, s, v, best, beta, wd, f0)
        pos = stop_pos[which]
        sg = stop_sign[which]
        if sg * vm > 0.0:
            vm = 0.0
        t = t + best
        record(rec, cnt[C_RECORDS], t, pos, vm, f0 - k * pos - c * vm, 0.0)
        cnt[C_RECORDS] += 1
        R = stop_R[which]
        vp = -R * vm
        record_impact(imp, cnt[C_IMPACTS], t, vm, vp, which)
        cnt[C_IMPACTS] += 1
        s, v = pos, vp
        record(rec, cnt[C_RECORDS], t, s, v, f0 - k * s - c * v, 0.0)
        cnt[C_RECORDS] += 1
        if sg * vp <= chatter_v:
            tacc = chatter_accumulation_time(sg * vp, sg * (f0 - k * pos), R)
            if tacc >= 0.0:
                t = min(t + tacc, t_end)
                v = 0.0
                record(rec, cnt[C_RECORDS], t, pos, 0.0, 0.0, 1.0)
                cnt[C_RECORDS] += 1
                stuck = which
    state[S_T] = t
    state[S_S] = s
    state[S_V] = v
    state[S_H] = 0.0
    state[S_STUCK] = stuck
    return status


@njit(cache=True, error_model="numpy")
def run(lin, stops, kind, t0, s0, v0, t_end, vlim, chatter_v, imp_cap, max_rec):
    """A whole stitched run in one call: the initial state (an impact or a rest on a stop at
    t0), the flights of :func:`stitch` in buffers grown by ``capacity`` as the Runge-Kutta
    driver grows them (``imp_cap``: max_impacts, or 2**62; ``max_rec``: max_records), the
    trimming.

    Returns ``(rec, imp, stop, status, steps, n_rest)``: the records (5, n) (t, s, v, a,
    rest), the impacts (3, m) (t, v-, v+) and their stops (m,), the final status, the flights
    counted, and the number of resting records.
    """
    f0, k, c = lin[0], lin[1], lin[2]
    state = np.empty(5)
    state[S_T] = t0
    state[S_S] = s0
    state[S_V] = v0
    state[S_H] = 0.0
    state[S_STUCK] = -1.0
    fopt = np.zeros(6)
    fopt[O_T_END] = t_end
    fopt[O_VLIM] = vlim
    fopt[O_CHATTER] = chatter_v
    iopt = np.zeros(3, dtype=np.int64)
    iopt[I_KIND] = kind
    # an initial state on a stop, moving into it (or resting while pushed): impact / rest now
    pre = -1
    vp0 = 0.0
    stuck = False
    for i in range(stops.shape[1]):
        pos, sign, R = stops[P_POS, i], stops[P_SIGN, i], stops[P_R, i]
        if s0 == pos and sign * v0 <= 0.0:
            a_away = sign * (f0 - k * pos - c * 0.0)
            if sign * v0 < 0.0:
                vp0 = -R * v0
                state[S_V] = vp0
                pre = i
                break
            if a_away < 0.0:
                state[S_STUCK] = i
                stuck = True
    rec = np.empty((5, min(1024, max_rec)))
    imp = np.empty((4, min(256, imp_cap)))
    cnt = np.zeros(5, dtype=np.int64)
    dco = np.empty((0, 0))
    record(rec, 0, t0, s0, v0, 0.0, 1.0 if stuck else 0.0)
    cnt[C_RECORDS] = 1
    if pre >= 0:
        record(rec, 1, t0, s0, vp0, 0.0, 0.0)
        record_impact(imp, 0, t0, v0, vp0, pre)
        cnt[C_RECORDS] = 2
        cnt[C_IMPACTS] = 1
    while True:
        state[S_H] = 0.0
        code = stitch(state, lin, stops, fopt, iopt, rec, imp, cnt, dco)
        if code != RECORDS_FULL and code != IMPACTS_FULL:
            status = code
            break
        done = (state[S_T] - t0) / (t_end - t0)  # fraction of the run behind
        if code == RECORDS_FULL:
            if rec.shape[1] >= max_rec:
                status = MAX_RECORDS
                break
            rec = grow(rec, cnt[C_RECORDS],
                        min(capacity(rec.shape[1], cnt[C_RECORDS], done), max_rec))
        else:
            if cnt[C_IMPACTS] >= imp_cap:
                status = MAX_IMPACTS
                break
            imp = grow(imp, cnt[C_IMPACTS],
                        min(capacity(imp.shape[1], cnt[C_IMPACTS], done), imp_cap))
    n, m = cnt[C_RECORDS], cnt[C_IMPACTS]
    if status == MAX_IMPACTS:
        # keep the records up to the last impact (its two records)
        n = np.searchsorted(rec[0, :n], imp[0, m - 1], side="right")
    # accelerations at the initial record(s), before and after an impact at t0 (a record
    # resting on the stop keeps a = 0)
    if not stuck:
        rec[3, 0] = f0 - k * s0 - c * v0
    if pre >= 0:
        rec[3, 1] = f0 - k * s0 - c * vp0
    n_rest = 0
    for j in range(n):
        if rec[4, j] != 0.0:
            n_rest += 1
    # trimmed: a copy unless the buffer is at least half full
    out = rec[:, :n].copy() if n < rec.shape[1] // 2 else rec[:, :n]
    stop = np.empty(m, dtype=np.int64)
    for j in range(m):
        stop[j] = int(imp[3, j])
    return out, imp[:3, :m].copy(), stop, status, cnt[C_STEPS], n_rest
