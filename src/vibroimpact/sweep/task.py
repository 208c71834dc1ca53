"""What runs at one grid point: the built-in tasks and user functions.

``run_point(task, model_spec, point, options, param_names)`` is what every executor calls, in
this process or in a worker. It never raises for a failure of the task itself: the point's row
gets ``status = "error"`` and the ``message``.

Built-in tasks
--------------
``"simulate"``
    :func:`~vibroimpact.analysis.measure.simulate_to_stationarity` from
    :func:`default_initial_state` (or the ``s0``/``v0`` options); columns ``sim_impact_speed,
    sim_frequency, sim_peak_distance, sim_drift, sim_stationary, sim_n_impacts, sim_t_end,
    sim_status, sim_message, sim_s0, sim_v0``.
``"stationary"``
    :func:`~vibroimpact.analysis.stationary.stationary` at each order of ``orders``; columns
    ``order{k}_amplitude, order{k}_impact_speed, order{k}_frequency, order{k}_stable,
    order{k}_valid, order{k}_n_solutions, order{k}_status, order{k}_message`` of the stable
    nontrivial solution (else the first nontrivial one, else the trivial one). The impact speed
    is the mean ``|v-|`` over the impacts of a period, as ``sim_impact_speed`` measures it: the
    mean of the two stops' speeds where they differ (an off-centre clearance).
``"both"``
    Both of the above.
"""

from __future__ import annotations

import dataclasses
import math
import os
import pickle
import socket
import time
from collections.abc import Callable, Iterable, Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from ..analysis.ballistic_flow import BallisticStationary
from ..analysis.measure import simulate_to_stationarity
from ..analysis.stationary import stationary
from ..catalog import model as catalog_model
from ..catalog import models as catalog_models
from ..errors import ModelError, SweepError, VibroImpactError
from ..model import ImpactOscillator
from ..model_file import resolve_model as resolve_model_file

if TYPE_CHECKING:
    from ..analysis.stationary import Stationary, StationarySolution

__all__ = ["TASKS", "SIMULATE_DEFAULTS", "STATIONARY_DEFAULTS", "STATIONARY_ORDERS",
           "default_initial_state", "run_point", "describe", "task_name", "resolve_model",
           "check_orders", "task_options", "model_signature", "pick_solution", "model_of"]

TASKS = ("simulate", "stationary", "both")

#: defaults of the built-in tasks' options (``s0``/``v0`` default per model, see below)
SIMULATE_DEFAULTS: dict[str, Any] = {"t_chunk": 500.0, "t_max": 20_000.0, "tol": 1e-4,
                                     "window": 50, "rtol": 1e-10, "method": "auto"}
STATIONARY_DEFAULTS: dict[str, Any] = {"orders": (1, 2)}
#: the orders :func:`~vibroimpact.analysis.stationary.stationary` computes (``orders`` option)
STATIONARY_ORDERS = (1, 2)
SIM_OPTIONS = ("s0", "v0", *SIMULATE_DEFAULTS)
STAT_OPTIONS = tuple(STATIONARY_DEFAULTS)

#: initial states of the catalogue models: those of the paper's figures
INITIAL_STATES: dict[str, Callable[[Mapping[str, float]], tuple[float, float]]] = {
    "oscillator-stop": lambda p: (-p["Delta"], 1.0),     # Fig. 3: on the stop, v0 = 1
    "mass-clearance": lambda p: (0.0, 1.0),              # Fig. 6
    "friction-stop": lambda p: (0.0, 0.1),               # Fig. 9
    "friction-clearance": lambda p: (0.0, 1.2),          # Fig. 11
}


def describe(exc: BaseException) -> str:
    """``Type: message`` on one line."""
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


# ------------------------------------------------------------------------ parent side
def task_name(task) -> str:
    """The name a task is recorded under: a built-in name or ``module.function``."""
    if isinstance(task, str):
        if task not in TASKS:
            raise SweepError(f"task = {task!r} is not one of {', '.join(TASKS)} or a function "
                             "f(model, **point) -> dict")
        return task
    if not callable(task):
        raise SweepError(f"task must be one of {', '.join(TASKS)} or a callable, got "
                         f"{type(task).__name__}")
    return f"{getattr(task, '__module__', '?')}.{getattr(task, '__qualname__', repr(task))}"


