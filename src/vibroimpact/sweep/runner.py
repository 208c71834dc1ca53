"""The sweep's loop: the grid's points through one executor, into the log and the result."""

from __future__ import annotations

import numbers
import os
import pickle
import sys
import time
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from ..errors import SweepError, SweepInterrupted
from ..results import Provenance
from .executors import (
    Processes,
    Serial,
    SigintIgnored,
    check_executor,
    is_dask_client,
    make_executor,
)
from .grid import Grid
from .log import CsvLog, fmt, normalize
from .result import SweepResult, sweep_status
from .schedule import Scheduler
from .task import (
    STATIONARY_DEFAULTS,
    describe,
    model_signature,
    resolve_model,
    run_point,
    task_name,
    task_options,
)

__all__ = ["sweep"]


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
        See :mod:`vibroimpact.sweep.task`; a callable is ``f(model, **point) -> dict`` and
        must be picklable (defined at module level) for the process and dask executors.
    varied : mapping name -> sequence
        The grid axes, e.g. ``{"Delta": np.linspace(0.0025, 0.2, 100)}``; model parameters or
        task options (``s0``, ``R``, ...). At most :data:`~vibroimpact.sweep.MAX_POINTS`
        points in all.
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
        CSV file: rows appended as points finish; an interrupted sweep resumes from it. It is
        locked while the sweep runs.
    progress : bool
        A tqdm progress bar on stderr.
    options : mapping, optional
        Task options (see :data:`~vibroimpact.sweep.SIMULATE_DEFAULTS`,
        :data:`~vibroimpact.sweep.STATIONARY_DEFAULTS`).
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
        Before any point runs: bad grid (or more points than ``MAX_POINTS``), option (e.g.
        ``orders`` other than 1 and/or 2), executor arguments, or an output file that is in
        use by another sweep or cannot be trusted. During the run: worker processes that
        cannot be restarted (the finished rows are in ``out``).
    SweepInterrupted
        On Ctrl-C (a ``KeyboardInterrupt``), after stopping the workers; the finished rows are
        in ``out``.
    """
    t_start = time.perf_counter()
    name = task_name(task)
    grid = Grid(varied)
    fixed = dict(fixed or {})
    options = dict(options or {})
    overlap = set(fixed) & set(grid.axes)
    if overlap:
        raise SweepError(f"{sorted(overlap)} are both fixed and varied; give each once")
    spec, base, model_name = resolve_model(model)
    param_names = base.param_names if base is not None else ()
    if isinstance(task, str):
        if base is None:
            raise SweepError(f"task {task!r} needs model= (a catalogue name such as "
                             "'friction-stop', a model file or an ImpactOscillator)")
        task_options(task, model_name, param_names, [*grid.axes, *fixed, *options],
                     grid.axes, fixed, options)
        # parameter values are checked here, once, not as 1000 failing points
        base.with_params(**{k: v for k, v in fixed.items() if k in param_names})
    elif executor not in ("serial", "dask") and scheduler is None \
            and not is_dask_client(executor):
        try:
            pickle.dumps(task)
        except Exception as exc:  # noqa: BLE001
            raise SweepError(f"task {name} cannot be sent to worker processes ({describe(exc)});"
                             " define it at module level, or use executor='serial'") from None
    if isinstance(max_attempts, bool) or not isinstance(max_attempts, numbers.Integral) \
            or max_attempts < 1:
        raise SweepError(f"max_attempts = {max_attempts!r} must be an integer >= 1")
    check_executor(executor, workers, scheduler)

    meta = {"task": name, "model": model_name, "model_signature": model_signature(base, fmt),
            "varied": grid.names,
            "fixed": {k: fmt(v) for k, v in fixed.items()},
            "options": {k: fmt(v) for k, v in options.items()}}
    log = CsvLog(out, meta, grid, fixed) if out is not None else None
    try:
        results: dict[int, dict[str, Any]] = log.rows if log is not None else {}
        if log is not None and retry_failed:
            log.discard([i for i, r in results.items() if r.get("status") == "error"])
        n_resumed = len(results)
        n_todo = grid.size - n_resumed
        runner = make_executor(executor, workers, scheduler, n_todo) if n_todo else Serial()
        loop = _Loop(runner, grid, results, log, fixed, task, name, spec, options,
                     param_names, int(max_attempts), _progress(grid.size, n_resumed, progress))
        loop.run(str(out) if out is not None else None)
    finally:
        if log is not None:
            log.close()

    columns = _columns((results[i] for i in range(grid.size)), grid.names, list(fixed))
    # every row with every column (None where a point has no value), resumed or computed
    rows = tuple({c: results[i].get(c) for c in columns} for i in range(grid.size))
    status, message = sweep_status(rows)
    executor_name = runner.name if n_todo else "(nothing to compute)"
    orders = options.get("orders", fixed.get("orders", STATIONARY_DEFAULTS["orders"]))
    order = (max(int(k) for k in (orders if isinstance(orders, Iterable) else [orders]))
             if name in ("stationary", "both") and "orders" not in grid.axes else None)
    provenance = Provenance.of(base, method=name, order=order, options={
        "varied": {k: list(v) for k, v in grid.axes.items()}, "fixed": fixed,
        "options": options, "executor": executor_name,
        "out": str(out) if out is not None else None})
    return SweepResult(rows=rows, varied=dict(grid.axes), fixed=fixed, task=name,
                       model=model_name, out=str(out) if out is not None else None,
                       n_computed=n_todo, n_resumed=n_resumed,
                       elapsed=time.perf_counter() - t_start, executor=executor_name,
                       columns=tuple(columns), status=status, message=message,
                       provenance=provenance)


class _Loop:
    """The grid's points through the one :class:`~vibroimpact.sweep.schedule.Scheduler`,
    each recorded (and logged) as it finishes."""

    def __init__(self, runner, grid: Grid, results, log, fixed, task, name, spec, options,
                 param_names, max_attempts: int, bar):
        self.runner, self.grid, self.results, self.log = runner, grid, results, log
        self.fixed, self.bar = fixed, bar
        task_arg = task if callable(task) else name
        if callable(task) and isinstance(runner, Processes):
            task_arg = pickle.dumps(task)
        calls = ((i, (run_point, task_arg, spec, {**fixed, **grid.point(i)}, options,
                      param_names)) for i in range(grid.size) if i not in results)
        self.scheduler = Scheduler(runner, calls, max_attempts, self.record, self.lose)

    def record(self, i: int, row: Mapping[str, Any]) -> None:
        full = normalize({"index": i, **self.grid.point(i), **self.fixed,
                          "status": row["status"], "message": row["message"], **row,
                          "attempts": self.scheduler.attempts[i]})
        if self.log is not None:
            self.log.append(i, full)
        self.results[i] = full
        self.bar.update(1)

    def lose(self, i: int, message: str, unrunnable: bool) -> None:
        if unrunnable:
            message += (" (a task function must be importable by the workers: define it in a "
                        "module, not in __main__ or a notebook, or use executor='serial')")
        self.record(i, {"status": "error", "message": f"the point was not computed: {message}"})

    def run(self, out: str | None) -> None:
        finished = False
        interrupted = False
        failure: SweepError | None = None
        try:
            self.scheduler.run()
            finished = True
        except KeyboardInterrupt:
            interrupted = True
        except SweepError as exc:  # the workers cannot be restarted
            failure = exc
        finally:
            # interrupted (or failed): cancel what is in flight, terminate the workers; a
            # second Ctrl-C (terminals and timeout(1) send more than one) must not cut this
            with SigintIgnored():
                if not finished:
                    self.bar.leave = False  # cleared: the error says what was done
                    self.scheduler.cancel()
                self.bar.close()
                self.runner.close(cancel=not finished)
        done, total = len(self.results), self.grid.size
        if interrupted:
            raise SweepInterrupted(done, total, out) from None
        if failure is not None:
            kept = (f"the finished rows are in {out}: run the same sweep again to resume"
                    if out is not None else "give an output file (out=, --out) to keep "
                    "finished rows")
            raise SweepError(f"{failure}; the sweep stopped with {done} of {total} points "
                             f"done; {kept}") from None


def _columns(rows: Iterable[Mapping[str, Any]], varied: list[str], fixed: list[str]
             ) -> list[str]:
    cols = ["index", *varied, *[f for f in fixed if f not in varied], "status", "message"]
    tail = ["elapsed", "worker", "attempts"]
    seen = set(cols) | set(tail)
    for r in rows:
        for k in r:
            if k not in seen:
                seen.add(k)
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
