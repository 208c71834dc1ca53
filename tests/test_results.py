"""One result convention: every public result type, walked.

Every subclass of :class:`vibroimpact.results.Result` defined in the package is found by
importing every module, and one instance of each is built here from a small, fast computation.
For each: a frozen dataclass; ``status`` snake_case and ``message`` a string; ``to_json()`` is
strict JSON whose ``provenance`` has exactly the keys of :data:`PROVENANCE_KEYS`, and equals
``to_dict()`` made JSON-safe; ``to_frame()`` is a method returning a DataFrame.
"""

from __future__ import annotations

import dataclasses
import importlib
import json
import pkgutil
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import vibroimpact as vi
from vibroimpact._json import jsonable
from vibroimpact.results import PROVENANCE_KEYS, Provenance, Result

SNAKE = re.compile(r"^[a-z][a-z0-9_]*$")


def _all_result_types() -> set[type]:
    for info in pkgutil.walk_packages(vi.__path__, "vibroimpact."):
        if info.name.endswith("__main__"):
            continue
        importlib.import_module(info.name)
    out, todo = set(), [Result]
    while todo:
        for sub in todo.pop().__subclasses__():
            if sub.__module__.startswith("vibroimpact.") and sub not in out:
                out.add(sub)
                todo.append(sub)
    return out


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    """One instance of every result type, from the fastest computation that makes one."""
    from vibroimpact.analysis.orbit_branch import continue_orbit
    from vibroimpact.analysis.orbits import clearance_orbits
    from vibroimpact.analysis.shooting import find_orbit
    from vibroimpact.analysis.stationary_report import stationary_report
    from vibroimpact.figures import compute
    from vibroimpact.figures.reproduce import reproduce
    from vibroimpact.transform.forced import forced_standard_form
    from vibroimpact.transform.forced_clearance import clearance_standard_form

    out = []
    m = vi.model("oscillator-stop", beta=0.01, R=0.99, Delta=0.01)
    traj = vi.simulate(m, 0.5, 0.5, 50.0)
    tr = vi.transform(m)
    flow = vi.average(tr.standard_form, 1)
    pred = vi.predict(m, 0.5, 0.5, np.linspace(0, 50, 201), order=1)
    # a self-excited stationary motion (Sec. 4.3, Fig. 9): a nontrivial stationary solution
    fr = vi.model("friction-stop")
    st = vi.stationary(fr, 1)
    _, meas = vi.simulate_to_stationarity(fr, 0.05, -0.6, t_chunk=500.0, t_max=6000.0)
    out += [traj, tr, tr.standard_form, flow,
            flow.integrate([0.5, 0.0], (0.0, 10.0), eps=1.0,
                           params={"beta": 0.01, "R": 0.99, "Delta": 0.01}),
            st, st.nontrivial[0], pred, vi.compare(pred, traj), meas,
            vi.compare_stationary(st, meas),
            stationary_report(fr, orders=(1,))]
    fm = vi.model("forced-stop")
    out.append(forced_standard_form(fm, 2))
    frc = vi.frequency_response(fm, omega=(1.9, 2.1, 21))
    out += [frc, frc.branches[0], frc.folds[0] if frc.folds else None,
            vi.validate_response(frc, exact=5)]
    out.append(vi.periodic_orbits(fm.with_params(Omega=1.95))[0])
    out.append(clearance_orbits(vi.model("forced-clearance"), 1)[0])
    out.append(clearance_standard_form(vi.model("forced-clearance"), 1))
    orb = find_orbit(vi.model("friction-clearance"))
    out += [orb, continue_orbit(orb, "h1", (-0.055, -0.045), step=0.01)]
    res = vi.sweep.sweep("stationary", varied={"Delta": [0.01, 0.02]}, fixed={"orders": (1,)},
                         model="oscillator-stop", executor="serial", progress=False)
    out.append(res)
    out.append(vi.sweep.bifurcation_diagram("forced-stop", "Omega", [2.0, 2.1], transient=5,
                                            record=3, executor="serial"))
    from vibroimpact.simulate.multibody import simulate_multibody
    from vibroimpact.simulate.multibody_orbits import symmetric_orbits

    damper = vi.load_model(Path(__file__).resolve().parents[1] / "examples"
                           / "impact_damper.toml").with_params(Omega=1.2, d=6.0)
    out.append(simulate_multibody(damper, [0.0, 0.5], [0.0, 0.0], 10.0))
    out.append(symmetric_orbits(damper)[0])
    from vibroimpact.transform.free_clearance import free_clearance_standard_form

    moving = vi.ImpactOscillator.from_strings(
        "moving-clearance", "0",
        [("-1 + X*cos(W*t)", "lower", "R"), ("1 + X*cos(W*t)", "upper", "R")],
        [vi.Parameter("X", 0.05, small=True), vi.Parameter("W", 1.2, 0, low_open=True),
         vi.Parameter("R", 0.95, 0, 1, low_open=True)], forcing_frequency="W")
    out.append(free_clearance_standard_form(moving, 1))
    from vibroimpact.transform.impact_damper import coupled_damper_form

    out.append(coupled_damper_form(1))
    out.append(compute("fig8"))
    out.append(reproduce(tmp_path_factory.mktemp("fig"), ["fig8"], progress=False))
    from vibroimpact.analysis.methods import compare_methods

    cmp = compare_methods(vi.model("friction-clearance"), ("describing-function",))
    out += [cmp, cmp.exact]
    from vibroimpact.analysis.ballistic_flow import ballistic_stationary, ballistic_transient

    ball = vi.load_model(Path(__file__).resolve().parents[1] / "examples"
                         / "bouncing_ball.toml").with_params(a=0.2, R=0.95)
    bst = ballistic_stationary(ball, 1, 2)
    out += [bst, bst.solutions[0], ballistic_transient(ball, 1.0, 3.0, 5, order=2)]

    from vibroimpact.analysis.rattle import rattle_boundary

    out.append(rattle_boundary(vi.load_model(Path(__file__).resolve().parents[1] / "examples"
                                             / "gear_rattle.toml"), [0.0, 0.25], Omega=2.0))
    return [r for r in out if r is not None]


def test_every_result_type_is_walked(results):
    built = {type(r) for r in results}
    missing = {t.__qualname__ for t in _all_result_types() - built}
    assert not missing, f"result types without an instance in this test: {sorted(missing)}"


def test_the_convention_holds_for_every_result(results):
    for r in results:
        name = type(r).__name__
        assert isinstance(r, Result), name
        assert dataclasses.is_dataclass(r) and type(r).__dataclass_params__.frozen, name
        assert isinstance(r.provenance, Provenance), name
        assert isinstance(r.status, str) and SNAKE.match(r.status), (name, r.status)
        assert isinstance(r.message, str), name
        d = json.loads(r.to_json())
        assert d == json.loads(json.dumps(jsonable(r.to_dict()), default=str)), name
        assert d["type"] == name and d["status"] == r.status
        assert tuple(d["provenance"]) == PROVENANCE_KEYS, name
        assert d["provenance"]["version"] == vi.__version__, name
        assert isinstance(r.to_frame(), pd.DataFrame), name


def test_provenance_names_the_model_and_its_parameters(results):
    for r in results:
        p = r.provenance
        if p.model is None:
            continue
        # one degree of freedom s'' = F; N degrees of freedom M q'' + C q' + K q = f(t)
        assert p.equation and p.equation.startswith(("s'' = ", "M q'' ")), type(r).__name__
        assert isinstance(p.parameters, dict) and p.parameters, type(r).__name__
