"""Analysis of slow flows and motions: stationary solutions, predicted time histories,
frequency responses and exact periodic orbits of forced models, their comparison with
simulation, and the measurement of simulated stationary motions."""

from .compare import Comparison, StationaryComparison, compare, compare_stationary, fit_order
from .measure import Measurement, measure, simulate_to_stationarity
from .predict import Prediction, predict, transformed
from .stationary import Stationary, StationarySolution, stationary

__all__ = ["Measurement", "measure", "simulate_to_stationarity", "stationary", "Stationary",
           "StationarySolution", "predict", "Prediction", "transformed", "compare",
           "Comparison", "fit_order", "compare_stationary", "StationaryComparison"]
