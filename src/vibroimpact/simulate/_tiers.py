"""Which compiled Runge-Kutta kernel runs a model: the generic one at once, the model's own later.

Two kernels compute the same run, bit for bit (the same statements, see
``codegen.generic_source``):

- the *specialised* kernel of the model (``codegen.kernel_module``): the model's ``rhs`` and
  ``rate`` inlined into the steps; the fastest, but about 2 s of compilation per model and
  method;
- the *generic* kernel of the method (``codegen.generic_module``), compiled once per cache
  directory for every model, which calls the model's functions by address
  (``_fnptr.call_at``): a new model compiles only its ``rhs`` and ``rate`` (about 0.2 s), and
  runs about a fifth slower.

A :class:`Tier` (one per model structure and method, shared by every parameter value) runs
the specialised kernel when it is compiled on disk already (a marker file written after its
first compilation: a stat, no numba cache loaded), else the generic one; and it switches to the
specialised kernel once the generic one has run :data:`SWITCH_SECONDS` in this process. The
choice is made between calls, never within one.

The threshold T is about the specialised compilation time C (ski rental). With the generic
kernel s ~ 1.2 times slower, the tiers lose against compiling at once at most the extra run
time before the switch, T (1 - 1/s) ~ 0.2 C (about 0.4 s), once per model, method and cache
directory; against never compiling, at most C (a process that ends right after the switch);
and any model used for more than a few seconds ends on the fast kernel, kept on disk.
"""

from __future__ import annotations

import sys
import threading
import time

import numba

from . import codegen
from ._fnptr import address

#: seconds of generic-kernel run time after which a model's specialised kernel is compiled:
#: about its compilation time (1.9-2.2 s for dopri5 on friction-stop and forced-stop, measured
#: on a 2-core machine; see benchmarks/bench_overhead.py)
SWITCH_SECONDS = 2.0

_TIERS: dict[tuple, Tier] = {}
_LOCK = threading.Lock()


def tier(model, order: int) -> Tier:
    """The :class:`Tier` of ``model``'s structure (F and the parameter order) and the method of
    ``order`` (5: DOPRI5, 8: DOP853), created once per process."""
    key = (model.F, model.param_names, model.name, order, str(codegen.cache_dir()))
    t = _TIERS.get(key)
    if t is None:
        with _LOCK:
            t = _TIERS.get(key)
            if t is None:
                t = _TIERS[key] = Tier(model, order)
    return t


def marker(model, order: int):
    """The file whose presence says that the specialised kernel of ``model`` and ``order`` has
    been compiled into numba's cache (by this Python: its cache tag is in the name)."""
    path = codegen.kernel_path(model, order)
    return path.with_name(f"{path.stem}.{sys.implementation.cache_tag}.compiled")


class Tier:
    """The kernel of one model structure and method, and the run time spent on the generic one.

    ``select()`` returns ``(kernel, modules)`` for the next call: the kernel with the calling
    convention of ``_kernels.integrate`` and the modules whose numba cache it uses (for
    ``_cache.call_repairing_cache``). ``rhs`` and ``rhs_modules``: the model's compiled
    ``rhs(t, s, v, p)`` and its module, for the driver's own evaluations of F.
    """

    def __init__(self, model, order: int, generic: bool | None = None):
        self.model, self.order = model, order
        self.spent = 0.0  # run time of the generic kernel in this process [s]
        self.fast = None  # (kernel, modules) of the specialised kernel, once chosen
        self.specialised = None  # its module
        self.marker = marker(model, order)
        if generic is None:  # the generic kernel unless the specialised one is compiled
            generic = not self.marker.exists()
        if generic:
            mod = self._functions = codegen.rhs_module(model)
            self.rhs, self.rhs_modules = mod.rhs, (mod,)
            self._generic = codegen.generic_module(order)
            self.slow = (self._run_generic, (self._generic, mod))
            self._bound = None  # (integrate, address of rhs, address of rate), at first call
        else:
            self.specialise()

    def select(self):
        """(kernel, modules) for the next call (see the class)."""
        fast = self.fast
        if fast is not None:
            return fast
        if self.spent >= SWITCH_SECONDS:
            self.specialise()
            return self.fast
        return self.slow

    def dispatchers(self) -> tuple:
        """The numba dispatchers that the current kernel runs: the specialised ``integrate``,
        or the generic ``integrate`` and the model's ``rhs`` and ``rate`` (to inspect numba's
        cache statistics)."""
        if self.specialised is not None:
            return (self.specialised.integrate,)
        mod = self._functions
        return (self._generic.integrate, mod.rhs, mod.rate)

    def specialise(self) -> None:
        """Use the specialised kernel from the next call on (compiled at that call, unless
        it is in numba's cache)."""
        mod = self.specialised = codegen.kernel_module(self.model, self.order)
        self.rhs, self.rhs_modules = mod.rhs, (mod,)
        if self.marker.exists():
            self.fast = (mod.integrate, (mod,))
        else:
            self.fast = (self._run_first_specialised, (mod,))

    def _run_first_specialised(self, *args):
        """The specialised kernel's first call (its compilation), then the marker written."""
        integrate = self.specialised.integrate
        code = integrate(*args)
        try:
            self.marker.touch()
        except OSError:  # a read-only cache: compiled again by the next process
            pass
        self.fast = (integrate, self.fast[1])
        return code

    def _run_generic(self, state, p, stops, fopt, iopt, rec, imp, cnt, dco):
        """The generic kernel on the model's functions; its run time added to ``spent``."""
        bound = self._bound
        if bound is None:
            bound = self._bind((state, p, stops, fopt, iopt, rec, imp, cnt, dco))
        integrate, f_rhs, f_rate = bound
        t0 = time.perf_counter()
        code = integrate(f_rhs, f_rate, state, p, stops, fopt, iopt, rec, imp, cnt, dco)
        self.spent += time.perf_counter() - t0
        return code

    def _bind(self, args):
        """Compile (or load from numba's cache) the model's functions and the generic kernel
        for the types of ``args``, so that the timed calls only run."""
        mod = self._functions
        f_rhs, f_rate = address(mod.rhs), address(mod.rate)
        integrate = self._generic.integrate
        integrate.compile((numba.int64, numba.int64, *(numba.typeof(a) for a in args)))
        self._bound = (integrate, f_rhs, f_rate)
        return self._bound
