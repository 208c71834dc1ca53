"""Stationary solutions of a model at several orders, optionally against a simulation.

:func:`stationary_report` is what ``vibroimpact stationary`` computes: :func:`stationary` at each
order and, with ``simulate=True``, the simulated stationary motion started on the first-order
solution (:func:`~vibroimpact.analysis.measure.simulate_to_stationarity`) and one
:func:`~vibroimpact.analysis.compare.compare_stationary` per order.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..errors import VibroImpactError
from ..results import Provenance, Result, frame
from .compare import compare_stationary
from .measure import simulate_to_stationarity
from .predict import transformed
from .stationary import stationary

__all__ = ["StationaryReport", "stationary_report"]


@dataclass(frozen=True)
class StationaryReport(Result):
    """:class:`~vibroimpact.analysis.stationary.Stationary` results at several orders.

    Attributes
    ----------
    results : tuple of Stationary
        One per available order.
    unavailable : dict
        Order -> why it could not be computed (e.g. no second order for the model).
    measurement : Measurement or None
        The simulated stationary motion (``simulate=True``).
    comparisons : tuple of StationaryComparison
        Each order's first nontrivial solution against the measurement (when it settled).
    status : str
        ``"ok"``, or ``"not_stationary"`` when the simulation did not settle (or has no
        impacts): nothing is compared then.
    message : str
    provenance : Provenance
        The model, its parameters, the orders and the simulation options.
    """

    results: tuple
    unavailable: dict = field(default_factory=dict)
    measurement: object = None
    comparisons: tuple = ()
    status: str = "ok"
    message: str = "ok"
    provenance: Provenance = field(default_factory=Provenance, compare=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "orders": [r.to_dict() for r in self.results],
                "unavailable": {str(k): v for k, v in self.unavailable.items()},
                "simulation": (self.measurement.to_dict() if self.measurement is not None
                               else None),
                "comparisons": [c.to_dict() for c in self.comparisons]}

    def to_frame(self):
        """One row per solution and order (the columns of ``Stationary.to_frame``)."""
        parts = [r.to_frame().assign(order=r.order) for r in self.results]
        if not parts:
            return frame({})
        import pandas as pd

        return pd.concat(parts, ignore_index=True)


def _start(model, first):
    """(s0, v0) on the first-order solution, a little after an impact."""
    tr = transformed(model, 1)
    amp = first.nontrivial[0].x_first
    x = np.zeros((len(tr.x), 1))
    for i, s in enumerate(tr.x):
        x[i, 0] = amp.get(str(s), 0.0)
    phi = np.array([float(tr.standard_form.jump_phase) + 0.3])
    _, s0, v0 = (float(np.ravel(a)[0]) for a in tr.to_original(x, phi))
    return s0, v0


def stationary_report(model, orders=(1, 2), *, second_order: str = "perturbative",
                      simulate: bool = False, t_max: float = 20000.0) -> StationaryReport:
    """:func:`stationary` of ``model`` at each of ``orders`` and, with ``simulate``, the
    simulated stationary motion and the errors.

    An order above the first that the model does not have (e.g. no closed-form second order)
    is listed in ``unavailable``; a failure at the first (or only) order raises.
    """
    results, skipped = [], {}
    for o in orders:
        try:
            results.append(stationary(model, o, second_order=second_order))
        except VibroImpactError as exc:
            if o == 1 or len(orders) == 1:
                raise
            skipped[o] = str(exc)
    meas, comparisons, status, message = None, (), "ok", "ok"
    if simulate:
        first = next((r for r in results if r.order == 1), results[0])
        if first.nontrivial:
            s0, v0 = _start(model, first)
            _, meas = simulate_to_stationarity(model, s0, v0, t_chunk=1000.0, t_max=t_max,
                                               tol=1e-7, window=100)
            if meas.stationary and meas.n_impacts > 0:
                comparisons = tuple(compare_stationary(r, meas) for r in results
                                    if r.nontrivial)
            else:
                status, message = "not_stationary", f"not stationary: {meas.message}"
        else:
            message = "simulation skipped (no nontrivial stationary solution to start from)"
    prov = Provenance.of(model, method="averaging", options={
        "orders": list(orders), "second_order": second_order, "simulate": bool(simulate),
        "t_max": t_max})
    return StationaryReport(results=tuple(results), unavailable=skipped, measurement=meas,
                            comparisons=comparisons, status=status, message=message,
                            provenance=prov)
