"""The numbers of Figs. 1, 3, 5, 6 and 8 of Thomsen & Fidlin (2008): transient motions.

Every prediction comes from the model through the transformation and the averaging engine
(:func:`vibroimpact.analysis.predict.predict`); no formula of the paper is typed in here. numpy and
pandas only: the pictures are drawn by :mod:`vibroimpact.figures.plot`.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..analysis.compare import compare
from ..analysis.predict import predict, transformed
from ..averaging import average
from ..catalog import model as catalog_model
from ..results import Provenance
from ..simulate import simulate
from .registry import FigureResult, register

__all__ = ["fig1", "fig3", "fig3_cases", "fig3_initial_state", "fig3_eq22", "fig5", "fig6",
           "fig8"]

#: relative tolerance of every simulation and prediction (the simulator's default)
RTOL = 1e-10


def tick(progress, text):
    """Report ``text`` to the progress callback, if any."""
    if progress is not None:
        progress(text)


def checked(message: str, **results) -> tuple[str, str]:
    """(status, message) of a figure from its predictions and simulations, by label.

    ``"ok"`` if every result's status is ``"ok"`` (a prediction) or ``"done"`` (a simulation
    that reached its end), else ``"warning"`` with the results' own messages appended.
    """
    bad = {k: r for k, r in results.items() if r.status not in ("ok", "done")}
    if not bad:
        return "ok", message
    return "warning", message + "; " + "; ".join(f"{k.replace('_', ' ')}: {r.message}"
                                                 for k, r in bad.items())


# ------------------------------------------------------------------------------------- Fig. 1
@register("fig1", "Elastic oscillator with a stop: s = A|sin(t + theta)| and its unfolding z")
def fig1(progress=None) -> FigureResult:
    m = catalog_model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    t = np.linspace(0.0, 4 * math.pi, 801)
    # (A, theta) = (1, 0): on the stop, moving away with unit speed
    pr = predict(m, 0.0, 1.0, t, order=1)
    tr = transformed(m, 1)
    z = pr.x[0] * np.sin(pr.phi)  # z = A sin psi (Eq. 15), the unfolded coordinate
    sim = simulate(m, 0.0, 1.0, float(t[-1]))
    s_sim, _ = sim(t)
    err = float(np.max(np.abs(pr.s - s_sim)))
    tick(progress, "fig1")
    data = {"fig1": pd.DataFrame({"t": t, "s_pred": pr.s, "z_unfolded": z, "s_sim": s_sim})}
    return FigureResult(
        "fig1", data, [{"quantity": "max |s_pred - s_sim|, t in [0, 4π]", "value": err}],
        {"beta": 0, "R": 1, "Delta": 0},
        [f"transformation chain: {'; '.join(tr.chain)}", "(A, θ) = (1, 0): s(0) = 0, s'(0) = 1"],
        ["R = 1, β = Δ = 0: the transformed system is exactly z'' + z = 0, so the prediction is "
         "exact (error at round-off level)"],
        {"max_err": err}, *checked(f"elastic case: max |s_pred - s_sim| = {err:.2g} (exact up "
                                   "to round-off)", prediction=pr, simulation=sim),
        provenance=Provenance.of(m, method="averaging+simulation", order=1,
                                 options={"s0": 0.0, "v0": 1.0, "t_end": float(t[-1]),
                                          "rtol": RTOL}))


# ------------------------------------------------------------------------------------- Fig. 3
def fig3_cases(eps: float = 0.01):
    """The four panels of Fig. 3: (label, Delta, 1 - R, beta)."""
    return [("(a)", eps, eps, eps), ("(b)", -eps, eps, eps),
            ("(c)", 10 * eps, 10 * eps, 10 * eps), ("(d)", -10 * eps, 10 * eps, 10 * eps)]


def _slow_flow_1(m):
    """The first-order slow flow of ``m``: ``(f(x) -> E1(x), transformation)``, with the
    parameter values of ``m`` bound (the engine's derivation, Eq. 17 -> 20)."""
    tr = transformed(m, 1)
    sl = average(tr.standard_form, 1)
    fn = sl.lambdify()
    pv = tuple(float(m.values[s.name]) for s in sl.parameters)
    return (lambda x: fn(0.0, np.asarray(x, dtype=float), 1.0, *pv)), tr


def fig3_initial_state(m):
    """(C1, C2) = (1, 0) of Eq. (21): A1(0) = C1 = 1, theta1(0) = C2 + E1[theta](C1)/beta~.

    With A1 = C1 exp(-beta~ t) and dtheta1/dt = E1[theta](A1) proportional to 1/A1 (derived,
    not typed in: checked below), theta1 = C2 + E1[theta](A1(t))/beta~, so C2 = 0 means
    theta1(0) = E1[theta](1)/beta~ (= -2 Delta/(pi beta~) in the paper's notation). The simulation
    starts from the state this gives, s(0), s'(0) by the inverse transformation (13), (15).

    Returns
    -------
    s0, v0, theta0, beta_t, t_star : float
    """
    e1_of, tr = _slow_flow_1(m)
    e1, e2 = e1_of([1.0, 0.0]), e1_of([2.0, 0.0])
    beta_t = -e1[0] / 1.0
    if not (abs(e2[0] - 2 * e1[0]) < 1e-12 and abs(2 * e2[1] - e1[1]) < 1e-12):
        raise AssertionError("Fig. 3 convention needs E1[A] linear and E1[theta] ~ 1/A")
    theta0 = e1[1] / beta_t
    _, s0, v0 = (float(np.ravel(a)[0]) for a in tr.to_original(np.array([1.0, theta0]),
                                                                  np.array(theta0)))
    t_star = min(1 / beta_t, 1 / abs(m.values["Delta"]),
                 math.log(1.0 / abs(m.values["Delta"])) / beta_t)  # Eq. (22), constant 1
    return float(s0), float(v0), float(theta0), float(beta_t), float(t_star)


def fig3_eq22(m, x0, t):
    """Eq. (22) as printed: the slow flow integrated in t, not in psi.

    Eq. (18) replaces dA/dt, dtheta/dt by dA/dpsi, dtheta/dpsi (an O(eps^2) change of the
    right-hand side); Eq. (21) integrates the averaged flow (20) in t, and (22) substitutes
    psi = t + theta1(t) in the inverse transformation (13), (15). Here the averaged right-hand
    side E1 is the engine's (derived from the model), integrated in t from ``x0`` = (A1(0),
    theta1(0)) and mapped back by the transformation's own inverse.

    Returns
    -------
    s, A1, theta1 : ndarray
        s1(t) of Eq. (22) and the slow variables A1(t), theta1(t) at ``t``.
    """
    from scipy.integrate import solve_ivp

    e1_of, tr = _slow_flow_1(m)
    t = np.asarray(t, dtype=float)
    sol = solve_ivp(lambda _t, y: e1_of(y), (float(t[0]), float(t[-1])), np.asarray(x0, float),
                    method="DOP853", rtol=RTOL, atol=1e-12, t_eval=t)
    x1 = sol.y
    _, s, _ = tr.to_original(x1, t + x1[1])
    return np.asarray(s, dtype=float), x1[0], x1[1]


@register("fig3", "Damped oscillator with a near-elastic offset stop: Eq. (22) and the psi form "
                  "vs simulation")
def fig3(progress=None, eps: float = 0.01) -> FigureResult:
    rows, data, params, numbers, checks = [], {}, {}, {}, {}
    for lab, D, r, b in fig3_cases(eps):
        m = catalog_model("oscillator-stop", Delta=D, R=1 - r, beta=b)
        s0, v0, th0, bt, ts = fig3_initial_state(m)
        t = np.linspace(0.0, ts, 4001)
        sim = simulate(m, s0, v0, ts)
        p1 = predict(m, s0, v0, t, order=1)
        p2 = predict(m, s0, v0, t, order=2)
        s22, a22, th22 = fig3_eq22(m, (1.0, th0), t)
        c1, c2 = compare(p1, sim), compare(p2, sim)
        s_sim, _ = sim(t)
        d22 = np.abs(s22 - s_sim)
        e22 = float(np.max(d22))
        e22_end = float(d22[-1])
        size = max(abs(D), r, b)
        checks.update({f"{lab} simulation": sim, f"{lab} first order": p1,
                       f"{lab} second order": p2})
        rows.append({"panel": lab, "Δ": D, "1-R": r, "β": b, "t*": round(ts, 3),
                     "max|s22-s| Eq. (22)": e22, "max|s22-s| / ε": e22 / size,
                     "|s22-s| at t*": e22_end,
                     "max|sψ-s| ψ form": c1.s_max_error, "max|sψ-s| / ε": c1.s_max_error / size,
                     "|sψ-s| near t*": c1.s_horizon_error,
                     "max|s2-s| (2nd order)": c2.s_max_error})
        numbers[lab] = {"err1": c1.s_max_error, "err2": c2.s_max_error, "err22": e22,
                        "err22_end": e22_end, "eps": size, "t_star": ts, "beta_t": bt,
                        "Delta": D}
        params[lab] = {"Delta": D, "R": 1 - r, "beta": b, "s0": s0, "v0": v0, "theta1(0)": th0}
        data[f"fig3{lab[1]}"] = pd.DataFrame({"t": t, "s_pred1": p1.s, "s_pred2": p2.s,
                                              "s_sim": s_sim, "A1": p1.x1[0],
                                              "theta1": p1.x1[1], "s_eq22": s22,
                                              "A1_eq22": a22, "theta1_eq22": th22})
        tick(progress, f"fig3 {lab}")
    conv = ["(C1, C2) = (1, 0) read literally in Eq. (21): A1(0) = 1, θ1(0) = C2 + "
            "E1[θ](C1)/β̃ = −2Δ/(πβ̃) (from the derived slow flow); the simulation starts from "
            "the state (s, s') this gives through the inverse transformation (13), (15)",
            "t* = min{1/β̃, 1/|Δ|, ln(C1/|Δ|)/β̃} (Eq. 22 with the O(·) constant 1)",
            "two first-order solutions: Eq. (22) as printed (the averaged flow (20) integrated "
            "in t, s1 = A1(t)|sin(t + θ1(t))| − Δ; column s_eq22) and the ψ form (the flow "
            "integrated in ψ, t = ψ − θ(ψ); column s_pred1); they differ by O(ε) terms "
            "(Eq. 18), visibly on panel (c)",
            "ε of a panel = the largest of |Δ|, 1 − R, β",
            "error = max over [0, t*] of |s_pred(t) − s_sim(t)| on 4001 points; s22: Eq. (22) "
            "as printed, sψ: the ψ form, s2: second order (ψ form with x2)"]
    better = [lab for lab, n in numbers.items() if n["err22"] < n["err1"]]
    worse = [lab for lab in numbers if lab not in better]
    notes = ["the averaging theorem bounds the error by C ε on t ≤ t*: the ratio max error / ε "
             "is O(1) for all four panels and both first-order forms, and the second-order "
             "prediction (not plotted in the paper) is 5-10x more accurate",
             "Eq. (22) as printed (the flow integrated in t) against the ψ form: "
             + (f"Eq. (22) is the more accurate on panels {', '.join(better)}" if better else "")
             + ("; " if better and worse else "")
             + (f"the ψ form is the more accurate on panels {', '.join(worse)}" if worse else "")
             + "; both errors are O(ε)"]
    return FigureResult(
        "fig3", data, rows, params, conv, notes, numbers,
        *checked("max |s22 − s| / ε = " + ", ".join(
            f"{lab} {n['err22'] / n['eps']:.2g}" for lab, n in numbers.items())
            + "; ψ form: " + ", ".join(f"{lab} {n['err1'] / n['eps']:.2g}"
                                        for lab, n in numbers.items()), **checks),
        provenance=Provenance.of(None, method="averaging+simulation", order=1,
                                 options={"model": "oscillator-stop", "eps": eps,
                                          "panels": params, "points": 4001, "rtol": RTOL}))


# ------------------------------------------------------------------------------------- Fig. 5
def _unfold_clearance(sim, D):
    """z(t) of s = (2D/pi) Pi(z) from a simulated clearance motion: branch k after k impacts."""
    t = sim.t
    k = np.searchsorted(sim.impacts.t, t, side="right")
    # a record at an impact time belongs after it (right limit)
    zeta = np.pi * sim.s / (2 * D)
    sign0 = 1 if sim.v[0] >= 0 else -1
    z = np.where(k % 2 == 0, sign0 * zeta, -sign0 * zeta) + k * np.pi * sign0
    if sign0 < 0:
        z = np.pi - z + 0 * k
    return t, z


@register("fig5", "The zigzag function Pi(z) and the unfolding of a mass in a clearance")
def fig5(progress=None) -> FigureResult:
    zz = np.linspace(-2 * np.pi, 2 * np.pi, 2001)
    Pi = np.arcsin(np.sin(zz))
    M = np.sign(np.cos(zz))
    R, D = 0.9, 1.0
    m = catalog_model("mass-clearance", R=R, Delta=D)
    sim = simulate(m, 0.0, 1.0, 20.0)
    t, z = _unfold_clearance(sim, D)
    t_q = np.linspace(0, 20, 1001)
    p = predict(m, 0.0, 1.0, t_q, order=1)
    slopes = np.abs(np.diff(z) / np.maximum(np.diff(t), 1e-300))
    # z' = (pi / 2 Delta) |s'| > 0: its jump ratio at an impact is |v+| / |v-|
    kink = float(np.mean(np.abs(sim.impacts.v_plus / sim.impacts.v_minus)))
    tick(progress, "fig5")
    data = {"fig5a": pd.DataFrame({"z": zz, "Pi": Pi, "M": M}),
            "fig5b": pd.DataFrame({"t": t, "s_sim": sim.s, "z_sim": z}),
            "fig5b_pred": pd.DataFrame({"t": t_q, "z_pred": p.phi, "s_pred": p.s})}
    zerr = float(np.max(np.abs(np.interp(t_q, t, z) - p.phi)))
    return FigureResult(
        "fig5", data,
        [{"quantity": "max |z1 - z_sim|, t in [0, 20] (2t*)", "value": zerr},
         {"quantity": "kink of z at the impacts: mean (dz/dt)+ / (dz/dt)−", "value": kink},
         {"quantity": "kink of s at the impacts: mean (ds/dt)+ / (ds/dt)−",
          "value": float(np.mean(sim.impacts.v_plus / sim.impacts.v_minus))}],
        {"R": R, "Delta": D, "s0": 0.0, "v0": 1.0},
        ["Δ = 1 and the initial state (0, 1) are chosen (the caption gives neither)"],
        ["z(t) of the simulation is a polygon with small kinks (its slope drops by the factor "
         "R at each impact) where s(t) reverses (slope ratio −R)"],
        {"z_err": zerr, "max_slope": float(slopes.max()), "kink": kink},
        *checked(f"max |z1 - z_sim| = {zerr:.3g} on [0, 20]; kink of z = {kink:.6g} (R = {R})",
                 prediction=p, simulation=sim),
        provenance=Provenance.of(m, method="averaging+simulation", order=1,
                                 options={"s0": 0.0, "v0": 1.0, "t_end": 20.0, "rtol": RTOL}))


# ------------------------------------------------------------------------------------- Fig. 6
@register("fig6", "Mass in a clearance: position and velocity, prediction (32) vs simulation")
def fig6(progress=None) -> FigureResult:
    R, D = 0.9, 1.0
    m = catalog_model("mass-clearance", R=R, Delta=D)
    ts = 1 / (1 - R)
    T = 2 * ts
    t = np.linspace(0, T, 4001)
    sim = simulate(m, 0.0, 1.0, T)
    p1 = predict(m, 0.0, 1.0, t, order=1)
    p2 = predict(m, 0.0, 1.0, t, order=2)
    s_sim, v_sim = sim(t)
    c1, c1s = compare(p1, sim), compare(p1, sim, horizon=ts)
    c2 = compare(p2, sim)
    tick(progress, "fig6")
    rows = [{"horizon": f"t* = {ts:g}", "max|s1-s|": c1s.s_max_error,
             "max|v1-v| away from impacts": c1s.v_away_max_error},
            {"horizon": f"2t* = {T:g}", "max|s1-s|": c1.s_max_error,
             "max|v1-v| away from impacts": c1.v_away_max_error},
            {"horizon": f"2t* = {T:g} (second order)", "max|s1-s|": c2.s_max_error,
             "max|v1-v| away from impacts": c2.v_away_max_error}]
    data = {"fig6": pd.DataFrame({"t": t, "s_pred": p1.s, "v_pred": p1.v, "s_sim": s_sim,
                                  "v_sim": v_sim, "s_pred2": p2.s, "v_pred2": p2.v})}
    return FigureResult(
        "fig6", data, rows, {"R": R, "Delta": D, "s0": 0.0, "v0": 1.0},
        ["Δ = 1, (s0, s'0) = (0, 1) chosen (the caption gives R = 0.9 only)",
         "t* = 1/(1 − R); the plot shows [0, 2t*]",
         "velocity error measured away (> 0.1) from the simulated impacts: at an impact the "
         "velocity jumps and an O(ε) timing offset gives an O(1) pointwise difference",
         "slow variable v = z' with z independent (Eq. 29), R treated as 1 − ε(1 − R)"],
        ["as in the paper, the predicted speed decays smoothly between impacts while the "
         "simulated one is piecewise constant: the velocity error is O(1 − R), the position "
         "error smaller"],
        {"err1_tstar": c1s.s_max_error, "err1": c1.s_max_error, "err2": c2.s_max_error,
         "verr1": c1s.v_away_max_error},
        *checked(f"max |s1 - s| = {c1s.s_max_error:.3g} on [0, t*], {c1.s_max_error:.3g} on "
                 f"[0, 2t*] (second order {c2.s_max_error:.3g})", prediction=p1, simulation=sim),
        provenance=Provenance.of(m, method="averaging+simulation", order=1,
                                 options={"s0": 0.0, "v0": 1.0, "t_end": T, "rtol": RTOL}))


# ------------------------------------------------------------------------------------- Fig. 8
#: Fig. 9 caption (the parameters of Figs. 8-10 and 12)
FIG9 = {"h1": -0.02, "h2": -0.1, "h3": 0.05, "R": 0.99, "Delta": 0.05}


@register("fig8", "Friction oscillator with a near-elastic stop: s, z and their velocities")
def fig8(progress=None) -> FigureResult:
    m = catalog_model("friction-stop", **FIG9)
    D = FIG9["Delta"]
    T = 20.0
    sim = simulate(m, 0.0, 0.6, T)
    # dense grid plus both one-sided limits at every impact (records at equal times)
    ti = sim.impacts.t
    tg = np.linspace(0.0, T, 4001)
    tg = tg[np.min(np.abs(tg[:, None] - ti[None, :]), axis=1) > 1e-9] if ti.size else tg
    s_g, v_g = sim(tg)
    k_g = np.searchsorted(ti, tg, side="right")
    t = np.concatenate([tg, ti, ti])
    s_all = np.concatenate([s_g, np.full_like(ti, D), np.full_like(ti, D)])
    v_all = np.concatenate([v_g, sim.impacts.v_minus, sim.impacts.v_plus])
    k = np.concatenate([k_g, np.arange(ti.size), np.arange(ti.size) + 1])
    key = np.concatenate([np.zeros_like(tg), np.zeros_like(ti), np.ones_like(ti)])
    order = np.lexsort((key, t))
    t, s_all, v_all, k = t[order], s_all[order], v_all[order], k[order]
    sgn = np.where(k % 2 == 0, 1.0, -1.0)
    z = sgn * (D - s_all)          # s = Delta - |z|, z changes sign at each impact (Eq. 35)
    zd = -sgn * v_all
    ji = np.nonzero(np.diff(t) == 0)[0]
    js = float(np.max(np.abs(np.diff(v_all)[ji]))) if ji.size else math.nan
    jz = float(np.max(np.abs(np.diff(zd)[ji]))) if ji.size else math.nan
    tick(progress, "fig8")
    ratio = (1 - FIG9["R"]) / (1 + FIG9["R"])
    return FigureResult(
        "fig8", {"fig8": pd.DataFrame({"t": t, "s": s_all, "v": v_all, "z": z, "zdot": zd})},
        [{"quantity": "largest jump of ds/dt at impacts", "value": js},
         {"quantity": "largest jump of dz/dt at impacts", "value": jz}],
        dict(FIG9, s0=0.0, v0=0.6),
        ["initial state (0, 0.6) chosen (near the stationary amplitude)"],
        [f"the velocity jump is reduced by the factor (1 − R)/(1 + R) = {ratio:.4f}"],
        {"js": js, "jz": jz},
        *checked(f"jump of dz/dt / jump of ds/dt = {jz / js:.6g} ((1 − R)/(1 + R) = "
                 f"{ratio:.6g})", simulation=sim),
        provenance=Provenance.of(m, method="simulation",
                                 options={"s0": 0.0, "v0": 0.6, "t_end": T, "rtol": RTOL}))
