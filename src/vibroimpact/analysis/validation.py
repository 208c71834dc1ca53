"""Validation of a frequency response against exact periodic orbits and simulation.

On the same footing as :func:`vibroimpact.analysis.compare.compare` for the autonomous
predictions: :func:`validate_response` takes a :class:`~vibroimpact.analysis.response.
FrequencyResponse` and returns a :class:`ResponseValidation` with

* ``exact``: the averaged stationary points at each Omega paired with the exact period-1 orbits
  (:func:`vibroimpact.analysis.orbits.periodic_orbits`, :func:`~vibroimpact.analysis.orbits.
  clearance_orbits`; off the centre of a clearance, :func:`offcentre_orbits`) by an optimal
  assignment in ``|dA|/A + |dchi|/pi``; unpaired points on either side get a row of their own;
* ``simulated``: a :func:`simulated_frequency_sweep` up and down in Omega (each point continues
  from the previous final state), against the nearest stable prediction.

:func:`exact_errors` gives the exact rows for a model directly, at order 1 or 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import VibroImpactError
from ..forms import A_sym
from ..model import ImpactOscillator, forcing_frequency
from ..results import Provenance, Result, frame
from ..simulate import simulate as simulate_model
from .forced_flow import ForcedSlowFlow, ForcedSlowFlowN, wrap
from .orbits import clearance_orbits, periodic_orbits
from .response_args import MAX_INDEX, check_int, check_order, count_arg
from .response_flags import linear_data
from .shooting import ImpactOrbit, Shooting
from .stationary import stationary_points
from .validity import check_model

__all__ = ["ResponseValidation", "validate_response", "exact_errors", "match_orbits",
           "match_clearance", "offcentre_orbits", "match_offcentre", "pair_rows", "assign",
           "simulated_frequency_sweep"]


@dataclass(frozen=True)
class ResponseValidation(Result):
    """A frequency response against exact periodic orbits and simulated sweeps.

    Attributes
    ----------
    exact : tuple of dict
        One row per (prediction, exact orbit) pair or unpaired point: ``omega``, ``A_pred``,
        ``chi_pred``, ``stable_pred``, ``A_exact``, ``chi_exact``, ``stable_exact``,
        ``v_minus``, ``error_A``, ``error_phase``, ``note``.
    simulated : tuple of dict
        Sweep points: ``direction`` ("up"/"down"), ``omega``, measured ``A``, ``impacting``,
        ``period1``, ``A_pred_stable`` (nearest stable prediction), ``error_A``.
    warnings : tuple of str
        Why a part could not be computed.
    status : str
        ``"ok"``, or ``"unavailable"`` when neither part could be computed.
    message : str
        The largest relative amplitude errors.
    provenance : Provenance
        Of the response, with ``options`` ``exact``, ``simulate``, ``sim_time_per_point``.
    """

    exact: tuple = ()
    simulated: tuple = ()
    warnings: tuple = ()
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        from .._json import jsonable

        return {**self._base_dict(), "exact": jsonable(list(self.exact)),
                "simulated": jsonable(list(self.simulated)), "warnings": list(self.warnings)}

    def exact_frame(self):
        """The rows against exact orbits as a DataFrame."""
        return frame(list(self.exact))

    def simulated_frame(self):
        """The simulated sweep points as a DataFrame."""
        return frame(list(self.simulated))

    def to_frame(self):
        """Both tables in one, with a column ``source`` ("exact" or "simulated")."""
        rows = [{"source": "exact", **r} for r in self.exact]
        rows += [{"source": "simulated", **r} for r in self.simulated]
        return frame(rows)


def _max_rel(rows, key_ref):
    e = [r["error_A"] / r[key_ref] for r in rows
         if r.get("error_A") is not None and np.isfinite(r["error_A"]) and r[key_ref]]
    return max(e) if e else math.nan


def validate_response(response, *, exact: int | bool = 25, simulate: int | bool = False,
                      sim_time: float | None = None) -> ResponseValidation:
    """Validate a :class:`~vibroimpact.analysis.response.FrequencyResponse`.

    Parameters
    ----------
    response : FrequencyResponse
        With its slow flow (``response.slow_flow``), as :func:`frequency_response` returns it.
    exact : int or bool
        Pair with exact periodic orbits at this many frequencies across the range (True: 25).
    simulate : int or bool
        Simulated sweeps up and down at this many frequencies (True: 25).
    sim_time : float, optional
        Simulated time per sweep point (default 60 / the first-order decay rate).

    Returns
    -------
    ResponseValidation
    """
    flow = getattr(response, "slow_flow", None)
    if flow is None:
        raise VibroImpactError("validate_response needs a FrequencyResponse with its slow flow "
                               "(from vibroimpact.frequency_response, status 'ok'), got "
                               f"{type(response).__name__}")
    exact, simulate = count_arg("exact", exact), count_arg("simulate", simulate)
    model, n = flow.model, response.n
    wlo, whi = response.omega_range
    alo, ahi = response.amplitude_range
    clearance = response.kind == "clearance"
    rows, sim, warnings, options = [], [], [], {"exact": exact, "simulate": simulate}
    W = flow.Wsym.name
    if exact:
        Ws = np.linspace(wlo, whi, 25 if exact is True else int(exact))
        if clearance and flow.geometry.symmetric:
            for w in Ws:
                orbs = clearance_orbits(model.with_params(**{W: float(w)}), n)
                rows += match_clearance(float(w), stationary_points(flow, float(w), alo, ahi),
                                        orbs)
        elif clearance:
            geo = flow.geometry
            for w in Ws:
                pred = stationary_points(flow, float(w), alo, ahi)
                orbs = offcentre_orbits(model.with_params(**{W: float(w)}), n, pred)
                rows += match_offcentre(float(w), pred, orbs, geo.centre)
        else:
            try:
                periodic_orbits(model.with_params(**{W: float(Ws[0])}), n, samples=8)
            except VibroImpactError as exc:
                warnings.append(f"no exact periodic orbits: {exc}")
            else:
                for w in Ws:
                    pred = stationary_points(flow, w, alo, ahi)
                    orbs = periodic_orbits(model.with_params(**{W: float(w)}), n)
                    rows += match_orbits(float(w), pred, orbs, flow)
    if simulate:
        Ws = np.linspace(wlo, whi, 25 if simulate is True else int(simulate))
        centre = 0.0
        if clearance:
            geo = flow.geometry      # the lower stop at centre - d1
            a0 = response.peak["A"] if response.peak else 1.5 * flow.Delta
            rate = (1.0 - geo.R) / math.pi + geo.flight.c / 2
            s0, v0, lo, hi = (geo.centre - geo.d1, math.sqrt(max(a0 * a0 - geo.d1 ** 2, 1e-12)),
                              alo, ahi)
            centre = geo.centre
        else:
            lin = linear_data(model)
            rate = float(flow.rate_expr.xreplace({A_sym: 1}))  # first-order decay rate
            A0 = response.peak["A"] if response.peak else 1.0
            s0, v0, lo, hi = lin["d"], lin["g"] * A0, 1e-12, 1e9
        t_settle = sim_time or 60.0 / max(rate, 1e-6)
        sim = (simulated_frequency_sweep(model, Ws, s0=s0, v0=v0, t_settle=t_settle,
                                         direction="up", centre=centre)
               + simulated_frequency_sweep(model, Ws[::-1], s0=s0, v0=v0, t_settle=t_settle,
                                           direction="down", centre=centre))
        for r in sim:
            stab = [a for a, _, st in stationary_points(flow, r["omega"], lo, hi) if st]
            r["A_pred_stable"] = (min(stab, key=lambda a: abs(a - r["A"])) if stab
                                  else math.nan)
            r["error_A"] = (abs(r["A"] - r["A_pred_stable"]) if r["impacting"] and stab
                            else math.nan)
        options["sim_time_per_point"] = t_settle
    parts = []
    if rows:
        parts.append(f"exact orbits: largest |dA|/A = {_max_rel(rows, 'A_exact'):.3g}")
    if sim:
        parts.append(f"simulation: largest |dA|/A = {_max_rel(sim, 'A_pred_stable'):.3g}")
    status = "ok" if rows or sim or not (exact or simulate) else "unavailable"
    message = "; ".join(parts) or "; ".join(warnings) or "nothing compared"
    prov = response.provenance.replace(options=options)
    return ResponseValidation(exact=tuple(rows), simulated=tuple(sim), warnings=tuple(warnings),
                              status=status, message=message, provenance=prov)


def exact_errors(model: ImpactOscillator, omegas, *, n: int = 2, order: int = 1) -> list[dict]:
    """Averaged stationary points of order 1, 2 or 3 against exact period-1 orbits, per Omega.

    One row per predicted or exact point: ``A_pred``, ``A_exact`` (psi-mean), ``chi_pred``,
    ``chi_exact``, ``error_A``, ``error_phase``, ``stable_pred``, ``stable_exact``, ``note``;
    and the observables ``impact_speed_*``, ``peak_*`` (:func:`match_orbits`).
    """
    check_model(model)
    n = check_int("n", n, 1, MAX_INDEX)
    order = check_order(order, 3)
    first = ForcedSlowFlow(model, n)
    flow = first if order == 1 else ForcedSlowFlowN(model, n, order, first)
    W = first.Wsym.name
    rows = []
    for w in np.atleast_1d(np.asarray(omegas, float)):
        orbs = periodic_orbits(model.with_params(**{W: float(w)}), n)
        rows += match_orbits(float(w), stationary_points(flow, float(w), 1e-9, 1e9), orbs, flow)
    return rows


def assign(cost, limit):
    """Optimal pairing (rows: predictions, columns: exact orbits), pairs with cost < limit."""
    from scipy.optimize import linear_sum_assignment  # scipy.optimize: slow to import

    if cost.size == 0:
        return {}
    r, c = linear_sum_assignment(cost)
    return {int(i): int(j) for i, j in zip(r, c, strict=True) if cost[i, j] < limit}


def pair_rows(w, pred, orbs, exact_of):
    """Rows pairing predicted stationary points ``(A, chi, stable)`` with exact orbits.

    ``exact_of(o) -> (A_exact, chi_exact, v)`` reads an orbit; the pairing is optimal in
    ``|dA|/A + |dchi|/pi`` (pairs with cost < 0.5), unpaired points on either side get a row.
    """
    ex = [exact_of(o) for o in orbs]
    cost = np.array([[abs(e[0] - a) / max(a, 1e-12) + abs(wrap(e[1] - chi)) / math.pi
                      for e in ex] for a, chi, _ in pred]).reshape(len(pred), len(orbs))
    pairs = assign(cost, 0.5)
    rows, used = [], set()
    for i, (a, chi, st) in enumerate(pred):
        bj = pairs.get(i)
        row = {"omega": w, "A_pred": float(a), "chi_pred": float(wrap(chi)), "stable_pred": st}
        if bj is None:
            row.update({"A_exact": math.nan, "chi_exact": math.nan, "stable_exact": None,
                        "error_A": math.nan, "error_phase": math.nan,
                        "note": "no exact period-1 orbit"})
        else:
            used.add(bj)
            (A_e, chi_e, v), o = ex[bj], orbs[bj]
            row.update({"A_exact": A_e, "chi_exact": chi_e, "stable_exact": o.stable,
                        "v_minus": v, "error_A": abs(A_e - a),
                        "error_phase": abs(wrap(chi_e - chi)),
                        "note": "" if o.stable == st else "stability differs"})
        rows.append(row)
    for j, o in enumerate(orbs):
        if j not in used:
            A_e, chi_e, v = ex[j]
            rows.append({"omega": w, "A_pred": math.nan, "chi_pred": math.nan,
                         "stable_pred": None, "A_exact": A_e, "chi_exact": chi_e,
                         "stable_exact": o.stable, "v_minus": v, "error_A": math.nan,
                         "error_phase": math.nan, "note": "exact orbit without prediction"})
    return rows


def match_orbits(w, pred, orbs, flow=None):
    """Rows pairing predictions ``(A, chi, stable)`` at Omega = w with the exact one-stop orbits
    (:class:`~vibroimpact.analysis.orbits.PeriodicOrbit`): chi, A of an exact orbit are its
    psi-means.

    With the slow ``flow`` the rows also hold the observables a measurement sees, at the order
    of the flow (``flow.observables``: with the near-identity part): ``impact_speed_pred``
    against the exact |v-| (``impact_speed_exact``) and ``peak_pred`` against the exact largest
    distance from the stop (``peak_exact``, :attr:`PeriodicOrbit.s_max`), with their
    ``impact_speed_error`` and ``peak_error``.
    """
    rows = pair_rows(w, pred, orbs, lambda o: (o.A_psi, o.chi_psi, o.v_minus))
    if flow is None:
        return rows
    by_A = {o.A_psi: o for o in orbs}
    for r in rows:
        o = by_A.get(r["A_exact"])
        vp = pk = math.nan
        if np.isfinite(r["A_pred"]):
            vp, pk = flow.observables(r["A_pred"], r["chi_pred"], w)
        ve, pe = (abs(o.v_minus), o.s_max) if o is not None else (math.nan, math.nan)
        r.update({"impact_speed_pred": vp, "impact_speed_exact": ve,
                  "impact_speed_error": abs(vp - ve), "peak_pred": pk, "peak_exact": pe,
                  "peak_error": abs(pk - pe)})
    return rows


def match_clearance(w, pred, orbs):
    """Pair predictions with exact symmetric clearance orbits
    (:class:`~vibroimpact.analysis.orbits.ClearanceOrbit`); chi is compared at the lower
    impact."""
    return pair_rows(w, pred, orbs,
                     lambda o: (o.amplitude, float(wrap(-o.phase)), o.v_plus))


def offcentre_orbits(model: ImpactOscillator, n: int, pred) -> list[ImpactOrbit]:
    """Exact orbits of an off-centre forced clearance with one impact at each stop per n
    forcing periods, one shot from each predicted stationary point ``(a, chi, stable)``.

    Multiple shooting on the closed-form flights (:class:`~vibroimpact.analysis.shooting.
    Shooting`), started from the unperturbed flight of amplitude a about the static equilibrium:
    the lower impact at ``Omega t = -chi`` (phi = 0), the upper one half the period later, the
    rebound speeds ``R sqrt(a^2 - d_i^2)``. The converged, admissible orbits, each once (two
    predictions may lead to one orbit; an orbit no prediction is near is not sought).
    """
    from .clearance_flow import clearance_geometry

    geo = clearance_geometry(model)
    lo = next(i for i, st in enumerate(model.stops) if st.side == "lower")
    hi = 1 - lo
    W = geo.flight.W
    T = n * 2 * math.pi / W
    sh = Shooting(model, [lo, hi], n)
    prov = Provenance.of(model, method="shooting", options={"n": n, "impacts": 2})
    out: list[ImpactOrbit] = []
    for a, chi, _ in pred:
        if a <= geo.a_min:
            continue
        y0 = np.array([(-chi / W) % T, geo.R * math.sqrt(a * a - geo.d1 ** 2),
                       geo.R * math.sqrt(a * a - geo.d2 ** 2), T / 2, T / 2])
        y, ok = sh.solve(y0, maxit=40)
        o = sh.orbit(y, ok, prov)
        if o.status != "ok":
            continue
        if not any(abs(o.t[0] - p.t[0]) < 1e-8 * T and abs(o.v_plus[0] - p.v_plus[0])
                   < 1e-8 * (1 + abs(p.v_plus[0])) for p in out):
            out.append(o)
    return out


def match_offcentre(w, pred, orbs, centre: float):
    """Pair predictions with the exact orbits of :func:`offcentre_orbits`: ``A`` of an orbit is
    the time mean of ``sqrt((s - centre)^2 + s'^2)`` over its period (the a of the averaged
    theory, as for :func:`match_clearance`), chi is compared at the lower impact, and ``v`` is
    the impact speed there."""
    def exact_of(o):
        t, s, v = o.path(800)
        h = np.hypot(s - centre, v)
        amp = float(np.sum(0.5 * (h[1:] + h[:-1]) * np.diff(t)) / (t[-1] - t[0]))
        return amp, float(wrap(-w * o.t[0])), float(abs(o.v_minus[0]))

    return pair_rows(w, pred, orbs, exact_of)


def simulated_frequency_sweep(model: ImpactOscillator, omegas, *, s0: float, v0: float,
                              t_settle: float, n_window: int = 8,
                              direction: str = "up", centre: float = 0.0) -> list[dict]:
    """Quasi-static simulated frequency sweep: each Omega continues from the previous final
    state, simulated for ``t_settle``.

    The forcing phase is kept continuous across a change of Omega (the new start time t0'
    satisfies Omega' t0' = Omega t_end).  Each point reports the time mean of
    ``sqrt((s - d)^2 + s'^2)`` over the last impact period (or forcing period when there is no
    impact), whether the motion impacts, and whether it is period-1 (equal impact velocities at
    each stop). ``d`` is the stop of a one-stop model, ``centre`` (the static equilibrium) for a
    clearance.
    """
    W = forcing_frequency(model)[0].name
    # amplitude about the stop (one stop, z = |s - d|) or about the equilibrium (clearance)
    d = model.stop_position(0) if len(model.stops) == 1 else centre
    rows = []
    t0, s, v = 0.0, float(s0), float(v0)
    phase = 0.0
    for w in omegas:
        w = float(w)
        m = model.with_params(**{W: w})
        t0 = phase / w
        tr = simulate_model(m, s, v, t0 + t_settle, t0=t0, rtol=1e-9)
        if tr.status not in ("done",):
            rows.append({"direction": direction, "omega": w, "A": math.nan, "impacting": None,
                         "period1": False, "status": tr.status, "message": tr.message})
            if not np.isfinite(tr.s[-1]):
                break
        te = float(tr.t[-1])
        s, v = float(tr.s[-1]), float(tr.v[-1])
        phase = (w * te) % (2 * math.pi)
        Tf = 2 * math.pi / w
        imp = tr.impacts.t[tr.impacts.t > te - n_window * Tf]
        impacting = len(imp) >= 2
        # the last period of the motion: one flight at a stop, or in a symmetric clearance
        # (whose two flights are mirror images); both flights off the centre
        back = 3 if centre != 0.0 and len(imp) >= 3 else 2
        if impacting:
            ta, tb = imp[-back], imp[-1]
            last = tr.impacts.t > te - n_window * Tf
            vm, at = np.abs(tr.impacts.v_minus[last]), tr.impacts.stop[last]
            period1 = all(bool(np.ptp(vm[at == k]) <= 1e-3 * np.max(vm))
                          for k in np.unique(at))
        else:
            ta, tb = te - Tf, te
            period1 = False
        tq = np.linspace(ta, tb, 801)[1:-1]
        sq, vq = tr(tq)
        rows.append({"direction": direction, "omega": w,
                     "A": float(np.mean(np.hypot(sq - d, vq))), "impacting": bool(impacting),
                     "period1": period1, "status": tr.status, "message": ""})
    return rows
