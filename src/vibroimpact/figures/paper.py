"""The figures of Thomsen & Fidlin (2008), reproduced: prediction (derived) against simulation.

Every prediction comes from the model through the transformation and the averaging engine
(:func:`vibroimpact.predict`, :func:`vibroimpact.stationary`); no formula of the paper is typed in
here. Styles as in the paper: prediction solid, second order dotted, simulation dashed or circles.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..analysis.compare import compare, fit_order
from ..analysis.measure import simulate_to_stationarity
from ..analysis.predict import predict, predict_stationary, transformed
from ..analysis.stationary import stationary
from ..averaging import average
from ..catalog import model as catalog_model
from ..simulate import simulate
from .registry import FigureResult, register

_SIM = dict(color="C3", ls="--", lw=1.3)
_P1 = dict(color="C0", ls="-", lw=1.3)
_P2 = dict(color="k", ls=":", lw=1.6)

FIG9 = {"h1": -0.02, "h2": -0.1, "h3": 0.05, "R": 0.99, "Delta": 0.05}  # Fig. 9 caption
FIG11 = {"Delta": 1.0, "R": 0.95, "h2": 0.0, "h3": 0.0}  # Fig. 11 caption


def _fig(w, h, rows=1, cols=1, **kw):
    from matplotlib.figure import Figure

    fig = Figure(figsize=(w, h), layout="constrained")
    axes = fig.subplots(rows, cols, squeeze=False, **kw)
    return fig, axes


def _tick(progress, text):
    if progress is not None:
        progress(text)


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
    _tick(progress, "fig1")
    fig, ax = _fig(7.5, 3.2)
    ax = ax[0, 0]
    ax.plot(t, pr.s, label="s(t) = A|sin(t + θ)| (prediction, Eq. 2)", **_P1)
    ax.plot(t, z, color="C2", ls="--", lw=1.2, label="unfolding z(t), s = |z| (Eq. 3)")
    ax.plot(t[::20], s_sim[::20], "o", ms=3.5, mfc="none", color="C3", label="simulation")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("time t")
    ax.set_ylabel("s, z")
    ax.set_title("Fig. 1(b): elastic impacts at the stop s = 0, (A, θ) = (1, 0)", fontsize=10)
    ax.set_ylim(-1.15, 1.75)  # room above the curves for the legend
    ax.legend(fontsize=8, loc="upper center", ncol=3, frameon=False)
    data = {"fig1": pd.DataFrame({"t": t, "s_pred": pr.s, "z_unfolded": z, "s_sim": s_sim})}
    return FigureResult("fig1", fig, data,
                        [{"quantity": "max |s_pred - s_sim|, t in [0, 4π]", "value": err}],
                        {"beta": 0, "R": 1, "Delta": 0},
                        [f"transformation chain: {'; '.join(tr.chain)}",
                         "(A, θ) = (1, 0): s(0) = 0, s'(0) = 1"],
                        ["R = 1, β = Δ = 0: the transformed system is exactly z'' + z = 0, so "
                         "the prediction is exact (error at round-off level)"],
                        {"max_err": err})


# ------------------------------------------------------------------------------------- Fig. 3
def fig3_cases(eps: float = 0.01):
    """The four panels of Fig. 3: (label, Delta, 1 - R, beta)."""
    return [("(a)", eps, eps, eps), ("(b)", -eps, eps, eps),
            ("(c)", 10 * eps, 10 * eps, 10 * eps), ("(d)", -10 * eps, 10 * eps, 10 * eps)]


def fig3_initial_state(m):
    """(C1, C2) = (1, 0) of Eq. (21): A1(0) = C1 = 1, theta1(0) = C2 + E1[theta](C1)/beta~.

    With A1 = C1 exp(-beta~ t) and dtheta1/dt = E1[theta](A1) proportional to 1/A1 (derived,
    not typed in: checked below), theta1 = C2 + E1[theta](A1(t))/beta~, so C2 = 0 means
    theta1(0) = E1[theta](1)/beta~ (= -2 Delta/(pi beta~) in the paper's notation). The simulation
    starts from the state this gives, s(0), s'(0) by the inverse transformation (13), (15).
    """
    tr = transformed(m, 1)
    sl = average(tr.standard_form, 1)
    fn = sl.lambdify()
    pv = sl._param_args({s.name: m.values[s.name] for s in sl.parameters})
    e1 = fn(0.0, np.array([1.0, 0.0]), 1.0, *pv)
    e2 = fn(0.0, np.array([2.0, 0.0]), 1.0, *pv)
    beta_t = -e1[0] / 1.0
    if not (abs(e2[0] - 2 * e1[0]) < 1e-12 and abs(2 * e2[1] - e1[1]) < 1e-12):
        raise AssertionError("Fig. 3 convention needs E1[A] linear and E1[theta] ~ 1/A")
    theta0 = e1[1] / beta_t
    _, s0, v0 = (float(np.ravel(a)[0]) for a in tr.to_original(np.array([1.0, theta0]),
                                                                  np.array(theta0)))
    t_star = min(1 / beta_t, 1 / abs(m.values["Delta"]),
                 math.log(1.0 / abs(m.values["Delta"])) / beta_t)  # Eq. (22), constant 1
    return float(s0), float(v0), float(theta0), float(beta_t), float(t_star)


@register("fig3", "Damped oscillator with a near-elastic offset stop: prediction (22) vs sim")
def fig3(progress=None, eps: float = 0.01) -> FigureResult:
    fig, axes = _fig(11.0, 6.6, 2, 2)
    rows, data, params, numbers = [], {}, {}, {}
    for ax, (lab, D, r, b) in zip(axes.ravel(), fig3_cases(eps), strict=True):
        m = catalog_model("oscillator-stop", Delta=D, R=1 - r, beta=b)
        s0, v0, th0, bt, ts = fig3_initial_state(m)
        t = np.linspace(0.0, ts, 4001)
        sim = simulate(m, s0, v0, ts)
        p1 = predict(m, s0, v0, t, order=1)
        p2 = predict(m, s0, v0, t, order=2)
        c1, c2 = compare(p1, sim), compare(p2, sim)
        s_sim, v_sim = sim(t)
        size = max(abs(D), r, b)
        rows.append({"panel": lab, "Δ": D, "1-R": r, "β": b, "t*": round(ts, 3),
                     "max|s1-s| on [0,t*]": c1.s_err_max, "max|s1-s| / ε": c1.s_err_max / size,
                     "|s1-s| near t*": c1.s_err_at_horizon,
                     "max|s2-s| (2nd order)": c2.s_err_max})
        numbers[lab] = {"err1": c1.s_err_max, "err2": c2.s_err_max, "eps": size, "t_star": ts}
        params[lab] = {"Delta": D, "R": 1 - r, "beta": b, "s0": s0, "v0": v0, "theta1(0)": th0}
        data[f"fig3{lab[1]}"] = pd.DataFrame({"t": t, "s_pred1": p1.s, "s_pred2": p2.s,
                                              "s_sim": s_sim, "A1": p1.x1[0],
                                              "theta1": p1.x1[1]})
        ax.plot(t, p1.s, label="first-order prediction (22)", **_P1)
        ax.plot(t, s_sim, label="simulation of (11)", **_SIM)
        ax.axhline(-D, color="0.5", lw=0.8, label="stop s = −Δ")
        ax.set_xlim(0, ts)
        ax.set_xlabel("time t")
        ax.set_ylabel("s(t)")
        ax.set_title(f"{lab} Δ = {D:g}, 1−R = {r:g}, β = {b:g}; t* = {ts:.3g}; "
                     f"max error {c1.s_err_max:.2g}", fontsize=9)
        ax.legend(fontsize=7, loc="upper right")
        _tick(progress, f"fig3 {lab}")
    fig.suptitle("Fig. 3: s(t), t ∈ [0, t*], (C1, C2) = (1, 0); ε = 0.01", fontsize=11)
    conv = ["(C1, C2) = (1, 0) read literally in Eq. (21): A1(0) = 1, θ1(0) = C2 + "
            "E1[θ](C1)/β̃ = −2Δ/(πβ̃) (from the derived slow flow); the simulation starts from "
            "the state (s, s') this gives through the inverse transformation (13), (15)",
            "t* = min{1/β̃, 1/|Δ|, ln(C1/|Δ|)/β̃} (Eq. 22 with the O(·) constant 1)",
            "ε of a panel = the largest of |Δ|, 1 − R, β",
            "error = max over [0, t*] of |s_pred(t) − s_sim(t)| on 4001 points"]
    return FigureResult("fig3", fig, data, rows, params, conv,
                        ["the averaging theorem bounds the error by C ε on t ≤ t*: the ratio "
                         "max error / ε is O(1) for all four panels, and the second-order "
                         "prediction (not plotted in the paper) is 5-10x more accurate"],
                        numbers)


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
    fig, axes = _fig(11.0, 3.8, 1, 2)
    zz = np.linspace(-2 * np.pi, 2 * np.pi, 2001)
    Pi = np.arcsin(np.sin(zz))
    M = np.sign(np.cos(zz))
    ax = axes[0, 0]
    ax.plot(zz, Pi, label="Π(z) = arcsin(sin z)  (Eq. 24)", **_P1)
    ax.plot(zz, M, color="C2", ls="--", lw=1.2, label="M(z) = dΠ/dz = sgn(cos z)")
    ax.set_xlabel("z")
    ax.set_ylabel("Π, M")
    ax.set_title("(a)", fontsize=10)
    ax.set_ylim(-1.75, 2.4)  # room above the curves for the legend
    ax.legend(fontsize=8, loc="upper center", ncol=2, frameon=False)
    m = catalog_model("mass-clearance", R=0.9, Delta=1.0)
    D = 1.0
    sim = simulate(m, 0.0, 1.0, 20.0)
    t, z = _unfold_clearance(sim, D)
    t_q = np.linspace(0, 20, 1001)
    p = predict(m, 0.0, 1.0, t_q, order=1)
    ax = axes[0, 1]
    ax.plot(t, sim.s, label="s(t), simulation", **_SIM)
    ax.plot(t, z, color="C2", lw=1.2, label="unfolding z(t) of the simulation (Eq. 25)")
    ax.plot(t_q, p.phi, label="z1(t), first-order prediction (31)", **_P1)
    for d in (-D, D):
        ax.axhline(d, color="0.5", lw=0.8)
    ax.set_xlabel("time t")
    ax.set_ylabel("s, z")
    ax.set_title("(b) mass in a clearance, R = 0.9, Δ = 1, s(0) = 0, s'(0) = 1", fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    slopes = np.abs(np.diff(z) / np.maximum(np.diff(t), 1e-300))
    # z' = (pi / 2 Delta) |s'| > 0: its jump ratio at an impact is |v+| / |v-|
    kink = float(np.mean(np.abs(sim.impacts.v_plus / sim.impacts.v_minus)))
    _tick(progress, "fig5")
    data = {"fig5a": pd.DataFrame({"z": zz, "Pi": Pi, "M": M}),
            "fig5b": pd.DataFrame({"t": t, "s_sim": sim.s, "z_sim": z}),
            "fig5b_pred": pd.DataFrame({"t": t_q, "z_pred": p.phi, "s_pred": p.s})}
    zerr = float(np.max(np.abs(np.interp(t_q, t, z) - p.phi)))
    return FigureResult("fig5", fig, data,
                        [{"quantity": "max |z1 - z_sim|, t in [0, 20] (2t*)", "value": zerr},
                         {"quantity": "kink of z at the impacts: mean (dz/dt)+ / (dz/dt)−",
                          "value": kink},
                         {"quantity": "kink of s at the impacts: mean (ds/dt)+ / (ds/dt)−",
                          "value": float(np.mean(sim.impacts.v_plus / sim.impacts.v_minus))}],
                        {"R": 0.9, "Delta": 1.0, "s0": 0.0, "v0": 1.0},
                        ["Δ = 1 and the initial state (0, 1) are chosen (the caption gives "
                         "neither)"],
                        ["z(t) of the simulation is a polygon with small kinks (its slope drops "
                         "by the factor R at each impact) where s(t) reverses (slope ratio −R)"],
                        {"z_err": zerr, "max_slope": float(slopes.max()), "kink": kink})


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
    fig, axes = _fig(11.0, 6.0, 2, 1, sharex=True)
    ax = axes[0, 0]
    ax.plot(t, p1.s, label="prediction (32), first order", **_P1)
    ax.plot(t, s_sim, label="simulation of (23)", **_SIM)
    for d in (-D, D):
        ax.axhline(d, color="0.5", lw=0.8)
    ax.set_ylabel("position s")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"Fig. 6: mass in a clearance 2Δ, R = {R}, Δ = {D:g}, s(0) = 0, s'(0) = 1",
                 fontsize=10)
    ax = axes[1, 0]
    ax.plot(t, p1.v, label="prediction, first order", **_P1)
    ax.plot(t, v_sim, label="simulation", **_SIM)
    ax.set_ylabel("velocity ds/dt")
    ax.set_xlabel("time t")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _tick(progress, "fig6")
    rows = [{"horizon": f"t* = {ts:g}", "max|s1-s|": c1s.s_err_max,
             "max|v1-v| away from impacts": c1s.v_err_max_away},
            {"horizon": f"2t* = {T:g}", "max|s1-s|": c1.s_err_max,
             "max|v1-v| away from impacts": c1.v_err_max_away},
            {"horizon": f"2t* = {T:g} (second order)", "max|s1-s|": c2.s_err_max,
             "max|v1-v| away from impacts": c2.v_err_max_away}]
    data = {"fig6": pd.DataFrame({"t": t, "s_pred": p1.s, "v_pred": p1.v, "s_sim": s_sim,
                                  "v_sim": v_sim, "s_pred2": p2.s, "v_pred2": p2.v})}
    return FigureResult("fig6", fig, data, rows, {"R": R, "Delta": D, "s0": 0.0, "v0": 1.0},
                        ["Δ = 1, (s0, s'0) = (0, 1) chosen (the caption gives R = 0.9 only)",
                         "t* = 1/(1 − R); the plot shows [0, 2t*]",
                         "velocity error measured away (> 0.1) from the simulated impacts: at "
                         "an impact the velocity jumps and an O(ε) timing offset gives an O(1) "
                         "pointwise difference",
                         "slow variable v = z' with z independent (Eq. 29), R treated as "
                         "1 − ε(1 − R)"],
                        ["as in the paper, the predicted speed decays smoothly between impacts "
                         "while the simulated one is piecewise constant: the velocity error is "
                         "O(1 − R), the position error smaller"],
                        {"err1_tstar": c1s.s_err_max, "err1": c1.s_err_max,
                         "err2": c2.s_err_max, "verr1": c1s.v_err_max_away})


# ------------------------------------------------------------------------------------- Fig. 8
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
    fig, axes = _fig(11.0, 6.0, 2, 1, sharex=True)
    ax = axes[0, 0]
    ax.plot(t, s_all, label="s(t)", **_SIM)
    ax.plot(t, z, color="C0", lw=1.2, label="z(t), s = Δ − |z|")
    ax.axhline(D, color="0.5", lw=0.8, label="stop s = Δ")
    ax.set_ylabel("displacement")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Fig. 8: friction oscillator (33) with a near-elastic stop, parameters of "
                 "Fig. 9; simulation", fontsize=10)
    ax = axes[1, 0]
    ax.plot(t, v_all, label="ds/dt: jumps by (1 + R)|v−| at impacts", **_SIM)
    ax.plot(t, zd, color="C0", lw=1.2, label="dz/dt: jumps by (1 − R)|v−| only")
    ax.set_ylabel("velocity")
    ax.set_xlabel("time t")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ji = np.nonzero(np.diff(t) == 0)[0]
    js = float(np.max(np.abs(np.diff(v_all)[ji]))) if ji.size else math.nan
    jz = float(np.max(np.abs(np.diff(zd)[ji]))) if ji.size else math.nan
    _tick(progress, "fig8")
    return FigureResult("fig8", fig, {"fig8": pd.DataFrame({"t": t, "s": s_all, "v": v_all,
                                                            "z": z, "zdot": zd})},
                        [{"quantity": "largest jump of ds/dt at impacts", "value": js},
                         {"quantity": "largest jump of dz/dt at impacts", "value": jz}],
                        dict(FIG9, s0=0.0, v0=0.6),
                        ["initial state (0, 0.6) chosen (near the stationary amplitude)"],
                        [f"the velocity jump is reduced by the factor (1 − R)/(1 + R) = "
                         f"{(1 - FIG9['R']) / (1 + FIG9['R']):.4f}"], {"js": js, "jz": jz})


# ------------------------------------------------------------------------------ Fig. 9, 10, 12
def _friction_stop_point(D):
    """Simulated stationary motion and predictions for the friction-stop at Delta = D."""
    m = catalog_model("friction-stop", **dict(FIG9, Delta=D))
    st1, st2 = stationary(m, 1), stationary(m, 2)
    a0 = st1.nontrivial[0].x["A"] if st1.nontrivial else 0.6
    traj, meas = simulate_to_stationarity(m, D, -a0, t_chunk=1000.0, t_max=8000.0, tol=1e-7,
                                          window=100)
    return m, st1, st2, traj, meas


@register("fig9", "Stationary friction oscillation with one stop: first, second order, sim")
def fig9(progress=None) -> FigureResult:
    D = FIG9["Delta"]
    m, st1, st2, traj, meas = _friction_stop_point(D)
    n1, n2 = st1.nontrivial[0], st2.nontrivial[0]
    t_a = float(traj.impacts.t[-60])
    t = np.linspace(t_a, t_a + 30.0, 3001)
    s_sim, _ = traj(t)
    s1, _ = predict_stationary(m, st1, t, t_impact=t_a)
    s2, _ = predict_stationary(m, st2, t, t_impact=t_a)
    e1 = float(np.max(np.abs(s1 - s_sim)))
    e2 = float(np.max(np.abs(s2 - s_sim)))
    fig, axes = _fig(11.0, 3.8)
    ax = axes[0, 0]
    ax.plot(t - t_a, s1, label="first order (42)", **_P1)
    ax.plot(t - t_a, s2, label="second order (81)", zorder=3, **_P2)
    ax.plot(t - t_a, s_sim, label="simulation of (33)", **_SIM)
    ax.axhline(D, color="0.5", lw=0.8, label="stop s = Δ")
    ax.set_xlabel(f"time t − {t_a:.1f} (stationary motion; phase aligned at an impact)")
    ax.set_ylabel("displacement s")
    ax.set_title("Fig. 9: h1 = −0.02, h2 = −0.1, h3 = 0.05, R = 0.99, Δ = 0.05", fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    _tick(progress, "fig9")
    rows = [
        {"quantity": "impact speed |v−| = A(jπ−)", "first order": n1.impact_speed,
         "second order": n2.impact_speed, "simulation": meas.impact_speed,
         "err 1st": n1.impact_speed - meas.impact_speed,
         "err 2nd": n2.impact_speed - meas.impact_speed},
        {"quantity": "slow amplitude A1∞ (period mean of A)", "first order": n1.x["A"],
         "second order": n2.x["A"], "simulation": math.nan, "err 1st": math.nan,
         "err 2nd": math.nan},
        {"quantity": "frequency ω", "first order": n1.frequency, "second order": n2.frequency,
         "simulation": meas.frequency, "err 1st": n1.frequency - meas.frequency,
         "err 2nd": n2.frequency - meas.frequency},
        {"quantity": "max |s_pred − s_sim| over 30 time units", "first order": e1,
         "second order": e2, "simulation": math.nan, "err 1st": e1, "err 2nd": e2}]
    data = {"fig9": pd.DataFrame({"t": t, "s_pred1": s1, "s_pred2": s2, "s_sim": s_sim})}
    return FigureResult("fig9", fig, data, rows, dict(FIG9),
                        ["compared amplitude: the impact speed |v−| of the simulation (mean of "
                         "the last 100 impacts) = A at ψ = jπ−; predicted by A1∞ (first order) "
                         "and A1∞ + ε x2(A1∞, jπ−) (second order, zero-mean gauge)",
                         "β̂ = h1/2 + (1−R)/π = {:.4f} (paper: −0.0068), A11∞ = {:.4f} "
                         "(paper: 0.60)".format(FIG9["h1"] / 2 + (1 - FIG9["R"]) / math.pi,
                                                n1.x["A"]),
                         "second-order amplitude: A11∞ + εA12∞, Eq. (81)/(84), with the "
                         "corrected E2 (errata item 1)",
                         "time window: 30 units of the stationary simulated motion, the "
                         "predicted phase θ0 put so that both have an impact at its start"],
                        [], {"err1": abs(n1.impact_speed - meas.impact_speed),
                             "err2": abs(n2.impact_speed - meas.impact_speed),
                             "ferr1": abs(n1.frequency - meas.frequency),
                             "ferr2": abs(n2.frequency - meas.frequency),
                             "serr1": e1, "serr2": e2})


FIG10_DELTAS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3)
FIG12_DELTAS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3)


def _amplitude_sweep(deltas, progress, tag):
    rows = []
    for D in deltas:
        m, st1, st2, traj, meas = _friction_stop_point(D)
        n1, n2 = st1.nontrivial[0], st2.nontrivial[0]
        tt = np.linspace(0.0, 1.1 * math.pi, 1101)  # one period (pi/omega) and a bit
        peaks = [float(np.max(D - predict_stationary(m, st, tt)[0])) for st in (st1, st2)]
        rows.append({"Delta": D, "A11": n1.x["A"], "A1_2nd": n2.x["A"],
                     "pred1_peak": peaks[0], "pred2_peak": peaks[1],
                     "A1_2nd_root": n2.x_root["A"] if n2.x_root else math.nan,
                     "pred1_impact_speed": n1.impact_speed,
                     "pred2_impact_speed": n2.impact_speed,
                     "sim_impact_speed": meas.impact_speed, "sim_peak": meas.peak_distance,
                     "sim_status": meas.status})
        _tick(progress, f"{tag} Δ = {D:g}")
    return pd.DataFrame(rows)


_AMPLITUDE_CONVENTIONS = [
    "two measured amplitudes, each compared with its own prediction: (i) the peak distance from "
    "the stop, max(Δ − s) over the last 100 impacts of the simulation, against the maximum over "
    "one period of the predicted stationary s(t) (first order: A11∞, since s1 = Δ − A1|sin ψ|; "
    "second order: max of Δ − A|sin ψ| with A = A1∞ + εx2(A1∞, ψ)); (ii) the impact speed |v−| "
    "(mean over the last 100 impacts) = A(ψ = jπ−), against A1∞ (first order) and "
    "A1∞ + εx2(A1∞, jπ−) (second order, zero-mean gauge)",
    "the paper does not say which amplitude it measured; its Fig. 10 ('a clear increase with "
    "Δ') and Fig. 12 (first-order error ~ Δ) match (i), the peak distance",
    "second-order amplitude A11∞ + εA12∞ (Eq. 81, 84, perturbative) with the corrected E2 "
    "(errata item 1)",
]


@register("fig10", "Stationary amplitude against Delta: first, second order, simulation")
def fig10(progress=None) -> FigureResult:
    df = _amplitude_sweep(FIG10_DELTAS, progress, "fig10")
    dd = np.linspace(0.0, 0.3, 31)
    curves = []
    tt = np.linspace(0.0, 1.1 * math.pi, 1101)
    for D in dd:
        m = catalog_model("friction-stop", **dict(FIG9, Delta=D))
        st1, st2 = stationary(m, 1), stationary(m, 2)
        n1, n2 = st1.nontrivial[0], st2.nontrivial[0]
        pk2 = float(np.max(D - predict_stationary(m, st2, tt)[0]))
        curves.append((D, n1.x["A"], pk2, n1.impact_speed, n2.impact_speed, n2.x["A"]))
    cv = pd.DataFrame(curves, columns=["Delta", "pred1_peak", "pred2_peak",
                                       "pred1_impact_speed", "pred2_impact_speed", "A1_2nd"])
    fig, axes = _fig(11.0, 4.2, 1, 2)
    ax = axes[0, 0]
    ax.plot(cv.Delta, cv.pred1_peak, label="first order A11∞ (40)", **_P1)
    ax.plot(cv.Delta, cv.pred2_peak, label="second order (81)", **_P2)
    ax.plot(df.Delta, df.sim_peak, "o", mfc="none", color="C3", ms=6,
            label="simulation of (33)")
    ax.set_xlabel("equilibrium-to-stop distance Δ")
    ax.set_ylabel("peak distance from the stop, max(Δ − s)")
    ax.set_title("(i) peak of the motion (as in the paper's Fig. 10)", fontsize=10)
    ax.legend(fontsize=8)
    ax = axes[0, 1]
    ax.plot(cv.Delta, cv.pred1_impact_speed, label="first order A11∞ (40)", **_P1)
    ax.plot(cv.Delta, cv.pred2_impact_speed, label="second order, A(jπ−)", **_P2)
    ax.plot(df.Delta, df.sim_impact_speed, "o", mfc="none", color="C3", ms=6,
            label="simulation: |v−|")
    ax.set_xlabel("equilibrium-to-stop distance Δ")
    ax.set_ylabel("impact speed |v−| = A(jπ−)")
    ax.set_title("(ii) amplitude at the impacts", fontsize=10)
    ax.legend(fontsize=8)
    fig.suptitle("Fig. 10: stationary amplitude against Δ; h1 = −0.02, h2 = −0.1, h3 = 0.05, "
                 "R = 0.99", fontsize=11)
    rows = [{"Δ": r.Delta, "peak 1st": r.pred1_peak, "peak 2nd": r.pred2_peak,
             "peak sim": r.sim_peak, "|v−| 1st": r.pred1_impact_speed,
             "|v−| 2nd": r.pred2_impact_speed, "|v−| sim": r.sim_impact_speed}
            for r in df.itertuples()]
    e1 = (df.pred1_peak - df.sim_peak).abs()
    e2 = (df.pred2_peak - df.sim_peak).abs()
    return FigureResult("fig10", fig, {"fig10_sim": df, "fig10_pred": cv}, rows, dict(FIG9),
                        [*_AMPLITUDE_CONVENTIONS,
                         f"Δ sampled at {', '.join(f'{d:g}' for d in FIG10_DELTAS)} "
                         "(the paper's range is not stated)"],
                        ["the first-order amplitude does not depend on Δ; the simulated peak "
                         "grows with Δ (about one for one) and the second order follows it to "
                         f"within {e2.max():.2g} over the whole range",
                         "the impact speed hardly depends on Δ (it rises by 1 % up to Δ = 0.1 "
                         "and falls beyond); there the second order is better than the first "
                         "only for Δ ≤ 0.1"],
                        {"peak_err1": e1.tolist(), "peak_err2": e2.tolist(),
                         "v_err1": (df.pred1_impact_speed - df.sim_impact_speed).abs().tolist(),
                         "v_err2": (df.pred2_impact_speed - df.sim_impact_speed).abs().tolist()})


@register("fig12", "Errors of the stationary amplitude against Delta, with fitted orders")
def fig12(progress=None) -> FigureResult:
    df = _amplitude_sweep(FIG12_DELTAS, progress, "fig12")
    d = df.Delta.to_numpy()
    p1 = np.abs(df.pred1_peak - df.sim_peak).to_numpy()
    p2 = np.abs(df.pred2_peak - df.sim_peak).to_numpy()
    v1 = np.abs(df.pred1_impact_speed - df.sim_impact_speed).to_numpy()
    v2 = np.abs(df.pred2_impact_speed - df.sim_impact_speed).to_numpy()
    big = d >= 0.05
    k = {"peak1": fit_order(d, p1), "peak2": fit_order(d, p2), "v1": fit_order(d, v1),
         "v2": fit_order(d, v2), "peak1_big": fit_order(d[big], p1[big]),
         "peak2_big": fit_order(d[big], p2[big]), "v2_big": fit_order(d[big], v2[big])}
    # the Delta-independent part: the second-order correction of the amplitude at Delta = 0
    m0 = catalog_model("friction-stop", **dict(FIG9, Delta=0.0))
    n10, n20 = stationary(m0, 1).nontrivial[0], stationary(m0, 2).nontrivial[0]
    floor_v = abs(n20.impact_speed - n10.impact_speed)
    fig, axes = _fig(11.0, 4.6, 1, 2)
    for ax, (e1, e2, k1, k2, what) in zip(axes.ravel(), [
            (p1, p2, k["peak1"], k["peak2"], "(i) peak distance max(Δ − s)"),
            (v1, v2, k["v1"], k["v2"], "(ii) impact speed |v−| = A(jπ−)")], strict=True):
        ax.loglog(d, e1, "o", mfc="none", color="C0", ms=7,
                  label=f"first order (40), slope {k1:.2f}")
        ax.loglog(d, e2, "s", mfc="none", color="k", ms=6,
                  label=f"second order (81), slope {k2:.2f}")
        ax.loglog(d, d, **_P1, label="|Δ|")
        ax.loglog(d, d**2, **_P2, label="Δ²")
        ax.set_xlabel("equilibrium-to-stop distance Δ")
        ax.set_ylabel("absolute error of the stationary amplitude")
        ax.set_title(what, fontsize=10)
        ax.legend(fontsize=8, loc="lower right")
    fig.suptitle("Fig. 12: errors of the stationary amplitude against Δ (parameters of Fig. 9); "
                 "slopes fitted by least squares in log-log", fontsize=11)
    _tick(progress, "fig12")
    rows = [{"Δ": a, "peak err 1st": b, "peak err 2nd": c, "|v−| err 1st": e, "|v−| err 2nd": f}
            for a, b, c, e, f in zip(d, p1, p2, v1, v2, strict=True)]
    rows.append({"Δ": "fitted slope (all Δ)", "peak err 1st": k["peak1"],
                 "peak err 2nd": k["peak2"], "|v−| err 1st": k["v1"], "|v−| err 2nd": k["v2"]})
    rows.append({"Δ": "fitted slope (Δ ≥ 0.05)", "peak err 1st": k["peak1_big"],
                 "peak err 2nd": k["peak2_big"], "|v−| err 1st": math.nan,
                 "|v−| err 2nd": k["v2_big"]})
    notes = [
        f"peak distance (the paper's quantity, convention (i)): first-order slope "
        f"{k['peak1']:.2f} ({k['peak1_big']:.2f} for Δ ≥ 0.05), as the paper's 'error ~ Δ'; "
        f"second-order slope {k['peak2']:.2f} ({k['peak2_big']:.2f} for Δ ≥ 0.05), the paper "
        "claims 2. The errors are O(ε) and O(ε²) with ε = max(|Δ|, |h_i|, 1 − R), not pure "
        "powers of Δ: h1, h2, h3 and 1 − R are held fixed, so both errors level off at a "
        "Δ-independent floor for small Δ (first order ≈ 0.013 at Δ → 0), which flattens the "
        "fitted slopes; the second-order error at small Δ is at the level of the neglected "
        "O(ε³) terms",
        "impact speed (convention (ii)): the first-order error is flat in Δ "
        f"(slope {k['v1']:.2f}): "
        f"it is the (h, 1 − R) part of A12∞ ε (at Δ = 0 the second-order correction is "
        f"{floor_v:.4f}, the first-order error {v1[0]:.4f} at Δ = {d[0]:g}), not a Δ effect; "
        f"the second-order error grows like Δ^{k['v2_big']:.2f} for Δ ≥ 0.05 and changes sign "
        "near Δ = 0.02",
    ]
    return FigureResult("fig12", fig, {"fig12": df}, rows, dict(FIG9),
                        [*_AMPLITUDE_CONVENTIONS,
                         "slopes: least-squares fit of log(error) against log(Δ)"],
                        notes, {**k, "p1": p1.tolist(), "p2": p2.tolist(), "v1_values": v1.tolist(),
                                "v2": v2.tolist(), "floor_v": floor_v})


# ------------------------------------------------------------------------------------- Fig. 11
FIG11_H1 = (-0.01, -0.02, -0.04, -0.06, -0.08, -0.1, -0.15, -0.2)


@register("fig11", "Two-stop friction oscillator: stationary frequency against -h1")
def fig11(progress=None) -> FigureResult:
    hh = np.linspace(-0.005, -0.2, 60)
    curve = []
    for h in hh:
        st = stationary(catalog_model("friction-clearance", **dict(FIG11, h1=h)), 1)
        curve.append((h, st.nontrivial[0].frequency if st.nontrivial else math.nan,
                      st.nontrivial[0].x["E"] if st.nontrivial else math.nan))
    cv = pd.DataFrame(curve, columns=["h1", "omega_pred", "E_pred"])
    # second order (beyond the paper): numeric averaging of the energy form (no closed form)
    hh2 = np.linspace(-0.005, -0.2, 14)
    cv2 = pd.DataFrame([(h, stationary(catalog_model("friction-clearance", **dict(FIG11, h1=h)),
                                       2).nontrivial[0].frequency) for h in hh2],
                       columns=["h1", "omega_pred2"])
    _tick(progress, "fig11 second order")
    rows, sims = [], []
    for h in FIG11_H1:
        m = catalog_model("friction-clearance", **dict(FIG11, h1=h))
        st = stationary(m, 1)
        w2 = stationary(m, 2).nontrivial[0].frequency
        _, meas = simulate_to_stationarity(m, 0.0, 1.2, t_chunk=1000.0, t_max=10000.0,
                                           tol=1e-7, window=100)
        w = st.nontrivial[0].frequency
        sims.append({"h1": h, "omega_pred": w, "omega_pred2": w2, "omega_sim": meas.frequency,
                     "E_pred": st.nontrivial[0].x["E"], "status": meas.status})
        rows.append({"-h1": -h, "ω pred (57)": w, "ω 2nd order": w2, "ω sim": meas.frequency,
                     "rel err": (w - meas.frequency) / meas.frequency,
                     "rel err 2nd": (w2 - meas.frequency) / meas.frequency,
                     "ε = 1−R² + |h1|": 1 - FIG11["R"] ** 2 + abs(h)})
        _tick(progress, f"fig11 h1 = {h:g}")
    sd = pd.DataFrame(sims)
    fig, axes = _fig(7.5, 4.2)
    ax = axes[0, 0]
    ax.plot(-cv.h1, cv.omega_pred, label="first-order prediction (57)", **_P1)
    ax.plot(-cv2.h1, cv2.omega_pred2, color="C1", ls=":", lw=1.6,
            label="second order (numeric averaging)")
    ax.plot(-sd.h1, sd.omega_sim, "o", mfc="none", color="C3", ms=6,
            label="simulation of (43): π / mean impact interval")
    ax.set_xlabel("energy input −h1")
    ax.set_ylabel("stationary frequency ω̃")
    ax.set_title("Fig. 11: Δ = 1, R = 0.95, h2 = h3 = 0", fontsize=10)
    ax.legend(fontsize=8)
    rel = ((sd.omega_pred - sd.omega_sim) / sd.omega_sim).abs()
    rel2 = ((sd.omega_pred2 - sd.omega_sim) / sd.omega_sim).abs()
    return FigureResult("fig11", fig, {"fig11_pred": cv, "fig11_pred2": cv2, "fig11_sim": sd},
                        rows, dict(FIG11),
                        ["frequency of the simulation: π / mean time between successive "
                         "impacts (two impacts per period 2π/ω̃) over the last 100 impacts",
                         "ω̃ from the stationary energy Ẽ (root of the quadrature-averaged E1, "
                         "Eq. 55 corrected) through T̃ = ∮ dz / sqrt(2(Ẽ − V(z))) (Eq. 56), "
                         "by quadrature; the jump is taken exactly, −(1 − R²)(E − π²/8)"],
                        ["relative error below 1 − R² + |h1| everywhere; it does not vanish as "
                         "h1 → 0 because 1 − R = 0.05 stays fixed",
                         "second order (not in the paper): E2 of the energy form by numeric "
                         "averaging (quadrature of the order-2 recursion); its relative error "
                         "is O(ε²)"],
                        {"rel": rel.tolist(), "rel2": rel2.tolist(), "h1": list(FIG11_H1)})
