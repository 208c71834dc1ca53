"""Independent calls through an :class:`~vibroimpact.sweep.executors.Executor`, with retries.

One scheduler for the sweep's points and for the few long calls of a bifurcation diagram
(:func:`run_calls`): at most ``runner.slots`` calls in flight, collected as they finish. A call
lost with its worker or its pool is resubmitted. After such a loss the lost calls run one at a
time, so that a call that kills its worker is told apart from the innocent calls that died
with it: only a death suffered alone (or one that dask already retried elsewhere) counts
against a call, and at ``max_attempts`` of them the call is given up.
"""

from __future__ import annotations

from collections import defaultdict
from collections.abc import Callable, Hashable, Iterable
from typing import Any

from ..errors import PoolFailure
from .executors import Executor, SigintIgnored
from .task import describe

__all__ = ["Scheduler", "run_calls"]


class Scheduler:
    """Run ``calls`` (``(key, (fn, *args))`` pairs, consumed lazily) through ``runner``.

    Parameters
    ----------
    runner : Executor
    calls : iterable of (key, tuple)
    max_attempts : int
        Deaths a call may cause alone before it is given up.
    on_result : callable
        ``on_result(key, value)`` for every finished call.
    on_lost : callable
        ``on_lost(key, message, unrunnable)`` for a call given up after ``max_attempts``
        deaths, or (``unrunnable`` True) one that cannot run in a worker at all (e.g. a
        function the workers cannot import); ``message`` says why.

    Attributes
    ----------
    attempts : dict
        Submissions of each key.
    """

    def __init__(self, runner: Executor, calls: Iterable[tuple[Hashable, tuple]],
                 max_attempts: int, on_result: Callable[[Hashable, Any], None],
                 on_lost: Callable[[Hashable, str, bool], None]):
        self.runner, self.max_attempts = runner, max_attempts
        self.on_result, self.on_lost = on_result, on_lost
        self.source = iter(calls)
        self.exhausted = False
        self.calls: dict[Hashable, tuple] = {}        # key -> call, until it is done
        self.attempts: dict[Hashable, int] = defaultdict(int)
        self.blame: dict[Hashable, int] = defaultdict(int)  # deaths it alone is known to cause
        self.retry: list = []      # lost with a pool broken at submission: resubmit
        self.suspects: list = []   # lost with a dead worker: rerun one at a time
        self.in_flight: dict[Any, tuple[Hashable, int, bool]] = {}  # future -> (key, gen, alone)

    def _next(self):
        if self.retry:
            return self.retry.pop()
        item = next(self.source, None)
        if item is None:
            self.exhausted = True
            return None
        key, call = item
        self.calls[key] = call
        return key

    def _submit(self, key, alone: bool = False) -> None:
        self.attempts[key] += 1
        try:
            fut = self.runner.submit(*self.calls[key])
        except PoolFailure:
            # the pool broke (and was replaced): every call of the old one is lost
            self.attempts[key] -= 1
            self.retry.append(key)
            self._drop_generation(self.runner.generation - 1)
            return
        self.in_flight[fut] = (key, self.runner.generation, alone)

    def _drop_generation(self, gen: int) -> list:
        lost = [k for k, g, _ in self.in_flight.values() if g == gen]
        for f in [f for f, (_, g, _) in self.in_flight.items() if g == gen]:
            del self.in_flight[f]
        self.retry.extend(lost)
        return lost

    def _finish(self, key, value) -> None:
        self.calls.pop(key, None)
        self.on_result(key, value)

    def _give_up(self, key, message: str, unrunnable: bool = False) -> None:
        self.calls.pop(key, None)
        self.on_lost(key, message, unrunnable)

    def _lose(self, key, exc: BaseException) -> None:
        if self.blame[key] >= self.max_attempts:
            self._give_up(key, f"the worker died {self.blame[key]} times running it alone "
                               f"({describe(exc)})")
        else:
            self.suspects.append(key)

    def pending(self) -> bool:
        return bool(self.in_flight or self.suspects or self.retry) or not self.exhausted

    def step(self) -> None:
        """Submit what may be submitted, then collect what finished."""
        if self.suspects:
            if not self.in_flight:
                self._submit(self.suspects.pop(0), alone=True)
        else:
            while len(self.in_flight) < self.runner.slots:
                key = self._next()
                if key is None:
                    break
                self._submit(key)
        if not self.in_flight:
            return
        for fut in self.runner.wait_first(list(self.in_flight)):
            entry = self.in_flight.pop(fut, None)
            if entry is None:  # lost with a broken pool and already resubmitted
                continue
            key, gen, alone = entry
            try:
                value = fut.result()
            except Exception as exc:  # noqa: BLE001 - infrastructure, not the call's own
                kind = self.runner.failure(exc)
                if kind == "pool":
                    # a process pool breaks as a whole: every future of it is lost
                    lost = [k for k, g, _ in self.in_flight.values() if g == gen]
                    for f in [f for f, (_, g, _) in self.in_flight.items() if g == gen]:
                        del self.in_flight[f]
                    if alone:
                        self.blame[key] += 1
                    for k in [key, *lost]:
                        self._lose(k, exc)
                elif kind == "worker":
                    # dask: the scheduler already retried it on other workers: blame it
                    self.blame[key] += 1
                    self._lose(key, exc)
                else:
                    self._give_up(key, f"it could not run in a worker: {describe(exc)}", True)
                continue
            self._finish(key, value)

    def run(self) -> None:
        """Step until every call is done or given up (exceptions of the runner pass)."""
        while self.pending():
            self.step()

    def cancel(self) -> None:
        """Cancel the calls in flight."""
        self.runner.cancel(list(self.in_flight))


def run_calls(runner: Executor, calls: list[tuple], max_attempts: int, *,
              what: str = "tasks") -> list[Any]:
    """``fn(*args)`` of every ``(fn, *args)`` in ``calls`` through ``runner``, all at once
    (up to its slots), for a few long independent tasks (the sweeps of a bifurcation
    diagram), retried as :class:`Scheduler` does; a call given up, or one that cannot run in a
    worker, has the result ``{"failure": message}``.
    On Ctrl-C the calls in flight are cancelled, the workers the runner started stopped, and
    a ``KeyboardInterrupt`` saying how many of the ``what`` were done is raised."""
    done: dict[int, Any] = {}
    sched = Scheduler(runner, enumerate(calls), max_attempts, done.__setitem__,
                      lambda k, msg, _: done.__setitem__(k, {"failure": msg}))
    finished = False
    try:
        sched.run()
        finished = True
    except KeyboardInterrupt:
        raise KeyboardInterrupt(f"stopped with {len(done)} of {len(calls)} {what} done; "
                                "nothing was saved") from None
    finally:
        with SigintIgnored():
            if not finished:
                sched.cancel()
            runner.close(cancel=not finished)
    return [done[k] for k in range(len(calls))]
