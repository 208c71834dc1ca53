"""Brute-force bifurcation diagrams: the impact Poincare section along a parameter, swept up
and down.

At each value of the parameter the motion is simulated from the last state of the previous
value (its last post-impact state, the forcing phase kept), ``transient`` impacts are
discarded and the next ``record`` impacts are kept: their velocity before the impact, their
forcing phase ``Omega t mod 2 pi`` (forced models) and the time since the impact before
(every model; the section of an autonomous one). The up-sweep and the down-sweep are serial
along the parameter, so they are two tasks for the sweep engine's executors (serial, local
processes, dask: :mod:`vibroimpact.sweep.executors`); ``chunks=k`` splits each direction into
k pieces, each started ``overlap`` values early from the model's initial state and those
warm-up values discarded, for more workers.

Each point gets a status (``"ok"``, ``"chatter"``, ``"sticking"``, ``"no_impacts"``,
``"few_impacts"``, a failure of the simulator, or ``"error"``; see
:class:`~vibroimpact.sweep.diagram.BifurcationDiagram`): a point that chattered, stuck or failed
is never recorded as if it were a clean section.
"""

from __future__ import annotations

import math
import numbers
import time
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np

from ..errors import ModelError, SweepError, TransformError, check_range
from ..model import ImpactOscillator, forcing_frequency
from ..results import Provenance
from ..simulate.methods import METHODS
from ..simulate.simulate import simulate
from .diagram import ENDED_STATUSES, IMPACT_COLUMNS, BifurcationDiagram, diagram_status
from .executors import check_executor, make_executor
from .grid import MAX_POINTS
from .schedule import run_calls
from .task import default_initial_state, describe, model_of, resolve_model

__all__ = ["bifurcation_diagram", "run_chain", "DIAGRAM_DEFAULTS", "MAX_RECORDED",
           "DIRECTIONS"]

#: defaults of the options of :func:`bifurcation_diagram`
DIAGRAM_DEFAULTS: dict[str, Any] = {"transient": 200, "record": 100, "t_max": 20_000.0,
                                    "rtol": 1e-10, "method": "auto"}
#: the most impacts one diagram records (values x record x directions): ~80 bytes each in the
#: result and as much again in its DataFrame, so about 3 GB at the limit
MAX_RECORDED = 20_000_000
DIRECTIONS = ("up", "down")


# ------------------------------------------------------------------------- worker side
def _frequency(model: ImpactOscillator) -> float | None:
    """The forcing frequency's value, None for an autonomous model."""
    if model.is_autonomous:
        return None
    P, c = forcing_frequency(model)
    return float(c) * float(model.values[str(P)])


def _onto_stops(model: ImpactOscillator, s: float) -> float:
    """``s`` moved onto a stop it violates (a stop moved by the parameter step)."""
    for i, st in enumerate(model.stops):
        d = model.stop_position(i)
        if st.sign * (s - d) < 0.0:
            s = d
    return s


