"""Parameter sweeps: one task per grid point, on one core, local processes or a dask cluster.

``sweep(task, varied={name: values}, fixed={...}, model=...)`` runs ``task`` at every point of
the Cartesian product of ``varied`` and returns a :class:`SweepResult` (a pandas DataFrame via
``.frame``, an xarray Dataset via ``.dataset`` when xarray is installed).

Tasks
-----
``"simulate"``
    :func:`~vibroimpact.analysis.measure.simulate_to_stationarity` from the model's default
    initial state (:func:`default_initial_state`), then :func:`~vibroimpact.measure`; columns
    ``sim_impact_speed, sim_frequency, sim_peak_distance, sim_drift, sim_stationary,
    sim_n_impacts, sim_t_end, sim_status, sim_message, sim_s0, sim_v0``.
``"stationary"``
    ``vibroimpact.stationary(model, order=k)`` for each order in ``orders`` (default 1, 2);
    columns ``order{k}_amplitude, order{k}_impact_speed, order{k}_frequency, order{k}_stable,
    order{k}_valid, order{k}_n_solutions, order{k}_status, order{k}_message``, for the stable
    non-trivial solution (else the first non-trivial, else the trivial one).
``"both"``
    Both of the above.
a callable ``f(model, **point) -> dict``
    ``model`` with the point's model parameters set (``None`` without ``model=``), ``point``
    every fixed and varied value; the dict's items become columns (``status`` and ``message``,
    if present, become the row's).

Task options (``options=`` or as fixed/varied names): ``s0, v0, t_chunk, t_max, tol, window,
rtol, method`` (simulate) and ``orders`` (stationary: 1 and/or 2, :data:`STATIONARY_ORDERS`).

Every point gets a ``status``: ``"ok"``, ``"partial"`` (part of a ``"both"`` task or one order
failed) or ``"error"``; ``message`` says what failed. A failing point never stops the sweep.
The simulated *outcome* (stationary, not yet stationary, sticking, slip limit, ...) is in
``sim_status``: it describes the motion, not a failure.

Executors
---------
One code path for all: points are submitted to an executor, at most a few per worker in flight,
and collected as they finish (``submit`` / ``wait-first-completed``):

* ``"serial"``: in this process, in grid order.
* ``"processes"`` (default): :class:`concurrent.futures.ProcessPoolExecutor` with the
  ``forkserver`` context (``spawn`` where there is none; never ``fork``: forking a process that
  has run numba or threads is unsafe). Workers import vibroimpact once and load the compiled
  kernels from the on-disk numba cache (:func:`vibroimpact.simulate.codegen.cache_dir`); no
  state is shared with the parent. A ``concurrent.futures.Executor`` instance may be passed to
  reuse a pool across sweeps.
* dask.distributed (extra ``[dask]``): a ``distributed.Client``, ``scheduler="tcp://HOST:PORT"``,
  or ``"dask"`` with ``workers=N`` for a ``LocalCluster`` of N single-threaded processes.

``workers=`` sizes the pool or LocalCluster the sweep starts itself; with a scheduler, a client,
an executor instance (they bring their own workers) or ``"serial"`` it is refused.

A worker that dies (killed, out of memory) takes its in-flight points with it: they are
resubmitted (dask reschedules them itself; a broken process pool is replaced), up to
``max_attempts`` times, after which the point is recorded as an error.

Interruption
------------
Ctrl-C (SIGINT) stops a sweep promptly: the points in flight are cancelled, the worker processes
of a pool the sweep started are terminated (they ignore SIGINT themselves, so that only this
process handles it), and :class:`SweepInterrupted` (a ``KeyboardInterrupt``) is raised, saying
how many points are done. The rows finished before are in ``out``: re-running resumes from them.
A second Ctrl-C while the sweep is stopping is ignored. A pool passed as ``executor=`` is left
running (only the sweep's futures are cancelled); create it with
``initializer=vibroimpact.sweep.ignore_sigint`` so that its workers leave Ctrl-C to the parent.

Output and resume
-----------------
With ``out="sweep.csv"`` each row is appended (and flushed) as its point finishes. The first
line is a ``#`` comment with the sweep's identity (task, model, varied names, fixed values).
Re-running the same sweep with the same ``out`` skips the points already in the file (matched
on the varied values) and computes only the missing ones; ``retry_failed=True`` recomputes the
points recorded as errors. A file written by a different sweep (other task, model or fixed
values) is refused rather than mixed.
"""

from __future__ import annotations

import concurrent.futures as cf
import csv
import dataclasses
import io
import itertools
import json
import math
import multiprocessing
import os
import pickle
import signal
import socket
import sys
import threading
import time
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .errors import ModelError, VibroImpactError

TASKS = ("simulate", "stationary", "both")
EXECUTORS = ("processes", "serial", "dask")

#: defaults of the built-in tasks' options (``s0``/``v0`` default per model, see below)
SIMULATE_DEFAULTS: dict[str, Any] = {"t_chunk": 500.0, "t_max": 20_000.0, "tol": 1e-4,
                                     "window": 50, "rtol": 1e-10, "method": "auto"}
STATIONARY_DEFAULTS: dict[str, Any] = {"orders": (1, 2)}
#: the orders ``vibroimpact.stationary`` computes (values of the ``orders`` option)
STATIONARY_ORDERS = (1, 2)
_SIM_OPTIONS = ("s0", "v0", *SIMULATE_DEFAULTS)
_STAT_OPTIONS = tuple(STATIONARY_DEFAULTS)

#: initial states of the catalogue models: those of the paper's figures
_INITIAL_STATES = {
    "oscillator-stop": lambda p: (-p["Delta"], 1.0),     # Fig. 3: on the stop, v0 = 1
    "mass-clearance": lambda p: (0.0, 1.0),              # Fig. 6
    "friction-stop": lambda p: (0.0, 0.1),               # Fig. 9
    "friction-clearance": lambda p: (0.0, 1.2),          # Fig. 11
}

