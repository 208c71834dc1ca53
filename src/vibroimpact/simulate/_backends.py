"""The backends of :func:`vibroimpact.simulate`: one small interface, three implementations.

A backend takes a validated :class:`Problem` (built by :func:`solve`, the entry point) and
returns a :class:`Trajectory`:

- :class:`StitchBackend`: exact closed-form flights, the whole run one compiled call
  (``_stitching.run``: the start on a stop, the flights, the buffer growth and the trimming),
- :class:`RungeKuttaBackend`: the compiled event-driven DOPRI5 / DOP853 kernel (the template
  ``_kernels.py``: a generic kernel per method, then the model's own, chosen by ``_tiers``),
- :class:`ScipyBackend`: ``solve_ivp`` with terminal events (``reference``), for cross-checks.

The kernels share one calling convention (packed arrays, see ``_layout``). The Runge-Kutta
driver, :meth:`KernelBackend.solve`, owns the record buffers: it grows them when the kernel
returns ``RECORDS_FULL`` / ``IMPACTS_FULL`` and resumes the kernel where it stopped, up to
``max_records`` records (the stitching driver grows its own by the same rule). The kernels are
imported at first use, so that importing this module loads neither numba nor the generated code.
"""

from __future__ import annotations

import datetime
import math
import time
import weakref
from typing import NamedTuple

import numpy as np

from ..errors import SimulationError, VibroImpactError, check_range
from ..model import ImpactOscillator
from ..results import Provenance
from . import _layout as L
from ._cache import call_repairing_cache
from ._interp import Hermite, LinearFlight, RKDense
from .methods import METHODS, Status
from .trajectory import Impacts, Trajectory

#: bytes per record of the buffers: (t, s, v, a, rest) plus the dense coefficients kept
REC_BYTES = 5 * 8


class Problem(NamedTuple):
    """A validated simulation request (built by :func:`solve` only); a named tuple, immutable
    and cheap to build (it is built once per call)."""

    model: ImpactOscillator
    s0: float
    v0: float
    t0: float
    t_end: float
    rtol: float
    atol: float
    h_max: float
    chatter_v: float
    max_impacts: int | None
    max_steps: int
    max_records: int
    dense_output: bool
    scipy_method: str
    prep: Prepared


class Backend:
    """Interface: ``solve(problem, method) -> Trajectory`` (``method``: the name the provenance
    records, "stitch", "dopri5", "dop853" or "scipy")."""

    name: str

    def solve(self, pb: Problem, method: str) -> Trajectory:  # pragma: no cover
        raise NotImplementedError


class ScipyBackend(Backend):
    name = "scipy"

    def solve(self, pb: Problem, method: str) -> Trajectory:
        from .reference import simulate_scipy

        return simulate_scipy(pb, provenance(pb, method, _now()), describe)