def _point(model, W, start, opts, t_prev):
    """One value: simulate from ``start`` = (t0, s0, v0), keep the impacts after the transient.

    ``W`` is the forcing frequency (None: autonomous), ``t_prev`` the time of the impact
    before the start (NaN if the start is not a post-impact state). Returns (status, message,
    the columns of the recorded impacts, the state to continue from: (t, s, v, post-impact)
    or None after a failure).
    """
    transient, record = int(opts["transient"]), int(opts["record"])
    t0, s0, v0 = start
    tr = simulate(model, s0, v0, t0 + float(opts["t_max"]), t0=t0, rtol=float(opts["rtol"]),
                  method=str(opts["method"]), max_impacts=transient + record,
                  dense_output=False)
    imp = tr.impacts
    n = len(imp)
    # the time since the impact before: the start is one when it is a post-impact state
    before = np.concatenate(([t_prev], imp.t))
    cols = {"t": imp.t[transient:], "v_minus": imp.v_minus[transient:],
            "v_plus": imp.v_plus[transient:], "stop": imp.stop[transient:],
            "interval": np.diff(before)[transient:],
            "phase": (np.mod(W * imp.t[transient:], 2 * math.pi) if W is not None
                      else np.full(max(n - transient, 0), np.nan))}
    kept = max(n - transient, 0)
    if tr.status in ENDED_STATUSES:
        return tr.status, tr.message, cols, None
    if tr.status == "max_impacts":
        # the last post-impact state, exactly: from the impact record (the stop's position
        # and v+)
        i = int(imp.stop[-1])
        state = (float(imp.t[-1]), model.stop_position(i), float(imp.v_plus[-1]), True)
        # rests (t_start, t_end, stop) ending after the first recorded impact
        rests = [r for r in tr.sticking if r[1] > imp.t[transient]]
        if rests:
            msg = (f"the mass came to rest on a stop {len(rests)} time(s) in the recorded "
                   "window (complete chatter): each chatter sequence is recorded up to its "
                   "accumulation point, its last impacts summed in closed form")
            return "chatter", msg, cols, state
        return "ok", "", cols, state
    state = (float(tr.t[-1]), float(tr.s[-1]), float(tr.v[-1]), False)
    if tr.status == "sticking":
        return "sticking", (f"{tr.message}; {kept} impact(s) recorded after the "
                            f"{transient} transient ones"), cols, state
    if kept == 0:
        return "no_impacts", (f"{n} impact(s) within t_max = {float(opts['t_max']):g}, none "
                              f"after the {transient} transient ones: a motion that does "
                              "not reach the stop, or a longer t_max needed"), cols, state
    msg = (f"{kept} of {record} impacts recorded within t_max = {float(opts['t_max']):g} "
           "(raise t_max for the full record)")
    return "few_impacts", msg, cols, state


def run_chain(model_spec, parameter: str, values: Sequence[float], warmup: int,
              fixed: Mapping[str, float], options: Mapping[str, Any]) -> dict[str, Any]:
    """Run one chain of values in order, each from the last state of the one before (in a
    worker): never raises for a point's own failure.

    Parameters
    ----------
    model_spec : tuple
        ``("catalog", name)`` or ``("object", model)`` (:func:`~vibroimpact.sweep.task.
        resolve_model`).
    parameter : str
        The varied parameter.
    values : sequence of float
        Its values in the order run (descending for a down-sweep).
    warmup : int
        The first ``warmup`` values are run to reach the attractor and not returned.
    fixed : mapping
        Parameter values set at every point.
    options : mapping
        ``transient, record, t_max, rtol, method`` and optionally ``s0, v0`` (the initial
        state of the first value; default :func:`~vibroimpact.sweep.default_initial_state`).

    Returns
    -------
    dict
        ``status``, ``message``, ``n_impacts``, ``elapsed`` (lists, one per returned value)
        and ``impacts``: the recorded columns, concatenated in the order run.
    """
    base = model_of(model_spec)
    if fixed:
        base = base.with_params(**fixed)
    out: dict[str, Any] = {"status": [], "message": [], "n_impacts": [], "elapsed": []}
    parts: dict[str, list] = {c: [] for c in IMPACT_COLUMNS}
    state = None  # (phase or None, s, v, post-impact) carried from one value to the next
    for j, value in enumerate(values):
        t_start = time.perf_counter()
        status, message, cols = "error", "", None
        try:
            model = base.with_params(**{parameter: float(value)})
            W = _frequency(model)
            if state is None:
                s0, v0 = default_initial_state(model)
                s0, v0 = float(options.get("s0", s0)), float(options.get("v0", v0))
                model.check_state(s0, v0)
                t0, t_prev = 0.0, math.nan
            else:
                phase, s0, v0, post = state
                # the forcing phase is kept across the step (Omega t continues where it was,
                # at the new Omega), and the time restarts within one forcing period
                t0 = phase / W if W is not None else 0.0
                s0 = _onto_stops(model, s0)
                t_prev = t0 if post else math.nan
            status, message, cols, nxt = _point(model, W, (t0, s0, v0), options, t_prev)
            if nxt is None:
                state = None
                message += "; the next value starts again from the initial state"
            else:
                t, s, v, post = nxt
                state = (math.fmod(W * t, 2 * math.pi) if W is not None else None, s, v, post)
        except Exception as exc:  # noqa: BLE001 - recorded per point, never fatal
            status, message, cols, state = "error", describe(exc), None, None
        if j < warmup:
            continue
        out["status"].append(status)
        out["message"].append(message)
        k = 0 if cols is None else len(cols["t"])
        out["n_impacts"].append(k)
        out["elapsed"].append(time.perf_counter() - t_start)
        for c in IMPACT_COLUMNS:
            parts[c].append(cols[c] if cols is not None else np.empty(0))
    out["impacts"] = {c: (np.concatenate(v) if v else np.empty(0)) for c, v in parts.items()}
    out["impacts"]["stop"] = out["impacts"]["stop"].astype(np.int64)
    return out


