"""vibroimpact: near-elastic vibro-impact analysis (Thomsen & Fidlin, J. Sound Vib. 311, 2008).

The public API follows the pipeline of the paper::

    model ──► simulate ──► Trajectory                       (the reference, event-driven)
    model ──► transform ──► StandardForm ──► average ──► SlowFlow ──► stationary / predict

Every public name is loaded at first use (PEP 562), so ``import vibroimpact`` costs no more
than Python itself; the science (sympy, numba, scipy) is imported by the first name that
needs it. ``dir(vibroimpact)`` and ``from vibroimpact import *`` list every name.
"""

from __future__ import annotations

import importlib
import sys
import types

from ._version import __version__

#: Public name -> defining module, grouped by pipeline stage (the order of ``__all__``).
_STAGES: tuple[tuple[str, dict[str, str]], ...] = (
    ("model", {
        "ImpactOscillator": "vibroimpact.model",
        "Stop": "vibroimpact.model",
        "Parameter": "vibroimpact.model",
        "model": "vibroimpact.catalog",
        "models": "vibroimpact.catalog",
        "load_model": "vibroimpact.model_file",
        "MultibodyOscillator": "vibroimpact.catalog.multibody",
    }),
    ("simulate", {
        "simulate": "vibroimpact.simulate.simulate",
        "Trajectory": "vibroimpact.simulate.trajectory",
        "Impacts": "vibroimpact.simulate.trajectory",
        "simulate_soft": "vibroimpact.simulate.soft_stop",
        "simulate_multibody": "vibroimpact.simulate.multibody",
        "MultibodyTrajectory": "vibroimpact.simulate.multibody",
        "symmetric_orbits": "vibroimpact.simulate.multibody_orbits",
        "SymmetricOrbit": "vibroimpact.simulate.multibody_orbits",
    }),
    ("transform", {
        "transform": "vibroimpact.transform.chain",
        "Transformed": "vibroimpact.transform.chain",
        "StandardForm": "vibroimpact.forms",
    }),
    ("averaging", {
        "average": "vibroimpact.averaging.core",
        "SlowFlow": "vibroimpact.averaging.slow_flow",
        "SlowFlowSolution": "vibroimpact.averaging.slow_flow",
    }),
    ("analysis", {
        "stationary": "vibroimpact.analysis.stationary",
        "Stationary": "vibroimpact.analysis.stationary",
        "StationarySolution": "vibroimpact.analysis.stationary",
        "predict": "vibroimpact.analysis.predict",
        "Prediction": "vibroimpact.analysis.predict",
        "predict_stationary": "vibroimpact.analysis.predict",
        "rattle_boundary": "vibroimpact.analysis.rattle",
        "RattleBoundary": "vibroimpact.analysis.rattle",
        "BallisticStationary": "vibroimpact.analysis.ballistic_flow",
        "ballistic_transient": "vibroimpact.analysis.ballistic_flow",
        "BallisticTransient": "vibroimpact.analysis.ballistic_flow",
        "compare": "vibroimpact.analysis.compare",
        "Comparison": "vibroimpact.analysis.compare",
        "fit_order": "vibroimpact.analysis.compare",
        "compare_stationary": "vibroimpact.analysis.compare",
        "measure": "vibroimpact.analysis.measure",
        "Measurement": "vibroimpact.analysis.measure",
        "simulate_to_stationarity": "vibroimpact.analysis.measure",
        "resonances": "vibroimpact.analysis.resonance",
        "frequency_response": "vibroimpact.analysis.response",
        "FrequencyResponse": "vibroimpact.analysis.response",
        "periodic_orbits": "vibroimpact.analysis.orbits",
        "PeriodicOrbit": "vibroimpact.analysis.orbits",
        "find_orbit": "vibroimpact.analysis.shooting",
        "ImpactOrbit": "vibroimpact.analysis.shooting",
        "continue_orbit": "vibroimpact.analysis.orbit_branch",
        "period_doubled": "vibroimpact.analysis.orbit_branch",
        "OrbitBranch": "vibroimpact.analysis.orbit_branch",
        "BifurcationPoint": "vibroimpact.analysis.orbit_branch",
        "validate_response": "vibroimpact.analysis.validation",
        "compare_methods": "vibroimpact.analysis.methods",
        "MethodAnswer": "vibroimpact.analysis.methods",
        "MethodComparison": "vibroimpact.analysis.methods",
        "ResponseValidation": "vibroimpact.analysis.validation",
    }),
    ("sweep", {
        "sweep": "vibroimpact.sweep",
        "SweepResult": "vibroimpact.sweep.result",
        "bifurcation_diagram": "vibroimpact.sweep.bifurcation",
        "BifurcationDiagram": "vibroimpact.sweep.diagram",
        "SweepError": "vibroimpact.errors",
        "SweepInterrupted": "vibroimpact.errors",
    }),
    ("results", {
        "Provenance": "vibroimpact.results",
        "Result": "vibroimpact.results",
    }),
    ("errors", {
        "VibroImpactError": "vibroimpact.errors",
        "InputError": "vibroimpact.errors",
        "ModelError": "vibroimpact.errors",
        "ExpressionError": "vibroimpact.errors",
        "SimulationError": "vibroimpact.errors",
        "TransformError": "vibroimpact.errors",
        "TransformInputError": "vibroimpact.errors",
        "AveragingError": "vibroimpact.errors",
        "OrbitError": "vibroimpact.errors",
    }),
)

#: public names that are subpackages, not functions: ``vibroimpact.sweep.sweep(...)`` runs one
_PACKAGES = frozenset({"sweep"})

_WHERE: dict[str, str] = {name: module for _, names in _STAGES for name, module in names.items()}

__all__ = ["__version__", *_WHERE]


def __getattr__(name: str):
    """Import the module that defines ``name`` and keep the value (PEP 562)."""
    try:
        module = _WHERE[name]
    except KeyError:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None
    mod = importlib.import_module(module)
    # a subpackage of the face (``sweep``) is itself the public name
    value = mod if module == f"{__name__}.{name}" and name in _PACKAGES else getattr(mod, name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted({*__all__, *(n for n in globals() if n.startswith("__"))})


class _Face(types.ModuleType):
    """The package module, which keeps a public function over a submodule of the same name.

    ``simulate``, ``transform`` and ``model`` are both functions of the face and
    modules of the package. Importing such a module binds its name on the package; here that
    binding is dropped, so ``vibroimpact.simulate`` stays the function (the module is
    ``sys.modules["vibroimpact.simulate"]``, and ``from vibroimpact.simulate import ...``
    works as usual).
    """

    def __setattr__(self, name: str, value) -> None:
        if name in _WHERE and name not in _PACKAGES and isinstance(value, types.ModuleType):
            return
        super().__setattr__(name, value)


sys.modules[__name__].__class__ = _Face