_META_PREFIX = "# vibroimpact-sweep "
_STRING_COLUMNS = ("status", "message", "worker")


class SweepError(VibroImpactError, ValueError):
    """A sweep cannot start: bad grid, unknown option, unusable executor or output file."""


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C (SIGINT): a ``KeyboardInterrupt`` saying what was kept.

    Attributes: ``done`` (points with a row, resumed ones included), ``total`` (grid points),
    ``out`` (the CSV holding the finished rows, or None).
    """

    def __init__(self, done: int, total: int, out: str | None):
        self.done, self.total, self.out = done, total, out
        if out is not None:
            kept = (f"the finished rows are in {out}; run the same sweep again (same output "
                    "file) to resume")
        else:
            kept = ("nothing was saved (give an output file, --out or out=, to make a sweep "
                    "resumable)")
        super().__init__(f"the sweep stopped with {done} of {total} points done; {kept}")

    def __reduce__(self):
        return type(self), (self.done, self.total, self.out)


def ignore_sigint() -> None:
    """Initializer of the sweep's worker processes: SIGINT ignored, so that Ctrl-C (sent by a
    terminal to the whole process group) reaches only the parent, which stops the workers."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


class _SigintIgnored:
    """SIGINT ignored inside the block (main thread only: elsewhere a no-op), the previous
    handler restored after: a clean-up that a second Ctrl-C must not cut short."""

    def __enter__(self):
        self.old = None
        if threading.current_thread() is threading.main_thread():
            try:
                self.old = signal.signal(signal.SIGINT, signal.SIG_IGN)
            except (ValueError, OSError):  # pragma: no cover - no signals here
                self.old = None
        return self

    def __exit__(self, *exc):
        if self.old is not None:
            signal.signal(signal.SIGINT, self.old)
        return False


# ---------------------------------------------------------------------------------- result
@dataclass(frozen=True)
class SweepResult:
    """The rows of a sweep, one per grid point, in grid order.

    Attributes
    ----------
    rows : tuple of dict
        ``index`` (position in the grid), the varied and fixed values, ``status``, ``message``,
        the task's columns, ``elapsed`` (seconds in the task), ``worker``, ``attempts``.
    varied : dict name -> tuple of values
    fixed : dict
    task : str
        ``"simulate"``, ``"stationary"``, ``"both"`` or ``module.function``.
    model : str or None
    out : str or None
        The CSV file written (and resumed from).
    n_computed, n_resumed : int
        Points computed in this call, and taken from ``out``.
    elapsed : float
        Wall-clock seconds of the call.
    executor : str
        What ran the points, e.g. ``"processes (2 workers)"``.
    """

    rows: tuple[dict[str, Any], ...]
    varied: dict[str, tuple]
    fixed: dict[str, Any]
    task: str
    model: str | None
    out: str | None
    n_computed: int
    n_resumed: int
    elapsed: float
    executor: str
    columns: tuple[str, ...] = field(default=(), repr=False)

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def status_counts(self) -> dict[str, int]:
        out: dict[str, int] = {}
        for r in self.rows:
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out

    @property
    def n_failed(self) -> int:
        return sum(1 for r in self.rows if r["status"] == "error")

    @property
    def frame(self):
        """The rows as a :class:`pandas.DataFrame` (needs pandas)."""
        try:
            import pandas as pd
        except ImportError as exc:  # pragma: no cover - pandas is in the [test], [dask] extras
            raise VibroImpactError("SweepResult.frame needs pandas: pip install pandas") from exc
        return pd.DataFrame(list(self.rows), columns=list(self.columns) or None)

    @property
    def dataset(self):
        """An :class:`xarray.Dataset` on the grid (dims = varied names), or ``None`` without
        xarray."""
        try:
            import xarray  # noqa: F401
        except ImportError:
            return None
        return self.to_xarray()

    def to_xarray(self):
        """The rows on the rectangular grid as an :class:`xarray.Dataset` (needs xarray)."""
        try:
            import xarray  # noqa: F401
        except ImportError as exc:
            raise VibroImpactError("to_xarray() needs xarray: pip install xarray") from exc
        names = list(self.varied)
        df = self.frame.drop(columns=["index"]).set_index(names)
        ds = df.to_xarray()
        ds.attrs.update({"task": self.task, "model": self.model or "",
                         "fixed": json.dumps(self.fixed, default=str)})
        return ds

    def summary(self, max_rows: int = 20) -> str:
        """A human-readable table of the results with the counts per status."""
        counts = ", ".join(f"{n} {s}" for s, n in sorted(self.status_counts.items()))
        head = (f"sweep {self.task!r} of model {self.model or '-'} over "
                f"{' x '.join(f'{k} ({len(v)})' for k, v in self.varied.items())}: "
                f"{len(self.rows)} points ({counts}); {self.n_computed} computed, "
                f"{self.n_resumed} resumed; {self.elapsed:.2f} s on {self.executor}")
        lines = [head]
        if self.fixed:
            lines.append("fixed: " + ", ".join(f"{k}={_short(v)}" for k, v in self.fixed.items()))
        cols = list(self.varied) + [c for c in _summary_columns(self.columns)
                                    if c not in self.varied]
        rows = list(self.rows)
        if len(rows) > max_rows:
            k = max_rows // 2
            rows = rows[:k] + [None] + rows[-k:]
        table = [[c for c in cols]]
        for r in rows:
            table.append(["..."] + [""] * (len(cols) - 1) if r is None
                         else [_short(r.get(c)) for c in cols])
        widths = [max(len(row[i]) for row in table) for i in range(len(cols))]
        lines.append("")
        for row in table:
            lines.append("  ".join(x.rjust(w) for x, w in zip(row, widths, strict=True)))
        bad = {}
        for r in self.rows:
            if r["status"] != "ok" and r.get("message"):
                bad.setdefault(r["message"], r["index"])
        if bad:
            lines.append("")
            lines.append("failures (first point with each message):")
            for msg, idx in list(bad.items())[:5]:
                lines.append(f"  point {idx}: {msg}")
        if self.out:
            lines.append(f"wrote {self.out}")
        return "\n".join(lines)


