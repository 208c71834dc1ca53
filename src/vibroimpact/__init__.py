"""vibroimpact: near-elastic vibro-impact analysis (Thomsen & Fidlin, J. Sound Vib. 311, 2008).

The public API follows the pipeline of the paper::

    model ──► simulate ──► Trajectory                       (the reference, event-driven)
    model ──► transform ──► StandardForm ──► average ──► SlowFlow ──► stationary / predict
"""

from __future__ import annotations

from .errors import (
    AveragingError,
    ExpressionError,
    ModelError,
    SimulationError,
    TransformError,
    VibroImpactError,
)

__version__ = "0.1.0"

__all__ = [
    "__version__",
    # errors
    "VibroImpactError",
    "ModelError",
    "ExpressionError",
    "SimulationError",
    "TransformError",
    "AveragingError",
]