def resolve_model(model) -> tuple[Any, ImpactOscillator | None, str | None]:
    """(spec sent to workers, the model, its name) for ``model=`` of the sweep.

    A catalogue model travels by name (each worker builds it once); any other model as a fresh
    copy of the object (without cached kernels, which do not pickle).
    """
    if model is None:
        return None, None, None
    if isinstance(model, ImpactOscillator):
        m = dataclasses.replace(model)
        return ("object", m), m, m.name
    if isinstance(model, str | os.PathLike):
        if isinstance(model, str) and model in catalog_models():
            return ("catalog", model), catalog_model(model), model
        m = dataclasses.replace(resolve_model_file(str(model), {}))
        return ("object", m), m, m.name
    raise SweepError(f"model must be a catalogue name, a model file or an ImpactOscillator, "
                     f"got {type(model).__name__}")


def model_signature(model: ImpactOscillator | None, fmt: Callable[[Any], str]) -> str | None:
    """The model's equation, stops and parameter values: a resumed file must match it."""
    if model is None:
        return None
    stops = "; ".join(f"{st.side} {st.position} R={st.R}" for st in model.stops)
    values = ", ".join(f"{k}={fmt(v)}" for k, v in model.values.items())
    return f"s'' = {model.F} | {stops} | {values}"


def check_orders(value, where: str) -> None:
    """``orders`` of the stationary task: 1 and/or 2 (an int or a sequence of them)."""
    items = list(value) if isinstance(value, Iterable) and not isinstance(value, str) \
        else [value]
    ok = bool(items) and all(
        not isinstance(k, bool | np.bool_) and isinstance(k, int | float | np.integer
                                                          | np.floating)
        and float(k) in STATIONARY_ORDERS for k in items)
    if not ok:
        raise SweepError(f"{where} = {value!r}: orders must be 1 and/or 2 (the orders of "
                         "vibroimpact.stationary), e.g. orders=(1, 2)")


def task_options(task: str, model_name: str | None, param_names: Iterable[str],
                 names: Iterable[str], axes: Mapping[str, Iterable],
                 fixed: Mapping[str, Any], options: Mapping[str, Any]) -> None:
    """Refuse, before any point runs, a name that is neither a model parameter nor an option of
    the built-in ``task``, and ``orders`` other than 1 and/or 2."""
    param_names = tuple(param_names)
    known = set(param_names) | set(SIM_OPTIONS if task != "stationary" else ()) \
        | set(STAT_OPTIONS if task != "simulate" else ())
    for key in names:
        if key == "order" and task != "simulate":
            raise SweepError(
                f"'order' is not an option of task {task!r}: the option is 'orders', "
                "1 and/or 2, e.g. options={'orders': (1, 2)}")
        if key not in known:
            raise SweepError(
                f"{key!r} is neither a parameter of model {model_name!r} "
                f"({', '.join(param_names)}) nor an option of task {task!r} "
                f"({', '.join(sorted(known - set(param_names)))})")
    if "orders" in known:
        for where, values in (("options['orders']", options), ("fixed['orders']", fixed)):
            if "orders" in values:
                check_orders(values["orders"], where)
        for v in axes.get("orders", ()):
            check_orders(v, "a value of varied['orders']")


