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

from ..errors import VibroImpactError, check_range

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
    horizon_shortened : bool
        True when the horizon is earlier than the last prediction time (the trajectory ends
        first, or ``horizon=`` is beyond it); an explicit shorter ``horizon=`` is not flagged.
    message : str
        ``"ok"``, or why the horizon is shorter than the prediction.
    """

    horizon: float
    s_err_max: float
    s_err_rms: float
    v_err_max: float
    v_err_max_away: float
    s_err_at_horizon: float
    order: int
    n_points: int
    horizon_shortened: bool = False
    message: str = "ok"

    def to_dict(self) -> dict:
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def _check_pair(prediction, trajectory) -> None:
    """Types (swapped arguments named) and the provenance: same model, same parameters."""
    from ..simulate import Trajectory
    from .predict import Prediction

    if isinstance(prediction, Trajectory) and isinstance(trajectory, Prediction):
        raise VibroImpactError("compare(prediction, trajectory): the arguments are swapped; "
                               "pass the Prediction (vibroimpact.predict) first and the "
                               "Trajectory (vibroimpact.simulate) second")
    if not isinstance(prediction, Prediction):
        raise VibroImpactError("prediction must be a Prediction (see vibroimpact.predict), "
                               f"got {type(prediction).__name__}")
    if not isinstance(trajectory, Trajectory):
        raise VibroImpactError("trajectory must be a Trajectory (see vibroimpact.simulate), "
                               f"got {type(trajectory).__name__}")
    prov = trajectory.provenance
    name = prov.model
    if name is not None and name != prediction.model:
        raise VibroImpactError(f"the prediction is of model {prediction.model!r} but the "
                               f"trajectory of model {name!r}: compare like with like")
    tpar = prov.parameters
    diff = [f"{k} = {prediction.params[k]:g} (prediction) vs {tpar[k]:g} (trajectory)"
            for k in sorted(set(prediction.params) & set(tpar))
            if not math.isclose(float(prediction.params[k]), float(tpar[k]),
                                rel_tol=1e-12, abs_tol=1e-15)]
    if diff:
        raise VibroImpactError("the prediction and the trajectory have different parameter "
                               f"values: {'; '.join(diff)}; compare like with like")
    start = (float(trajectory.t[0]), float(trajectory.s[0]), float(trajectory.v[0]))
    if not all(math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-12) for a, b in
               zip(start, (prediction.t0, prediction.s0, prediction.v0), strict=True)):
        raise VibroImpactError(
            "the prediction starts from (t0, s0, v0) = "
            f"({prediction.t0:g}, {prediction.s0:g}, {prediction.v0:g}) but the trajectory "
            f"from ({start[0]:g}, {start[1]:g}, {start[2]:g}): compare like with like")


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
    _check_pair(prediction, trajectory)
    t = prediction.t
    t_end = min(float(t[-1]), trajectory.t_end)
    notes = []
    if trajectory.t_end < float(t[-1]) - 1e-12:
        notes.append(f"the trajectory ends at t = {trajectory.t_end:.6g} ({trajectory.status}), "
                     f"before the prediction's last time {float(t[-1]):.6g}: the horizon is "
                     "shortened to it")
    if horizon is not None:
        horizon = check_range("horizon", horizon, error=VibroImpactError)
        if horizon > t_end + 1e-12:
            notes.append(f"horizon = {horizon:g} is beyond the last common time "
                         f"{t_end:.6g}: shortened to it")
        horizon = min(horizon, t_end)
    else:
        horizon = t_end
    guard = check_range("guard", guard, 0.0, None, error=VibroImpactError)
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
                      n_points=int(tq.size), horizon_shortened=bool(notes),
                      message="; ".join(notes) or "ok")


def fit_order(small, errors) -> float:
    """Least-squares slope of log(error) against log(small parameter) (the error order).

    ``small`` and ``errors``: equally long 1-d sequences (at least two points) of positive,
    finite values, with at least two distinct values of ``small``.
    """
    try:
        n_small, n_err = len(small), len(errors)
    except TypeError:
        n_small = n_err = None  # scalars: reported below
    if n_small is not None and n_small != n_err:
        raise VibroImpactError(f"small and errors must have the same length, got {n_small} and "
                               f"{n_err}")
    arrays = []
    for name, val in (("small", small), ("errors", errors)):
        try:
            a = np.asarray(val, dtype=float)
        except (TypeError, ValueError):
            raise VibroImpactError(f"{name} must be a 1-d sequence of positive numbers, "
                                   f"got {val!r}") from None
        if a.ndim != 1 or a.size < 2:
            raise VibroImpactError(f"{name} must be a 1-d sequence of at least 2 positive "
                                   f"numbers, got {a.size} value(s)")
        if not np.all(np.isfinite(a) & (a > 0)):
            raise VibroImpactError(f"{name} must be positive and finite (a log-log fit), got "
                                   f"{a.tolist()}")
        arrays.append(a)
    x, y = arrays
    if x.size != y.size:
        raise VibroImpactError(f"small and errors must have the same length, got {x.size} and "
                               f"{y.size}")
    if np.ptp(x) == 0:
        raise VibroImpactError("small must have at least two distinct values to fit a slope")
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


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
    from .measure import Measurement
    from .stationary import Stationary

    if isinstance(result, Measurement) and isinstance(measurement, Stationary):
        raise VibroImpactError("compare_stationary(result, measurement): the arguments are "
                               "swapped; pass the Stationary (vibroimpact.stationary) first and "
                               "the Measurement (vibroimpact.measure) second")
    if not isinstance(result, Stationary):
        raise VibroImpactError("result must be a Stationary (see vibroimpact.stationary), got "
                               f"{type(result).__name__}")
    if not isinstance(measurement, Measurement):
        raise VibroImpactError("measurement must be a Measurement (see vibroimpact.measure or "
                               f"simulate_to_stationarity), got {type(measurement).__name__}")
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
