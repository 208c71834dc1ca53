"""``simulate(model, s0, v0, t_end)``: the event-driven reference simulation.

A thin driver in the manner of scipy's ``OdeSolver``: the input is validated once into a
:class:`~vibroimpact.simulate._backends.Problem`, a backend is picked by ``method`` (exact
stitching, the compiled Runge-Kutta kernels, or scipy), and the backend builds the
:class:`Trajectory`.
"""

from __future__ import annotations

import datetime
import math
import time
from typing import TYPE_CHECKING

from ..errors import SimulationError, VibroImpactError, check_range
from .methods import METHODS

if TYPE_CHECKING:
    from ..model import ImpactOscillator
    from ..results import Provenance
    from .trajectory import Trajectory

# numpy, sympy (the model) and the kernels are imported at the first call, so that importing
# this module (and the package, and the command line's parser) loads none of them

#: default bound on the records of one run (t, s, v, a, rest and the dense coefficients: about
#: 100 bytes each with dopri5, 150 with dop853, so ~1.5 GB at most)
MAX_RECORDS = 10_000_000

#: smallest admissible ``chatter_velocity`` relative to the scale of the motion: below it the
#: rebound speeds stop decaying at rounding noise and chatter is never summed
CHATTER_REL_MIN = 1e-9


def simulate(model: ImpactOscillator, s0: float, v0: float, t_end: float, *, t0: float = 0.0,
             rtol: float = 1e-10, atol: float | None = None, method: str = "auto",
             max_step: float | None = None, chatter_velocity: float | None = None,
             max_impacts: int | None = None, max_steps: int = 100_000_000,
             max_records: int = MAX_RECORDS,
             scipy_method: str = "RK45", dense_output: bool = True) -> Trajectory:
    """Simulate ``s'' = F(s, s', t)`` with impacts ``s'+ = -R s'-`` from (s0, v0) to t_end.

    Parameters
    ----------
    model : ImpactOscillator
        E.g. ``vibroimpact.model("oscillator-stop", beta=0.01)``.
    s0, v0 : float
        Initial displacement and velocity; ``s0`` must respect every stop. Starting on a stop
        and moving into it is an impact at ``t0``.
    t_end : float
        Final time, > t0.
    rtol, atol : float
        Local error tolerances of the integrator (``atol`` defaults to ``rtol``); ignored by
        exact stitching except for the chatter threshold.
    method : {"auto", "stitch", "dopri5", "dop853", "scipy"}
        ``"stitch"``: exact closed-form flights (models linear between impacts, e.g.
        oscillator-stop, mass-clearance, friction-clearance with h2 = h3 = 0);
        ``"dopri5"``: compiled adaptive Dormand-Prince 5(4) with dense output and grazing-safe
        event location; ``"dop853"``: the same with Dormand-Prince 8(5,3) and its 7th-order
        dense output, for tight tolerances and long runs; ``"scipy"``: ``solve_ivp`` with
        terminal events (cross-checks only); ``"auto"``: stitch where possible, else dop853
        for rtol < 1e-8 and dopri5 otherwise.
    max_step : float, optional
        Largest integrator step (default: none). Independently, every step is kept below
        2 / (sqrt|dF/ds| + |dF/dv|), 2 rad of the local motion (less than the pi between
        velocity zeros), because the grazing detection assumes the velocity changes sign at
        most once per step.
    chatter_velocity : float, optional
        Rebound speed below which a chatter sequence (flights shrinking geometrically towards
        the stop, force pushing into it) is summed in closed form and the mass put at rest on
        the stop (default ``max(1e-6 * scale, 10 * atol)``, scale = the largest of |s0|, |v0|,
        the stop distances and 1e-3). It must be at least ``1e-9 * scale``: below that the
        rebound speeds stop decaying at rounding noise, and the chatter would be followed
        impact by impact (millions of them) to a wrong sticking time.
    max_impacts : int, optional
        Stop (status ``"max_impacts"``) after this many impacts.
    max_steps : int
        Step budget of the integrators (status ``"max_steps"`` when exhausted).
    max_records : int
        Bound on the records kept (step ends and both sides of every impact), hence on the
        memory (about 100 bytes per record with dopri5, 150 with dop853, 40 without dense
        output or with stitching): the run stops with status ``"max_records"`` when it is
        reached (default :data:`MAX_RECORDS` = 10^7). A horizon that needs more records is
        cut there, not allowed to exhaust the memory.
    dense_output : bool
        Keep the integrator's own interpolant of every step (order 4 for dopri5, 7 for dop853),
        so that ``traj(t)`` is as accurate as the steps; ``False`` saves memory on very long
        runs and interpolates by quintic Hermite on (s, s', s'') instead.

    Returns
    -------
    Trajectory
    """
    from ._backends import backend, prepared

    pb, method = _problem(model, s0, v0, t_end, t0=t0, rtol=rtol, atol=atol, method=method,
                          max_step=max_step, chatter_velocity=chatter_velocity,
                          max_impacts=max_impacts, max_steps=max_steps, max_records=max_records,
                          scipy_method=scipy_method, dense_output=dense_output)
    kind = prepared(model).kind
    if method == "auto":
        method = "stitch" if kind is not None else ("dop853" if rtol < 1e-8 else "dopri5")
    if method == "stitch" and kind is None:
        raise SimulationError(f"method 'stitch' needs flights linear in (s, v) with constant "
                              f"coefficients (damped oscillator or free mass); model "
                              f"{model.name!r} has F = {model.F}; use method='dopri5'")
    options = {"rtol": pb.rtol, "atol": pb.atol, "method": method, "max_step": pb.h_max,
               "chatter_velocity": pb.chatter_v}
    options.update(s0=pb.s0, v0=pb.v0, t0=pb.t0, t_end=pb.t_end)
    return backend(method, kind).solve(pb, _provenance(model, method, options))


