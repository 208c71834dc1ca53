"""Numba helpers shared by the integrating and the stitching kernels and their drivers (no
Python objects): the chatter (Zeno) extrapolation, the record writers (layouts in ``_layout``)
and the growth of the record buffers."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True, error_model="numpy")
def chatter_accumulation_time(v_away: float, a_away: float, R: float) -> float:
    """Time left until a chatter sequence accumulates, or -1 if it does not.

    After an impact the mass leaves the stop with speed ``v_away > 0`` against a constant
    acceleration ``a_away < 0`` (pushing it back). Each flight lasts ``2 v / |a|`` and the next
    impact leaves with ``R v``, so the flights sum to the geometric series
    ``2 v_away / (|a| (1 - R))``. This is exact for constant contact force, and the error of
    assuming it over the remaining (short) accumulation time is O(v_away^2).
    """
    if a_away >= 0.0 or R >= 1.0 or v_away < 0.0:
        return -1.0
    return 2.0 * v_away / ((-a_away) * (1.0 - R))


@njit(cache=True, error_model="numpy")
def is_finite(x: float) -> bool:
    return not (math.isnan(x) or math.isinf(x))


@njit(cache=True, error_model="numpy")
def record(rec, n, t, s, v, a, rest):
    """Write column n of rec: (t, s, v, a, rest); rest = 1: at rest on a stop until the next."""
    rec[0, n] = t
    rec[1, n] = s
    rec[2, n] = v
    rec[3, n] = a
    rec[4, n] = rest


@njit(cache=True, error_model="numpy")
def record_impact(imp, n, t, v_minus, v_plus, stop):
    """Write impact n = column n of imp: (t, v-, v+, stop index)."""
    imp[0, n] = t
    imp[1, n] = v_minus
    imp[2, n] = v_plus
    imp[3, n] = stop


@njit(cache=True, error_model="numpy")
def capacity(cap, n, done):
    """New size of a full buffer of size cap holding n entries after a fraction done of the run:
    n / done projected to the end plus 1/8 (one growth, no final copy, for steady rates),
    at least doubled (geometric growth when the rate rises), at most x16."""
    want = 1.125 * n / done + 64.0 if done > 0.0 else math.inf
    return int(min(max(want, 2.0 * cap), 16.0 * cap))


@njit(cache=True, error_model="numpy")
def grow(buf, n, cap):
    """A larger copy (cap columns) of the 2-d buf with its first n columns."""
    new = np.empty((buf.shape[0], cap))
    new[:, :n] = buf[:, :n]
    return new
