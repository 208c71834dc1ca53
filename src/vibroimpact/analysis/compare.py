"""Prediction against simulation: error norms over a horizon and fitted error orders.

``compare(prediction, trajectory)`` evaluates the simulated motion at the prediction's times and
returns the error norms of the displacement (max and RMS over ``[t0, horizon]``) and of the
velocity. The velocity jumps at every impact and a prediction places the impacts with an O(eps)
timing error, so its max-norm is O(1) near the impacts by construction; ``v_away_max_error`` is
the max over the times farther than ``guard`` from every simulated impact (the comparison the
paper makes by eye in Fig. 6).

``fit_order(small, errors)`` is the least-squares slope of log(error) against log(small).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import VibroImpactError, check_range
from ..results import Provenance, Result, frame

__all__ = ["Comparison", "StationaryComparison", "compare", "compare_stationary", "fit_order"]


@dataclass(frozen=True)
class Comparison(Result):
    """Errors of a :class:`Prediction` against a simulated :class:`Trajectory`.

    Attributes
    ----------
    horizon : float
        Errors are taken over ``t0 <= t <= horizon``.
    s_max_error, s_rms_error : float
        ``max |s_pred - s_sim|`` and its RMS.
    v_max_error, v_away_max_error : float
        ``max |v_pred - v_sim|``: everywhere, and away (``guard``) from the simulated impacts.
    s_horizon_error : float
        ``max |s_pred - s_sim|`` over the last 2 pi before the horizon.
    n_points : int
        Prediction times inside the horizon.
    horizon_shortened : bool
        True when the horizon is earlier than the last prediction time for a reason the caller
        did not choose (an explicit shorter ``horizon=`` is not flagged).
    status : str
        ``"ok"``; else why the horizon is shortened: ``"prediction_not_finite"`` (the prediction
        is NaN from some time on: its slow flow left its domain), ``"trajectory_ended"`` (the
        simulation stops first), ``"horizon_beyond_data"`` (``horizon=`` is beyond the last
        common time). When several apply, the one that sets the horizon.
    message : str
        ``"ok"``, or why and where the horizon is shortened.
    provenance : Provenance
        The prediction's, with ``method="compare"`` and the options ``horizon``, ``guard`` and
        ``simulation_method``.
    """

    horizon: float
    s_max_error: float
    s_rms_error: float
    v_max_error: float
    v_away_max_error: float
    s_horizon_error: float
    n_points: int
    horizon_shortened: bool
    status: str
    message: str
    provenance: Provenance

    @property
    def order(self) -> int:
        return self.provenance.order

    def _numbers(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("horizon", "s_max_error", "s_rms_error",
                                              "v_max_error", "v_away_max_error",
                                              "s_horizon_error", "n_points",
                                              "horizon_shortened")}

    def to_dict(self) -> dict[str, Any]:
        return {**self._base_dict(), **self._numbers()}

    def to_frame(self):
        """One row: the horizon and the error norms."""
        return frame([{"order": self.order, **self._numbers()}])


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
    tpar, ppar = prov.parameters, prediction.parameters
    diff = [f"{k} = {ppar[k]:g} (prediction) vs {tpar[k]:g} (trajectory)"
            for k in sorted(set(ppar) & set(tpar))
            if not math.isclose(float(ppar[k]), float(tpar[k]),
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
        Simulated from the same initial state, model and parameter values.
    horizon : float, optional
        Default: the last time where both are defined -- the trajectory's end, and the last
        finite prediction time (a prediction is NaN where its slow flow has left its domain).
    guard : float
        Half width of the windows around simulated impacts excluded from ``v_away_max_error``.

    Returns
    -------
    Comparison
        Its ``status`` and ``message`` say when and why the horizon is shorter than the
        prediction (``horizon_shortened``).
    """
    _check_pair(prediction, trajectory)
    if horizon is not None:
        horizon = check_range("horizon", horizon, error=VibroImpactError)
    guard = check_range("guard", guard, 0.0, None, error=VibroImpactError)
    t = prediction.t
    t_last = float(t[-1])
    # the last time where both are defined, and why it is earlier than the prediction's end
    limits = [(t_last, "ok", "ok")]
    if trajectory.t_end < t_last - 1e-12:
        limits.append((trajectory.t_end, "trajectory_ended",
                       f"the trajectory ends at t = {trajectory.t_end:.6g} "
                       f"({trajectory.status}), before the prediction's last time "
                       f"{t_last:.6g}: the horizon is shortened to it"))
    bad = ~(np.isfinite(prediction.s) & np.isfinite(prediction.v))
    if np.any(bad):
        i = int(np.argmax(bad))
        t_ok = float(t[i - 1]) if i else -math.inf
        # the prediction's own condition says why ("...: the slow flow left its domain (...)")
        cond = next((c for c in prediction.validity if "not defined (NaN)" in c), "")
        why = cond.partition(" on: ")[2] or "the slow flow left its domain"
        to = (f"shortened to the last finite prediction time t = {t_ok:.6g}" if i else
              "empty: the prediction is not finite at any time")
        limits.append((t_ok, "prediction_not_finite",
                       f"the prediction is not finite from t = {float(t[i]):.6g} on ({why}): "
                       f"the horizon is {to}"))
    t_common, status, note = min(limits, key=lambda x: x[0])
    if horizon is None:
        horizon = t_common
    elif horizon > t_common + 1e-12:
        if status == "ok":
            status, note = "horizon_beyond_data", (
                f"horizon = {horizon:g} is beyond the last common time {t_common:.6g}: "
                "shortened to it")
        horizon = t_common
    else:
        status, note = "ok", "ok"  # the caller's horizon, inside the data
    prov = prediction.provenance.replace(
        method="compare", options={"horizon": horizon, "guard": guard,
                                   "simulation_method": trajectory.method})
    if not math.isfinite(horizon):
        nan = math.nan
        return Comparison(horizon=nan, s_max_error=nan, s_rms_error=nan, v_max_error=nan,
                          v_away_max_error=nan, s_horizon_error=nan, n_points=0,
                          horizon_shortened=True, status=status, message=note,
                          provenance=prov)
    sel = t <= horizon + 1e-12
    if not np.any(sel):
        raise VibroImpactError(f"no prediction times inside the horizon {horizon:g} (the "
                               f"prediction starts at t = {float(t[0]):g})")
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
    return Comparison(horizon=float(horizon), s_max_error=float(ds.max()),
                      s_rms_error=float(np.sqrt(np.mean(ds**2))), v_max_error=float(dv.max()),
                      v_away_max_error=float(dv[away].max()) if np.any(away) else math.nan,
                      s_horizon_error=float(ds[last].max()), n_points=int(tq.size),
                      horizon_shortened=status != "ok", status=status, message=note,
                      provenance=prov)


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
class StationaryComparison(Result):
    """A predicted stationary solution against a measured stationary simulation, like with like.

    ``impact_speed``: predicted A(psi = j pi-) (x1 + eps x2 at second order) against the mean
    |v-| of the last impacts (z = 0 there, so |s'| = |z'| = A); ``frequency``: predicted omega
    against pi / <impact interval> (one impact per period pi/omega at one stop, two per 2 pi/omega
    in a clearance). Errors are predicted minus measured.

    ``status`` is ``"ok"`` when the measured motion is stationary, else the measurement's status
    (``"not_stationary"``, ``"too_few_impacts"``, ...): its numbers are then not those of a
    stationary motion. ``provenance`` is the measurement's, with ``method="compare_stationary"``,
    the order of the prediction and the option ``which``.
    """

    impact_speed_pred: float
    impact_speed_sim: float
    impact_speed_error: float
    frequency_pred: float
    frequency_sim: float
    frequency_error: float
    stationary: bool
    status: str
    message: str
    provenance: Provenance

    @property
    def order(self) -> int:
        return self.provenance.order

    def _numbers(self) -> dict[str, Any]:
        return {k: getattr(self, k) for k in ("impact_speed_pred", "impact_speed_sim",
                                              "impact_speed_error", "frequency_pred",
                                              "frequency_sim", "frequency_error",
                                              "stationary")}

    def to_dict(self) -> dict[str, Any]:
        return {**self._base_dict(), **self._numbers()}

    def to_frame(self):
        """One row: the predicted and measured impact speed and frequency, and their errors."""
        return frame([{"order": self.order, **self._numbers()}])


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
    ok = bool(measurement.stationary)
    prov = measurement.provenance.replace(method="compare_stationary", order=result.order,
                                          options={"which": which})
    return StationaryComparison(
        impact_speed_pred=sol.impact_speed, impact_speed_sim=measurement.impact_speed,
        impact_speed_error=sol.impact_speed - measurement.impact_speed,
        frequency_pred=sol.frequency, frequency_sim=measurement.frequency,
        frequency_error=sol.frequency - measurement.frequency, stationary=ok,
        status="ok" if ok else measurement.status, message=measurement.message,
        provenance=prov)