def _summary_columns(columns: Iterable[str]) -> list[str]:
    keep = []
    for c in columns:
        if c in ("index", "message", "elapsed", "worker", "attempts") or c.endswith("_message"):
            continue
        if c.endswith(("_drift", "_n_impacts", "_t_end", "_s0", "_v0", "_n_solutions",
                       "_valid", "_peak_distance", "_stationary")):
            continue
        keep.append(c)
    return keep


def _short(x) -> str:
    if x is None:
        return ""
    if isinstance(x, bool | np.bool_):
        return "yes" if x else "no"
    if isinstance(x, float | np.floating):
        return "nan" if math.isnan(x) else f"{x:.6g}"
    return str(x)


# ---------------------------------------------------------------------------- the tasks
def default_initial_state(model) -> tuple[float, float]:
    """The initial state (s0, v0) of the ``"simulate"`` task for ``model``.

    Catalogue models start as in the paper's figures: oscillator-stop on its stop with
    ``v0 = 1`` (Fig. 3), mass-clearance ``(0, 1)`` (Fig. 6), friction-stop ``(0, 0.1)``
    (Fig. 9), friction-clearance ``(0, 1.2)`` (Fig. 11). Any other model (or a catalogue state
    that violates the stops at these parameters): ``s0 = 0`` if admissible, else the violated
    stop's position, and ``v0 = 0.1`` (away from a stop it starts on), at most half of the
    model's ``v_limit``.
    """
    rule = _INITIAL_STATES.get(model.name)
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


def _task_simulate(model, opts) -> dict[str, Any]:
    from .analysis.measure import simulate_to_stationarity

    if model is None:
        raise ModelError("task 'simulate' needs a model (model=...)")
    s0, v0 = default_initial_state(model)
    s0 = float(opts.get("s0", s0))
    v0 = float(opts.get("v0", v0))
    o = {k: opts.get(k, d) for k, d in SIMULATE_DEFAULTS.items()}
    traj, m = simulate_to_stationarity(model, s0, v0, t_chunk=float(o["t_chunk"]),
                                       t_max=float(o["t_max"]), tol=float(o["tol"]),
                                       window=int(o["window"]), rtol=float(o["rtol"]),
                                       method=str(o["method"]))
    return {"sim_impact_speed": m.impact_speed, "sim_frequency": m.frequency,
            "sim_peak_distance": m.peak_distance, "sim_drift": m.drift,
            "sim_stationary": bool(m.stationary), "sim_n_impacts": int(m.n_impacts),
            "sim_t_end": m.t_end, "sim_status": m.status, "sim_message": m.message,
            "sim_s0": s0, "sim_v0": v0}


def _stationary_function():
    """(``vibroimpact.stationary``, None) if this installation has it, else (None, reason);
    imported lazily, at the first point that needs it."""
    import vibroimpact

    fn = getattr(vibroimpact, "stationary", None)
    if callable(fn) and not isinstance(fn, type(vibroimpact)):
        return fn, None
    try:
        from .analysis import stationary as mod_or_fn
    except Exception as exc:  # noqa: BLE001 - not there yet, or broken: say so per point
        return None, _describe(exc)
    fn = getattr(mod_or_fn, "stationary", mod_or_fn)
    return (fn, None) if callable(fn) else (None, "vibroimpact.analysis.stationary has no "
                                                  "function stationary()")


def _pick_solution(result):
    """The solution a sweep reports: stable non-trivial, else non-trivial, else the first."""
    if hasattr(result, "solutions"):
        sols = list(result.solutions or ())
    else:
        sols = list(result) if isinstance(result, list | tuple) else [result]
    if not sols:
        return None, 0

    def rank(s):
        nontrivial = getattr(s, "kind", "nontrivial") != "trivial"
        return (nontrivial and bool(getattr(s, "stable", False)), nontrivial,
                bool(getattr(s, "valid", True)))

    best = max(sols, key=rank)  # max keeps the first of equals
    return best, len(sols)


def _amplitude(sol) -> float:
    x = getattr(sol, "x", None)
    if isinstance(x, Mapping) and x:
        return float(next(iter(x.values())))
    for name in ("amplitude", "A", "x"):
        val = getattr(sol, name, None)
        if isinstance(val, int | float | np.floating):
            return float(val)
    return math.nan


def _task_stationary(model, opts) -> tuple[dict[str, Any], list[str]]:
    """Columns of every order, and the messages of the orders that failed."""
    if model is None:
        raise ModelError("task 'stationary' needs a model (model=...)")
    orders = opts.get("orders", STATIONARY_DEFAULTS["orders"])
    orders = (int(orders),) if isinstance(orders, int | float) else tuple(int(k) for k in orders)
    fn, reason = _stationary_function()
    cols: dict[str, Any] = {}
    failed: list[str] = []
    for k in orders:
        p = f"order{k}_"
        cols.update({p + "amplitude": math.nan, p + "impact_speed": math.nan,
                     p + "frequency": math.nan, p + "stable": None, p + "valid": None,
                     p + "n_solutions": 0})
        if fn is None:
            msg = ("vibroimpact.stationary is not available in this installation (stationary "
                   f"predictions, issue 5: {reason}); only the 'simulate' task can run")
            cols.update({p + "status": "unavailable", p + "message": msg})
            failed.append(f"order {k}: {msg}")
            continue
        try:
            res = fn(model, order=k)
            status = str(getattr(res, "status", "ok"))
            message = str(getattr(res, "message", ""))
            sol, n = _pick_solution(res)
            cols[p + "n_solutions"] = n
            if sol is not None:
                cols[p + "amplitude"] = _amplitude(sol)
                cols[p + "impact_speed"] = float(getattr(sol, "impact_speed", math.nan))
                cols[p + "frequency"] = float(getattr(sol, "frequency", math.nan))
                cols[p + "stable"] = bool(getattr(sol, "stable", False))
                cols[p + "valid"] = bool(getattr(sol, "valid", True))
            elif status == "ok":
                status, message = "no_solution", "no stationary solution found"
        except Exception as exc:  # noqa: BLE001 - recorded per point, never fatal
            status, message = "error", _describe(exc)
        cols[p + "status"], cols[p + "message"] = status, message
        if status in ("error", "unavailable"):
            failed.append(f"order {k}: {message}")
    return cols, failed


