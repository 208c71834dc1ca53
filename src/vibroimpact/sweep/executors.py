"""Where the points run: serial, local processes, dask.distributed -- behind one protocol.

The sweep submits points with :meth:`Executor.submit` (at most :attr:`Executor.slots` in
flight), collects them with :meth:`Executor.wait_first`, asks :meth:`Executor.failure` what an
exception of a future means (the task's own failure, a dead worker, a broken pool), and ends
with :meth:`Executor.close`. Every executor below implements it; the sweep's loop is the same
for all (:mod:`vibroimpact.sweep.schedule`, which also runs the few long independent calls
of a bifurcation diagram, the up- and down-sweeps).

Worker processes of the local pool ignore SIGINT (the parent handles Ctrl-C and stops them)
and watch the parent: when it dies, even by SIGKILL, they exit, and with them the forkserver
and the resource tracker (which live as long as a client holds their pipes).
"""

from __future__ import annotations

import concurrent.futures as cf
import math
import multiprocessing
import os
import select
import signal
import threading
import time
from typing import Any, Protocol

import numpy as np

from ..errors import PoolFailure, SweepError
from .task import describe

__all__ = ["Executor", "Serial", "Processes", "Dask", "EXECUTORS", "make_executor",
           "check_executor", "is_dask_client", "process_context", "ignore_sigint",
           "SigintIgnored", "cpu_count"]

EXECUTORS = ("processes", "serial", "dask")

#: consecutive pool replacements without a finished point, before the sweep gives up; the
#: n-th waits 0.05 * 2**(n-1) s first (3 s in all): a forkserver killed with its workers is
#: seen dead (and restarted by ``forkserver.ensure_running``) only once the kernel has reaped it
MAX_POOL_RESTARTS = 6


class Executor(Protocol):
    """What the sweep needs of an executor."""

    #: shown in the result, e.g. ``"processes (2 workers)"``
    name: str
    #: bumped when the pool is replaced: futures of an older generation are lost
    generation: int

    @property
    def slots(self) -> int:
        """Points to keep in flight."""

    def submit(self, fn, *args) -> Any:
        """Start ``fn(*args)``; a future. Raises :class:`PoolFailure` if the pool is
        broken (it is replaced: submit again)."""

    def wait_first(self, pending: list) -> list:
        """The futures of ``pending`` that are done (at least one)."""

    def failure(self, exc: BaseException) -> str:
        """What a future's exception means: ``"pool"`` (the pool broke and was replaced:
        every future of its generation is lost), ``"worker"`` (a worker died under this
        point) or ``"task"`` (the point could not be sent or run)."""

    def cancel(self, futures: list) -> None:
        """Cancel what has not started."""

    def close(self, cancel: bool = False) -> None:
        """Release the workers the sweep started; with ``cancel``, without waiting for them."""


def cpu_count() -> int:
    """CPUs this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


# --------------------------------------------------------------------------- signals
def ignore_sigint() -> None:
    """SIGINT ignored, so that Ctrl-C (sent by a terminal to the whole process group) reaches
    only the parent, which stops the workers. Pass it as ``initializer=`` of a pool given to
    the sweep as ``executor=``."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _watch_parent(pid: int) -> None:
    """Exit this process when process ``pid`` has ended (the sweep, killed or not)."""
    try:
        fd = os.pidfd_open(pid)
    except ProcessLookupError:
        os._exit(1)
    except (AttributeError, OSError):  # pragma: no cover - no pidfd (old kernel, not Linux)
        fd = None
    if fd is not None:
        select.select([fd], [], [])  # readable when the process has exited
        os._exit(1)
    while True:  # pragma: no cover - the portable fallback: poll
        time.sleep(1.0)
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            os._exit(1)
        except PermissionError:
            pass


def worker_init(parent_pid: int) -> None:
    """Initializer of the sweep's own pool: SIGINT ignored, and exit with the parent."""
    ignore_sigint()
    threading.Thread(target=_watch_parent, args=(parent_pid,), daemon=True,
                     name="vibroimpact-parent-watch").start()


class SigintIgnored:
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
    if "forkserver" in multiprocessing.get_all_start_methods():
        ctx = multiprocessing.get_context("forkserver")
        ctx.set_forkserver_preload(["vibroimpact.sweep"])
        return ctx
    return multiprocessing.get_context("spawn")


# ------------------------------------------------------------------------- executors
class Serial:
    """Runs each point when it is waited for, in submission order, in this process."""

    name = "serial"
    slots = 1
    generation = 0

    def submit(self, fn, *args):
        fut: cf.Future = cf.Future()
        fut.vi_call = (fn, args)  # type: ignore[attr-defined]
        return fut

    def wait_first(self, pending):
        fut = pending[0]
        fn, args = fut.vi_call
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


