"""``simulate(model, s0, v0, t_end)``: the event-driven reference simulation.

A thin driver in the manner of scipy's ``OdeSolver``: ``_backends.solve`` validates the input
once into a ``Problem`` and picks a backend by ``method`` (exact stitching, the compiled
Runge-Kutta kernels, or scipy), which builds the :class:`Trajectory`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from ..model import ImpactOscillator
    from .trajectory import Trajectory

# numpy, sympy (the model) and the kernels are imported at the first call, so that importing
# this module (and the package, and the command line's parser) loads none of them

#: default bound on the records of one run (t, s, v, a, rest and the dense coefficients: about
#: 100 bytes each with dopri5, 150 with dop853, so ~1.5 GB at most)
MAX_RECORDS = 10_000_000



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
    return (_SOLVE or _import_solve())(model, s0, v0, t_end, t0, rtol, atol, method, max_step,
                                       chatter_velocity, max_impacts, max_steps, max_records,
                                       scipy_method, dense_output)


_SOLVE = None  # ._backends.solve, imported at the first call


def _import_solve():
    global _SOLVE
    from ._backends import solve

    _SOLVE = solve
    return solve


__all__ = ["simulate", "MAX_RECORDS"]