# ---------------------------------------------------------------------- the tasks
def default_initial_state(model: ImpactOscillator) -> tuple[float, float]:
    """The initial state (s0, v0) of the ``"simulate"`` task for ``model``.

    Catalogue models start as in the paper's figures: oscillator-stop on its stop with
    ``v0 = 1`` (Fig. 3), mass-clearance ``(0, 1)`` (Fig. 6), friction-stop ``(0, 0.1)``
    (Fig. 9), friction-clearance ``(0, 1.2)`` (Fig. 11). Any other model (or a catalogue state
    that violates the stops at these parameters): ``s0 = 0`` if admissible, else the violated
    stop's position, and ``v0 = 0.1`` (away from a stop it starts on), at most half of the
    model's ``v_limit``.
    """
    rule = INITIAL_STATES.get(model.name)
    if rule is not None:
        s0, v0 = rule(model.values)
        try:
            model.check_state(s0, v0)
        except VibroImpactError:
            pass
        else:
            if v0 < model.numeric_v_limit():
                return float(s0), float(v0)
    s0 = 0.0
    direction = 1.0
    for i, st in enumerate(model.stops):
        d = model.stop_position(i)
        if st.sign * (s0 - d) <= 0.0:
            s0, direction = d, float(st.sign)
    v0 = direction * min(0.1, 0.5 * model.numeric_v_limit())
    return s0, v0


def simulate_columns(model: ImpactOscillator, opts: Mapping[str, Any]) -> dict[str, Any]:
    """The ``sim_*`` columns: simulated to stationarity and measured."""
    s0, v0 = default_initial_state(model)
    s0 = float(opts.get("s0", s0))
    v0 = float(opts.get("v0", v0))
    o = {k: opts.get(k, d) for k, d in SIMULATE_DEFAULTS.items()}
    _, m = simulate_to_stationarity(model, s0, v0, t_chunk=float(o["t_chunk"]),
                                    t_max=float(o["t_max"]), tol=float(o["tol"]),
                                    window=int(o["window"]), rtol=float(o["rtol"]),
                                    method=str(o["method"]))
    return {"sim_impact_speed": m.impact_speed, "sim_frequency": m.frequency,
            "sim_peak_distance": m.peak_distance, "sim_drift": m.drift,
            "sim_stationary": bool(m.stationary), "sim_n_impacts": int(m.n_impacts),
            "sim_t_end": m.t_end, "sim_status": m.status, "sim_message": m.message,
            "sim_s0": s0, "sim_v0": v0}


def pick_solution(result: Stationary) -> tuple[StationarySolution | None, int]:
    """The solution a sweep reports: stable nontrivial, else nontrivial, else the first;
    and how many there are."""
    sols = list(result.solutions)
    if not sols:
        return None, 0

    def rank(s):
        nontrivial = s.kind != "trivial"
        return nontrivial and bool(s.stable), nontrivial, bool(s.valid)

    return max(sols, key=rank), len(sols)  # max keeps the first of equals


def stationary_columns(model: ImpactOscillator, opts: Mapping[str, Any]
                       ) -> tuple[dict[str, Any], list[str]]:
    """The ``order{k}_*`` columns of every order, and the messages of the orders that failed."""
    orders = opts.get("orders", STATIONARY_DEFAULTS["orders"])
    orders = (int(orders),) if isinstance(orders, int | float) else tuple(int(k) for k in orders)
    cols: dict[str, Any] = {}
    failed: list[str] = []
    for k in orders:
        p = f"order{k}_"
        cols.update({p + "amplitude": math.nan, p + "impact_speed": math.nan,
                     p + "frequency": math.nan, p + "stable": None, p + "valid": None,
                     p + "n_solutions": 0})
        try:
            res = stationary(model, order=k)
            if isinstance(res, BallisticStationary):
                # its orbits are (xi, chi, take-off and impact speeds), not these columns
                cols[p + "status"] = "not_applicable"
                cols[p + "message"] = (f"model {model.name!r} has a ballistic flight: its "
                                       "period-n motions (BallisticStationary) have no columns "
                                       "here; call vibroimpact.stationary on it directly")
                continue
            status, message = str(res.status), str(res.message)
            sol, n = pick_solution(res)
            cols[p + "n_solutions"] = n
            if sol is not None:
                # the slow flow has one amplitude-like variable (A, or the energy E)
                cols[p + "amplitude"] = float(next(iter(sol.x.values())))
                cols[p + "impact_speed"] = float(
                    sol.impact_speed if sol.impact_speed_lower is None
                    else 0.5 * (sol.impact_speed + sol.impact_speed_lower))
                cols[p + "frequency"] = float(sol.frequency)
                cols[p + "stable"] = bool(sol.stable)
                cols[p + "valid"] = bool(sol.valid)
            elif status == "ok":
                status, message = "no_solution", "no stationary solution found"
        except Exception as exc:  # noqa: BLE001 - recorded per point, never fatal
            status, message = "error", describe(exc)
        cols[p + "status"], cols[p + "message"] = status, message
        if status == "error":
            failed.append(f"order {k}: {message}")
    return cols, failed