def _describe(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


_MODEL_CACHE: dict[Any, Any] = {}


def _base_model(spec):
    """The model of a spec: ("catalog", name) built once per process, or the object sent."""
    if spec is None:
        return None
    kind, value = spec
    if kind == "object":
        return value
    m = _MODEL_CACHE.get(spec)
    if m is None:
        from .catalog import model as catalog_model

        m = _MODEL_CACHE[spec] = catalog_model(value)
    return m


def run_point(task, model_spec, point: Mapping[str, Any], options: Mapping[str, Any],
              param_names: tuple[str, ...]) -> dict[str, Any]:
    """Run one grid point (in a worker): never raises for the task's own failures.

    Returns the task's columns with ``status``, ``message``, ``elapsed`` and ``worker``.
    """
    t0 = time.perf_counter()
    row: dict[str, Any] = {"status": "error", "message": ""}
    try:
        if isinstance(task, bytes):
            # a user function pickled by the parent: unpickled here, so that a worker which
            # cannot import it records an error instead of dying on the unpickling
            try:
                task = pickle.loads(task)
            except Exception as exc:  # noqa: BLE001
                raise SweepError(
                    f"the task function could not be loaded in the worker ({_describe(exc)}); "
                    "define it in a module the workers can import (not in a notebook or an "
                    "interactive session), or use executor='serial'") from None
        base = _base_model(model_spec)
        params = {k: v for k, v in point.items() if k in param_names}
        model = base.with_params(**params) if (base is not None and params) else base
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
            failed: list[str] = []
            parts = 0
            if task in ("simulate", "both"):
                parts += 1
                try:
                    row.update(_task_simulate(model, opts))
                except Exception as exc:  # noqa: BLE001
                    failed.append(f"simulate: {_describe(exc)}")
                    row.update({"sim_status": "error", "sim_message": _describe(exc)})
            if task in ("stationary", "both"):
                cols, bad = _task_stationary(model, opts)
                parts += len([c for c in cols if c.endswith("_status")])
                row.update(cols)
                failed += bad
            if not failed:
                row["status"], row["message"] = "ok", ""
            else:
                row["status"] = "error" if len(failed) >= parts else "partial"
                row["message"] = "; ".join(failed)
    except Exception as exc:  # noqa: BLE001 - a failing point is recorded, never fatal
        row = {"status": "error", "message": _describe(exc)}
    row["elapsed"] = time.perf_counter() - t0
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


# ------------------------------------------------------------------------------- executors
class _Serial:
    """Runs each point when it is waited for, in submission order, in this process."""

    name = "serial"
    slots = 1
    generation = 0

    def submit(self, fn, *args):
        fut: cf.Future = cf.Future()
        fut._vi_call = (fn, args)  # type: ignore[attr-defined]
        return fut

    def wait_first(self, pending):
        fut = pending[0] if isinstance(pending, list) else next(iter(pending))
        fn, args = fut._vi_call
        try:
            fut.set_result(fn(*args))
        except BaseException as exc:  # noqa: BLE001
            fut.set_exception(exc)
        return [fut]

    def failure(self, exc) -> str:
        return "task"

    def cancel(self, futures) -> None:
        pass

    def close(self, cancel: bool = False) -> None:
        pass


class _Processes:
    """A ProcessPoolExecutor (forkserver/spawn), replaced when a worker dies."""

    def __init__(self, workers: int | None, pool: cf.Executor | None = None):
        self.own = pool is None
        self.workers = workers or _cpu_count()
        self.pool = pool if pool is not None else self._new_pool()
        if pool is not None:
            self.workers = getattr(pool, "_max_workers", self.workers)
        self.slots = 2 * self.workers
        self.generation = 0
        self.name = f"processes ({self.workers} worker{'s' if self.workers != 1 else ''})"

    def _new_pool(self):
        ctx = process_context()
        if ctx.get_start_method() == "forkserver":
            # started (if it is not yet) with SIGINT ignored, as CPython starts its resource
            # tracker: a Ctrl-C during its preload import would print a traceback, and the
            # workers it forks then ignore SIGINT from birth, before their initializer runs
            from multiprocessing import forkserver

            with _SigintIgnored():
                forkserver.ensure_running()
        return cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                      initializer=ignore_sigint)

    def submit(self, fn, *args):
        return self.pool.submit(fn, *args)

    def wait_first(self, pending):
        done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        return list(done)

    def failure(self, exc) -> str:
        """"pool" (a worker died, the pool is broken: replaced here) or "task" (the point
        could not be sent or run, e.g. an unpicklable task)."""
        if isinstance(exc, cf.process.BrokenProcessPool):
            if not self.own:
                raise SweepError("a worker of the process pool passed as executor died; the "
                                 "pool is broken (pass executor='processes' to let the sweep "
                                 "replace it)") from exc
            self.pool.shutdown(wait=False, cancel_futures=True)
            self.pool = self._new_pool()
            self.generation += 1
            return "pool"
        return "task"

    def cancel(self, futures) -> None:
        for fut in futures:
            fut.cancel()  # the queued ones; a running one runs on (terminated in close)

    def close(self, cancel: bool = False) -> None:
        """Shut the pool down (if the sweep started it); with ``cancel`` (interrupted or
        failed) without waiting for the running points: their workers are terminated, so
        that neither this call nor the interpreter's exit waits for them."""
        if not self.own:
            return
        if not cancel:
            self.pool.shutdown(wait=True)
            return
        procs = list((getattr(self.pool, "_processes", None) or {}).values())
        manager = getattr(self.pool, "_executor_manager_thread", None)
        self.pool.shutdown(wait=False, cancel_futures=True)
        for proc in procs:
            if proc.is_alive():
                proc.terminate()  # SIGTERM (the workers ignore only SIGINT)
        deadline = time.monotonic() + 5.0
        for proc in procs:
            proc.join(max(0.0, deadline - time.monotonic()))
            if proc.is_alive():  # pragma: no cover - SIGTERM blocked in native code
                proc.kill()
                proc.join(1.0)
        if manager is not None:
            # it sees its workers gone, fails their futures and exits: joined here, not by
            # the interpreter at exit
            manager.join(max(1.0, deadline - time.monotonic()))