# ------------------------------------------------------------------------- parent side
def _check_int(name: str, value, low: int) -> int:
    if isinstance(value, bool) or not isinstance(value, numbers.Integral) or value < low:
        raise SweepError(f"{name} = {value!r} must be an integer >= {low}")
    return int(value)


def _check_values(parameter: str, values) -> np.ndarray:
    try:
        v = np.asarray(list(values) if not isinstance(values, np.ndarray) else values,
                       dtype=float)
    except (TypeError, ValueError):
        raise SweepError(f"the values of {parameter} must be numbers") from None
    if v.ndim != 1 or v.size < 2:
        raise SweepError(f"a bifurcation diagram needs at least 2 values of {parameter}, got "
                         f"{v.size}")
    if v.size > MAX_POINTS:
        raise SweepError(f"{v.size} values of {parameter}: more than the limit of "
                         f"{MAX_POINTS} (vibroimpact.sweep.MAX_POINTS)")
    if not np.all(np.isfinite(v)):
        raise SweepError(f"the values of {parameter} must be finite")
    if not np.all(np.diff(v) > 0):
        raise SweepError(f"the values of {parameter} must increase strictly (from {v[0]:g} "
                         f"to {v[-1]:g}); the diagram sweeps them up and down itself")
    return v


def _chains(n: int, directions, chunks: int, overlap: int):
    """(direction, indices run, warm-up count) of every chain: each direction split into
    ``chunks`` contiguous pieces, each after the first preceded by ``overlap`` warm-up
    values of the piece before."""
    out = []
    edges = np.linspace(0, n, chunks + 1).round().astype(int)
    for d in directions:
        for c in range(chunks):
            lo, hi = int(edges[c]), int(edges[c + 1])
            if lo == hi:
                continue
            if d == "up":
                warm = min(overlap, lo)
                idx = list(range(lo - warm, hi))
            else:
                # the down-sweep runs from the top: its first piece is the highest values
                lo, hi = n - hi, n - lo
                warm = min(overlap, n - hi)
                idx = list(range(hi - 1 + warm, lo - 1, -1))
            out.append((d, idx, warm))
    return out