# ------------------------------------------------------------------------ worker side
_MODEL_CACHE: dict[Any, ImpactOscillator] = {}


def model_of(spec) -> ImpactOscillator | None:
    """The model of a spec of :func:`resolve_model`: ("catalog", name) built once per process,
    or the object sent."""
    if spec is None:
        return None
    kind, value = spec
    if kind == "object":
        return value
    m = _MODEL_CACHE.get(spec)
    if m is None:
        m = _MODEL_CACHE[spec] = catalog_model(value)
    return m


def _builtin(task: str, model, opts: Mapping[str, Any]) -> dict[str, Any]:
    if model is None:
        raise ModelError(f"task {task!r} needs a model (model=...)")
    row: dict[str, Any] = {"status": "error", "message": ""}
    failed: list[str] = []
    parts = 0
    if task in ("simulate", "both"):
        parts += 1
        try:
            row.update(simulate_columns(model, opts))
        except Exception as exc:  # noqa: BLE001
            failed.append(f"simulate: {describe(exc)}")
            row.update({"sim_status": "error", "sim_message": describe(exc)})
    if task in ("stationary", "both"):
        cols, bad = stationary_columns(model, opts)
        parts += len([c for c in cols if c.endswith("_status")])
        row.update(cols)
        failed += bad
    if not failed:
        row["status"], row["message"] = "ok", ""
    else:
        row["status"] = "error" if len(failed) >= parts else "partial"
        row["message"] = "; ".join(failed)
    return row


def run_point(task, model_spec, point: Mapping[str, Any], options: Mapping[str, Any],
              param_names: tuple[str, ...]) -> dict[str, Any]:
    """Run one grid point (in a worker): never raises for the task's own failures.

    Parameters
    ----------
    task : str, callable or bytes
        A built-in task name, a function ``f(model, **point) -> dict``, or such a function
        pickled by the parent (unpickled here, so that a worker that cannot import it records
        an error instead of dying).
    model_spec : tuple or None
        ``("catalog", name)`` or ``("object", model)``.
    point : mapping
        The fixed and varied values of the point.
    options : mapping
        Task options.
    param_names : tuple of str
        The model's parameter names (the rest of ``point`` are task options).

    Returns
    -------
    dict
        The task's columns with ``status``, ``message``, ``elapsed`` and ``worker``.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {"status": "error", "message": ""}
    try:
        if isinstance(task, bytes):
            try:
                task = pickle.loads(task)
            except Exception as exc:  # noqa: BLE001
                raise SweepError(
                    f"the task function could not be loaded in the worker ({describe(exc)}); "
                    "define it in a module the workers can import (not in a notebook or an "
                    "interactive session), or use executor='serial'") from None
        base = model_of(model_spec)
        values = {k: v for k, v in point.items() if k in param_names}
        model = base.with_params(**values) if (base is not None and values) else base
        if callable(task):
            res = task(model, **dict(point))
            if res is None:
                res = {}
            if not isinstance(res, Mapping):
                raise TypeError(f"the task must return a dict of columns, got "
                                f"{type(res).__name__}")
            res = dict(res)
            row["status"] = str(res.pop("status", "ok"))
            row["message"] = str(res.pop("message", ""))
            row.update(res)
        else:
            opts = {**options, **{k: v for k, v in point.items() if k not in param_names}}
            row = _builtin(task, model, opts)
    except Exception as exc:  # noqa: BLE001 - a failing point is recorded, never fatal
        row = {"status": "error", "message": describe(exc)}
    row["elapsed"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row