class _Dask:
    """A dask.distributed Client (given, or connected/started here and closed at the end)."""

    def __init__(self, client=None, scheduler: str | None = None, workers: int | None = None):
        try:
            import distributed
        except ImportError as exc:
            raise SweepError("the dask executor needs dask.distributed: "
                             "pip install 'vibroimpact[dask]'") from exc
        self.distributed = distributed
        self.cluster = None
        self.own = client is None
        if client is not None:
            self.client = client
            where = getattr(client.scheduler, "address", "client")
        elif scheduler is not None:
            self.client = distributed.Client(scheduler)
            where = scheduler
        else:
            n = workers or _cpu_count()
            self.cluster = distributed.LocalCluster(n_workers=n, threads_per_worker=1,
                                                    processes=True, host="127.0.0.1",
                                                    dashboard_address=None)
            self.client = distributed.Client(self.cluster)
            where = f"LocalCluster, {n} workers"
        self._slots, self._slots_time = 4, -math.inf
        self.name = f"dask ({where})"
        self._token = f"{os.getpid()}-{time.time_ns()}"
        self._n = 0
        self.generation = 0

    @property
    def slots(self) -> int:
        """Points in flight: twice the cluster's threads (workers may join or leave; asked
        of the scheduler at most once a second)."""
        now = time.monotonic()
        if now - self._slots_time > 1.0:
            self._slots_time = now
            try:
                self._slots = max(4, 2 * sum(self.client.nthreads().values()))
            except Exception:  # noqa: BLE001 - keep the last known value
                pass
        return self._slots

    def submit(self, fn, *args):
        self._n += 1
        return self.client.submit(fn, *args, pure=False,
                                  key=f"vibroimpact-sweep-{self._token}-{self._n}")

    def wait_first(self, pending):
        res = self.distributed.wait(list(pending), return_when="FIRST_COMPLETED")
        return list(res.done)

    def failure(self, exc) -> str:
        """"worker" (the scheduler gave up on it after the workers running it died, or the
        connection was lost) or "task" (it could not be sent or run)."""
        if isinstance(exc, self.distributed.KilledWorker | OSError
                      | self.distributed.comm.CommClosedError):
            return "worker"
        return "task"

    def cancel(self, futures) -> None:
        if futures:
            try:
                self.client.cancel(list(futures))
            except Exception:  # noqa: BLE001 - the connection may be gone: nothing to cancel
                pass

    def close(self, cancel: bool = False) -> None:
        if self.own:
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()


def _cpu_count() -> int:
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def process_context():
    """The multiprocessing context of the process executor: forkserver (with vibroimpact
    preloaded, so workers start as cheap forks of an import-only server) where available,
    else spawn. Never fork: numba's threading layers and LLVM state do not survive it.

    The sweep starts the forkserver (if it is not running yet) with SIGINT ignored, so the
    processes it forks start ignoring SIGINT: pool workers leave Ctrl-C to their parent."""
    # One task at a time per worker: its BLAS/OpenMP libraries get one thread each, so that N
    # workers use N cores (left as they are if the user set them). Oversubscribed, the Fig. 10
    # benchmark ran at 1.5x on 2 cores instead of 2.0x. The variables must be in place before
    # the forkserver (or a spawned worker) starts and imports numpy.
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")
    methods = multiprocessing.get_all_start_methods()
    if "forkserver" in methods:
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["vibroimpact.sweep"])
        return ctx
    return multiprocessing.get_context("spawn")


def _check_executor(executor, workers, scheduler) -> None:
    """Refuse ``workers=`` where it would be ignored: it sizes only a pool or LocalCluster
    that the sweep starts itself."""
    if workers is None:
        return
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise SweepError(f"workers = {workers!r} must be a positive integer")
    if scheduler is not None:
        raise SweepError(f"workers = {workers} and scheduler = {scheduler!r} exclude each "
                         "other: the workers of a dask scheduler are its own (started with "
                         "dask-worker); workers= sizes a local pool or LocalCluster")
    if _is_dask_client(executor):
        raise SweepError(f"workers = {workers} does not apply to a distributed.Client passed "
                         "as executor: its cluster has its own workers")
    if isinstance(executor, cf.Executor):
        raise SweepError(f"workers = {workers} does not apply to an executor instance: it "
                         "has its own workers (set max_workers when creating it)")
    if isinstance(executor, str) and executor == "serial":
        raise SweepError(f"workers = {workers} does not apply to executor='serial' (one "
                         "point at a time in this process); use executor='processes'")


def _check_orders(value, where: str) -> None:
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


def _make_executor(executor, workers, scheduler, n_tasks):
    _check_executor(executor, workers, scheduler)
    local = min(int(workers) if workers else _cpu_count(), max(n_tasks, 1))
    if scheduler is not None:
        if executor not in ("processes", "dask"):
            raise SweepError("scheduler= selects the dask executor; do not combine it with "
                             f"executor={executor!r}")
        return _Dask(scheduler=scheduler)
    if isinstance(executor, str):
        if executor == "serial":
            return _Serial()
        if executor == "processes":
            return _Processes(local)
        if executor == "dask":
            return _Dask(workers=workers)
        raise SweepError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}, a "
                         "concurrent.futures.Executor or a distributed.Client")
    if isinstance(executor, cf.Executor):
        return _Processes(None, pool=executor)
    if type(executor).__name__ == "Client" and hasattr(executor, "submit"):
        return _Dask(client=executor)
    raise SweepError(f"executor must be one of {', '.join(EXECUTORS)}, a concurrent.futures "
                     f"Executor or a distributed.Client, got {type(executor).__name__}")