class KernelBackend(Backend):
    """Driver of a compiled kernel ``kernel(state, par, stops, fopt, iopt, rec, imp, cnt, dco)``.

    :meth:`solve` runs the kernel and returns its :class:`Trajectory`, whose provenance is built
    at its first read (:class:`_Provenance`).
    """

    m_dense = 0  # dense coefficients per variable kept per record (0: none)

    def kernel(self, model):  # pragma: no cover - defined by the subclasses
        """(the kernel, the modules whose numba cache it uses)."""
        raise NotImplementedError

    def setup(self, pb: Problem, prep: Prepared):
        """(par, iopt, initial record capacity, first trial step) of ``pb`` on the model
        ``prep`` is prepared from."""
        raise NotImplementedError  # pragma: no cover

    def solve(self, pb: Problem, method: str) -> Trajectory:
        created = _time()
        t0, t_end, s0, v0, prep = pb.t0, pb.t_end, pb.s0, pb.v0, pb.prep
        kernel, modules = self.kernel(pb.model)
        par, iopt, n_cap, h = self.setup(pb, prep)
        # state and fopt: two views of one array (one allocation)
        buf = np.array([t0, s0, v0, 0.0, -1.0,
                        t_end, prep.v_limit, pb.rtol, pb.atol, pb.h_max, pb.chatter_v])
        state, fopt = buf[:5], buf[5:]
        # an initial state on a stop, moving into it (or resting while pushed): impact / rest now
        pre_impact = None
        stuck = False
        if s0 in prep.stop_pos:
            for i, (pos, sign, R) in enumerate(prep.stop_list):
                if s0 == pos and sign * v0 <= 0.0:
                    a_away = sign * force(pb.model, t0, pos)
                    if sign * v0 < 0.0:
                        state[L.S_V] = -R * v0
                        pre_impact = (t0, v0, state[L.S_V], i)
                        break
                    if a_away < 0.0:
                        state[L.S_STUCK] = i
                        stuck = True
        imp_cap = pb.max_impacts if pb.max_impacts is not None else _NO_BOUND
        max_rec = pb.max_records
        n_cap = min(n_cap, max_rec)
        # one growing buffer for the records and the dense coefficients (rows t, s, v, a, rest,
        # then 2 m coefficients); its first two columns zeroed (the kernel leaves the dense
        # coefficients of records 0 and 1 alone): a small one zeroed whole (as fast), a large
        # one not (calloc of reused memory would clear it all)
        m = self.m_dense if pb.dense_output else 0
        if n_cap <= _ZEROED:
            block = np.zeros((5 + 2 * m, n_cap))
        else:
            block = np.empty((5 + 2 * m, n_cap))
            block[:, :2] = 0.0
        block[0, 0] = t0
        block[1, 0] = s0
        block[2, 0] = v0
        imp = np.empty((4, min(256, imp_cap)))
        cnt = _ONE_RECORD.copy()
        if stuck:
            block[4, 0] = 1.0
        if pre_impact is not None:
            block[:3, 1] = (t0, s0, state[L.S_V])
            imp[:, 0] = pre_impact
            cnt[L.C_RECORDS], cnt[L.C_IMPACTS] = 2, 1
        stops = prep.stops
        while True:
            state[L.S_H] = h
            rec, dco = (block[:5], block[5:]) if m else (block, _NO_DENSE[self.m_dense])
            try:
                code = kernel(state, par, stops, fopt, iopt, rec, imp, cnt, dco)
            except Exception:  # a damaged numba cache: repaired there, or raised again
                code = call_repairing_cache(kernel, modules, state, par, stops, fopt, iopt, rec,
                                            imp, cnt, dco)
            if code != L.RECORDS_FULL and code != L.IMPACTS_FULL:
                status = _STATUS[code]
                break
            h = state[L.S_H] if state[L.S_H] > 0 else h
            done = (state[L.S_T] - t0) / (t_end - t0)  # fraction of the run behind
            from ._impact import capacity, grow  # (numba: imported with the first growth)

            if code == L.RECORDS_FULL:
                if block.shape[1] >= max_rec:
                    status = _MAX_RECORDS
                    break
                block = grow(block, cnt[L.C_RECORDS],
                             min(capacity(block.shape[1], cnt[L.C_RECORDS], done), max_rec))
            else:
                if cnt[L.C_IMPACTS] >= imp_cap:
                    status = _MAX_IMPACTS
                    break
                imp = grow(imp, cnt[L.C_IMPACTS],
                           min(capacity(imp.shape[1], cnt[L.C_IMPACTS], done), imp_cap))
        n, n_imp, steps, rejected, rhs = cnt.tolist()  # the order of _layout's C_* counters
        if status is _MAX_IMPACTS:
            # the integrators stop at the start of the step that holds the next impact: keep the
            # records up to the last impact (its two records), as stitching and scipy do
            n = int(np.searchsorted(block[0, :n], imp[0, n_imp - 1], side="right"))
        block = block[:, :n].copy() if n < block.shape[1] // 2 else block[:, :n]
        # accelerations at the initial record(s), before and after an impact at t0 (a record
        # resting on the stop keeps a = 0)
        if not stuck:
            block[3, 0] = force(pb.model, t0, s0, v0)
        if pre_impact is not None:
            block[3, 1] = force(pb.model, t0, s0, pre_impact[2])
        imp = imp[:, :n_imp].copy()
        impacts = Impacts._of(imp, imp[3].astype(int))
        rest = block[4]
        message, sticking = _outcome(status, block, n_imp, np.count_nonzero(rest), pb,
                                     REC_BYTES + 16 * m)
        t, s, v, a = block[0], block[1], block[2], block[3]
        return Trajectory._deferred({
            "t": t, "s": s, "v": v, "a": a, "impacts": impacts, "status": _LABEL[status],
            "message": message, "method": self.name, "sticking": sticking,
            "counters": {"steps": steps, "rejected": rejected, "rhs_evaluations": rhs,
                         "impacts": n_imp, "records": n},
            "_interp": RKDense(block, m) if m else Hermite(t, s, v, a, rest),
            "_pending": _Provenance(pb, method, created)})


