"""Analysis of motions and predictions: measurement of simulated stationary motions, ...."""

from .measure import Measurement, measure, simulate_to_stationarity

__all__ = ["Measurement", "measure", "simulate_to_stationarity"]

# issue 5: stationary solutions, predictions, comparison with simulation
from .compare import (  # noqa: E402
    Comparison,
    StationaryComparison,
    compare,
    compare_stationary,
    fit_order,
)
from .predict import Prediction, predict, transformed  # noqa: E402
from .stationary import Stationary, StationarySolution, stationary  # noqa: E402

__all__ += ["stationary", "Stationary", "StationarySolution", "predict", "Prediction",
            "transformed", "compare", "Comparison", "fit_order", "compare_stationary",
            "StationaryComparison"]