# ------------------------------------------------------------------------------ CSV log
def _fmt(v) -> str:
    if v is None:
        return ""
    if isinstance(v, bool | np.bool_):
        return "True" if v else "False"
    if isinstance(v, float | np.floating):
        return repr(float(v))
    if isinstance(v, int | np.integer):
        return str(int(v))
    return str(v)


def _parse(text: str, column: str):
    if text == "":
        return None
    if column in _STRING_COLUMNS or column.endswith(("_status", "_message")):
        return text
    if text in ("True", "False"):
        return text == "True"
    try:
        return int(text)
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _normalize(row: Mapping[str, Any]) -> dict[str, Any]:
    """A row as it reads back from the CSV (so resumed and computed rows are alike)."""
    return {k: _parse(_fmt(v), k) for k, v in row.items()}


def _key_value(v):
    if isinstance(v, bool | np.bool_):
        return str(bool(v))
    if isinstance(v, int | float | np.integer | np.floating):
        return float(v)
    return str(v)


class _CsvLog:
    """Append-only CSV of finished rows; the header grows (file rewritten) when new columns
    appear. A truncated last line (interrupted write) is dropped on opening."""

    def __init__(self, path: str | os.PathLike, meta: dict[str, Any]):
        self.path = Path(path)
        self.meta = meta
        self.columns: list[str] = []
        self.rows: list[dict[str, Any]] = []
        if self.path.exists() and self.path.stat().st_size > 0:
            self._load()
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._rewrite()

    def _load(self) -> None:
        text = self.path.read_text()
        if not text.endswith("\n"):
            text = text[:text.rfind("\n") + 1]
        lines = text.splitlines(keepends=True)
        if not lines or not lines[0].startswith(_META_PREFIX):
            raise SweepError(f"{self.path} is not a vibroimpact sweep file (its first line "
                             f"should start with {_META_PREFIX.strip()!r}); choose another out")
        try:
            meta = json.loads(lines[0][len(_META_PREFIX):])
        except json.JSONDecodeError as exc:
            raise SweepError(f"{self.path}: unreadable sweep header: {exc}") from None
        for key in ("task", "model", "model_signature", "varied", "fixed", "options"):
            if meta.get(key) != self.meta.get(key):
                raise SweepError(
                    f"{self.path} was written by a different sweep ({key} = "
                    f"{meta.get(key)!r}, this sweep has {self.meta.get(key)!r}); resume only "
                    "the same sweep, or choose another out file")
        reader = csv.DictReader(io.StringIO("".join(lines[1:])))
        self.columns = list(reader.fieldnames or [])
        for rec in reader:
            if None in rec or any(v is None for v in rec.values()):
                continue  # a malformed (cut) line
            self.rows.append({k: _parse(v, k) for k, v in rec.items() if v != ""})
        # rewrite without a cut last line, so appends start on a fresh line
        if len(text) != self.path.stat().st_size:
            self._rewrite()

    def _rewrite(self) -> None:
        tmp = self.path.with_name(self.path.name + ".tmp")
        with open(tmp, "w", newline="") as fh:
            fh.write(_META_PREFIX + json.dumps(self.meta) + "\n")
            if self.columns:
                w = csv.DictWriter(fh, fieldnames=self.columns, restval="")
                w.writeheader()
                for r in self.rows:
                    w.writerow({k: _fmt(v) for k, v in r.items()})
        os.replace(tmp, self.path)

    def append(self, row: dict[str, Any]) -> None:
        self.rows.append(row)
        new = [k for k in row if k not in self.columns]
        if new or not self.columns:
            self.columns += new
            self._rewrite()
            return
        buf = io.StringIO()
        csv.DictWriter(buf, fieldnames=self.columns, restval="").writerow(
            {k: _fmt(v) for k, v in row.items()})
        with open(self.path, "a", newline="") as fh:
            fh.write(buf.getvalue())
            fh.flush()


# ---------------------------------------------------------------------------------- sweep
def _grid(varied: Mapping[str, Iterable]) -> tuple[dict[str, tuple], list[dict[str, Any]]]:
    if not isinstance(varied, Mapping) or not varied:
        raise SweepError("varied must be a non-empty mapping {name: values}, e.g. "
                         "varied={'Delta': np.linspace(0.0025, 0.2, 40)}")
    axes: dict[str, tuple] = {}
    for name, values in varied.items():
        vals = np.atleast_1d(np.asarray(values)).tolist() if not isinstance(values, str) \
            else [values]
        if not vals:
            raise SweepError(f"varied[{name!r}] has no values")
        keys = [_key_value(v) for v in vals]
        if len(set(keys)) != len(keys):
            dup = sorted({k for k in keys if keys.count(k) > 1}, key=str)
            raise SweepError(f"varied[{name!r}] repeats values {dup[:5]}; each grid point must "
                             "be unique")
        axes[str(name)] = tuple(vals)
    names = list(axes)
    points = [dict(zip(names, combo, strict=True))
              for combo in itertools.product(*axes.values())]
    return axes, points


