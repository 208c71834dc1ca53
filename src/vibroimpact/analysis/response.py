"""Frequency responses of resonantly forced impact oscillators: stationary solutions continued
in Omega.

Near a resonance ``Omega ~ n`` (found by averaging, :mod:`vibroimpact.analysis.resonance`) the
slow flow ``dA/dpsi = E_A(A, chi; Omega)``, ``dchi/dpsi = E_chi(A, chi; Omega)``
(:mod:`vibroimpact.analysis.forced_flow`; the clearance: :mod:`vibroimpact.analysis.
clearance_flow`) has stationary points whose stability comes from the eigenvalues of its
Jacobian (:func:`vibroimpact.analysis.stationary.stationary_points`).  :func:`frequency_response`
continues them in Omega (:mod:`vibroimpact.analysis.response_curves`): at first order along the
implicit closed form ``N(A, Omega) = 0`` (``sin^2 chi + cos^2 chi = 1`` eliminated), at order
N >= 2 in (Omega, A, chi); folds (saddle-nodes, det J = 0), the peak and the backbone
(the unforced frequency-amplitude relation) come with them.  Validation against exact
periodic orbits and simulated sweeps: :func:`vibroimpact.analysis.validation.validate_response`
(``exact=`` and ``simulate=`` call it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from .._json import jsonable
from ..errors import ResponseError
from ..model import ImpactOscillator, forcing_frequency
from ..results import Provenance, Result, frame
from ..transform.unfold import centre_clearance
from .clearance_flow import (
    ClearanceSlowFlow,
    ClearanceSlowFlowN,
    clearance_geometry,
    clearance_index,
)
from .forced_flow import ForcedSlowFlow, ForcedSlowFlowN
from .orbits import LinearForcedFlight
from .resonance import resonances_at
from .response_args import (
    MAX_INDEX,
    candidate_indices,
    check_int,
    check_options,
    check_order,
    count_arg,
    omega_grid,
)
from .response_curves import (
    H0,
    backbone,
    branches_of,
    peak_along,
    peak_implicit,
    trace_from_branches,
    trace_from_roots,
)
from .response_flags import (
    linear_data,
    nonimpacting,
    point_flags,
    preload_warnings,
    response_warnings,
)
from .validation import validate_response
from .validity import check_model, small_parameter_conditions

__all__ = ["FrequencyResponse", "frequency_response"]

_EMPTY_BACKBONE = {"omega": np.array([]), "A": np.array([]), "expr": ""}


@dataclass(frozen=True)
class FrequencyResponse(Result):
    """The averaged frequency response of a forced impact oscillator near ``Omega ~ n``.

    Attributes
    ----------
    n : int
        Resonance index: chi = n psi - Omega t, impacts every n pi / Omega (one stop).
    kind : str
        ``"one_stop"`` (van der Pol amplitude A of z = |s - d|) or ``"clearance"`` (energy
        amplitude a = sqrt(s^2 + s'^2), Omega ~ n omega(a)).
    resonant_indices : tuple of int
        The first-order resonances n found among the indices tried (one stop: those whose
        resonance can meet the range; clearance: n <= max_index).
    equations : tuple of str
        ``dA/dpsi = ...``, ``dchi/dpsi = ...`` (eps = 1).
    closed_form : str
        The implicit first-order response ``N(A, Omega) = 0``.
    omega_range, amplitude_range : (float, float)
        The Omega range and the amplitudes considered.
    branches : tuple of Branch
    folds : tuple of Fold
    peak : dict or None
        ``{"omega", "A", "interior"}`` of the largest amplitude.
    backbone : dict
        ``{"omega": array, "A": array, "expr": str}``: free-oscillation Omega(A) = n omega(A).
    nonimpacting : dict
        ``{"omega", "amplitude", "exists"}``: the linear motion that does not reach the stop.
    exact, simulated : tuple of dict
        The rows of :func:`~vibroimpact.analysis.validation.validate_response` when
        ``frequency_response`` was asked for them (``exact=``, ``simulate=``).
    warnings : tuple of str
        Every validity problem found (grazing, coexisting motions, sticking, non-resonance).
    order : int
        Averaging order of the branches.
    reference_branches : tuple of Branch
        At order >= 2: the first-order branches (drawn thin for comparison).
    status : str
        ``"ok"``, ``"non_resonant"`` or ``"no_branch"``.
    message : str
    provenance : Provenance
        Model, parameters (Omega is the varied one), method, order, options.
    slow_flow : object
        The numeric slow flow the branches come from (not serialised).
    """

    n: int
    kind: str
    resonant_indices: tuple
    equations: tuple
    closed_form: str
    omega_range: tuple
    amplitude_range: tuple
    branches: tuple
    folds: tuple
    peak: dict | None
    backbone: dict
    nonimpacting: dict
    exact: tuple = ()
    simulated: tuple = ()
    warnings: tuple = ()
    order: int = 1
    reference_branches: tuple = ()
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False)
    slow_flow: object = field(default=None, repr=False, compare=False)

    @property
    def model(self) -> str | None:
        """The model's name (``provenance.model``)."""
        return self.provenance.model

    @property
    def parameters(self) -> dict:
        """The parameter values (``provenance.parameters``)."""
        return self.provenance.parameters

    # ------------------------------------------------------------------ views
    def to_frame(self):
        """One row per curve point: branch, stable, omega, A, chi, eigenvalues, flags."""
        cols = ["branch", "curve", "stable", "omega", "A", "chi", "eig1_re", "eig1_im",
                "eig2_re", "eig2_im", "flags"]
        if not self.branches:
            return frame({c: [] for c in cols})
        import pandas as pd

        return pd.concat([b.to_frame() for b in self.branches], ignore_index=True)[cols]

    def exact_frame(self):
        """The rows against exact orbits as a DataFrame."""
        return frame(list(self.exact))

    def simulated_frame(self):
        """The simulated sweep points as a DataFrame."""
        return frame(list(self.simulated))

    def to_csv(self, path) -> None:
        """The curve points (:meth:`to_frame`) as CSV."""
        self.to_frame().to_csv(path, index=False)

    def to_dict(self) -> dict:
        d = {k: jsonable(getattr(self, k)) for k in
             ("n", "kind", "order", "resonant_indices", "equations", "closed_form",
              "omega_range", "amplitude_range", "peak", "backbone", "nonimpacting", "exact",
              "simulated", "warnings")}
        d["branches"] = [b.to_dict() for b in self.branches]
        d["folds"] = [f.to_dict() for f in self.folds]
        d["reference_branches"] = [b.to_dict() for b in self.reference_branches]
        return {**self._base_dict(), **d}

    def plot(self, ax=None, *, backbone: bool = True, legend: bool = True):
        """A against Omega: stable branches solid, unstable dashed, simulated points circles
        (filled: sweep up, open: sweep down), exact periodic orbits '+', folds triangles,
        the backbone dash-dotted and the non-impacting motion's range dotted."""
        if ax is None:
            import matplotlib.pyplot as plt

            _, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
        for b in self.reference_branches:
            ax.plot(b.omega, b.A, "-" if b.stable else "--", color="0.7", lw=0.9)
        if self.reference_branches:
            ax.plot([], [], "-", color="0.7", lw=0.9, label="first order (reference)")
        faded = False
        for b in self.branches:
            graz = np.array(["near-grazing" in f for f in b.flags], bool)
            ls, col = ("-" if b.stable else "--"), ("C0" if b.stable else "C3")
            ax.plot(b.omega, np.where(graz, np.nan, b.A), ls, color=col, lw=1.6)
            if graz.any():
                # keep the joining point so that the faded part continues the line
                g2 = graz | np.r_[graz[1:], False] | np.r_[False, graz[:-1]]
                ax.plot(b.omega, np.where(g2, b.A, np.nan), ls, color=col, lw=1.0, alpha=0.3)
                faded = True
        if faded:
            ax.plot([], [], "-", color="0.5", alpha=0.3, label="near-grazing (outside validity)")
        ordname = {1: "1st", 2: "2nd", 3: "3rd"}.get(self.order, f"order {self.order}")
        ax.plot([], [], "-", color="C0", label=f"stable (averaged, {ordname} order)")
        ax.plot([], [], "--", color="C3", label=f"unstable (averaged, {ordname} order)")
        if backbone and len(self.backbone.get("omega", ())):
            ax.plot(self.backbone["omega"], self.backbone["A"], "-.", color="0.5", lw=1,
                    label="backbone")
        for f in self.folds:
            ax.plot(f.omega, f.A, "v", color="k", ms=6)
        if self.folds:
            ax.plot([], [], "v", color="k", label="fold (saddle-node)")
        if self.exact:
            ex = [r for r in self.exact if r.get("A_exact") is not None
                  and np.isfinite(r["A_exact"])]
            st = [r for r in ex if r["stable_exact"]]
            un = [r for r in ex if not r["stable_exact"]]
            if st:
                ax.plot([r["omega"] for r in st], [r["A_exact"] for r in st], "+", color="k",
                        ms=7, label="exact orbit, stable")
            if un:
                ax.plot([r["omega"] for r in un], [r["A_exact"] for r in un], "x", color="C3",
                        ms=5, label="exact orbit, unstable")
        if self.simulated:
            for direction, fill in (("up", "full"), ("down", "none")):
                pts = [r for r in self.simulated if r["direction"] == direction
                       and (r["period1"] or not r["impacting"])]
                if pts:
                    ax.plot([r["omega"] for r in pts], [r["A"] for r in pts], "o",
                            mfc="C2" if fill == "full" else "none", mec="C2", ms=5,
                            label=f"simulated, sweep {direction}")
            other = [r for r in self.simulated if r["impacting"] and not r["period1"]]
            if other:
                ax.plot([r["omega"] for r in other], [r["A"] for r in other], "o", mfc="none",
                        mec="0.5", ms=4, label="simulated, impacting, not period-1")
        ni = self.nonimpacting
        if len(ni.get("omega", ())):
            om = np.asarray(ni["omega"])
            amp = np.where(np.asarray(ni["exists"]), np.asarray(ni["amplitude"]), np.nan)
            if np.any(np.isfinite(amp)):
                ax.plot(om, amp, ":", color="0.3", lw=1,
                        label="non-impacting motion (exists)")
        ax.set_xlabel(r"forcing frequency $\Omega$")
        clearance = self.kind == "clearance"
        ax.set_ylabel(r"amplitude $a=\sqrt{s^2+\dot s^2}$" if clearance
                      else r"amplitude $A$ of $z=|s-d|$")
        ax.set_xlim(*self.omega_range)
        tops = [float(np.max(b.A)) for b in self.branches]
        tops += [r["A"] for r in self.simulated if np.isfinite(r["A"])]
        ax.set_ylim(0, 1.25 * max(tops) if tops else None)
        pars = ", ".join(f"{k}={v:g}" for k, v in self.parameters.items() if k != "Omega")
        near = (f"{self.n}\\,\\omega(a)" if clearance and self.n != 1 else
                r"\omega(a)" if clearance else f"{self.n}")
        ax.set_title(f"{self.model}: response near $\\Omega\\approx{near}$  ({pars})",
                     fontsize=9)
        if legend:  # beside the axes: inside, it hides branch or simulated points
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      borderaxespad=0.0)
        return ax


def frequency_response(model: ImpactOscillator, omega=(1.8, 2.2), *, n: int | None = None,
                       A_range: tuple[float, float] | None = None, exact: int | bool = False,
                       simulate: int | bool = False, sim_time: float | None = None,
                       grazing_ratio: float = 0.25, detuning_tol: float = 0.15,
                       max_index: int | None = None, order: int = 1) -> FrequencyResponse:
    """Averaged frequency response ``A(Omega)`` of a forced impact oscillator with stops.

    Parameters
    ----------
    model : ImpactOscillator
        E.g. ``vibroimpact.model("forced-stop", beta=0.01, q=0.01, R=0.99, Delta=0.01)``;
        one stop or a clearance (its equilibrium at the centre or not), harmonic forcing
        ``cos(Omega t)``; the model's value of Omega is ignored.
    omega : (lo, hi) or array
        Forcing frequencies (the curve is traced continuously over [min, max]); at most
        :data:`~vibroimpact.analysis.response_args.MAX_FREQUENCIES`.
    n : int, optional
        Resonance index (Omega ~ n); default: the resonant index (found by averaging) nearest
        to the centre of the range.
    A_range : (float, float), optional
        Amplitudes considered (default: (|d|/10 or 1e-4, 10 * the largest root)).
    exact : int or bool
        Compare with exact period-1 orbits at this many frequencies (True: 25).
    simulate : int or bool
        Simulated sweeps up and down in Omega at this many frequencies (True: 25), each point
        continuing from the previous final state.
    sim_time : float, optional
        Simulated time per sweep point (default 60 / damping rate of the slow flow).
    grazing_ratio : float
        Flag points with ``|d - f0/k| / A`` above this ("near-grazing": the theory needs the
        stop distance small against A).
    detuning_tol : float
        Flag points with ``|Omega - n| / n`` above this ("non-resonant").
    max_index : int, optional
        Highest resonance index averaged, 1..12 (default 12).  Only the indices n whose
        resonance ``|Omega - n|/n <= detuning_tol`` can meet the range are averaged (the
        nearest resonant one to the centre is used); a range needing n > max_index gives a
        "non_resonant" result ("Omega range beyond the resonances computed").  For a clearance
        (odd n, Omega ~ n omega(a)) the default is 7.
    order : {1, 2, 3}
        Averaging order.  Order 1: implicit closed form + continuation; order N >= 2:
        E_1 + ... + E_N of the embedded (A, cos chi, sin chi) form, no closed form,
        stationary points continued in (Omega, A, chi) from the first-order ones.

    Returns
    -------
    FrequencyResponse
        With ``exact`` and ``simulated`` filled by
        :func:`~vibroimpact.analysis.validation.validate_response` when asked.
    """
    check_model(model)
    # an asymmetric clearance: the exact shift to its centre (amplitudes and impact speeds
    # do not change)
    model = centre_clearance(model)
    order = check_order(order, 3)
    W = omega_grid(omega)
    if n is not None:
        n = check_int("n", n, 1)
    kmax = MAX_INDEX if max_index is None else check_int("max_index", max_index, 1, MAX_INDEX)
    exact, simulate = count_arg("exact", exact), count_arg("simulate", simulate)
    A_range, sim_time, grazing_ratio, detuning_tol = check_options(A_range, sim_time,
                                                                   grazing_ratio, detuning_tol)
    P, fac = forcing_frequency(model)
    small = small_parameter_conditions(model)
    options = {"omega_range": [float(W[0]), float(W[-1])], "frequencies": len(W),
               "A_range": A_range, "grazing_ratio": grazing_ratio,
               "detuning_tol": detuning_tol, "max_index": kmax}
    if len(model.stops) == 2:
        out = _clearance_response(model, W, n=n, A_range=A_range, grazing_ratio=grazing_ratio,
                                  max_index=min(kmax, max_index or 7), options=options,
                                  order=order)
    else:
        out = _one_stop_response(model, W, P, fac, n=n, A_range=A_range,
                                 grazing_ratio=grazing_ratio, detuning_tol=detuning_tol,
                                 kmax=kmax, explicit_max=max_index is not None, order=order,
                                 options=options)
    if out.status == "ok" and (exact or simulate):
        v = validate_response(out, exact=exact, simulate=simulate, sim_time=sim_time)
        opts = {k: v.provenance.options[k] for k in ("sim_time_per_point",)
                if k in v.provenance.options}
        out = replace(out, exact=v.exact, simulated=v.simulated,
                      warnings=out.warnings + v.warnings,
                      provenance=out.provenance.replace(options=opts))
    if small:
        out = replace(out, warnings=tuple(small) + tuple(out.warnings))
    return out


def _provenance(model, method, order, options, n):
    return Provenance.of(model, method=method, order=order, options={**options, "n": n})


def _one_stop_response(model, W, P, fac, *, n, A_range, grazing_ratio, detuning_tol, kmax,
                       explicit_max, order, options):
    wlo, whi = float(W[0]), float(W[-1])
    if fac != 1:
        raise ResponseError(f"the forcing frequency of {model.name!r} is {fac}*{P}; "
                            "frequency_response varies the angular forcing frequency itself: "
                            f"declare it as a parameter (e.g. Omega = {fac}*{P}) and write the "
                            "forcing as cos(Omega*t)")
    centre = 0.5 * (wlo + whi)
    method = "first-order averaging, implicit closed form, pseudo-arclength"

    def empty(n, found, status, message):
        return _empty(n, "one_stop", found, (wlo, whi), status, message,
                      _provenance(model, method, 1, options, n))

    cand, beyond = candidate_indices(wlo, whi, detuning_tol, kmax)
    if n is not None:
        if n > kmax:
            raise ResponseError(f"n = {n} is beyond the resonances computed (n <= {kmax}, "
                                f"max_index at most {MAX_INDEX})")
        cand = [n]
    elif beyond and not cand:
        msg = (f"Omega range beyond the resonances computed (n <= {kmax}): [{wlo:g}, {whi:g}] "
               f"needs n > {kmax}" + ("" if explicit_max else
                                      f" (max_index is at most {MAX_INDEX})"))
        return empty(0, (), "non_resonant", msg)
    # average only the candidate indices; the nearest resonant one to the centre is used
    found = []
    for k in cand:
        if resonances_at(model, k):
            found.append(k)
            if n is None:
                break
    if n is None and not found:
        # nothing resonant in the window: name the nearest resonance outside it (cheap indices)
        near = range(1, min(kmax, 2 * math.ceil(whi) + 2) + 1)
        for k in sorted(set(near) - set(cand), key=lambda k: (abs(k - centre), k)):
            if resonances_at(model, k):
                found.append(k)
                break
    found = tuple(sorted(found))
    if n is None:
        if not found:
            return empty(0, found, "non_resonant",
                         f"no first-order resonance Omega ~ n near [{wlo:g}, {whi:g}] "
                         f"(n tried: {sorted(cand)}, |Omega - n|/n <= {detuning_tol:g}): the "
                         "averaged forcing vanishes; no forced impacting branch at first order")
        n = found[0]
    elif n not in found:
        return empty(n, found, "non_resonant",
                     f"Omega ~ {n} is not a first-order resonance of {model.name!r} "
                     "(the averaged forcing vanishes at this n)")
    if abs(centre - n) / n > detuning_tol:
        return empty(n, found, "non_resonant",
                     f"the range {wlo:g}..{whi:g} is far from the resonance Omega ~ {n} "
                     f"(|Omega - n|/n > {detuning_tol:g}); choose n nearer the range")
    flow = ForcedSlowFlow(model, n)
    fl_lin = linear_data(model)
    d_eff = abs(fl_lin["gap"])
    equations = (f"dA/dpsi = {flow.E[0]}", f"dchi/dpsi = {flow.E[1]}")

    # ------------------------------------------------------------- roots on the grid
    Wfine = np.linspace(wlo, whi, max(401, 4 * len(W)))
    lo0 = A_range[0] if A_range else max(1e-6, 0.02 * d_eff if d_eff > 0 else 1e-4)
    hi0 = A_range[1] if A_range else 1e3
    roots = [flow.roots(w, lo0, hi0) for w in Wfine]
    allr = np.concatenate([r for r in roots if len(r)] or [np.array([])])
    if allr.size == 0:
        out = empty(n, found, "no_branch",
                    f"no stationary impacting motion of the first-order slow flow for Omega in "
                    f"[{wlo:g}, {whi:g}] (the forcing is too weak for the damping or the range "
                    "misses the resonance); see backbone and nonimpacting")
        pre = preload_warnings(fl_lin)
        return replace(out, equations=equations, closed_form=f"{flow.closed_form} = 0",
                       nonimpacting=nonimpacting(model, W, fl_lin),
                       warnings=(*pre, *out.warnings),
                       message="; ".join([*pre, out.message]) if pre else out.message)
    amax = float(np.max(allr))
    alo = lo0
    ahi = A_range[1] if A_range else 3.0 * amax
    scale = (whi - wlo, amax)
    box = ((wlo, whi), (alo, ahi))
    flat = [(w, a) for w, rr in zip(Wfine, roots, strict=True) for a in rr]
    curves = trace_from_roots(flow, flat, box, scale)

    def flag_of(w, a):
        return point_flags(w, a, n, d_eff, grazing_ratio, detuning_tol, fl_lin)

    prov = _provenance(model, method, 1, options, n)
    branches, folds = branches_of(flow, curves, box, flag_of, prov)
    peak = peak_implicit(flow, curves, box)
    bb = backbone(flow, alo, max(ahi, amax), wlo, whi)
    closed_form = f"{flow.closed_form} = 0"
    reference = ()
    if order > 1:
        reference = tuple(branches)
        flow = ForcedSlowFlowN(model, n, order, flow)
        method = (f"order-{order} averaging, Newton from first order, pseudo-arclength in "
                  "(Omega, A, chi)")
        prov = _provenance(model, method, order, options, n)
        curves = trace_from_branches(flow, reference, box, scale)
        branches, folds = branches_of(flow, curves, box, flag_of, prov)
        peak = peak_along(curves)
        bb = backbone(flow, alo, ahi, wlo, whi, flow.backbone_text)
        equations = (f"dA/dpsi = {flow.E[0]}", f"dchi/dpsi = {flow.E[1]}")
        closed_form = f"(first order) {closed_form}"
    nonimp = nonimpacting(model, W, fl_lin)
    warnings = response_warnings(branches, nonimp, fl_lin, model, d_eff, grazing_ratio,
                                 detuning_tol, n)
    suffix = f" (order {order})" if order > 1 else ""
    return FrequencyResponse(
        n=n, kind="one_stop", resonant_indices=found, equations=equations,
        closed_form=closed_form, omega_range=(wlo, whi), amplitude_range=(alo, ahi),
        branches=tuple(branches), folds=tuple(folds), peak=peak, backbone=bb,
        nonimpacting=nonimp, warnings=tuple(warnings), order=order,
        reference_branches=reference, status="ok",
        message=f"{len(branches)} branch(es), {len(folds)} fold(s) near Omega ~ {n}{suffix}",
        provenance=prov, slow_flow=flow)


def _empty(n, kind, found, rng, status, message, prov):
    return FrequencyResponse(
        n=n, kind=kind, resonant_indices=found, equations=(), closed_form="", omega_range=rng,
        amplitude_range=(math.nan, math.nan), branches=(), folds=(), peak=None,
        backbone=dict(_EMPTY_BACKBONE),
        nonimpacting={"omega": np.array([]), "amplitude": np.array([]),
                      "exists": np.array([], bool)},
        warnings=(message,), status=status, message=message, provenance=prov)


def _clearance_response(model, W, *, n, A_range, grazing_ratio, max_index, options, order=1):
    """Response of a forced clearance oscillator: first order from the energy-angle slow form
    (:class:`ClearanceSlowFlow`), order N >= 2 from the chain's standard form in the resonance
    zone (:class:`ClearanceSlowFlowN`), continued from the first-order branches."""
    wlo, whi = float(W[0]), float(W[-1])
    method = "energy-angle slow form, quadrature averages, pseudo-arclength"
    try:
        geo = clearance_geometry(model)
    except ResponseError as e:      # the equilibrium on or beyond a stop: no such flight
        prov = _provenance(model, method, 1, options, n)
        return _empty(n or 1, "clearance", (), (wlo, whi), "not_applicable", str(e), prov)
    n, found, reason = clearance_index(model, n, int(max_index or 7))
    prov = _provenance(model, method, 1, options, n)
    if reason:
        return _empty(n, "clearance", found, (wlo, whi), "non_resonant", reason, prov)
    wmin = geo.omega_min(n)
    if order > 1 and whi <= wmin:
        return _empty(n, "clearance", found, (wlo, whi), "non_resonant",
                      f"Omega <= {whi:g} <= n = {n}: the order-{order} slow flow of the "
                      "clearance lives in the resonance zone Omega = n omega(a) > n"
                      if geo.symmetric else
                      f"Omega <= {whi:g} <= {wmin:.6g}: the order-{order} slow flow of the "
                      "clearance lives in the resonance zone Omega = n omega(a) of orbits "
                      "reaching both stops", prov)
    flow = ClearanceSlowFlow(model, n)
    D, amin = flow.Delta, flow.a_min
    lo = A_range[0] if A_range else amin * (1 + 1e-4)
    hi = A_range[1] if A_range else 50 * D
    Wfine = np.linspace(wlo, whi, max(201, 2 * len(W)))
    flow.set_grid(wlo, whi, lo, hi)
    roots = [flow.roots(w, lo, hi) for w in Wfine]
    flat = [(w, a) for w, rr in zip(Wfine, roots, strict=True) for a in rr]
    bb_a = np.geomspace(amin * (1 + 1e-4), hi, 600)
    bb_w = np.array([n * flow.omega(a) for a in bb_a])
    keep = (bb_w >= wlo) & (bb_w <= whi)
    bb = {"omega": bb_w[keep], "A": bb_a[keep], "expr": flow.backbone_text}
    fl0 = LinearForcedFlight.from_model(model)
    # the linear motion about the equilibrium must stay clear of the nearer stop
    nonimp = nonimpacting(model, W, {"flight": fl0, "d": geo.centre, "gap": min(geo.d1, geo.d2)})
    base = dict(n=n, kind="clearance", resonant_indices=found,
                equations=(("da/dphi = <v f>/(a omega(a)) - (1-R)(a^2-Delta^2)/(pi a)"
                            if geo.symmetric else "da/dphi = <v f>/(a omega(a)) - (1-R)"
                            "(2 a^2 - d1^2 - d2^2)/(2 pi a)"),
                           "dchi/dphi = n - Omega/omega(a) + (Omega/omega^2) <phi_a v f / a>",
                           ("omega(a) = pi/(2 asin(Delta/a)); averages by quadrature"
                            if geo.symmetric else "omega(a) = pi/(asin(d1/a) + asin(d2/a)), "
                            f"d1 = {geo.d1:g}, d2 = {geo.d2:g} (the stop distances from the "
                            "static equilibrium); averages by quadrature")),
                closed_form=flow.closed_form, omega_range=(wlo, whi), amplitude_range=(lo, hi),
                backbone=bb, nonimpacting=nonimp, provenance=prov, slow_flow=flow)
    if not flat:
        return FrequencyResponse(**base, branches=(), folds=(), peak=None, status="no_branch",
                                 message="no stationary impacting motion in the range",
                                 warnings=("no stationary impacting motion in the range",))
    amax = max(a for _, a in flat)
    scale = (whi - wlo, amax - amin)
    box = ((wlo, whi), (lo, hi))
    curves = trace_from_roots(flow, flat, box, scale)

    def flag_of(w, a):
        f = []
        if math.sqrt(max(a * a - amin * amin, 0.0)) / a < grazing_ratio:
            f.append("near-grazing")
        if nonimp["exists"][int(np.argmin(np.abs(W - w)))]:
            f.append("coexists-nonimpacting")
        return ",".join(f)

    branches, folds = branches_of(flow, curves, box, flag_of, prov, a_hi_open=True)
    peak = peak_implicit(flow, curves, box)
    reference = ()
    if order > 1:
        # the resonance zone Omega = n omega(a) needs Omega > n pi/(2 alpha_g) (> n when symmetric)
        box = ((max(wlo, geo.omega_min(n) * (1 + 1e-3)), whi), box[1])
        reference = tuple(branches)
        flow = ClearanceSlowFlowN(model, n, order, flow)
        prov = _provenance(model, f"order-{order} averaging of the resonance-zone standard form "
                           "(quadrature), Newton from first order, pseudo-arclength in "
                           "(Omega, a, chi)", order, options, n)
        curves = trace_from_branches(flow, reference, box, scale, h0=4 * H0)
        branches, folds = branches_of(flow, curves, box, flag_of, prov, a_hi_open=True)
        peak = peak_along(curves)
        base.update(slow_flow=flow, provenance=prov, order=order, reference_branches=reference,
                    equations=(f"dxi/dphi = {flow.E[0]}", f"dchi/dphi = {flow.E[1]}",
                               "a = Delta/sin(alpha_r + xi), alpha_r = n pi/(2 Omega)"
                               if geo.symmetric else "a = d1/sin(alpha_1), alpha_1 = alpha + "
                               "atan(k tan alpha), alpha = alpha_r + xi, alpha_r = n pi/(2 "
                               "Omega), k = (d1 - d2)/(d1 + d2)"),
                    closed_form=flow.closed_form)
    warnings = []
    graz = [b for b in branches if any("near-grazing" in f for f in b.flags)]
    if graz:
        warnings.append(f"near-grazing: parts of {len(graz)} branch(es) have impact speed "
                        f"sqrt(a^2 - d^2) < {grazing_ratio:g} a at the farther stop (a close to "
                        f"d = {amin:g}); "
                        "the averaged theory is not valid there and no exact orbit may exist")
    if np.any(nonimp["exists"]):
        om = nonimp["omega"][nonimp["exists"]]
        warnings.append(f"coexisting non-impacting motion (the linear forced response stays "
                        f"inside the clearance) for Omega in [{om.min():.4g}, {om.max():.4g}]")
    warnings.append("strongly nonlinear resonance: the first-order theory is valid in an O(eps) "
                    "band about the backbone Omega = n omega(a), where the branches lie"
                    if order == 1 else
                    f"strongly nonlinear resonance: the order-{order} flow is an expansion in "
                    "sqrt(eps) about the backbone (its stationary amplitudes converge as "
                    f"eps**{(order + 1) / 2:g})")
    suffix = f" (order {order})" if order > 1 else ""
    return FrequencyResponse(**base, branches=tuple(branches), folds=tuple(folds),
                             peak=peak, warnings=tuple(warnings), status="ok",
                             message=f"{len(branches)} branch(es), {len(folds)} fold(s) near "
                             f"Omega ~ {n} omega(a) (clearance){suffix}")