def bifurcation_diagram(model, parameter: str, values: Iterable[float], *,
                        fixed: Mapping[str, float] | None = None,
                        directions: Sequence[str] = DIRECTIONS,
                        transient: int = DIAGRAM_DEFAULTS["transient"],
                        record: int = DIAGRAM_DEFAULTS["record"],
                        t_max: float = DIAGRAM_DEFAULTS["t_max"],
                        rtol: float = DIAGRAM_DEFAULTS["rtol"],
                        method: str = DIAGRAM_DEFAULTS["method"],
                        s0: float | None = None, v0: float | None = None,
                        chunks: int = 1, overlap: int = 5,
                        executor: Any = "processes", workers: int | None = None,
                        scheduler: str | None = None,
                        max_attempts: int = 3) -> BifurcationDiagram:
    """The brute-force bifurcation diagram of ``model`` in ``parameter``.

    At every value the impacts after ``transient`` ones are recorded: the impact Poincare
    section (velocity before the impact ``v_minus``; forcing phase ``Omega t mod 2 pi`` of a
    forced model; time since the impact before, ``interval``). Each value starts from the
    last post-impact state of the value before, with the forcing phase kept, so that an
    attractor is followed while it exists (hysteresis shows as up- and down-sweeps that
    differ).

    Parameters
    ----------
    model : str, ImpactOscillator or path
        Catalogue name (``"forced-stop"``), model file or model. Forced models need a harmonic
        forcing (:func:`~vibroimpact.model.forcing_frequency`).
    parameter : str
        A parameter of the model.
    values : sequence of float
        At least 2, strictly increasing (e.g. ``np.linspace(2.3, 3.0, 400)``).
    fixed : mapping, optional
        Other parameter values.
    directions : sequence of {"up", "down"}
        The sweeps to run (default both).
    transient, record : int
        Impacts discarded (>= 0) and recorded (>= 1) at every value.
    t_max : float
        Longest simulated time per value; a motion that does not impact
        ``transient + record`` times in it is recorded as ``"few_impacts"`` or
        ``"no_impacts"``.
    rtol, method :
        Of :func:`~vibroimpact.simulate`.
    s0, v0 : float, optional
        Initial state of the first value of each chain (default
        :func:`~vibroimpact.sweep.default_initial_state`).
    chunks : int
        Pieces of each direction run as separate tasks (in parallel); each but the first
        starts ``overlap`` values early from the initial state. ``chunks=1`` (default):
        each direction is one unbroken continuation.
    overlap : int
        Warm-up values of a chunk, simulated and discarded.
    executor, workers, scheduler, max_attempts :
        As for :func:`~vibroimpact.sweep.sweep`; the tasks are the chains.

    Returns
    -------
    BifurcationDiagram

    Raises
    ------
    SweepError
        Bad values, options, executor, or a diagram of more than :data:`MAX_RECORDED`
        impacts; a model without a forcing frequency that is not autonomous.
    """
    t_start = time.perf_counter()
    spec, base, model_name = resolve_model(model)
    if base is None:
        raise SweepError("model is required: a catalogue name such as 'forced-stop', a model "
                         "file or an ImpactOscillator")
    if not isinstance(parameter, str) or parameter not in base.param_names:
        raise SweepError(f"{parameter!r} is not a parameter of model {model_name!r} (its "
                         f"parameters: {', '.join(base.param_names)})")
    try:
        fixed = {str(k): float(v) for k, v in dict(fixed or {}).items()}
    except (TypeError, ValueError):
        raise SweepError(f"fixed = {fixed!r} must map parameter names to numbers") from None
    if parameter in fixed:
        raise SweepError(f"{parameter!r} is both varied and fixed; give it once")
    unknown = [k for k in fixed if k not in base.param_names]
    if unknown:
        raise SweepError(f"{unknown[0]!r} is not a parameter of model {model_name!r} (its "
                         f"parameters: {', '.join(base.param_names)})")
    vals = _check_values(parameter, values)
    directions = tuple(directions)
    if not directions or any(d not in DIRECTIONS for d in directions) \
            or len(set(directions)) != len(directions):
        raise SweepError(f"directions = {directions!r} must be 'up' and/or 'down', each once")
    transient = _check_int("transient", transient, 0)
    record = _check_int("record", record, 1)
    chunks = _check_int("chunks", chunks, 1)
    overlap = _check_int("overlap", overlap, 0)
    max_attempts = _check_int("max_attempts", max_attempts, 1)
    if chunks > vals.size:
        raise SweepError(f"chunks = {chunks} is more than the {vals.size} values")
    if method not in METHODS:
        raise SweepError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    for name, x in (("t_max", t_max), ("rtol", rtol)):
        if isinstance(x, bool) or not isinstance(x, numbers.Real) or not x > 0 \
                or not math.isfinite(x):
            raise SweepError(f"{name} = {x!r} must be a positive number")
    total = vals.size * record * len(directions)
    if total > MAX_RECORDED:
        raise SweepError(
            f"{vals.size} values x record = {record} x {len(directions)} direction(s) = "
            f"{total:.3g} impacts, more than the limit of {MAX_RECORDED:.3g} "
            f"(vibroimpact.sweep.MAX_RECORDED; about {160 * total / 1e9:.3g} GB): lower "
            "record or the number of values")
    # the model at the ends of the range and its section, checked once here
    model0 = base.with_params(**fixed)
    ends = [model0.with_params(**{parameter: float(v)}) for v in (vals[0], vals[-1])]
    try:
        W = _frequency(ends[0])
    except TransformError as exc:
        raise SweepError(f"model {model_name!r}: the impact section needs an autonomous model "
                         f"or harmonic forcing ({exc})") from None
    options: dict[str, Any] = {"transient": transient, "record": record,
                               "t_max": float(t_max), "rtol": float(rtol), "method": method}
    for name, x in (("s0", s0), ("v0", v0)):
        if x is not None:
            options[name] = check_range(name, x, error=SweepError)
    if s0 is not None or v0 is not None:
        d0 = default_initial_state(model0)
        try:
            model0.check_state(options.get("s0", d0[0]), options.get("v0", d0[1]))
        except ModelError as exc:
            raise SweepError(str(exc)) from None
    check_executor(executor, workers, scheduler)

    chains = _chains(vals.size, directions, chunks, overlap)
    calls = [(run_chain, spec, parameter, [float(vals[i]) for i in idx], warm, fixed, options)
             for _, idx, warm in chains]
    runner = make_executor(executor, workers, scheduler, len(calls))
    done = run_calls(runner, calls, max_attempts, what="sweeps")
    results = [(d, idx[warm:], done[k]) for k, (d, idx, warm) in enumerate(chains)]
    points, impacts = _assemble(results, directions, vals.size)
    status, message = diagram_status(points["status"], points["direction"])
    # the parameters but the varied one (its values are in the options); stops at values[0]
    prov = Provenance.of(ends[0], method="brute_force", parameters={
        k: v for k, v in ends[0].values.items() if k != parameter}, options={
        "parameter": parameter, "values": vals.tolist(), "fixed": fixed,
        "directions": list(directions), **options, "chunks": chunks, "overlap": overlap,
        "executor": runner.name})
    return BifurcationDiagram(
        parameter=parameter, values=vals, directions=directions, points=points,
        impacts=impacts, section="phase" if W is not None else "interval",
        options={**options, "chunks": chunks, "overlap": overlap}, executor=runner.name,
        elapsed=time.perf_counter() - t_start, status=status, message=message,
        provenance=prov)