def _resolve_model(model):
    """(spec sent to workers, the model object, its name) for model= of :func:`sweep`."""
    from .model import ImpactOscillator

    if model is None:
        return None, None, None
    if isinstance(model, ImpactOscillator):
        m = dataclasses.replace(model)  # a fresh copy: no cached kernels (not picklable)
        return ("object", m), m, m.name
    if isinstance(model, str | os.PathLike):
        from .catalog import _REGISTRY
        from .catalog import model as catalog_model

        if isinstance(model, str) and model in _REGISTRY:
            return ("catalog", model), catalog_model(model), model
        try:
            from .model_file import resolve_model
        except ImportError:
            catalog_model(str(model))  # raises the catalogue's error naming the valid names
            raise  # pragma: no cover
        m = dataclasses.replace(resolve_model(str(model), {}))
        return ("object", m), m, m.name
    raise SweepError(f"model must be a catalogue name, a model file or an ImpactOscillator, "
                     f"got {type(model).__name__}")


def _task_name(task) -> str:
    if isinstance(task, str):
        if task not in TASKS:
            raise SweepError(f"task = {task!r} is not one of {', '.join(TASKS)} or a function "
                             "f(model, **point) -> dict")
        return task
    if not callable(task):
        raise SweepError(f"task must be one of {', '.join(TASKS)} or a callable, got "
                         f"{type(task).__name__}")
    return f"{getattr(task, '__module__', '?')}.{getattr(task, '__qualname__', repr(task))}"


def sweep(task: str | Callable[..., Mapping[str, Any]], varied: Mapping[str, Iterable],
          fixed: Mapping[str, Any] | None = None, *, model=None,
          executor: Any = "processes", workers: int | None = None,
          scheduler: str | None = None, out: str | os.PathLike | None = None,
          progress: bool = True, options: Mapping[str, Any] | None = None,
          retry_failed: bool = False, max_attempts: int = 3) -> SweepResult:
    """Run ``task`` at every point of the grid ``varied`` (Cartesian product), ``fixed`` set.

    Parameters
    ----------
    task : {"simulate", "stationary", "both"} or callable
        See the module docstring; a callable is ``f(model, **point) -> dict`` and must be
        picklable (defined at module level) for the process and dask executors.
    varied : mapping name -> sequence
        The grid axes, e.g. ``{"Delta": np.linspace(0.0025, 0.2, 100)}``; model parameters or
        task options (``s0``, ``R``, ...).
    fixed : mapping, optional
        Values set at every point (model parameters or task options).
    model : str, ImpactOscillator or path, optional
        Catalogue name (``"friction-stop"``), model file, or model object. Required by the
        built-in tasks.
    executor : {"processes", "serial", "dask"}, concurrent.futures.Executor or distributed.Client
    workers : int, optional
        Processes (or LocalCluster workers); default: the CPUs available. Refused with
        ``scheduler``, a client or executor instance, or ``"serial"`` (it would be ignored).
    scheduler : str, optional
        Address of a dask scheduler, ``"tcp://HOST:PORT"`` (selects the dask executor).
    out : path, optional
        CSV file: rows appended as points finish; an interrupted sweep resumes from it.
    progress : bool
        A tqdm progress bar on stderr.
    options : mapping, optional
        Task options (see :data:`SIMULATE_DEFAULTS`, :data:`STATIONARY_DEFAULTS`).
    retry_failed : bool
        With ``out``: recompute the points recorded there with status ``"error"``.
    max_attempts : int
        Attempts per point when workers die under it.

    Returns
    -------
    SweepResult

    Raises
    ------
    SweepError
        Before any point runs: bad grid, option (e.g. ``orders`` other than 1 and/or 2),
        executor arguments or output file.
    SweepInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``), after stopping the workers; the finished rows are
        in ``out``.
    """
    t_start = time.perf_counter()
    name = _task_name(task)
    axes, points = _grid(varied)
    fixed = dict(fixed or {})
    options = dict(options or {})
    overlap = set(fixed) & set(axes)
    if overlap:
        raise SweepError(f"{sorted(overlap)} are both fixed and varied; give each once")
    spec, base, model_name = _resolve_model(model)
    param_names = base.param_names if base is not None else ()
    if isinstance(task, str):
        if base is None:
            raise SweepError(f"task {task!r} needs model= (a catalogue name such as "
                             "'friction-stop', a model file or an ImpactOscillator)")
        known = set(param_names) | set(_SIM_OPTIONS if task != "stationary" else ()) \
            | set(_STAT_OPTIONS if task != "simulate" else ())
        for key in [*axes, *fixed, *options]:
            if key == "order" and task != "simulate" and key not in known:
                raise SweepError(
                    f"'order' is not an option of task {task!r}: the option is 'orders', "
                    "1 and/or 2, e.g. options={'orders': (1, 2)}")
            if key not in known:
                raise SweepError(
                    f"{key!r} is neither a parameter of model {model_name!r} "
                    f"({', '.join(param_names)}) nor an option of task {task!r} "
                    f"({', '.join(sorted(known - set(param_names)))})")
        # parameter values are checked here, once, not as 1000 failing points
        base.with_params(**{k: v for k, v in fixed.items() if k in param_names})
        if "orders" in known:
            for where, values in (("options['orders']", options), ("fixed['orders']", fixed)):
                if "orders" in values:
                    _check_orders(values["orders"], where)
            for v in axes.get("orders", ()):
                _check_orders(v, "a value of varied['orders']")
    elif executor not in ("serial", "dask") and scheduler is None \
            and not _is_dask_client(executor):
        try:
            pickle.dumps(task)
        except Exception as exc:  # noqa: BLE001
            raise SweepError(f"task {name} cannot be sent to worker processes ({_describe(exc)});"
                             " define it at module level, or use executor='serial'") from None
    if int(max_attempts) < 1:
        raise SweepError(f"max_attempts = {max_attempts} must be >= 1")
    _check_executor(executor, workers, scheduler)

    meta = {"task": name, "model": model_name, "model_signature": _signature(base),
            "varied": list(axes),
            "fixed": {k: _fmt(v) for k, v in fixed.items()},
            "options": {k: _fmt(v) for k, v in options.items()}}
    log = _CsvLog(out, meta) if out is not None else None
    index_of = {tuple(_key_value(p[k]) for k in axes): i for i, p in enumerate(points)}
    results: dict[int, dict[str, Any]] = {}
    if log is not None:
        for r in log.rows:
            try:
                key = tuple(_key_value(r[k]) for k in axes)
            except KeyError:
                continue
            i = index_of.get(key)
            if i is not None:
                results[i] = r  # a later row of the same point overrides an earlier one
        if retry_failed:
            results = {i: r for i, r in results.items() if r.get("status") != "error"}
    n_resumed = len(results)
    todo = [i for i in range(len(points)) if i not in results]

    runner = _make_executor(executor, workers, scheduler, len(todo)) if todo else _Serial()
    bar = _progress(len(points), n_resumed, progress)
    attempts = dict.fromkeys(todo, 0)   # submissions of each point
    blame = dict.fromkeys(todo, 0)      # worker deaths that point alone is known to cause
    queue = list(reversed(todo))
    suspects: list[int] = []            # points lost with a dead worker: rerun one at a time
    in_flight: dict[Any, tuple[int, int, bool]] = {}  # future -> (point, generation, alone)
    task_arg = task if callable(task) else name
    if callable(task) and isinstance(runner, _Processes):
        task_arg = pickle.dumps(task)

    def submit(i, alone=False):
        attempts[i] += 1
        point = {**fixed, **points[i]}
        fut = runner.submit(run_point, task_arg, spec, point, options, param_names)
        in_flight[fut] = (i, runner.generation, alone)

    def record(i, row):
        full = {"index": i, **points[i], **fixed, **row, "attempts": attempts[i]}
        full = _normalize(full)
        results[i] = full
        if log is not None:
            log.append(full)
        bar.update(1)

    def lose(i, exc):
        if blame[i] >= max_attempts:
            record(i, {"status": "error",
                       "message": f"the worker died {blame[i]} times running this point "
                                  f"alone ({_describe(exc)})"})
        else:
            suspects.append(i)

    finished = False
    interrupted = False
    try:
        while queue or in_flight or suspects:
            if suspects:
                # after a worker death: the lost points one at a time, so that a point which
                # kills its worker is told apart from the innocent ones that died with it
                if not in_flight:
                    submit(suspects.pop(0), alone=True)
            else:
                while queue and len(in_flight) < runner.slots:
                    submit(queue.pop())
            for fut in runner.wait_first(list(in_flight)):
                entry = in_flight.pop(fut, None)
                if entry is None:  # lost with a broken pool and already resubmitted
                    continue
                i, gen, alone = entry
                try:
                    row = fut.result()
                except Exception as exc:  # noqa: BLE001 - infrastructure, not the task's own
                    kind = runner.failure(exc)
                    if kind == "pool":
                        # a process pool breaks as a whole: every future of it is lost
                        lost = [j for f, (j, g, _) in list(in_flight.items()) if g == gen]
                        for f in [f for f, (_, g, _) in list(in_flight.items()) if g == gen]:
                            del in_flight[f]
                        if alone:
                            blame[i] += 1
                        for j in [i, *lost]:
                            lose(j, exc)
                    elif kind == "worker":
                        # dask: the scheduler already retried it on other workers: blame it
                        blame[i] += 1
                        lose(i, exc)
                    else:
                        record(i, {"status": "error", "message": (
                            f"the point could not run in a worker: {_describe(exc)} (a task "
                            "function must be importable by the workers: define it in a "
                            "module, not in __main__ or a notebook, or use executor='serial')")})
                    continue
                record(i, row)
        finished = True
    except KeyboardInterrupt:
        interrupted = True
    finally:
        # interrupted (or failed): cancel what is in flight, terminate the workers; a second
        # Ctrl-C (terminals and timeout(1) send more than one) must not cut this short
        with _SigintIgnored():
            if not finished:
                bar.leave = False  # cleared: the interruption's message says what was done
                runner.cancel(list(in_flight))
            bar.close()
            runner.close(cancel=not finished)
    if interrupted:
        raise SweepInterrupted(len(results), len(points),
                               str(out) if out is not None else None) from None

    columns = _columns([results[i] for i in range(len(points))], list(axes), list(fixed))
    # every row with every column (None where a point has no value), resumed or computed
    rows = tuple({c: results[i].get(c) for c in columns} for i in range(len(points)))
    return SweepResult(rows=rows, varied=axes, fixed=fixed, task=name, model=model_name,
                       out=str(out) if out is not None else None, n_computed=len(todo),
                       n_resumed=n_resumed, elapsed=time.perf_counter() - t_start,
                       executor=runner.name if todo else "(nothing to compute)",
                       columns=tuple(columns))


