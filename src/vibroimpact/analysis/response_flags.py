"""What the averaged forced response cannot see: the linear flight, the non-impacting motion,
validity flags per point and the warnings of a response.

The averaged theory needs the stop distance small against the amplitude (``near-grazing``
otherwise), Omega within O(eps) of the resonance (``non-resonant``), and says nothing about the
non-impacting forced motion that may coexist (``coexists-nonimpacting``) or about sticking on a
pre-loaded stop: these come from the closed-form linear flight
(:class:`vibroimpact.analysis.orbits.LinearForcedFlight`).
"""

from __future__ import annotations

import math

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..model import forcing_frequency, s_sym, t_sym, v_sym
from .orbits import LinearForcedFlight
from .validity import SMALL_THRESHOLD

__all__ = ["linear_data", "nonimpacting", "point_flags", "preload_warnings",
           "response_warnings"]


def linear_data(model):
    """Offset of the stop from the static equilibrium and the forcing amplitude.

    For flights that are not linear the data come from the linearization about the static
    equilibrium (``linearized`` True): the non-impacting motion is then an estimate."""
    st = model.stops[0]
    g = 1.0 if st.side == "lower" else -1.0
    d = model.stop_position(0)
    linearized = False
    try:
        fl = LinearForcedFlight.from_model(model)
    except TransformError:
        linearized = True
        vals = {p.symbol: model.values[p.name] for p in model.parameters}
        P, fac = forcing_frequency(model)
        F = sp.expand(model.F.xreplace(vals))
        trig = {a: 0 for a in F.atoms(sp.sin, sp.cos) if a.has(t_sym)}
        F0 = F.xreplace(trig).xreplace({v_sym: 0})
        try:
            s_eq = float(sp.nsolve(F0, s_sym, 0.0))
        except (ValueError, TypeError, ZeroDivisionError):
            s_eq = 0.0
        at = {s_sym: s_eq, v_sym: 0}
        k = float(-sp.diff(F.xreplace(trig), s_sym).xreplace(at))
        c = float(-sp.diff(F.xreplace(trig), v_sym).xreplace(at))
        W0 = float((fac * P).xreplace(vals))
        Ft = sp.expand(sp.expand_trig(F - F.xreplace(trig))).xreplace(at)
        qc = float(Ft.coeff(sp.cos(W0 * t_sym)))
        qs = float(Ft.coeff(sp.sin(W0 * t_sym)))
        fl = LinearForcedFlight(k, c, k * s_eq, qc, qs, W0)
    eq = fl.f0 / fl.k
    return {"flight": fl, "d": d, "g": g, "equilibrium": eq, "gap": g * (eq - d),
            "forcing": math.hypot(fl.qc, fl.qs), "k": fl.k, "linearized": linearized}


def nonimpacting(model, W, lin):
    """``{"omega", "amplitude", "s_amplitude", "exists"}``: the linear forced motion at each
    Omega, its mean distance from the stop (the A of the theory) and whether it stays clear."""
    fl0 = lin["flight"]
    amp, exists, meanA = [], [], []
    for w in W:
        fl = LinearForcedFlight(fl0.k, fl0.c, fl0.f0, fl0.qc, fl0.qs, float(w))
        a, b = fl.ab
        am = math.hypot(a, b)
        amp.append(am)
        exists.append(lin["gap"] - am > 0)
        t = np.linspace(0, 2 * math.pi / w, 256, endpoint=False)
        s, v, _ = fl.particular(t)
        meanA.append(float(np.mean(np.hypot(s - lin["d"], v))))
    return {"omega": np.asarray(W, float), "amplitude": np.asarray(meanA),
            "s_amplitude": np.asarray(amp), "exists": np.asarray(exists, bool)}


def point_flags(w, a, n, d_eff, grazing_ratio, detuning_tol, lin):
    """The validity flags of the response point (Omega = w, A = a), comma-separated."""
    f = []
    if a <= 0 or d_eff / a > grazing_ratio:
        f.append("near-grazing")
    if abs(w - n) / n > detuning_tol:
        f.append("non-resonant")
    fl0 = lin["flight"]
    a_, b_ = LinearForcedFlight(fl0.k, fl0.c, fl0.f0, fl0.qc, fl0.qs, float(w)).ab
    if lin["gap"] - math.hypot(a_, b_) > 0:
        f.append("coexists-nonimpacting")
    return ",".join(f)


def preload_warnings(lin) -> list[str]:
    """Sticking on a pre-loaded stop (it lies beyond the static equilibrium)."""
    if lin["gap"] >= 0:
        return []
    F_push = lin["g"] * (lin["k"] * (lin["equilibrium"] - lin["d"])) + lin["forcing"]
    if F_push <= 0:
        return ["sticking: the stop is pre-loaded (it lies beyond the static equilibrium) and "
                "the forcing amplitude does not exceed the pre-load, so a state at rest on the "
                "stop coexists; low-velocity impacting motions chatter and stick"]
    return ["pre-loaded stop: the mass presses on the stop between lift-offs; low-velocity "
            "impacts may chatter and stick for part of a period"]


def response_warnings(branches, nonimp, lin, model, d_eff, grazing_ratio, detuning_tol, n):
    """Every validity problem of a one-stop response, in words."""
    out = []
    graz = [b for b in branches if any("near-grazing" in f for f in b.flags)]
    if graz:
        amin = min(float(np.min(b.A)) for b in graz)
        out.append(f"near-grazing: parts of {len(graz)} branch(es) have |d|/A > {grazing_ratio:g}"
                   f" (down to A = {amin:.3g}, stop distance |d| = {d_eff:.3g}); the first-order "
                   "theory needs |d| << A there and the exact orbit may not exist (see flags)")
    if lin.get("linearized"):
        out.append("nonlinear flights: the non-impacting motion and the stop distance are "
                   "estimated from the linearization about the static equilibrium, and exact "
                   "periodic orbits (linear flights only) are not available")
    if np.any(nonimp["exists"]):
        om = nonimp["omega"][nonimp["exists"]]
        out.append(f"coexisting non-impacting motion (the linear forced response stays clear of "
                   f"the stop) for Omega in [{om.min():.4g}, {om.max():.4g}]: it is stable and "
                   "attracts part of the initial conditions; the unstable impacting branch "
                   "separates the basins")
    out += preload_warnings(lin)
    F = lin["forcing"]
    weak = [b for b in branches if F / max(float(np.min(b.A)), 1e-300) > SMALL_THRESHOLD]
    if weak:
        amin = min(float(np.min(b.A)) for b in weak)
        out.append(f"forcing not small against the amplitude: the van der Pol phase "
                   f"theta' = -h sin(psi)/A is O(eps) only if |h|/A <= (|d| + q)/A + 2 beta "
                   f"<< 1, but q/A > {SMALL_THRESHOLD:g} (A < {F / SMALL_THRESHOLD:.3g}, "
                   f"q = {F:.3g}) on "
                   f"{len(weak)} branch(es), down to A = {amin:.3g}")
    nonres = [b for b in branches if any("non-resonant" in f for f in b.flags)]
    if nonres:
        out.append(f"non-resonant: part of the range has |Omega - {n}|/{n} > {detuning_tol:g}, "
                   "outside the O(eps) detuning of the theory")
    return out