class _Provenance:
    """The provenance of a run, built at its first read (see ``Trajectory._deferred``): the
    callers of many runs seldom read it, and it costs more than a short run. ``created``: the
    run's ``time.time()``."""

    __slots__ = ("pb", "method", "created")

    complete = True  # the one field left to build

    def __init__(self, pb, method, created: float):
        self.pb, self.method, self.created = pb, method, created

    def build(self, name: str) -> dict:
        return {"provenance": provenance(self.pb, self.method, _iso(self.created))}


class StitchBackend(Backend):
    """Exact stitching: the whole run (initial impact or rest, flights, buffer growth,
    trimming) is one compiled call, ``_stitching.run``."""

    name = "stitch"

    def solve(self, pb: Problem, method: str) -> Trajectory:
        created = _time()
        prep = pb.prep
        run, modules = _STITCH if _STITCH is not None else _stitch_kernel()
        args = (prep.lin, prep.stops, prep.kind[0], pb.t0, pb.s0, pb.v0, pb.t_end, prep.v_limit,
                pb.chatter_v, _NO_BOUND if pb.max_impacts is None else pb.max_impacts,
                pb.max_records)
        try:
            rec, imp, stop, code, steps, n_rest = run(*args)
        except Exception:  # a damaged numba cache: repaired there, or raised again
            rec, imp, stop, code, steps, n_rest = call_repairing_cache(run, modules, *args)
        status = _STATUS[code]
        n_imp = stop.shape[0]
        impacts = Impacts._of(imp, stop)
        message, sticking = _outcome(status, rec, n_imp, n_rest, pb, REC_BYTES)
        return Trajectory._deferred({
            "t": rec[0], "s": rec[1], "v": rec[2], "a": rec[3], "impacts": impacts,
            "status": _LABEL[status], "message": message, "method": "stitch",
            "sticking": sticking,
            "counters": {"steps": steps, "rejected": 0, "rhs_evaluations": 0, "impacts": n_imp,
                         "records": rec.shape[1]},
            "_interp": LinearFlight(rec, prep.kind), "_pending": _Provenance(pb, method, created)})


def _stitch_kernel():
    """(``_stitching.run``, the modules whose numba cache it uses), imported at first use."""
    global _STITCH
    from . import _impact, _stitching

    _STITCH = _stitching.run, (_stitching, _impact)
    return _STITCH


class RungeKuttaBackend(KernelBackend):
    """DOPRI5 (order 5, quartic dense output) or DOP853 (order 8, dense output of order 7)."""

    def __init__(self, order: int):
        self.order = order
        self.name = "dop853" if order == 8 else "dopri5"
        self.m_dense = 7 if order == 8 else 4

    def kernel(self, model):
        return kernels(model, self.order).select()

    def setup(self, pb, prep):
        # the kernels only read iopt: one array per (order, step budget) and model
        iopt = prep.iopt.get((self.order, pb.max_steps))
        if iopt is None:
            iopt = prep.iopt[self.order, pb.max_steps] = np.array(
                [1 if prep.autonomous else 0, pb.max_steps, self.order], dtype=np.int64)
        tq = pb.rtol ** (0.125 if self.order == 8 else 0.2)  # step ~ tolerance^(1/(order+1))
        n_cap = int(min(1 << 22, (pb.t_end - pb.t0) / min(pb.h_max, 1.0, 2.0 * tq) + 64))
        h = min(pb.h_max, 0.5 * tq)  # first trial step
        return prep.par, iopt, n_cap, h


def stitch_kind(model: ImpactOscillator):
    """(kind, f0, k, c) if the flights have a closed form handled by stitching, else None."""
    lin = model.numeric.linear
    if lin is None:
        return None
    f0, k, c = lin
    if k == 0.0 and c == 0.0:
        return L.KIND_CONSTANT, f0, k, c
    if k > 0.0 and c * c < 4.0 * k * (1.0 - 1e-12):
        return L.KIND_OSCILLATOR, f0, k, c
    return None


