"""Event-driven simulation of impact oscillators: the reference for every prediction."""

from .simulate import METHODS, simulate
from .trajectory import Impacts, Trajectory

__all__ = ["simulate", "Trajectory", "Impacts", "METHODS"]
