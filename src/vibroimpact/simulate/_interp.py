"""Dense evaluation of a trajectory between its records: the three interpolants.

Each is called with an array of times and returns ``(s, v)`` there (right-continuous at
impacts); :class:`~vibroimpact.simulate.trajectory.Trajectory` holds one of them.
"""

from __future__ import annotations

import math

import numpy as np


class Hermite:
    """Quintic Hermite interpolation on (t, s, v, a) records (O(h^6) accurate per step)."""

    def __init__(self, t, s, v, a, rest):
        self.t, self.s, self.v, self.a, self.rest = t, s, v, a, rest

    def __call__(self, tq):
        t, n = self.t, self.t.shape[0]
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, max(n - 2, 0))
        i1 = np.minimum(i + 1, n - 1)
        h = t[i1] - t[i]
        hs = np.where(h > 0, h, 1.0)
        u = np.clip((tq - t[i]) / hs, 0.0, 1.0)
        s0, v0, a0, s1, v1, a1 = self.s[i], self.v[i], self.a[i], self.s[i1], self.v[i1], self.a[i1]
        u2, u3 = u * u, u * u * u
        u4, u5 = u3 * u, u3 * u2
        H0 = 1 - 10 * u3 + 15 * u4 - 6 * u5
        H1 = u - 6 * u3 + 8 * u4 - 3 * u5
        H2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5)
        H3 = 10 * u3 - 15 * u4 + 6 * u5
        H4 = -4 * u3 + 7 * u4 - 3 * u5
        H5 = 0.5 * (u3 - 2 * u4 + u5)
        d0 = -30 * u2 + 60 * u3 - 30 * u4
        d1 = 1 - 18 * u2 + 32 * u3 - 15 * u4
        d2 = 0.5 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4)
        d4 = -12 * u2 + 28 * u3 - 15 * u4
        d5 = 0.5 * (3 * u2 - 8 * u3 + 5 * u4)
        s = s0 * H0 + hs * v0 * H1 + hs * hs * a0 * H2 + s1 * H3 + hs * v1 * H4 + hs * hs * a1 * H5
        v = (s0 * d0 + hs * v0 * d1 + hs * hs * a0 * d2 - s1 * d0 + hs * v1 * d4
             + hs * hs * a1 * d5) / hs
        flat = h <= 0
        s = np.where(flat, s0, s)
        v = np.where(flat, v0, v)
        return s, v


class RKDense:
    """The integrator's own dense output. ``block``: the records (rows t, s, v, a, rest), then
    2 m rows of coefficients: column n holds the m coefficients of s and the m of v for the step
    that ends at record n; y(th) = y0 + th (c0 + (1-th)(c1 + th(...)))."""

    __slots__ = ("block", "m")

    def __init__(self, block, m):
        self.block, self.m = block, m

    def __call__(self, tq):
        block, m = self.block, self.m
        t, n = block[0], block.shape[1]
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, max(n - 2, 0))
        j = np.minimum(i + 1, n - 1)
        h = t[j] - t[i]
        th = np.clip((tq - t[i]) / np.where(h > 0, h, 1.0), 0.0, 1.0)
        c = block[5:, j]
        vs = c[m - 1]
        vv = c[2 * m - 1]
        for k in range(m - 2, -1, -1):
            f = (1.0 - th) if k % 2 == 0 else th
            vs = c[k] + f * vs
            vv = c[m + k] + f * vv
        flat = (h <= 0) | (block[4, i] > 0)
        s = np.where(flat, block[1, i], block[1, i] + th * vs)
        v = np.where(flat, block[2, i], block[2, i] + th * vv)
        return s, v


class LinearFlight:
    """Exact evaluation for stitched linear flights: closed form from the preceding record.

    ``rec``: the records (rows t, s, v, a, rest); ``kind``: (flight kind, f0, k, c) of the
    flight ``s'' = f0 - k s - c s'``.
    """

    __slots__ = ("rec", "kind")

    def __init__(self, rec, kind):
        self.rec, self.kind = rec, kind

    def __call__(self, tq):
        t, s, v, _, rest = self.rec
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.shape[0] - 1)
        tau = np.maximum(tq - t[i], 0.0)
        s0, v0 = s[i], v[i]
        _, f0, k, c = self.kind
        if k == 0.0 and c == 0.0:
            s = s0 + v0 * tau + 0.5 * f0 * tau * tau
            v = v0 + f0 * tau
        else:
            beta = 0.5 * c
            wd = math.sqrt(k - beta * beta)
            seq = f0 / k
            x0 = s0 - seq
            e, co, si = np.exp(-beta * tau), np.cos(wd * tau), np.sin(wd * tau)
            s = seq + e * (x0 * co + (v0 + beta * x0) / wd * si)
            v = e * (v0 * co - (k * x0 + beta * v0) / wd * si)
        at_rest = rest[i] > 0
        return np.where(at_rest, s0, s), np.where(at_rest, 0.0, v)