def _assemble(results, directions, n: int):
    """The points (direction by direction, index ascending) and their impacts in the same
    order, from the chains' outputs."""
    per: dict[tuple[str, int], tuple] = {}
    for d, idx, res in results:
        if "failure" in res:
            for i in idx:
                per[(d, i)] = ("error", res["failure"], 0, math.nan, None)
            continue
        imp = res["impacts"]
        start = 0
        for j, i in enumerate(idx):
            k = int(res["n_impacts"][j])
            per[(d, i)] = (res["status"][j], res["message"][j], k, res["elapsed"][j],
                           {c: a[start:start + k] for c, a in imp.items()})
            start += k
    cols: dict[str, list] = {"direction": [], "index": [], "status": [], "message": [],
                             "n_impacts": [], "elapsed": []}
    parts: dict[str, list] = {c: [] for c in IMPACT_COLUMNS}
    for d in directions:
        for i in range(n):
            status, message, k, elapsed, imp = per[(d, i)]
            for c, x in zip(("direction", "index", "status", "message", "n_impacts",
                             "elapsed"), (d, i, status, message, k, elapsed), strict=True):
                cols[c].append(x)
            if imp is not None:
                for c in IMPACT_COLUMNS:
                    parts[c].append(imp[c])
    points = {"direction": np.array(cols["direction"], dtype=object),
              "index": np.array(cols["index"], dtype=np.int64),
              "status": np.array(cols["status"], dtype=object),
              "message": np.array(cols["message"], dtype=object),
              "n_impacts": np.array(cols["n_impacts"], dtype=np.int64),
              "elapsed": np.array(cols["elapsed"], dtype=float)}
    impacts = {c: (np.concatenate(parts[c]) if parts[c] else np.empty(0)) for c in parts}
    impacts["stop"] = impacts["stop"].astype(np.int64)
    return points, impacts
