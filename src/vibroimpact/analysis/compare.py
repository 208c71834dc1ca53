"""Prediction against simulation: error norms over a horizon and fitted error orders.

``compare(prediction, trajectory)`` evaluates the simulated motion at the prediction's times and
returns the error norms of the displacement (max and RMS over ``[t0, horizon]``) and of the
velocity. The velocity jumps at every impact and a prediction places the impacts with an O(eps)
timing error, so its max-norm is O(1) near the impacts by construction; ``v_err_max_away`` is
the max over the times farther than ``guard`` from every simulated impact (the comparison the
paper makes by eye in Fig. 6).

``fit_order(small, errors)`` is the least-squares slope of log(error) against log(small).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import VibroImpactError

__all__ = ["Comparison", "StationaryComparison", "compare", "compare_stationary", "fit_order"]


@dataclass(frozen=True)
class Comparison:
    """Errors of a :class:`Prediction` against a simulated :class:`Trajectory`.

    Attributes
    ----------
    horizon : float
        Errors are taken over ``t0 <= t <= horizon``.
    s_err_max, s_err_rms : float
        ``max |s_pred - s_sim|`` and its RMS.
    v_err_max, v_err_max_away : float
        Velocity errors: everywhere, and away (``guard``) from the simulated impacts.
    s_err_at_horizon : float
        ``max |s_pred - s_sim|`` over the last 2 pi before the horizon.
    order : int
    n_points : int
    """

    horizon: float
    s_err_max: float
    s_err_rms: float
    v_err_max: float
    v_err_max_away: float
    s_err_at_horizon: float
    order: int
    n_points: int

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def compare(prediction, trajectory, *, horizon: float | None = None,
            guard: float = 0.1) -> Comparison:
    """Error norms of ``prediction`` against ``trajectory`` over ``[t0, horizon]``.

    Parameters
    ----------
    prediction : Prediction
    trajectory : Trajectory
        Simulated from the same initial state.
    horizon : float, optional
        Default: the last time common to both.
    guard : float
        Half width of the windows around simulated impacts excluded from ``v_err_max_away``.
    """
    t = prediction.t
    t_end = min(float(t[-1]), trajectory.t_end)
    horizon = t_end if horizon is None else min(float(horizon), t_end)
    sel = t <= horizon + 1e-12
    if not np.any(sel):
        raise VibroImpactError("no prediction times inside the horizon")
    tq = t[sel]
    s_sim, v_sim = trajectory(tq)
    ds = np.abs(prediction.s[sel] - s_sim)
    dv = np.abs(prediction.v[sel] - v_sim)
    ti = trajectory.impacts.t
    if ti.size:
        j = np.clip(np.searchsorted(ti, tq), 1, ti.size) - 1
        near = np.minimum(np.abs(tq - ti[j]), np.abs(tq - ti[np.minimum(j + 1, ti.size - 1)]))
        away = near > guard
    else:
        away = np.ones_like(tq, dtype=bool)
    last = tq >= horizon - 2 * math.pi
    return Comparison(horizon=float(horizon), s_err_max=float(ds.max()),
                      s_err_rms=float(np.sqrt(np.mean(ds**2))), v_err_max=float(dv.max()),
                      v_err_max_away=float(dv[away].max()) if np.any(away) else math.nan,
                      s_err_at_horizon=float(ds[last].max()), order=prediction.order,
                      n_points=int(tq.size))


def fit_order(small, errors) -> float:
    """Least-squares slope of log(error) against log(small parameter) (the error order)."""
    x = np.log(np.abs(np.asarray(small, dtype=float)))
    y = np.log(np.abs(np.asarray(errors, dtype=float)))
    if x.size < 2:
        raise VibroImpactError("fit_order needs at least two points")
    return float(np.polyfit(x, y, 1)[0])


@dataclass(frozen=True)
class StationaryComparison:
    """A predicted stationary solution against a measured stationary simulation, like with like.

    ``impact_speed``: predicted A(psi = j pi-) (x1 + eps x2 at second order) against the mean
    |v-| of the last impacts (z = 0 there, so |s'| = |z'| = A); ``frequency``: predicted omega
    against pi / <impact interval> (one impact per period pi/omega at one stop, two per 2 pi/omega
    in a clearance). Errors are predicted minus measured.
    """

    order: int
    impact_speed_pred: float
    impact_speed_sim: float
    impact_speed_err: float
    frequency_pred: float
    frequency_sim: float
    frequency_err: float
    stationary: bool
    message: str

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def compare_stationary(result, measurement, *, which: int = 0) -> StationaryComparison:
    """Compare ``result.nontrivial[which]`` (:func:`stationary`) with a :class:`Measurement`."""
    if not result.nontrivial:
        raise VibroImpactError("the stationary result has no nontrivial solution to compare")
    sol = result.nontrivial[which]
    return StationaryComparison(
        order=result.order, impact_speed_pred=sol.impact_speed,
        impact_speed_sim=measurement.impact_speed,
        impact_speed_err=sol.impact_speed - measurement.impact_speed,
        frequency_pred=sol.frequency, frequency_sim=measurement.frequency,
        frequency_err=sol.frequency - measurement.frequency,
        stationary=bool(measurement.stationary), message=measurement.message)
