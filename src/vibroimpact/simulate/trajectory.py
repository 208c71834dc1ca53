"""The result of a simulation: an immutable :class:`Trajectory` with its impacts."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._json import dumps
from ..results import Provenance, Result


@dataclass(frozen=True)
class Impacts:
    """The impacts of a trajectory, in time order: (t, v-, v+, stop index)."""

    t: np.ndarray
    v_minus: np.ndarray
    v_plus: np.ndarray
    stop: np.ndarray

    def __len__(self) -> int:
        return int(self.t.shape[0])


class _Hermite:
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


class _RKDense:
    """The integrator's own dense output: column n of ``dco`` holds the m coefficients of s and
    the m of v for the step that ends at record n; y(th) = y0 + th (c0 + (1-th)(c1 + th(...)))."""

    def __init__(self, t, s, v, rest, dco):
        self.t, self.s, self.v, self.rest, self.dco = t, s, v, rest, dco
        self.m = dco.shape[0] // 2

    def __call__(self, tq):
        t, n, m = self.t, self.t.shape[0], self.m
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, max(n - 2, 0))
        j = np.minimum(i + 1, n - 1)
        h = t[j] - t[i]
        th = np.clip((tq - t[i]) / np.where(h > 0, h, 1.0), 0.0, 1.0)
        c = self.dco[:, j]
        vs = c[m - 1]
        vv = c[2 * m - 1]
        for k in range(m - 2, -1, -1):
            f = (1.0 - th) if k % 2 == 0 else th
            vs = c[k] + f * vs
            vv = c[m + k] + f * vv
        flat = (h <= 0) | (self.rest[i] > 0)
        s = np.where(flat, self.s[i], self.s[i] + th * vs)
        v = np.where(flat, self.v[i], self.v[i] + th * vv)
        return s, v


class _LinearFlight:
    """Exact evaluation for stitched linear flights: closed form from the preceding record."""

    def __init__(self, t, s, v, rest, f0, k, c):
        self.t, self.s, self.v, self.rest = t, s, v, rest
        self.f0, self.k, self.c = f0, k, c

    def __call__(self, tq):
        t = self.t
        i = np.clip(np.searchsorted(t, tq, side="right") - 1, 0, t.shape[0] - 1)
        tau = np.maximum(tq - t[i], 0.0)
        s0, v0 = self.s[i], self.v[i]
        f0, k, c = self.f0, self.k, self.c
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
        rest = self.rest[i] > 0
        return np.where(rest, s0, s), np.where(rest, 0.0, v)


@dataclass(frozen=True)
class Trajectory(Result):
    """A simulated motion of an impact oscillator.

    Attributes
    ----------
    t, s, v, a : ndarray
        Records: step ends (integrator), flight ends (stitching), and both sides of every
        impact (two records with the same t: before, then after).
    impacts : Impacts
    status : str
        ``"done"`` (reached t_end), ``"sticking"`` (came to rest on a stop after chatter and
        stays there), ``"slip_limit"`` (s' reached v_b: the friction law no longer holds),
        ``"max_steps"``, ``"step_too_small"``, ``"nonfinite"``.
    message : str
        What happened, in words, with what to do about it.
    method : str
        ``"stitch"``, ``"dopri5"`` or ``"scipy-<method>"``.
    counters : dict
        steps, rejected steps, rhs evaluations, impacts, records.
    provenance : Provenance
        model, parameters, stops, method and options (tolerances, s0, v0, t0, t_end), version.
    sticking : list of (t_start, t_end, stop)
        Intervals during which the mass rests on a stop.

    Call ``traj(t)`` for the dense state ``(s, v)`` at any times in [t[0], t[-1]]
    (right-continuous at impacts: the state after the impact).
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    a: np.ndarray
    impacts: Impacts
    status: str
    message: str
    method: str
    counters: dict[str, int]
    provenance: Provenance
    sticking: list[tuple[float, float, int]] = field(default_factory=list)
    _interp: Any = field(default=None, repr=False, compare=False)

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray]:
        tq = np.asarray(t, dtype=float)
        if tq.size and (tq.min() < self.t[0] - 1e-12 or tq.max() > self.t[-1] + 1e-12):
            from ..errors import SimulationError

            raise SimulationError(f"t must lie in the simulated interval [{self.t[0]:g}, "
                                  f"{self.t[-1]:g}]")
        s, v = self._interp(tq)
        return s, v

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def to_dict(self) -> dict[str, Any]:
        """Status, message, provenance and a summary of the run (no arrays)."""
        return {
            **self._base_dict(),
            "method": self.method,
            "t_end": self.t_end,
            "final_state": {"s": float(self.s[-1]), "v": float(self.v[-1])},
            "impacts": len(self.impacts),
            "counters": dict(self.counters),
            "sticking": [list(x) for x in self.sticking],
        }

    def to_frame(self):
        """The records as a pandas DataFrame (columns t, s, v, a, impact, stop)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - pandas is in the [test] extra
            from ..errors import VibroImpactError

            raise VibroImpactError("to_frame() needs pandas: pip install pandas") from exc
        impact, stop = self._impact_columns()
        return pd.DataFrame({"t": self.t, "s": self.s, "v": self.v, "a": self.a,
                             "impact": impact, "stop": stop})

    def _impact_columns(self):
        """Per record: 1 before an impact, 2 after it, 0 otherwise; and the stop index."""
        impact = np.zeros(self.t.shape, dtype=int)
        stop = np.full(self.t.shape, -1, dtype=int)
        for ti, si in zip(self.impacts.t, self.impacts.stop, strict=True):
            j = np.searchsorted(self.t, ti, side="left")
            if j + 1 < self.t.shape[0] and self.t[j + 1] == ti:
                impact[j], impact[j + 1] = 1, 2
                stop[j] = stop[j + 1] = si
        return impact, stop

    def to_csv(self, path) -> None:
        """Write the records as CSV (t, s, v, a, impact, stop), with provenance as comments."""
        impact, stop = self._impact_columns()
        header = "# " + dumps(self.provenance.to_dict()) + "\n"
        with open(path, "w") as fh:
            fh.write(header)
            fh.write("t,s,v,a,impact,stop\n")
            for row in zip(self.t, self.s, self.v, self.a, impact, stop, strict=True):
                fh.write(f"{row[0]:.17g},{row[1]:.17g},{row[2]:.17g},{row[3]:.17g},"
                         f"{row[4]},{row[5]}\n")

    def plot(self, ax=None, *, velocity: bool = False, **kwargs):
        """Plot s(t) (or s'(t)) with impacts marked; returns the matplotlib Axes."""
        from ..plotting import plot_trajectory

        return plot_trajectory(self, ax=ax, velocity=velocity, **kwargs)
