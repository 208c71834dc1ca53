"""Event location on the dense output of a Runge-Kutta step (numba only, model independent).

Compiled once for all models and cached beside this file; the generated kernel modules (see
``codegen.py``) call these functions, so a new model compiles only its own right-hand side and
the integrator loop.
"""

from numba import njit

# Layout of the step output w: s1, v1, a1, error norm, then the m dense coefficients of s and
# the m of v (m = 4 for DOPRI5, 7 for DOP853); the dense output of both methods is
#   y(th) = y0 + th (c0 + (1-th) (c1 + th (c2 + (1-th) (c3 + ...))))
W_DENSE = 4


@njit(cache=True, error_model="numpy")
def store_dense(dco, n, w, m):
    for k in range(2 * m):
        dco[k, n] = w[W_DENSE + k]


@njit(cache=True, error_model="numpy")
def dense(y0, w, off, m, th):
    """Dense output at th in [0, 1] from the m coefficients w[off:off+m]."""
    val = w[off + m - 1]
    for i in range(m - 2, -1, -1):
        f = (1.0 - th) if i % 2 == 0 else th
        val = w[off + i] + f * val
    return y0 + th * val


@njit(cache=True, error_model="numpy")
def dense_deriv(w, off, m, th):
    """d/dth of :func:`dense` (divide by h for a time derivative)."""
    val = w[off + m - 1]
    dval = 0.0
    for i in range(m - 2, -1, -1):
        if i % 2 == 0:
            f, df = 1.0 - th, -1.0
        else:
            f, df = th, 1.0
        dval = df * val + f * dval
        val = w[off + i] + f * val
    return val + th * dval


@njit(cache=True, error_model="numpy")
def root(kind, y0, w, off, m, target, lo, hi, flo, fhi):
    """Root of ``dense(th) - target`` (kind 0) or ``dense_deriv(th)`` (kind 1) in [lo, hi].

    Illinois (modified regula falsi) with a bisection safeguard; f(lo) and f(hi) of opposite
    sign. Converges to a bracket of width ~1e-16 in th.
    """
    side = 0
    for _ in range(200):
        if hi - lo <= 4e-16 * max(1.0, abs(hi)):
            break
        if fhi != flo:
            mid = (lo * fhi - hi * flo) / (fhi - flo)
        else:
            mid = 0.5 * (lo + hi)
        if not (lo < mid < hi):
            mid = 0.5 * (lo + hi)
        if kind == 0:
            fm = dense(y0, w, off, m, mid) - target
        else:
            fm = dense_deriv(w, off, m, mid)
        if fm == 0.0:
            return mid
        if (fm > 0.0) == (flo > 0.0):
            lo, flo = mid, fm
            if side == -1:
                fhi *= 0.5
            side = -1
        else:
            hi, fhi = mid, fm
            if side == 1:
                flo *= 0.5
            side = 1
    return 0.5 * (lo + hi) if flo != 0.0 else lo


@njit(cache=True, error_model="numpy")
def first_contact(s0, v0, s1, v1, w, m, sign, pos):
    """Earliest th in (0, 1] where sign*(s - pos) reaches 0 within the step, or 2.0 if none.

    The velocity towards the stop changes sign at most once per step (steps are kept below
    2 rad of the local motion, less than the pi between velocity zeros), so g is monotone on
    each side of that zero; this catches the grazing case (both end points admissible,
    interior minimum beyond the stop).
    """
    os_, ov = W_DENSE, W_DENSE + m
    g1 = sign * (s1 - pos)
    u0 = sign * v0  # > 0: moving away from the stop
    u1 = sign * v1
    lo = 0.0
    hi = 1.0
    if u0 < 0.0 and u1 >= 0.0:
        # minimum of g inside: at the zero of the velocity interpolant
        thv = root(0, v0, w, ov, m, 0.0, 0.0, 1.0, v0, v1) if u1 > 0.0 else 1.0
        gm = sign * (dense(s0, w, os_, m, thv) - pos)
        if gm >= 0.0:
            return 2.0
        hi = thv
    elif u0 >= 0.0 and u1 < 0.0:
        # apex of g inside; a crossing needs g1 < 0 and lies after the apex
        if g1 >= 0.0:
            return 2.0
        lo = root(0, v0, w, ov, m, 0.0, 0.0, 1.0, v0, v1) if u0 > 0.0 else 0.0
    elif u0 >= 0.0 and u1 >= 0.0:
        return 2.0
    else:
        if g1 >= 0.0:
            return 2.0
    glo = sign * (dense(s0, w, os_, m, lo) - pos)
    ghi = sign * (dense(s0, w, os_, m, hi) - pos)
    if glo <= 0.0:
        return lo if lo > 0.0 else 2.0
    if ghi > 0.0:
        return 2.0
    return root(0, s0, w, os_, m, pos, lo, hi, sign * glo, sign * ghi)


@njit(cache=True, error_model="numpy")
def first_slip(v0, a0, v1, a1, w, m, vlim):
    """Earliest th in (0, 1] where v reaches vlim within the step, or 2.0."""
    ov = W_DENSE + m
    if v1 >= vlim:
        return root(0, v0, w, ov, m, vlim, 0.0, 1.0, v0 - vlim, v1 - vlim)
    if a0 > 0.0 and a1 < 0.0:
        thm = root(1, 0.0, w, ov, m, 0.0, 0.0, 1.0, a0, a1)
        vm = dense(v0, w, ov, m, thm)
        if vm >= vlim:
            return root(0, v0, w, ov, m, vlim, 0.0, thm, v0 - vlim, vm - vlim)
    return 2.0
