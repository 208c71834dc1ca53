"""Analysis of motions and predictions: measurement of simulated stationary motions, ...."""

from .measure import Measurement, measure, simulate_to_stationarity

__all__ = ["Measurement", "measure", "simulate_to_stationarity"]