class Prepared:
    """What the kernels need of a model, in their types, computed once per (immutable) model."""

    __slots__ = ("stops", "stop_list", "par", "v_limit", "autonomous", "kind", "lin",
                 "iopt", "pos_scale", "stop_pos", "s_min", "s_max", "provenance", "kernels")

    def __init__(self, model: ImpactOscillator):
        num = model.numeric
        n = len(num.pos)
        #: (3, n) float64: stop positions, signs (+1: lower), restitution coefficients
        self.stops = np.array([num.pos, num.sign, num.R], dtype=float).reshape(3, n)
        self.stop_list = tuple(zip(num.pos, num.sign, num.R, strict=True))
        self.stop_pos = tuple(num.pos)
        self.par = np.array(num.p, dtype=float)
        self.v_limit = num.v_limit
        self.autonomous = num.autonomous
        self.kind = stitch_kind(model)
        self.lin = np.array(self.kind[1:]) if self.kind is not None else None
        self.pos_scale = max([abs(d) for d in num.pos] + [1e-3])
        # the admissible s: above every lower stop (sign +1), below every upper one
        self.s_min = max([d for d, g in zip(num.pos, num.sign, strict=True) if g > 0],
                         default=-math.inf)
        self.s_max = min([d for d, g in zip(num.pos, num.sign, strict=True) if g < 0],
                         default=math.inf)
        self.iopt: dict[tuple[int, int], np.ndarray] = {}  # integrator options (read only)
        self.provenance: dict[str, Provenance] = {}  # the model's part, by method
        self.kernels: dict = {}  # the kernels (``_tiers.Tier``) by order, at first use


# by id of a live model (a weak reference drops the entry with the model); not in the model's
# __dict__, which must stay picklable for sweep workers
_PREPARED: dict[int, Prepared] = {}


def prepared(model: ImpactOscillator) -> Prepared:
    """The :class:`Prepared` view of ``model``, computed once per instance."""
    prep = _PREPARED.get(id(model))
    if prep is None:
        prep = _PREPARED[id(model)] = Prepared(model)
        weakref.finalize(model, _PREPARED.pop, id(model), None)
    return prep


def kernels(model, order: int = 5):
    """The kernels of ``model`` for the method of ``order`` (5: DOPRI5, 8: DOP853): its
    ``_tiers.Tier`` (generic kernel first, its own later), memoised for the instance."""
    prep = prepared(model)
    tier = prep.kernels.get(order)
    if tier is None:
        from ._tiers import tier as tier_of

        tier = prep.kernels[order] = tier_of(model, order)
    return tier


def force(model, t, s, v=0.0):
    """F(t, s, v) of the model (the stitching kinds are linear: no compilation needed)."""
    lin = model.numeric.linear
    if lin is not None:
        return lin[0] - lin[1] * s - lin[2] * v
    prep = prepared(model)
    tier = next(iter(prep.kernels.values())) if prep.kernels else kernels(model)
    return float(call_repairing_cache(tier.rhs, tier.rhs_modules, t, s, v, prep.par))


def describe(status: Status, rec, impacts, model, pb: Problem, bytes_per_record: int):
    """Message and sticking intervals of a run that ended with ``status`` (``model`` is
    ``pb.model``; the interface of ``reference.simulate_scipy``)."""
    return _outcome(status, rec, len(impacts), np.count_nonzero(rec[4]), pb, bytes_per_record)


def _outcome(status: Status, rec, n_imp: int, resting: int, pb: Problem,
             bytes_per_record: int):
    """Message and sticking intervals of a run that ended with ``status``: records ``rec``
    (rows t, s, v, a, rest; ``resting`` of them at rest on a stop), ``n_imp`` impacts."""
    sticking = _rest_intervals(rec, pb.model) if resting else []
    t_end = pb.t_end
    if status is _DONE:
        msg = f"reached t_end = {t_end:g} with {n_imp} impacts"
        if sticking:
            msg += f"; rested on a stop during {len(sticking)} interval(s)"
        return msg, sticking
    t_last = rec[0, -1]
    if status == _MAX_IMPACTS:
        msg = f"stopped after max_impacts = {n_imp} impacts at t = {t_last:.6g}"
    elif status == _MAX_RECORDS:
        msg = (f"stopped after max_records = {pb.max_records} records at t = {t_last:.6g} of "
               f"t_end = {t_end:g} ({n_imp} impacts): raise max_records (about "
               f"{bytes_per_record} bytes each) or shorten t_end")
        if bytes_per_record > REC_BYTES:
            msg += f", or pass dense_output=False ({REC_BYTES} bytes per record)"
    elif status == _STICKING:
        t0s, _, k = sticking[-1]
        msg = (f"chatter accumulated at t = {t0s:.10g}: the mass rests on stop {k} "
               f"(s = {rec[1, -1]:g}) from then until t_end = {t_end:g}, the force pressing it "
               "against the stop")
    elif status == _SLIP_LIMIT:
        msg = (f"s' reached v_limit = {pb.model.numeric.v_limit:g} at t = {t_last:.10g}: the "
               f"friction law of model {pb.model.name!r} holds only for pure slip (s' < v_b); "
               "stick-slip is not modelled, so the simulation ends here")
    elif status == _MAX_STEPS:
        msg = f"step budget exhausted at t = {t_last:.6g}; raise max_steps or loosen rtol"
    elif status == _STEP_TOO_SMALL:
        msg = (f"step size underflow at t = {t_last:.10g}: the equation is too stiff or "
               "singular there")
    else:
        msg = f"non-finite state at t = {t_last:.10g}: the solution blows up"
    return msg, sticking


