"""Stationary solutions of a slow flow: amplitudes/energies, stability and frequency (Sec. 4.3-5.2).

``stationary(model | slow_flow, order=1 | 2)`` finds every stationary point of the slow flow
``dx1/dphi = eps E1(x1) + eps^2 E2(x1)`` (Eq. 60) on the valid domain:

* the components on which no E_k depends are *phases* (theta of the van der Pol form); the others
  (A, or the energy E of Sec. 4.4) are the *amplitudes*, and a stationary solution is a root of
  their E (the trivial A1 = 0 and the nontrivial A1_inf of Eq. 40; E~ of Sec. 4.4);
* stability: eigenvalues of the Jacobian d(E1 + eps E2)/dx1 of the amplitude part (Eq. 40's
  dA1dot/dA1 < 0);
* frequency, computed from the transformation, never transcribed: for the van der Pol form
  t = psi - theta, so over one period of psi, T = 2 pi (1 - sum_k eps^k E_k[theta]) and
  omega = 2 pi / T (the exact reading of Eq. 41-42 whose first-order Taylor form is
  1 + E1[theta]); for the energy form T = int_0^{2 pi} dt/dz dz = 2 int dz / sqrt(2(E - V))
  (Eq. 56-57), by quadrature;
* second order, both ways (Eq. 80-84): ``"perturbative"`` A11 + eps A12 with
  A12 = -E2(A11)/E1'(A11) (Eq. 84, the paper's), and ``"root"`` the root of E1 + eps E2 near A11.
  ``Stationary.x`` holds the one selected by ``second_order=`` (default perturbative).

A forced model (F depends on t) has the slow flow of its resonance Omega ~ n in (A, chi)
(:mod:`vibroimpact.analysis.forced_flow`, :mod:`vibroimpact.analysis.clearance_flow`): its
stationary points at the model's Omega (:func:`stationary_points`) are classified by the same
:func:`stability` of the Jacobian; :func:`vibroimpact.analysis.response.frequency_response` is
their continuation in Omega.

The amplitude that a simulation can measure is the one at the impacts, A(psi = j pi-) =
|s'-| (z = 0 there): :attr:`StationarySolution.impact_speed` is x1 at first order; at second
order, with x1 = A11 + eps A12 + O(eps^2), the O(eps^2)-consistent value
A11 + eps A12 + eps x2(A11, j pi-) (``observables="consistent"``, the default: the near-identity
term at the first-order amplitude) or x1 + eps x2(x1, j pi-) (``observables="at_amplitude"``); the
two differ at O(eps^2) (see docs/reproduction.md for which is nearer the simulation).

At second order the first-order roots are searched with the first-order slow flow (E1 is the
same function at both orders, and its quadrature is the cheaper one), and the root of
E1 + eps E2 is bracketed around the perturbative estimate (an expanding bracket, then Brent's
method), the grid scan being the fallback.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from .._json import jsonable
from ..errors import VibroImpactError
from ..model import forcing_frequency, t_sym
from ..results import Provenance, Result, frame
from ..transform.ballistic import is_ballistic
from ..transform.free_clearance import is_free_flight
from ..transform.unfold import centre_clearance
from .ballistic_flow import ballistic_stationary
from .clearance_flow import clearance_flows
from .forced_flow import ForcedSlowFlow, ForcedSlowFlowN
from .free_clearance_flow import free_clearance_flows
from .resonance import resonances_at
from .response_args import MAX_INDEX, candidate_indices, check_int, check_order
from .response_flags import linear_data, point_flags
from .roots import e1_screen, root_near, roots_1d
from .validity import small_parameter_conditions

__all__ = ["StationarySolution", "Stationary", "stationary", "stability", "stationary_points"]


def stability(J) -> tuple[np.ndarray, bool, float, float]:
    """``(eigenvalues, stable, det, trace)`` of the slow-flow Jacobian ``J`` at a stationary
    point: stable when every eigenvalue has a negative real part (Eq. 40's dA1dot/dA1 < 0 in
    one dimension).  The one stability test of every slow flow, autonomous or forced."""
    J = np.atleast_2d(np.asarray(J, dtype=float))
    eig = np.linalg.eigvals(J)
    return eig, bool(np.max(eig.real) < 0), float(np.linalg.det(J)), float(np.trace(J))


def stationary_points(flow, omega: float, lo: float, hi: float) -> list:
    """``[(A, chi, stable)]``: every stationary point of a forced slow flow at Omega = omega
    with lo < A < hi.

    ``flow`` gives the points, ``flow.points(omega, lo, hi) -> [(A, chi)]``, and the Jacobian
    ``flow.jacobian(A, chi, omega)`` = d(E_A, E_chi)/d(A, chi) (e.g.
    :class:`vibroimpact.analysis.forced_flow.ForcedSlowFlow`); the stability is
    :func:`stability` of that Jacobian.
    """
    return [(a, chi, stability(flow.jacobian(a, chi, omega))[1])
            for a, chi in flow.points(omega, lo, hi)]


@dataclass(frozen=True)
class StationarySolution(Result):
    """One stationary point of the slow flow.

    Attributes
    ----------
    kind : str
        ``"trivial"`` (A1 = 0) or ``"nontrivial"``.
    x : dict
        Amplitude-like components, name -> value (e.g. ``{"A": 0.60}`` or ``{"E": 2.1}``); for
        a forced model also the slow phase (``{"A": 0.16, "chi": 2.6}``).
    x_first : dict
        The first-order value (root of E1) the solution continues.
    x_root : dict or None
        Second order: the root of E1 + eps E2 (None at first order or if none is found).
    x_perturbative : dict or None
        Second order: A11 + eps A12 of Eq. (81), (84).
    eigenvalues : tuple of float
        Of the Jacobian of the amplitude part at x (per unit phi).
    stable : bool
    frequency : float
        Angular frequency omega of the motion (oscillation period in s is pi/omega for one
        impact per period of psi, Eq. 42; 2 pi/omega for the two-stop form, Eq. 57).
    impact_speed : float
        |s'-| at the impacts predicted for this solution (van der Pol: A(j pi-); energy:
        (2 Delta / pi) sqrt(2 (E - V(pi/2)))); at order 2 with the near-identity term x2 at
        the first-order amplitude (``observables="consistent"``) or at x
        (``observables="at_amplitude"``).  A clearance: at the upper stop.
    impact_speed_lower : float or None
        A clearance whose jumps alternate (a potential that differs at the two stops, e.g. a
        static force): |s'-| at the lower stop, ``impact_speed`` being the upper one's; None
        otherwise (the two are equal).
    valid : bool
    conditions : tuple of str
        Validity conditions that fail or are marginal.
    status : str
        ``"ok"``, ``"warning"`` (a condition is marginal) or ``"invalid"`` (outside the domain
        of the theory).
    message : str
        The conditions, or "ok".
    provenance : Provenance
        That of the :class:`Stationary` result it belongs to.
    """

    kind: str
    x: dict
    x_first: dict
    eigenvalues: tuple
    stable: bool
    frequency: float
    impact_speed: float
    valid: bool
    conditions: tuple = ()
    x_root: dict | None = None
    x_perturbative: dict | None = None
    impact_speed_lower: float | None = None
    status: str = "ok"
    message: str = "ok"
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(),
                **{k: jsonable(getattr(self, k)) for k in _SOLUTION_KEYS}}

    def to_frame(self):
        """One row: kind, the x components, eigenvalues, stability, frequency, impact speed."""
        return frame([_solution_row(self)])


_SOLUTION_KEYS = ("kind", "x", "x_first", "x_root", "x_perturbative", "eigenvalues", "stable",
                  "frequency", "impact_speed", "impact_speed_lower", "valid", "conditions")


def _solution_row(s: StationarySolution) -> dict:
    row = {"kind": s.kind, **s.x}
    row.update({f"eig{i + 1}": complex(e) if np.iscomplexobj(e) else float(e)
                for i, e in enumerate(s.eigenvalues)})
    row.update({"stable": s.stable, "frequency": s.frequency, "impact_speed": s.impact_speed})
    if s.impact_speed_lower is not None:
        row["impact_speed_lower"] = s.impact_speed_lower
    row["valid"] = s.valid
    return row


@dataclass(frozen=True)
class Stationary(Result):
    """All stationary solutions of a model's slow flow at one order.

    Attributes
    ----------
    order : int
    second_order : str
        ``"perturbative"`` or ``"root"`` (which value ``solutions[i].x`` holds at order 2).
    solutions : tuple of StationarySolution
    slow_flow : SlowFlow
        Not serialised.
    status : str
        ``"ok"``, ``"warning"`` (a validity condition is marginal) or ``"none"`` (no
        nontrivial solution on the domain).
    message : str
    provenance : Provenance
        Model (None for a bare slow flow), parameter values, method, order, options
        (``second_order``, ``domain``).
    """

    order: int
    second_order: str
    solutions: tuple
    slow_flow: object = field(repr=False, compare=False)
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False)

    @property
    def nontrivial(self) -> tuple:
        return tuple(s for s in self.solutions if s.kind == "nontrivial")

    def to_dict(self) -> dict:
        return {**self._base_dict(), "order": self.order, "second_order": self.second_order,
                "solutions": [s.to_dict() for s in self.solutions]}

    def to_frame(self):
        """One row per solution (:meth:`StationarySolution.to_frame`)."""
        return frame([_solution_row(s) for s in self.solutions])


def _check_order(order) -> None:
    if isinstance(order, bool) or order not in (1, 2):
        raise VibroImpactError(f"order must be 1 or 2, got {order!r}")


def _check_domain(domain) -> tuple[float, float]:
    """``(lo, hi)`` with 0 < lo < hi, both finite, or a clear error."""
    try:
        lo, hi = (float(x) for x in domain)
    except (TypeError, ValueError):
        raise VibroImpactError("domain must be a pair (low, high) of real amplitudes with "
                               f"0 < low < high, got {domain!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
        raise VibroImpactError(f"domain = ({lo:g}, {hi:g}) is not valid: it must be finite with "
                               "0 < low < high (amplitudes/energies are positive)")
    return lo, hi


def _trivial_note(model, lam: float) -> str:
    """What the trivial solution A1 = 0 of the van der Pol slow flow means for ``model``."""
    head = ("A1 = 0 is outside the domain of the averaging theorem (A >> |Delta| fails); it is "
            "the slow flow's trivial solution, ")
    head += ("stable in the slow flow (small motions die out)" if lam < 0 else
             "unstable in the slow flow (small motions grow: self-excitation towards the "
             "nontrivial solution)" if lam > 0 else "neutral in the slow flow")
    if model is None or len(model.stops) != 1:
        return head
    st = model.stops[0]
    d = model.stop_position(0)
    gap = st.sign * (0.0 - d)  # > 0: the equilibrium s = 0 is on the free side of the stop
    delta = model.values.get("Delta")
    dtext = f"Delta = {delta:g}" if delta is not None else f"stop at s = {d:g}"
    if gap > 0:
        rest = (f"; at rest ({dtext}) the mass sits at its equilibrium s = 0 without touching "
                f"the {st.side} stop at s = {d:g}")
    elif gap == 0:
        rest = (f"; at rest ({dtext}) the equilibrium s = 0 is on the {st.side} stop "
                "(grazing)")
    else:
        rest = (f"; at rest ({dtext}, pre-compressed) the equilibrium s = 0 lies beyond the "
                f"{st.side} stop, so the mass rests pressed on the stop at s = {d:g}")
    return head + rest


def stationary(model, order: int | None = None, *, second_order: str = "perturbative",
               observables: str = "consistent",
               domain: tuple[float, float] | None = None, params=None,
               transformation=None, n: int | None = None) -> Stationary:
    """Every stationary solution of the model's slow flow of ``order`` on the valid domain.

    Parameters
    ----------
    model : ImpactOscillator, SlowFlow or str
        A catalogue name or a TOML model file (:func:`vibroimpact.model_file.resolve_model`),
        a model with bound parameter values (the transformation and the averaging are derived
        from it), or a slow flow from :func:`vibroimpact.average` (then pass ``params``; the
        frequency assumes the van der Pol time t = phi - theta unless ``transformation`` is
        given, and the impact speed and validity need ``transformation``).
    order : {1, 2}, or {1, 2, 3} for a forced model
        Default 1 for a model, the slow flow's order for a slow flow.
    second_order : {"perturbative", "root"}
        How the second-order amplitude is formed (Eq. 81-84 or the root of E1 + eps E2).
    observables : {"consistent", "at_amplitude"}
        Second order: where the near-identity term x2 of the impact speed is evaluated, at the
        first-order amplitude A11 (the O(eps^2)-consistent expansion
        A11 + eps A12 + eps x2(A11, j pi-)) or at the second-order amplitude x
        (x + eps x2(x, j pi-)).
    domain : (low, high), optional
        Search interval of the amplitude (van der Pol: default (1e-3, 50); energy: (V(pi/2), the
        slip limit of Eq. 49).
    params : mapping, optional
        Parameter values by name. For a slow flow: the values of its parameters. For a model
        (or a catalogue name / model file): applied through ``model.with_params(**params)``,
        which validates names and ranges (an unknown name or a value out of range raises).
    transformation : Transformed, optional
        The transformation the slow flow came from (slow-flow input only).
    n : int, optional
        Forced models only: the resonance index (Omega ~ n; default: the first-order resonance
        nearest to the model's Omega).  The solutions are then the stationary points (A, chi)
        of the forced slow flow at the model's Omega (see :func:`stationary_points`), with
        ``frequency`` Omega / n (one impact every n pi / Omega) and ``impact_speed`` |s'-| at
        the order of the flow (with its near-identity part at order 2).

    Returns
    -------
    Stationary
        Every nontrivial solution's ``conditions`` (and the result's ``message``, status
        ``"warning"``) say when a declared small parameter (``Parameter.small``, 1 - R) exceeds
        0.2: the averaging theorem assumes them << 1.  A forced ballistic flight (a ball on a
        vibrating table) gives its period-n motions instead,
        :class:`~vibroimpact.analysis.ballistic_flow.BallisticStationary`
        (:func:`~vibroimpact.analysis.ballistic_flow.ballistic_stationary`, default n = 1).
    """
    from ..averaging import SlowFlow, average
    from ..catalog.multibody import MultibodyOscillator
    from ..model import ImpactOscillator
    from .predict import kind_of, transformed

    if isinstance(model, str):
        # a catalogue name or a TOML model file; params (if any) are its parameter values
        from ..model_file import resolve_model

        model = resolve_model(model, dict(params or {}))
        params = None
    if isinstance(model, SlowFlow):
        sl = model
        order = sl.order if order is None else order
        _check_order(order)
        if order > sl.order:
            raise VibroImpactError(f"the slow flow has order {sl.order} < {order}")
        tr = transformation
        values = dict(params or {})
        if tr is not None:
            values = {**{p.name: float(v) for p, v in
                         ((p, tr.model.values[p.name]) for p in tr.model.parameters)}, **values}
        missing = [s.name for s in sl.parameters if s.name not in values]
        if missing:
            raise VibroImpactError(f"stationary(slow_flow) needs params for {missing}")
        oscillator = tr.model if tr is not None else None
    elif isinstance(model, MultibodyOscillator):
        lim = (model.with_params(**dict(params)) if params else model).light_mass_limit()
        st = stationary(lim.model, order, domain=domain, n=n)
        return replace(st, status="warning" if lim.conditions and st.status == "ok"
                       else st.status, message=f"{lim.summary()}; {st.message}")
    elif isinstance(model, ImpactOscillator):
        order = 1 if order is None else order
        if model.F.has(t_sym):
            order = check_order(order, 3)   # the orders of a forced response
        else:
            _check_order(order)
        if transformation is not None:
            raise VibroImpactError("transformation is for a slow-flow input only; a model is "
                                   "transformed by stationary() itself")
        if params:
            # applied (and validated against the parameter ranges) through with_params
            model = model.with_params(**dict(params))
        if model.F.has(t_sym):
            # a forced model: the stationary points of its slow flow in (A, chi) at its Omega
            # (an asymmetric clearance shifted to its centre first: the same amplitudes)
            if is_ballistic(model):
                # a ballistic flight (a ball on a vibrating table): its period-n motions
                if domain is not None:
                    raise VibroImpactError("domain does not apply to a ballistic flight (its "
                                           "slow variable is the take-off speed near n T)")
                return ballistic_stationary(model, 1 if n is None else n, order)
            if domain is not None:
                domain = _check_domain(domain)
            return _forced(centre_clearance(model), order, n, domain)
        if n is not None:
            raise VibroImpactError(f"n (resonance index) applies to forced models only; "
                                   f"{model.name!r} is autonomous")
        tr = None
        values = dict(model.values)
        oscillator = model
    else:
        raise VibroImpactError(
            "model must be an ImpactOscillator (see vibroimpact.model), a SlowFlow (see "
            "vibroimpact.average) or a catalogue name / model file, got "
            f"{type(model).__name__}")
    if second_order not in ("perturbative", "root"):
        raise VibroImpactError("second_order must be 'perturbative' or 'root', "
                               f"got {second_order!r}")
    if observables not in ("consistent", "at_amplitude"):
        raise VibroImpactError("observables must be 'consistent' (x2 at the first-order "
                               "amplitude) or 'at_amplitude' (x2 at the second-order "
                               f"amplitude), got {observables!r}")
    if domain is not None:
        domain = _check_domain(domain)
    if not isinstance(model, SlowFlow):
        tr = transformed(model, order)
        sl = average(tr.standard_form, order)
    not_small = small_parameter_conditions(oscillator) if oscillator is not None else []
    params = {s.name: float(values[s.name]) for s in sl.parameters}
    pv = [params[s.name] for s in sl.parameters]
    xs = sl.x
    n = len(xs)
    if sl.numeric:
        # the E_k of a numeric (quadrature) flow are opaque functions of every x: a phase is a
        # variable on which no f_k, g_k of the standard form depends (then no E_k does)
        sf = sl.standard_form
        exprs = [e for k in range(1, order + 1) for e in (*sf.f_k(k), *sf.g_k(k))]
    else:
        exprs = [sl.E[k][j] for k in range(order) for j in range(n)]
    amp = [i for i in range(n) if any(sp.sympify(e).has(xs[i]) for e in exprs)]
    phase = [i for i in range(n) if i not in amp]
    if len(amp) != 1:
        raise VibroImpactError("stationary() handles one amplitude-like slow variable "
                               f"(found {len(amp)}: {[str(xs[i]) for i in amp]})")
    ia = amp[0]
    x_dummy = np.zeros(n)

    # compiled component functions (cached on the slow flow); the phase variables do not
    # enter (autonomous slow flow) and are set to 0 in the quadrature (numeric) functions
    syms = (xs[ia], *sl.parameters)
    no_phase = {xs[i]: 0 for i in phase}

    def comp(k, i):
        return sp.lambdify(syms, sl.E[k][i].xreplace(no_phase), "math")

    Ek, dEk, Eph = sl.memo(("stationary", ia, tuple(phase), order), lambda: (
        [comp(k, ia) for k in range(order)],
        None if sl.numeric else
        [sp.lambdify(syms, sp.diff(sl.E[k][ia], xs[ia]), "math") for k in range(order)],
        [[comp(k, i) for k in range(order)] for i in phase]))

    def E1(a):
        return Ek[0](a, *pv)

    def Etot(a):
        return sum(f(a, *pv) for f in Ek)

    if dEk is not None:
        def dE(a, upto):
            return sum(dEk[k](a, *pv) for k in range(upto))
    else:  # quadrature: central difference (E_k are smooth in x, accurate to ~1e-13)
        def dE(a, upto, h=1e-5):
            def tot(y):
                return sum(Ek[k](y, *pv) for k in range(upto))
            return (tot(a * (1 + h)) - tot(a * (1 - h))) / (2 * a * h)

    kind = kind_of(tr) if tr is not None else ("vdp" if phase else "none")
    if kind in ("vdp", "speed", "none"):
        lo, hi = domain or (1e-3, 50.0)
    else:
        vmax = float(tr.details["V_stop"].xreplace(
            {p.symbol: float(values[p.name]) for p in tr.model.parameters}))
        top = 1000 * max(vmax, 1.0)
        if "v_b" in values and "Delta" in values:
            # slip limit s' < v_b, Eq. (49)
            top = vmax * (1 + (values["v_b"] / values["Delta"]) ** 2)
        lo, hi = domain or (vmax * (1 + 1e-9), top)
    phi_imp = float(sl.standard_form.jump_phase) + np.pi - 1e-9  # just before an impact

    def impact_speed(xs1, a11, phi_imp=phi_imp):
        if tr is None:
            return math.nan
        xx = xs1.reshape(n, 1)
        if order == 2 and sl.u:
            if observables == "consistent":
                # A11 + eps A12 + eps x2(A11): x2 at the first-order amplitude, the rest of
                # x1 - A11 (= eps A12 + O(eps^2)) added outside the near-identity term
                base = xx.copy()
                base[ia, 0] = a11
                xx = sl.to_x(base, np.array([phi_imp]), params=params)
                xx[ia, 0] += xs1[ia] - a11
            else:
                xx = sl.to_x(xx, np.array([phi_imp]), params=params)
        _, _, v = tr.to_original(xx, np.array([phi_imp]))
        return abs(float(np.ravel(v)[0]))

    sols = []
    E1_first, sl1, pv1 = E1, sl, pv
    if order == 2 and not isinstance(model, SlowFlow):
        # E1 is the same function at both orders: its roots are searched with the first-order
        # slow flow (cached), whose E1 is a cheaper quadrature than the order-2 flow's (which
        # also carries E2)
        sl1 = average(transformed(model, 1).standard_form, 1)
        zero = {sl1.x[i]: 0 for i in phase}
        f1 = sl1.memo(("stationary E1", ia, tuple(phase)), lambda: sp.lambdify(
            (sl1.x[ia], *sl1.parameters), sl1.E[0][ia].xreplace(zero), "math"))
        pv1 = [float(values[q.name]) for q in sl1.parameters]

        def E1_first(a, _f=f1):
            return _f(a, *pv1)
    probe = np.geomspace(lo, hi, 25)
    if all(abs(E1_first(a)) <= 1e-14 * max(1.0, a) for a in probe):
        raise VibroImpactError(
            "the first-order amplitude equation vanishes identically (E1 = 0: no dissipation "
            "and no energy input to first order, e.g. beta = 0 and R = 1), so every amplitude is "
            "stationary: there is no isolated stationary solution to report; give the model "
            "some damping or restitution loss")
    # a quadrature E1: the grid at once (exact signs)
    sc = sl1.memo(("E1 screen", ia, *phase), lambda: e1_screen(sl1, ia, phase)) \
        if sl1.numeric else None
    first_roots = roots_1d(E1_first, lo, hi, screen=sc and (lambda g: sc(g, pv1)))
    # the trivial solution A1 = 0 of the van der Pol form (E1(0) = 0 at first order)
    if kind == "vdp" and not sl.numeric:
        a0 = 1e-9
        if abs(E1(a0)) <= 10 * a0 * abs(dE(a0, 1)) + 1e-14:  # E1(A) -> 0 as A -> 0
            lam = float(dE(a0, 1))
            conds = (_trivial_note(oscillator, lam),)
            sols.append(StationarySolution(
                kind="trivial", x={str(xs[ia]): 0.0}, x_first={str(xs[ia]): 0.0},
                eigenvalues=(lam,), stable=stability([[lam]])[1], frequency=math.nan,
                impact_speed=0.0, valid=False, conditions=conds))
    name = str(xs[ia])
    for a11 in first_roots:
        x_first = {name: a11}
        x_root = x_pert = None
        a = a11
        if order == 2:
            d1 = dE(a11, 1)
            e2 = Ek[1](a11, *pv)
            # Eq. (84); a double root of E1 (d1 = 0) has no perturbative correction
            x_pert = {name: a11 - e2 / d1} if d1 != 0.0 else None
            # the root of E1 + eps E2 nearest A11 in [A11/2, 2 A11]: bracketed around the
            # perturbative estimate (O(eps^2) from it), the grid scan when no sign change is found
            w_lo, w_hi = max(lo, 0.5 * a11), min(hi, 2 * a11)
            x0 = x_pert[name] if x_pert is not None and w_lo < x_pert[name] < w_hi else a11
            r = root_near(Etot, x0, a11, w_lo, w_hi)
            rr = [r] if r is not None else roots_1d(Etot, w_lo, w_hi, n=200)
            if rr:
                x_root = {name: min(rr, key=lambda r: abs(r - a11))}
            if second_order == "perturbative" and x_pert is not None or x_root is None:
                a = x_pert[name] if x_pert is not None else a11
            else:
                a = x_root[name]
        lam = dE(a, order)
        x = x_dummy.copy()
        x[ia] = a
        # frequency: one period of phi (2 pi) in time
        if kind == "none":
            omega = math.nan
        elif kind == "vdp":
            rate_th = sum(Eph[0][k](a, *pv) for k in range(order))
            omega = 1.0 / (1.0 - rate_th)  # t = psi - theta: T = 2 pi (1 - dtheta1/dpsi)
        else:
            from scipy.integrate import quad

            def rate(z, _x=x):
                xx = _x.reshape(n, 1)
                if order == 2 and sl.u:
                    xx = sl.to_x(xx, np.array([z]), params=params)
                return float(np.atleast_1d(tr.rate(xx, np.array([z])))[0])

            z0 = float(tr.standard_form.jump_phase)
            T = quad(rate, z0, z0 + np.pi, limit=200)[0] \
                + quad(rate, z0 + np.pi, z0 + 2 * np.pi, limit=200)[0]
            omega = 2 * np.pi / T
        imp = impact_speed(x, a11)
        # alternating jumps: the other stop, just before the impact at jump_phase + 2 pi
        imp_lower = (impact_speed(x, a11, phi_imp + np.pi)
                     if sl.standard_form.alternating else None)
        conds = list(tr.validity(x.reshape(n, 1))) if tr is not None else []
        conds += not_small  # a warning: the solution exists, its error bound does not hold
        valid = not any("fails" in c or "no impacts" in c for c in conds)
        sols.append(StationarySolution(
            kind="nontrivial", x={name: float(a)}, x_first=x_first, eigenvalues=(float(lam),),
            stable=stability([[lam]])[1], frequency=float(omega), impact_speed=float(imp),
            valid=valid, conditions=tuple(conds), x_root=x_root, x_perturbative=x_pert,
            impact_speed_lower=imp_lower))
    msgs = [c for s in sols for c in s.conditions if s.kind == "nontrivial"]
    status = "ok" if not msgs else "warning"
    if not any(s.kind == "nontrivial" for s in sols):
        status, msgs = "none", ["no nontrivial stationary solution on the domain "
                                f"[{lo:.3g}, {hi:.3g}]", *not_small]
    prov = Provenance.of(oscillator, method="averaging", order=order,
                         options={"second_order": second_order, "observables": observables,
                                  "domain": [lo, hi]},
                         parameters=dict(values))
    sols = [replace(s, provenance=prov, status=_solution_status(s),
                    message="; ".join(s.conditions) or "ok") for s in sols]
    return Stationary(order=order, second_order=second_order, solutions=tuple(sols),
                      slow_flow=sl, status=status,
                      message="; ".join(dict.fromkeys(msgs)) or "ok", provenance=prov)


def _solution_status(s: StationarySolution) -> str:
    if not s.valid:
        return "invalid"
    return "warning" if s.conditions else "ok"


_FLAG_TEXT = {
    "near-grazing": "near-grazing: the stop distance is not small against the amplitude (the "
                    "averaging needs |d| << A; the exact orbit may not exist)",
    "non-resonant": "non-resonant: |Omega - n|/n > 0.15, outside the O(eps) detuning",
    "coexists-nonimpacting": "a non-impacting forced motion coexists (the linear response "
                             "stays clear of the stop)",
}


def _forced(model, order, n, domain) -> Stationary:
    """Stationary solutions of a forced model's slow flow at the model's Omega: the points of
    :func:`stationary_points`, each classified by :func:`stability` (the same test as the
    autonomous solutions above)."""
    P, _ = forcing_frequency(model)
    W = float(model.values[P.name])
    conds = small_parameter_conditions(model)
    if len(model.stops) == 2:
        n = None if n is None else check_int("n", n, 1, MAX_INDEX)
        if is_free_flight(model):
            # a free mass in a (moving) clearance: A is the relative speed k z' of the flight
            first, flow, impact, flags = free_clearance_flows(model, n, order, W)
            lo, hi = domain or (0.0, math.inf)
        else:
            first, flow, impact, flags = clearance_flows(model, n, order, W)
            lo, hi = domain or (first.a_min * (1 + 1e-4), 50 * first.Delta)
        n = flow.n
    else:
        if n is None:
            cand, _ = candidate_indices(W, W, 0.15, MAX_INDEX)
            n = next((k for k in cand if resonances_at(model, k)), None)
            if n is None:
                raise VibroImpactError(f"Omega = {W:g} of {model.name!r} is not near a first-order "
                                       f"resonance Omega ~ n (n <= {MAX_INDEX}, |Omega - n|/n <= "
                                       "0.15); give n= or set Omega near a resonance")
        n = check_int("n", n, 1, MAX_INDEX)
        if not resonances_at(model, n):
            raise VibroImpactError(f"Omega ~ {n} is not a first-order resonance of "
                                   f"{model.name!r} (the averaged forcing vanishes at this n)")
        first = ForcedSlowFlow(model, n)
        flow = first if order == 1 else ForcedSlowFlowN(model, n, order, first)
        lo, hi = domain or (1e-6, 1e3)
        lin = linear_data(model)

        def impact(a, chi):
            return flow.observables(a, chi, W)[0], None

        def flags(a):
            return point_flags(W, a, n, abs(lin["gap"]), 0.25, 0.15, lin)
    x_first = {(round(a, 6), round(chi, 6)): (a, chi) for a, chi in first.points(W, lo, hi)}
    sols = []
    for a, chi in flow.points(W, lo, hi):
        eig, stable, _, _ = stability(flow.jacobian(a, chi, W))
        a1 = min(x_first.values(), key=lambda p: abs(p[0] - a) + abs(math.remainder(
            p[1] - chi, 2 * math.pi))) if x_first else (a, chi)
        f = [x for x in flags(a).split(",") if x]
        notes = [_FLAG_TEXT[x] for x in f]
        speed, speed_lower = impact(a, chi)
        sols.append(StationarySolution(
            kind="nontrivial", x={"A": float(a), "chi": float(chi)},
            x_first={"A": float(a1[0]), "chi": float(a1[1])},
            eigenvalues=tuple(complex(e) if e.imag else float(e.real) for e in eig),
            stable=stable, frequency=W / n, impact_speed=speed, impact_speed_lower=speed_lower,
            valid="near-grazing" not in f, conditions=tuple(notes + conds)))
    prov = Provenance.of(model, method="averaging (forced slow flow)", order=order,
                         options={"n": n, "domain": [lo, hi]})
    sols = [replace(s, provenance=prov, status=_solution_status(s),
                    message="; ".join(s.conditions) or "ok") for s in sols]
    if sols:
        notes = list(dict.fromkeys(c for s in sols for c in s.conditions))
        status = "warning" if notes else "ok"
        message = "; ".join(notes) or f"{len(sols)} stationary point(s) near Omega ~ {n}"
    else:
        status = "none"
        message = "; ".join([f"no stationary impacting motion at Omega = {W:g} near Omega ~ {n} "
                             f"with A in [{lo:.3g}, {hi:.3g}]", *conds])
    return Stationary(order=order, second_order="perturbative", solutions=tuple(sols),
                      slow_flow=flow, status=status, message=message, provenance=prov)
