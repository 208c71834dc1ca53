"""vibroimpact: near-elastic vibro-impact analysis (Thomsen & Fidlin, J. Sound Vib. 311, 2008).

The public API follows the pipeline of the paper::

    model ──► simulate ──► Trajectory                       (the reference, event-driven)
    model ──► transform ──► StandardForm ──► average ──► SlowFlow ──► stationary / predict
"""

from __future__ import annotations

from ._version import __version__  # noqa: E402
from .averaging import SlowFlow, SlowFlowSolution, average  # noqa: E402
from .catalog import model, models  # noqa: E402
from .errors import (
    AveragingError,
    ExpressionError,
    ModelError,
    SimulationError,
    TransformError,
    VibroImpactError,
)
from .forms import StandardForm  # noqa: E402
from .model import ImpactOscillator, Parameter, Stop  # noqa: E402
from .simulate import Impacts, Trajectory, simulate  # noqa: E402

__all__ = [
    "__version__",
    # model
    "ImpactOscillator",
    "Stop",
    "Parameter",
    "model",
    "models",
    # simulate
    "simulate",
    "Trajectory",
    "Impacts",
    # averaging
    "StandardForm",
    "average",
    "SlowFlow",
    "SlowFlowSolution",
    # errors
    "VibroImpactError",
    "ModelError",
    "ExpressionError",
    "SimulationError",
    "TransformError",
    "AveragingError",
]

# analysis: measurement of simulated stationary motions (appended)
from .analysis.measure import Measurement, measure, simulate_to_stationarity  # noqa: E402

__all__ += ["Measurement", "measure", "simulate_to_stationarity"]

# transform: from a model to its standard form (appended)
from .model_file import load_model  # noqa: E402
from .transform import Transformed, transform  # noqa: E402

__all__ += ["transform", "Transformed", "load_model"]

# sweeps: one task per grid point on serial / processes / dask executors (appended)
from .sweep import SweepError, SweepResult  # noqa: E402
from .sweep import sweep as sweep  # noqa: E402  (the function; the module: vibroimpact.sweep)

__all__ += ["sweep", "SweepResult", "SweepError"]

# analysis: stationary solutions, predictions, comparison with simulation (appended, issue 5)
from .analysis.compare import Comparison, compare, compare_stationary, fit_order  # noqa: E402
from .analysis.predict import Prediction, predict, predict_stationary  # noqa: E402
from .analysis.stationary import Stationary, StationarySolution, stationary  # noqa: E402

__all__ += ["stationary", "Stationary", "StationarySolution", "predict", "Prediction",
            "predict_stationary", "compare", "Comparison", "fit_order", "compare_stationary"]

# forced oscillators with stops: frequency responses, exact periodic orbits (appended, issue 7)
from .analysis.orbits import periodic_orbits  # noqa: E402
from .analysis.response import FrequencyResponse, frequency_response  # noqa: E402

__all__ += ["frequency_response", "FrequencyResponse", "periodic_orbits"]