def _provenance(model: ImpactOscillator, method: str, options: dict) -> Provenance:
    """``Provenance.of(model, method=method, options=options)``, the model's part (equation
    text, parameters, stops) built once per model and method: printing F costs ~0.5 ms."""
    from ..results import Provenance
    from ._backends import prepared

    memo = prepared(model).provenance
    base = memo.get(method)
    if base is None:
        base = memo[method] = Provenance.of(model, method=method)
    return Provenance(base.model, base.equation, dict(base.parameters), list(base.stops),
                      base.version, method, None, options, _now())


_CLOCK = [-1, ""]  # the last second formatted, and its text


def _now() -> str:
    """The current UTC time to the second, ISO 8601 (formatted once per second)."""
    sec = int(time.time())
    if sec != _CLOCK[0]:
        _CLOCK[1] = datetime.datetime.fromtimestamp(sec, datetime.timezone.utc).isoformat()
        _CLOCK[0] = sec
    return _CLOCK[1]


def _problem(model, s0, v0, t_end, *, t0, rtol, atol, method, max_step, chatter_velocity,
             max_impacts, max_steps, max_records, scipy_method, dense_output):
    """The validated :class:`Problem` (one-line :class:`SimulationError` on bad input)."""
    from ..model import ImpactOscillator
    from ._backends import Problem

    if not isinstance(model, ImpactOscillator):
        raise SimulationError(f"model must be an ImpactOscillator (see vibroimpact.model), "
                              f"got {type(model).__name__}")
    if method not in METHODS:
        raise SimulationError(f"method = {method!r} is not one of {', '.join(METHODS)}")
    s0 = check_range("s0", s0, error=SimulationError)
    v0 = check_range("v0", v0, error=SimulationError)
    t0 = check_range("t0", t0, error=SimulationError)
    t_end = check_range("t_end", t_end, error=SimulationError)
    if t_end <= t0:
        raise SimulationError(f"t_end = {t_end:g} must be greater than t0 = {t0:g}")
    rtol = check_range("rtol", rtol, 1e-14, 1e-2, error=SimulationError)
    atol = rtol if atol is None else check_range("atol", atol, 0.0, 1.0, low_open=True,
                                                 error=SimulationError)
    h_max = math.inf if max_step is None else check_range("max_step", max_step, 0.0, None,
                                                          low_open=True, error=SimulationError)
    try:
        model.check_state(s0, v0)
    except VibroImpactError as exc:
        raise SimulationError(str(exc)) from None
    num = model.numeric
    if v0 >= num.v_limit:
        raise SimulationError(f"v0 = {v0:g} must be below v_limit = {num.v_limit:g} (the "
                              "model's law holds only while s' < v_limit)")
    scale = max(abs(s0), abs(v0), *(abs(d) for d in num.pos), 1e-3)
    chatter_v = (max(1e-6 * scale, 10.0 * atol) if chatter_velocity is None
                 else check_range("chatter_velocity", chatter_velocity, CHATTER_REL_MIN * scale,
                                  None, error=SimulationError))
    max_impacts = None if max_impacts is None else _count("max_impacts", max_impacts, 1)
    max_steps = _count("max_steps", max_steps, 1)
    max_records = _count("max_records", max_records, 16)
    return Problem(model, s0, v0, t0, t_end, rtol, atol, h_max, chatter_v, max_impacts,
                   max_steps, max_records, bool(dense_output), scipy_method), method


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


__all__ = ["simulate", "MAX_RECORDS"]
