"""Event-driven Dormand-Prince integrator (DOPRI5 or DOP853) for ``s'' = F(t, s, v; p)`` with
rigid stops.

numba only: float64 scalars and arrays in, no Python objects. This file is a *template*: the
model's right-hand side ``rhs(t, s, v, p)`` is generated from its sympy form and appended to a
copy of this text in the user's cache directory (see ``codegen.py``), with the method (the
lines after ``_step = _step5`` below, replaced for DOP853), so that the kernel is compiled and
cached on disk once per model and method, with the model inlined into the steps. The same
text, rewritten by ``codegen.with_model_arguments`` to take the addresses of the model's
compiled ``rhs`` and ``rate``, is the generic kernel of each method, compiled once for every
model: a new model runs on it (about a fifth slower) until its own kernel pays (``_tiers``).
Call ``rhs`` and ``rate`` only directly, by name (the rewrite refuses any other use). The
placeholders ``rhs`` and ``rate`` are replaced there, and the DOPRI5 coefficients
``PA[i, j]`` ... are written as literals (they compile faster). The event location on the
dense output does not depend on the model: it is compiled once, in ``_events.py``.

Impacts are events ``g_i = sign_i (s - pos_i) = 0`` located on the dense output (Hairer's
quartic continuous extension of DOPRI5, the 7th-order one of DOP853), then re-stepped exactly
to the root. Grazing: a step
whose end points are both admissible is still searched for an interior minimum of ``g_i`` at the
zero of the velocity interpolant, so a touch-and-leave inside one step is not missed. What can
still be missed: two separate excursions beyond a stop within one step; steps are limited by
the local rate sqrt|dF/ds| + |dF/dv| (at most 2 rad of the motion per step, less than the pi
between velocity zeros) to exclude that.
"""

import math

import numpy as np
from numba import njit

from vibroimpact.simulate._dop853 import E3 as DE3
from vibroimpact.simulate._dop853 import E5 as DE5
from vibroimpact.simulate._dop853 import A as DA
from vibroimpact.simulate._dop853 import B as DB
from vibroimpact.simulate._dop853 import C as DC
from vibroimpact.simulate._dop853 import D as DD
from vibroimpact.simulate._dopri5 import A as PA
from vibroimpact.simulate._dopri5 import B as PB
from vibroimpact.simulate._dopri5 import C as PC
from vibroimpact.simulate._dopri5 import D as PD
from vibroimpact.simulate._dopri5 import E as PE
from vibroimpact.simulate._events import (
    W_DENSE,
    first_contact,
    first_slip,
    store_dense,
)
from vibroimpact.simulate._impact import (
    chatter_accumulation_time,
    is_finite,
    record,
    record_impact,
)
from vibroimpact.simulate._layout import (
    C_IMPACTS,
    C_RECORDS,
    C_REJECTED,
    C_RHS,
    C_STEPS,
    DONE,
    I_AUTONOMOUS,
    I_MAX_STEPS,
    IMPACTS_FULL,
    MAX_STEPS,
    NONFINITE,
    O_ATOL,
    O_CHATTER,
    O_HMAX,
    O_RTOL,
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
    STEP_TOO_SMALL,
    STICKING,
)


@njit(cache=True, error_model="numpy")
def rhs(t, s, v, p):  # pragma: no cover - replaced by the generated model module
    return 0.0


@njit(cache=True, error_model="numpy")
def rate(t, s, v, p):  # pragma: no cover - replaced by the generated model module
    return 0.0