def _rest_intervals(rec, model) -> list[tuple[float, float, int]]:
    """(t_start, t_end, stop) of each run of resting records (rest flag = rec[4])."""
    t = rec[0]
    edges = np.flatnonzero(np.diff(np.concatenate([[0], (rec[4] > 0).astype(np.int8), [0]])))
    out = []
    pos = np.asarray(model.numeric.pos)
    for j, k in zip(edges[::2], edges[1::2] - 1, strict=True):
        end = t[k + 1] if k + 1 < t.shape[0] else t[k]
        out.append((float(t[j]), float(end), int(np.argmin(np.abs(pos - rec[1, j])))))
    return out


_STITCH = None  # (kernel, its modules), imported at first use
_STATUS = {int(s): s for s in Status}  # Status by code, without the enum's lookup
_LABEL = {s: s.label for s in Status}
# the members as module constants: a class attribute of an enum is a slow descriptor
_DONE, _STICKING, _SLIP_LIMIT = Status.DONE, Status.STICKING, Status.SLIP_LIMIT
_MAX_STEPS, _STEP_TOO_SMALL = Status.MAX_STEPS, Status.STEP_TOO_SMALL
_MAX_IMPACTS, _MAX_RECORDS = Status.MAX_IMPACTS, Status.MAX_RECORDS
_NO_DENSE = {m: np.empty((2 * m, 0)) for m in (4, 7)}  # no dense output kept
_ONE_RECORD = np.zeros(L.N_COUNTERS, dtype=np.int64)  # counters with the initial record
_ONE_RECORD[L.C_RECORDS] = 1  # (copied: faster than np.zeros and a write)
_NO_BOUND = 1 << 62  # max_impacts = None
_ZEROED = 4096  # records of a block small enough to be allocated zeroed



#: the backend of each method (stateless: one of each)
BACKENDS = {"stitch": StitchBackend(), "scipy": ScipyBackend(), "dopri5": RungeKuttaBackend(5),
            "dop853": RungeKuttaBackend(8)}

#: smallest admissible ``chatter_velocity`` relative to the scale of the motion: below it the
#: rebound speeds stop decaying at rounding noise and chatter is never summed
CHATTER_REL_MIN = 1e-9


def provenance(pb: Problem, method: str, created: str) -> Provenance:
    """``Provenance.of(model, method=method, options=...)`` of the run ``pb``, created at
    ``created``; the model's part (equation text, parameters, stops) built once per model and
    method: printing F costs ~0.5 ms."""
    memo = pb.prep.provenance
    base = memo.get(method)
    if base is None:
        base = memo[method] = Provenance.of(pb.model, method=method)
    options = {"rtol": pb.rtol, "atol": pb.atol, "method": method, "max_step": pb.h_max,
               "chatter_velocity": pb.chatter_v, "s0": pb.s0, "v0": pb.v0, "t0": pb.t0,
               "t_end": pb.t_end}
    return Provenance(base.model, base.equation, dict(base.parameters), list(base.stops),
                      base.version, method, None, options, created)


_CLOCK = [-1, ""]  # the last second formatted, and its text
_time = time.time


def _now() -> str:
    """The current UTC time to the second, ISO 8601."""
    return _iso(time.time())


def _iso(when: float) -> str:
    """The UTC time ``when`` (seconds since the epoch) to the second, ISO 8601 (formatted once
    per second)."""
    sec = int(when)
    if sec != _CLOCK[0]:
        _CLOCK[1] = datetime.datetime.fromtimestamp(sec, datetime.timezone.utc).isoformat()
        _CLOCK[0] = sec
    return _CLOCK[1]


