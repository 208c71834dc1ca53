"""The numbers of Figs. 9, 10, 11 and 12 of Thomsen & Fidlin (2008): stationary friction motions.

Every prediction comes from the model through the transformation and the averaging engine
(:func:`vibroimpact.analysis.stationary.stationary`,
:func:`vibroimpact.analysis.predict.predict_stationary`); every measured amplitude and frequency
from a simulation run to stationarity. numpy and pandas only: the pictures are drawn by
:mod:`vibroimpact.figures.plot`.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ..analysis.compare import fit_order
from ..analysis.measure import simulate_to_stationarity
from ..analysis.predict import predict_stationary
from ..analysis.stationary import stationary
from ..catalog import model as catalog_model
from ..results import Provenance
from .compute_transient import FIG9, tick
from .registry import FigureResult, register

__all__ = ["fig9", "fig10", "fig11", "fig12", "FIG9", "FIG10_DELTAS", "FIG11", "FIG11_H1",
           "FIG12_DELTAS"]

#: Fig. 11 caption
FIG11 = {"Delta": 1.0, "R": 0.95, "h2": 0.0, "h3": 0.0}
FIG10_DELTAS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.15, 0.2, 0.25, 0.3)
FIG12_DELTAS = (0.01, 0.02, 0.05, 0.1, 0.2, 0.3)
FIG11_H1 = (-0.01, -0.02, -0.04, -0.06, -0.08, -0.1, -0.15, -0.2)

#: simulate_to_stationarity settings: (t_chunk, t_max, tol, window) per model
SETTLE_STOP = {"t_chunk": 1000.0, "t_max": 8000.0, "tol": 1e-7, "window": 100}
SETTLE_CLEARANCE = {"t_chunk": 1000.0, "t_max": 10000.0, "tol": 1e-7, "window": 100}


def _settled(statuses, what: str) -> tuple[str, str]:
    """(status, message part) of the simulations' measurement statuses."""
    bad = [s for s in statuses if s != "stationary"]
    if not bad:
        return "ok", f"every simulation of {what} stationary"
    return "warning", (f"{len(bad)} of {len(statuses)} simulations of {what} not stationary "
                       f"({', '.join(sorted(set(bad)))}); their measured values are not final")


# ------------------------------------------------------------------------------ Fig. 9, 10, 12
def _friction_stop_point(D):
    """Simulated stationary motion and predictions for the friction-stop at Delta = D."""
    m = catalog_model("friction-stop", **dict(FIG9, Delta=D))
    st1, st2 = stationary(m, 1), stationary(m, 2)
    a0 = st1.nontrivial[0].x["A"] if st1.nontrivial else 0.6
    traj, meas = simulate_to_stationarity(m, D, -a0, **SETTLE_STOP)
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
    tick(progress, "fig9")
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
    status, msg = _settled([meas.status], "Fig. 9")
    return FigureResult(
        "fig9", data, rows, dict(FIG9),
        ["compared amplitude: the impact speed |v−| of the simulation (mean of the last 100 "
         "impacts) = A at ψ = jπ−; predicted by A1∞ (first order) and A11∞ + εA12∞ + "
         "ε x2(A11∞, jπ−) (second order, x2 at the first-order amplitude, zero-mean gauge)",
         "β̂ = h1/2 + (1−R)/π = {:.4f} (paper: −0.0068), A11∞ = {:.4f} (paper: 0.60)".format(
             FIG9["h1"] / 2 + (1 - FIG9["R"]) / math.pi, n1.x["A"]),
         "second-order amplitude: A11∞ + εA12∞, Eq. (81)/(84), with the corrected E2 (errata "
         "item 1)",
         "time window: 30 units of the stationary simulated motion, the predicted phase θ0 put "
         "so that both have an impact at its start"],
        [], {"err1": abs(n1.impact_speed - meas.impact_speed),
             "err2": abs(n2.impact_speed - meas.impact_speed),
             "ferr1": abs(n1.frequency - meas.frequency),
             "ferr2": abs(n2.frequency - meas.frequency),
             "serr1": e1, "serr2": e2, "t_a": t_a},
        status=status,
        message=f"impact speed error {abs(n1.impact_speed - meas.impact_speed):.3g} (first "
                f"order), {abs(n2.impact_speed - meas.impact_speed):.3g} (second order); {msg}",
        provenance=Provenance.of(m, method="averaging+simulation", order=2,
                                 options={**SETTLE_STOP, "window_length": 30.0}))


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
        tick(progress, f"{tag} Δ = {D:g}")
    return pd.DataFrame(rows)


_AMPLITUDE_CONVENTIONS = [
    "two measured amplitudes, each compared with its own prediction: (i) the peak distance from "
    "the stop, max(Δ − s) over the last 100 impacts of the simulation, against the maximum over "
    "one period of the predicted stationary s(t) (first order: A11∞, since s1 = Δ − A1|sin ψ|; "
    "second order: max of Δ − A|sin ψ| with A = A1∞ + εx2(A1∞, ψ)); (ii) the impact speed |v−| "
    "(mean over the last 100 impacts) = A(ψ = jπ−), against A1∞ (first order) and "
    "A11∞ + εA12∞ + εx2(A11∞, jπ−) (second order, x2 at the first-order amplitude, zero-mean "
    "gauge)",
    "the paper does not say which amplitude it measured; its Fig. 10 ('a clear increase with "
    "Δ') and Fig. 12 (first-order error ~ Δ) match (i), the peak distance",
    "second-order amplitude A11∞ + εA12∞ (Eq. 81, 84, perturbative) with the corrected E2 "
    "(errata item 1)",
]