@njit(cache=True, error_model="numpy")
def _step5(t, s, v, a, h, p, rtol, atol, w, ks, kv):
    """One DOPRI5 step from (s, v), s' = v, v' = a (FSAL); fills w (see W_DENSE).

    ``ks``, ``kv`` are unused (the signature of :func:`_step8`).
    """
    ks1, kv1 = v, a
    s2 = s + h * PA[1, 0] * ks1
    v2 = v + h * PA[1, 0] * kv1
    ks2, kv2 = v2, rhs(t + PC[1] * h, s2, v2, p)
    s3 = s + h * (PA[2, 0] * ks1 + PA[2, 1] * ks2)
    v3 = v + h * (PA[2, 0] * kv1 + PA[2, 1] * kv2)
    ks3, kv3 = v3, rhs(t + PC[2] * h, s3, v3, p)
    s4 = s + h * (PA[3, 0] * ks1 + PA[3, 1] * ks2 + PA[3, 2] * ks3)
    v4 = v + h * (PA[3, 0] * kv1 + PA[3, 1] * kv2 + PA[3, 2] * kv3)
    ks4, kv4 = v4, rhs(t + PC[3] * h, s4, v4, p)
    s5 = s + h * (PA[4, 0] * ks1 + PA[4, 1] * ks2 + PA[4, 2] * ks3 + PA[4, 3] * ks4)
    v5 = v + h * (PA[4, 0] * kv1 + PA[4, 1] * kv2 + PA[4, 2] * kv3 + PA[4, 3] * kv4)
    ks5, kv5 = v5, rhs(t + PC[4] * h, s5, v5, p)
    s6 = s + h * (PA[5, 0] * ks1 + PA[5, 1] * ks2 + PA[5, 2] * ks3 + PA[5, 3] * ks4
                  + PA[5, 4] * ks5)
    v6 = v + h * (PA[5, 0] * kv1 + PA[5, 1] * kv2 + PA[5, 2] * kv3 + PA[5, 3] * kv4
                  + PA[5, 4] * kv5)
    ks6, kv6 = v6, rhs(t + h, s6, v6, p)
    s1 = s + h * (PB[0] * ks1 + PB[2] * ks3 + PB[3] * ks4 + PB[4] * ks5 + PB[5] * ks6)
    v1 = v + h * (PB[0] * kv1 + PB[2] * kv3 + PB[3] * kv4 + PB[4] * kv5 + PB[5] * kv6)
    ks7, kv7 = v1, rhs(t + h, s1, v1, p)
    es = h * (PE[0] * ks1 + PE[2] * ks3 + PE[3] * ks4 + PE[4] * ks5 + PE[5] * ks6 + PE[6] * ks7)
    ev = h * (PE[0] * kv1 + PE[2] * kv3 + PE[3] * kv4 + PE[4] * kv5 + PE[5] * kv6 + PE[6] * kv7)
    sc_s = atol + rtol * max(abs(s), abs(s1))
    sc_v = atol + rtol * max(abs(v), abs(v1))
    w[0] = s1
    w[1] = v1
    w[2] = kv7
    w[3] = math.sqrt(0.5 * ((es / sc_s) ** 2 + (ev / sc_v) ** 2))
    # Hairer's contd5
    ds = s1 - s
    bs = h * ks1 - ds
    w[4] = ds
    w[5] = bs
    w[6] = ds - h * ks7 - bs
    w[7] = h * (PD[0] * ks1 + PD[2] * ks3 + PD[3] * ks4 + PD[4] * ks5 + PD[5] * ks6 + PD[6] * ks7)
    dv = v1 - v
    bv = h * kv1 - dv
    w[8] = dv
    w[9] = bv
    w[10] = dv - h * kv7 - bv
    w[11] = h * (PD[0] * kv1 + PD[2] * kv3 + PD[3] * kv4 + PD[4] * kv5 + PD[5] * kv6 + PD[6] * kv7)


@njit(cache=True, error_model="numpy")
def _stage8(i, t, s, v, h, p, ks, kv):
    """Stage i of DOP853: derivatives at y + h sum_j A[i, j] k_j."""
    ds = 0.0
    dv = 0.0
    for j in range(i):
        ds += DA[i, j] * ks[j]
        dv += DA[i, j] * kv[j]
    vi = v + h * dv
    ks[i] = vi
    kv[i] = rhs(t + DC[i] * h, s + h * ds, vi, p)