def solve(model, s0, v0, t_end, t0, rtol, atol, method, max_step, chatter_velocity,
          max_impacts, max_steps, max_records, scipy_method, dense_output) -> Trajectory:
    """:func:`vibroimpact.simulate` (same arguments, positional): the request validated into
    a :class:`Problem` (a one-line :class:`SimulationError` on bad input), "auto" resolved,
    and solved by the backend of its method."""
    if not isinstance(model, ImpactOscillator):
        from ..catalog.multibody import MultibodyOscillator

        hint = ("; a model with coordinates (degrees of freedom) is simulated by "
                "vibroimpact.simulate_multibody" if isinstance(model, MultibodyOscillator)
                else "")
        raise SimulationError(f"model must be an ImpactOscillator (see vibroimpact.model), "
                              f"got {type(model).__name__}{hint}")
    if method not in METHODS:
        raise SimulationError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    # the checks of check_range, inline for the usual finite floats in range (x - x == 0.0:
    # finite); anything else goes through check_range for its one-line message
    if not (type(s0) is float and s0 - s0 == 0.0):
        s0 = _real("s0", s0)
    if not (type(v0) is float and v0 - v0 == 0.0):
        v0 = _real("v0", v0)
    if not (type(t0) is float and t0 - t0 == 0.0):
        t0 = _real("t0", t0)
    if not (type(t_end) is float and t_end - t_end == 0.0):
        t_end = _real("t_end", t_end)
    if t_end <= t0:
        raise SimulationError(f"t_end = {t_end:g} must be greater than t0 = {t0:g}")
    if not (type(rtol) is float and 1e-14 <= rtol <= 1e-2):
        rtol = check_range("rtol", rtol, 1e-14, 1e-2, error=SimulationError)
    if atol is None:
        atol = rtol
    elif not (type(atol) is float and 0.0 < atol <= 1.0):
        atol = check_range("atol", atol, 0.0, 1.0, low_open=True, error=SimulationError)
    h_max = math.inf if max_step is None else check_range("max_step", max_step, 0.0, None,
                                                          low_open=True, error=SimulationError)
    prep = _PREPARED.get(id(model)) or prepared(model)
    if not prep.s_min <= s0 <= prep.s_max:  # beyond a stop: the model's message
        try:
            model.check_state(s0, v0)
        except VibroImpactError as exc:
            raise SimulationError(str(exc)) from None
    if v0 >= prep.v_limit:
        raise SimulationError(f"v0 = {v0:g} must be below v_limit = {prep.v_limit:g} (the "
                              "model's law holds only while s' < v_limit)")
    if chatter_velocity is None:
        chatter_v = 1e-6 * max(abs(s0), abs(v0), prep.pos_scale)
        if chatter_v < 10.0 * atol:
            chatter_v = 10.0 * atol
    else:
        chatter_v = check_range("chatter_velocity", chatter_velocity,
                                CHATTER_REL_MIN * max(abs(s0), abs(v0), prep.pos_scale), None,
                                error=SimulationError)
    if max_impacts is not None and not (type(max_impacts) is int and max_impacts >= 1):
        max_impacts = _count("max_impacts", max_impacts, 1)
    if not (type(max_steps) is int and max_steps >= 1):
        max_steps = _count("max_steps", max_steps, 1)
    if not (type(max_records) is int and max_records >= 16):
        max_records = _count("max_records", max_records, 16)
    if method == "auto":
        method = "stitch" if prep.kind is not None else ("dop853" if rtol < 1e-8 else "dopri5")
    elif method == "stitch" and prep.kind is None:
        raise SimulationError(f"method 'stitch' needs flights linear in (s, v) with constant "
                              f"coefficients (damped oscillator or free mass); model "
                              f"{model.name!r} has F = {model.F}; use method='dopri5'")
    # tuple.__new__: the named tuple's own __new__ is a Python function
    return BACKENDS[method].solve(
        _new_tuple(Problem, (model, s0, v0, t0, t_end, rtol, atol, h_max, chatter_v, max_impacts,
                             max_steps, max_records, bool(dense_output), scipy_method, prep)),
        method)


_new_tuple = tuple.__new__


def _real(name: str, x) -> float:
    """``check_range(name, x)``: ``float(x)`` if finite, else a one-line SimulationError."""
    return check_range(name, x, error=SimulationError)


def _count(name: str, value, low: int) -> int:
    """``int(value)`` if it is an integer >= low, else a one-line SimulationError."""
    try:
        n = int(value)
        ok = n == value
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok or n < low:
        raise SimulationError(f"{name} = {value!r} must be an integer >= {low}")
    return n