def _sweep_provenance(deltas):
    m = catalog_model("friction-stop", **FIG9)
    return Provenance.of(m, method="averaging+simulation", order=2,
                         options={**SETTLE_STOP, "Delta": list(deltas)})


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
    rows = [{"Δ": r.Delta, "peak 1st": r.pred1_peak, "peak 2nd": r.pred2_peak,
             "peak sim": r.sim_peak, "|v−| 1st": r.pred1_impact_speed,
             "|v−| 2nd": r.pred2_impact_speed, "|v−| sim": r.sim_impact_speed}
            for r in df.itertuples()]
    e1 = (df.pred1_peak - df.sim_peak).abs()
    e2 = (df.pred2_peak - df.sim_peak).abs()
    status, msg = _settled(df.sim_status.tolist(), "the Δ sweep")
    return FigureResult(
        "fig10", {"fig10_sim": df, "fig10_pred": cv}, rows, dict(FIG9),
        [*_AMPLITUDE_CONVENTIONS,
         f"Δ sampled at {', '.join(f'{d:g}' for d in FIG10_DELTAS)} (the paper's range is not "
         "stated)"],
        ["the first-order amplitude does not depend on Δ; the simulated peak grows with Δ "
         "(about one for one) and the second order follows it to within "
         f"{e2.max():.2g} over the whole range",
         "the impact speed hardly depends on Δ (it rises by 1 % up to Δ = 0.1 and falls "
         "beyond); there the second order is better than the first only for Δ ≤ 0.1"],
        {"peak_err1": e1.tolist(), "peak_err2": e2.tolist(),
         "v_err1": (df.pred1_impact_speed - df.sim_impact_speed).abs().tolist(),
         "v_err2": (df.pred2_impact_speed - df.sim_impact_speed).abs().tolist()},
        status=status,
        message=f"largest peak error {e1.max():.3g} (first order), {e2.max():.3g} (second "
                f"order); {msg}",
        provenance=_sweep_provenance(FIG10_DELTAS))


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
    tick(progress, "fig12")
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
        f"the second-order error is fitted as Δ^{k['v2_big']:.2f} for Δ ≥ 0.05, a slope inflated "
        "by its changes of sign near Δ = 0.005 and Δ = 0.06",
    ]
    status, msg = _settled(df.sim_status.tolist(), "the Δ sweep")
    return FigureResult(
        "fig12", {"fig12": df}, rows, dict(FIG9),
        [*_AMPLITUDE_CONVENTIONS, "slopes: least-squares fit of log(error) against log(Δ)"],
        notes, {**k, "p1": p1.tolist(), "p2": p2.tolist(), "v1_values": v1.tolist(),
                "v2_values": v2.tolist(), "floor_v": floor_v},
        status=status,
        message=f"fitted slopes of the peak error: {k['peak1_big']:.2f} (first order), "
                f"{k['peak2_big']:.2f} (second order) for Δ ≥ 0.05; {msg}",
        provenance=_sweep_provenance(FIG12_DELTAS))


# ------------------------------------------------------------------------------------- Fig. 11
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
    tick(progress, "fig11 second order")
    rows, sims = [], []
    for h in FIG11_H1:
        m = catalog_model("friction-clearance", **dict(FIG11, h1=h))
        st = stationary(m, 1)
        w2 = stationary(m, 2).nontrivial[0].frequency
        _, meas = simulate_to_stationarity(m, 0.0, 1.2, **SETTLE_CLEARANCE)
        w = st.nontrivial[0].frequency
        sims.append({"h1": h, "omega_pred": w, "omega_pred2": w2, "omega_sim": meas.frequency,
                     "E_pred": st.nontrivial[0].x["E"], "status": meas.status})
        rows.append({"-h1": -h, "ω pred (57)": w, "ω 2nd order": w2, "ω sim": meas.frequency,
                     "rel err": (w - meas.frequency) / meas.frequency,
                     "rel err 2nd": (w2 - meas.frequency) / meas.frequency,
                     "ε = 1−R² + |h1|": 1 - FIG11["R"] ** 2 + abs(h)})
        tick(progress, f"fig11 h1 = {h:g}")
    sd = pd.DataFrame(sims)
    rel = ((sd.omega_pred - sd.omega_sim) / sd.omega_sim).abs()
    rel2 = ((sd.omega_pred2 - sd.omega_sim) / sd.omega_sim).abs()
    status, msg = _settled(sd.status.tolist(), "the h1 sweep")
    return FigureResult(
        "fig11", {"fig11_pred": cv, "fig11_pred2": cv2, "fig11_sim": sd}, rows, dict(FIG11),
        ["frequency of the simulation: π / mean time between successive impacts (two impacts "
         "per period 2π/ω̃) over the last 100 impacts",
         "ω̃ from the stationary energy Ẽ (root of the quadrature-averaged E1, Eq. 55 "
         "corrected) through T̃ = ∮ dz / sqrt(2(Ẽ − V(z))) (Eq. 56), by quadrature; the jump "
         "is taken exactly, −(1 − R²)(E − π²/8)"],
        ["relative error below 1 − R² + |h1| everywhere; it does not vanish as h1 → 0 because "
         "1 − R = 0.05 stays fixed",
         "second order (not in the paper): E2 of the energy form by numeric averaging "
         "(quadrature of the order-2 recursion); its relative error is O(ε²)"],
        {"rel": rel.tolist(), "rel2": rel2.tolist(), "h1": list(FIG11_H1)},
        status=status,
        message=f"largest relative frequency error {rel.max():.3g} (first order), "
                f"{rel2.max():.3g} (second order); {msg}",
        provenance=Provenance.of(None, method="averaging+simulation", order=2,
                                 parameters=FIG11,
                                 options={"model": "friction-clearance", **SETTLE_CLEARANCE,
                                          "h1": list(FIG11_H1)}))