def _signature(model) -> str | None:
    """The model's equation, stops and parameter values: a resumed file must match it."""
    if model is None:
        return None
    stops = "; ".join(f"{st.side} {st.position} R={st.R}" for st in model.stops)
    values = ", ".join(f"{k}={_fmt(v)}" for k, v in model.values.items())
    return f"s'' = {model.F} | {stops} | {values}"


def _is_dask_client(obj) -> bool:
    return type(obj).__name__ == "Client" and hasattr(obj, "submit")


def _columns(rows, varied: list[str], fixed: list[str]) -> list[str]:
    cols = ["index", *varied, *[f for f in fixed if f not in varied], "status", "message"]
    tail = ["elapsed", "worker", "attempts"]
    for r in rows:
        for k in r:
            if k not in cols and k not in tail:
                cols.append(k)
    return cols + tail


class _NoBar:
    leave = True

    def update(self, n=1):
        pass

    def close(self):
        pass


def _progress(total: int, initial: int, enabled: bool):
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, initial=initial, file=sys.stderr, unit="point", desc="sweep",
                dynamic_ncols=True, leave=True)


__all__ = ["sweep", "SweepResult", "SweepError", "SweepInterrupted", "run_point",
           "default_initial_state", "process_context", "ignore_sigint", "TASKS", "EXECUTORS",
           "SIMULATE_DEFAULTS", "STATIONARY_DEFAULTS", "STATIONARY_ORDERS"]
