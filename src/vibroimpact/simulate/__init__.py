"""Event-driven simulation of impact oscillators: the reference for every prediction."""

from .methods import METHODS, Status
from .simulate import MAX_RECORDS, simulate
from .trajectory import Impacts, Trajectory

__all__ = ["simulate", "Trajectory", "Impacts", "METHODS", "Status", "MAX_RECORDS"]