class Processes:
    """A ProcessPoolExecutor (forkserver/spawn), replaced when a worker or the forkserver
    dies."""

    def __init__(self, workers: int | None, pool: cf.Executor | None = None):
        self.own = pool is None
        self.workers = workers or cpu_count()
        self.pool = pool if pool is not None else self._new_pool()
        if pool is not None:
            self.workers = getattr(pool, "_max_workers", self.workers)
        self.slots = 2 * self.workers
        self.generation = 0
        self.restarts = 0  # replacements since the last finished point
        self.name = f"processes ({self.workers} worker{'s' if self.workers != 1 else ''})"

    def _new_pool(self):
        ctx = process_context()
        if ctx.get_start_method() == "forkserver":
            # started (or, if it died, restarted) with SIGINT ignored, as CPython starts its
            # resource tracker: a Ctrl-C during its preload import would print a traceback,
            # and the workers it forks then ignore SIGINT from birth
            from multiprocessing import forkserver

            with SigintIgnored():
                forkserver.ensure_running()
        return cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx,
                                      initializer=worker_init, initargs=(os.getpid(),))

    def _replace(self, exc: BaseException) -> None:
        if not self.own:
            raise SweepError("a worker of the process pool passed as executor died; the "
                             "pool is broken (pass executor='processes' to let the sweep "
                             "replace it)") from exc
        self.restarts += 1
        if self.restarts > MAX_POOL_RESTARTS:
            raise SweepError(f"the worker processes could not be restarted "
                             f"({MAX_POOL_RESTARTS} times in a row without a finished point: "
                             f"{describe(exc)})") from None
        self.pool.shutdown(wait=False, cancel_futures=True)
        time.sleep(0.05 * 2 ** (self.restarts - 1))
        self.pool = self._new_pool()
        self.generation += 1

    def submit(self, fn, *args):
        try:
            return self.pool.submit(fn, *args)
        except (cf.process.BrokenProcessPool, OSError, EOFError) as exc:
            # a dead worker seen at submission, or a dead forkserver that cannot fork a new one
            self._replace(exc)
            raise PoolFailure(describe(exc)) from exc

    def wait_first(self, pending):
        done, _ = cf.wait(pending, return_when=cf.FIRST_COMPLETED)
        for fut in done:
            if not fut.cancelled() and fut.exception() is None:
                self.restarts = 0
        return list(done)

    def failure(self, exc) -> str:
        if isinstance(exc, cf.process.BrokenProcessPool):
            self._replace(exc)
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


class Dask:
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
            n = workers or cpu_count()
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


# ----------------------------------------------------------------------- selection
def is_dask_client(obj) -> bool:
    """A ``distributed.Client`` (told by name: dask is an optional dependency)."""
    return type(obj).__name__ == "Client" and hasattr(obj, "submit")


def check_executor(executor, workers, scheduler) -> None:
    """Refuse ``workers=`` where it would be ignored: it sizes only a pool or LocalCluster
    that the sweep starts itself; an unknown executor name is refused here, before any output
    file is touched."""
    if isinstance(executor, str) and executor not in EXECUTORS:
        raise SweepError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}, a "
                         "concurrent.futures.Executor or a distributed.Client")
    if workers is None:
        return
    if isinstance(workers, bool) or not isinstance(workers, int | np.integer) or workers < 1:
        raise SweepError(f"workers = {workers!r} must be a positive integer")
    if scheduler is not None:
        raise SweepError(f"workers = {workers} and scheduler = {scheduler!r} exclude each "
                         "other: the workers of a dask scheduler are its own (started with "
                         "dask-worker); workers= sizes a local pool or LocalCluster")
    if is_dask_client(executor):
        raise SweepError(f"workers = {workers} does not apply to a distributed.Client passed "
                         "as executor: its cluster has its own workers")
    if isinstance(executor, cf.Executor):
        raise SweepError(f"workers = {workers} does not apply to an executor instance: it "
                         "has its own workers (set max_workers when creating it)")
    if isinstance(executor, str) and executor == "serial":
        raise SweepError(f"workers = {workers} does not apply to executor='serial' (one "
                         "point at a time in this process); use executor='processes'")


def make_executor(executor, workers, scheduler, n_tasks: int) -> Executor:
    """The :class:`Executor` for the sweep's ``executor=``, ``workers=``, ``scheduler=``."""
    check_executor(executor, workers, scheduler)
    local = min(int(workers) if workers else cpu_count(), max(n_tasks, 1))
    if scheduler is not None:
        if executor not in ("processes", "dask"):
            raise SweepError("scheduler= selects the dask executor; do not combine it with "
                             f"executor={executor!r}")
        return Dask(scheduler=scheduler)
    if isinstance(executor, str):
        if executor == "serial":
            return Serial()
        if executor == "processes":
            return Processes(local)
        if executor == "dask":
            return Dask(workers=workers)
        raise SweepError(f"executor = {executor!r} is not one of {', '.join(EXECUTORS)}, a "
                         "concurrent.futures.Executor or a distributed.Client")
    if isinstance(executor, cf.Executor):
        return Processes(None, pool=executor)
    if is_dask_client(executor):
        return Dask(client=executor)
    raise SweepError(f"executor must be one of {', '.join(EXECUTORS)}, a concurrent.futures "
                     f"Executor or a distributed.Client, got {type(executor).__name__}")