@njit(cache=True, error_model="numpy")
def _step8(t, s, v, a, h, p, rtol, atol, w, ks, kv):
    """One DOP853 step (12 stages + FSAL, 3 more for the 7th-order dense output); fills w.

    Error norm as Hairer's DOP853 (and scipy): the 5th- and 3rd-order estimates combined.
    ``ks``, ``kv`` are work arrays of length 16 (stage derivatives of s and v).
    """
    ks[0] = v
    kv[0] = a
    for i in range(1, 12):
        _stage8(i, t, s, v, h, p, ks, kv)
    ds = 0.0
    dv = 0.0
    for j in range(12):
        ds += DB[j] * ks[j]
        dv += DB[j] * kv[j]
    s1 = s + h * ds
    v1 = v + h * dv
    ks[12] = v1
    kv[12] = rhs(t + h, s1, v1, p)
    sc_s = atol + rtol * max(abs(s), abs(s1))
    sc_v = atol + rtol * max(abs(v), abs(v1))
    e5s = 0.0
    e5v = 0.0
    e3s = 0.0
    e3v = 0.0
    for j in range(13):
        e5s += DE5[j] * ks[j]
        e5v += DE5[j] * kv[j]
        e3s += DE3[j] * ks[j]
        e3v += DE3[j] * kv[j]
    n5 = (e5s / sc_s) ** 2 + (e5v / sc_v) ** 2
    n3 = (e3s / sc_s) ** 2 + (e3v / sc_v) ** 2
    w[0] = s1
    w[1] = v1
    w[2] = kv[12]
    w[3] = 0.0 if n5 == 0.0 and n3 == 0.0 else abs(h) * n5 / math.sqrt((n5 + 0.01 * n3) * 2.0)
    for i in range(13, 16):
        _stage8(i, t, s, v, h, p, ks, kv)
    dsy = s1 - s
    dvy = v1 - v
    w[4] = dsy
    w[5] = h * ks[0] - dsy
    w[6] = 2.0 * dsy - h * (ks[12] + ks[0])
    w[11] = dvy
    w[12] = h * kv[0] - dvy
    w[13] = 2.0 * dvy - h * (kv[12] + kv[0])
    for k in range(4):
        fs = 0.0
        fv = 0.0
        for j in range(16):
            fs += DD[k, j] * ks[j]
            fv += DD[k, j] * kv[j]
        w[7 + k] = h * fs
        w[14 + k] = h * fv


@njit(cache=True, error_model="numpy")
def _release_time(t, t_end, pos, sign, p, dt):
    """While resting on a stop: first time the contact force lets go (sign*F(t, pos, 0) > 0).

    Scans with step ``dt`` and refines by bisection; returns t_end if it does not happen.
    """
    f0 = sign * rhs(t, pos, 0.0, p)
    if f0 > 0.0:
        return t
    tt = t
    while tt < t_end:
        tn = min(tt + dt, t_end)
        fn = sign * rhs(tn, pos, 0.0, p)
        if fn > 0.0:
            lo, hi = tt, tn
            for _ in range(100):
                mid = 0.5 * (lo + hi)
                if sign * rhs(mid, pos, 0.0, p) > 0.0:
                    hi = mid
                else:
                    lo = mid
                if hi - lo <= 4e-16 * max(1.0, abs(hi)):
                    break
            return hi
        tt = tn
    return t_end


# The method, fixed per generated module (codegen appends the DOP853 lines for order 8), so
# that a kernel compiles one method only: the step, its dense coefficients per variable, its
# right-hand side evaluations per step and the exponent of the step-size controller.
_step = _step5
M_DENSE, N_EVAL, EXPO = 4, 6, -0.2


