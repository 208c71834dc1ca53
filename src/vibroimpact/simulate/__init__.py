"""Event-driven simulation of impact oscillators: the reference for every prediction.

Importing this package loads no numerics (numpy, sympy, numba): ``simulate`` imports them at its
first call, ``Trajectory`` and ``Impacts`` on first access.
"""

from .methods import METHODS, Status
from .simulate import MAX_RECORDS, simulate

__all__ = ["simulate", "Trajectory", "Impacts", "METHODS", "Status", "MAX_RECORDS"]


def __getattr__(name: str):
    if name in ("Trajectory", "Impacts"):
        from . import trajectory

        return getattr(trajectory, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