@njit(cache=True, error_model="numpy")
def integrate(state, p, stops, fopt, iopt, rec, imp, cnt, dco):
    """Integrate from ``state`` (t, s, v, h, stuck) to t_end with impacts; returns a status code.

    Arrays as in ``_layout``: ``p`` the parameter values, ``stops`` (position, sign, R) rows,
    ``fopt`` (t_end, v_limit, rtol, atol, h_max, chatter velocity), ``iopt`` (autonomous, step
    budget, order: 5 = DOPRI5 or 8 = DOP853, the method this module was generated for).
    rec[0:5, n] = (t, s, v, a, rest) records (step ends, both sides of impacts); imp[0:4, n] =
    (t, v-, v+, stop index); ``cnt`` counters.
    ``state`` receives the final (t, s, v, h, stuck) so that a call ending with a full buffer
    can resume; ``state[4] >= 0`` on entry means the mass rests on that stop (sticking). If
    ``dco`` has columns, ``dco[:, n]`` receives the dense coefficients (s then v, see W_DENSE)
    of the step that ends at record n.
    """
    t, s, v, h = state[S_T], state[S_S], state[S_V], state[S_H]
    stop_pos, stop_sign, stop_R = stops[P_POS], stops[P_SIGN], stops[P_R]
    t_end, vlim, rtol, atol = fopt[O_T_END], fopt[O_VLIM], fopt[O_RTOL], fopt[O_ATOL]
    h_max, chatter_v = fopt[O_HMAX], fopt[O_CHATTER]
    autonomous, max_steps = iopt[I_AUTONOMOUS] != 0, iopt[I_MAX_STEPS]
    nstop = stop_pos.shape[0]
    m = M_DENSE
    w = np.empty(W_DENSE + 2 * m)
    ks = np.empty(16)
    kv = np.empty(16)
    n_eval = N_EVAL
    expo = EXPO
    nrec_max = rec.shape[1]
    nimp_max = imp.shape[1]
    keep_dense = dco.shape[1] > 0
    stuck = int(state[S_STUCK])
    # counters live in registers during the loop; written back to cnt on exit
    nrec, nimp, nsteps = cnt[C_RECORDS], cnt[C_IMPACTS], cnt[C_STEPS]
    nrej, nrhs = cnt[C_REJECTED], cnt[C_RHS]
    a = rhs(t, s, v, p)
    nrhs += 1
    while True:
        if nrec + 4 > nrec_max:
            status = RECORDS_FULL
            break
        if stuck >= 0:
            # resting on stop `stuck`: s = pos, v = 0 until the force pulls away
            if autonomous:
                t_rel = t_end
            else:
                # scan the contact force at 0.01 time units (or h_max/20) for its sign change
                t_rel = _release_time(t, t_end, stop_pos[stuck], stop_sign[stuck], p,
                                      min(0.01, 0.05 * h_max))
            t = t_rel
            s = stop_pos[stuck]
            v = 0.0
            a = rhs(t, s, v, p) if t_rel < t_end else 0.0
            record(rec, nrec, t, s, v, a, 0.0 if t_rel < t_end else 1.0)
            if keep_dense:
                dco[:, nrec] = 0.0
            nrec += 1
            if t_rel >= t_end:
                status = STICKING
                break
            stuck = -1
            continue
        if t >= t_end:
            status = DONE
            break
        if nsteps >= max_steps:
            status = MAX_STEPS
            break
        # at most 2 rad (< pi) of the local motion per step (see rate() in codegen): one
        # velocity zero per step at most, as the event location assumes
        r = rate(t, s, v, p)
        h = min(h, h_max, t_end - t, 2.0 / r if r > 0.0 else h_max)
        if h <= 1e-14 * max(1.0, abs(t)):
            if t_end - t <= 1e-14 * max(1.0, abs(t)):
                status = DONE
                break
            status = STEP_TOO_SMALL
            break
        _step(t, s, v, a, h, p, rtol, atol, w, ks, kv)
        nrhs += n_eval
        err = w[3]
        if not is_finite(err):
            if h > 1e-10:
                h *= 0.1
                nrej += 1
                continue
            status = NONFINITE
            break
        fac = 0.9 * err**expo if err > 0.0 else 10.0
        fac = min(10.0, max(0.2, fac))
        if err > 1.0:
            h *= max(0.2, fac)
            nrej += 1
            continue
        nsteps += 1
        s1, v1, a1 = w[0], w[1], w[2]
        # earliest event in this step: impact with some stop, or the slip limit
        th_ev = 2.0
        which = -1
        for i in range(nstop):
            thi = first_contact(s, v, s1, v1, w, m, stop_sign[i], stop_pos[i])
            if thi < th_ev:
                th_ev = thi
                which = i
        if vlim < math.inf:
            ths = first_slip(v, a, v1, a1, w, m, vlim)
            if ths < th_ev:
                th_ev = ths
                which = nstop
        if which < 0:
            t += h
            s, v, a = s1, v1, a1
            record(rec, nrec, t, s, v, a, 0.0)
            if keep_dense:
                store_dense(dco, nrec, w, m)
            nrec += 1
            h *= fac
            continue
        if which < nstop and nimp >= nimp_max:
            status = IMPACTS_FULL  # resume from the start of this step with a larger buffer
            break
        # re-step exactly to the event (a shorter, hence accurate, step), then polish
        he = th_ev * h
        if he > 0.0:
            _step(t, s, v, a, he, p, rtol, atol, w, ks, kv)
            nrhs += n_eval
            te, se, ve = t + he, w[0], w[1]
            if keep_dense:
                store_dense(dco, nrec, w, m)  # the interval up to the event record
        else:
            te, se, ve = t, s, v
            if keep_dense:
                dco[:, nrec] = 0.0
        if which == nstop:
            # slip limit: Newton on v = vlim with v' = a
            ae = rhs(te, se, ve, p)
            nrhs += 1
            if ae != 0.0:
                dt = (vlim - ve) / ae
                if abs(dt) < 0.5 * h:
                    te += dt
                    se += ve * dt
                    ve = vlim
            record(rec, nrec, te, se, ve, rhs(te, se, ve, p), 0.0)
            nrec += 1
            t, s, v = te, se, ve
            status = SLIP_LIMIT
            break
        pos = stop_pos[which]
        sg = stop_sign[which]
        # Newton correction of the impact time on the re-stepped state (s' = v)
        if ve != 0.0:
            dt = -(se - pos) / ve
            if abs(dt) < 0.5 * h:
                ae = rhs(te, se, ve, p)
                nrhs += 1
                te += dt
                ve += ae * dt
        if sg * ve > 0.0:
            ve = 0.0  # the re-step put the root a rounding error past the apex
        am = rhs(te, pos, ve, p)
        record(rec, nrec, te, pos, ve, am, 0.0)
        nrec += 1
        R = stop_R[which]
        vp = -R * ve
        record_impact(imp, nimp, te, ve, vp, which)
        nimp += 1
        t, s, v = te, pos, vp
        a = rhs(t, s, v, p)
        nrhs += 2
        record(rec, nrec, t, s, v, a, 0.0)
        if keep_dense:
            dco[:, nrec] = 0.0
        nrec += 1
        # chatter: a geometric sequence of ever shorter flights ending at rest on the stop
        a_away = sg * rhs(t, pos, 0.0, p)
        if sg * vp <= chatter_v:
            tacc = chatter_accumulation_time(sg * vp, a_away, R)
            if tacc >= 0.0:
                t = min(t + tacc, t_end)
                s, v, a = pos, 0.0, 0.0
                record(rec, nrec, t, s, v, 0.0, 1.0)
                if keep_dense:
                    dco[:, nrec] = 0.0
                nrec += 1
                stuck = which
                continue
        if he > 0.0:
            h = max(he, 0.2 * h)
    cnt[C_RECORDS], cnt[C_IMPACTS], cnt[C_STEPS] = nrec, nimp, nsteps
    cnt[C_REJECTED], cnt[C_RHS] = nrej, nrhs
    state[S_T] = t
    state[S_S] = s
    state[S_V] = v
    state[S_H] = h
    state[S_STUCK] = stuck
    return status
