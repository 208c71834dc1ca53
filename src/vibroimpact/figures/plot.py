"""The pictures of the paper's figures, drawn from the numbers of a :class:`FigureResult`.

One plot function per figure, ``plot_figN(result, ax=None) -> matplotlib.figure.Figure``;
matplotlib is imported at the first call. Styles as in the paper: prediction solid, second order
dotted, simulation dashed or circles.
"""

from __future__ import annotations

import numpy as np

from ..errors import VibroImpactError
from .registry import FigureResult, register_plot

__all__ = ["plot_fig1", "plot_fig3", "plot_fig5", "plot_fig6", "plot_fig8", "plot_fig9",
           "plot_fig10", "plot_fig11", "plot_fig12"]

_SIM = dict(color="C3", ls="--", lw=1.3)
_P1 = dict(color="C0", ls="-", lw=1.3)
_P2 = dict(color="k", ls=":", lw=1.6)
_PSI = dict(color="C2", ls="-.", lw=1.2)


def _axes(ax, w, h, rows=1, cols=1, **kw):
    """(figure, axes of shape (rows, cols)): new, or the given ``ax`` reshaped."""
    if ax is None:
        from matplotlib.figure import Figure

        fig = Figure(figsize=(w, h), layout="constrained")
        return fig, fig.subplots(rows, cols, squeeze=False, **kw)
    axes = np.asarray(ax, dtype=object)
    if axes.size != rows * cols:
        raise VibroImpactError(f"this figure has {rows * cols} panel(s): pass ax as "
                               f"{'an Axes' if rows * cols == 1 else f'{rows * cols} Axes'}, "
                               f"got {axes.size}")
    axes = axes.reshape(rows, cols)
    return axes[0, 0].figure, axes


@register_plot("fig1")
def plot_fig1(res: FigureResult, ax=None):
    df = res.data["fig1"]
    fig, axes = _axes(ax, 7.5, 3.2)
    ax = axes[0, 0]
    ax.plot(df.t, df.s_pred, label="s(t) = A|sin(t + θ)| (prediction, Eq. 2)", **_P1)
    ax.plot(df.t, df.z_unfolded, color="C2", ls="--", lw=1.2,
            label="unfolding z(t), s = |z| (Eq. 3)")
    ax.plot(df.t[::20], df.s_sim[::20], "o", ms=3.5, mfc="none", color="C3", label="simulation")
    ax.axhline(0, color="0.5", lw=0.8)
    ax.set_xlabel("time t")
    ax.set_ylabel("s, z")
    ax.set_title("Fig. 1(b): elastic impacts at the stop s = 0, (A, θ) = (1, 0)", fontsize=10)
    ax.set_ylim(-1.15, 1.75)  # room above the curves for the legend
    ax.legend(fontsize=8, loc="upper center", ncol=3, frameon=False)
    return fig


@register_plot("fig3")
def plot_fig3(res: FigureResult, ax=None):
    fig, axes = _axes(ax, 11.0, 7.0, 2, 2)
    for ax, (lab, n) in zip(axes.ravel(), res.numbers.items(), strict=True):
        df = res.data[f"fig3{lab[1]}"]
        p = res.parameters[lab]
        D, ts = n["Delta"], n["t_star"]
        ax.plot(df.t, df.s_eq22, label=f"Eq. (22) as printed (flow in t): error {n['err22']:.2g}",
                **_P1)
        ax.plot(df.t, df.s_pred1, label=f"ψ form A(ψ), t = ψ − θ: error {n['err1']:.2g}",
                **_PSI)
        ax.plot(df.t, df.s_sim, label="simulation of (11)", **_SIM)
        ax.axhline(-D, color="0.5", lw=0.8, label="stop s = −Δ")
        ax.set_xlim(0, ts)
        lo = min(float(df.s_sim.min()), -D)
        hi = max(float(df.s_sim.max()), float(df.s_eq22.max()))
        ax.set_ylim(lo - 0.05 * (hi - lo), hi + 0.45 * (hi - lo))  # room for the legend
        ax.set_xlabel("time t")
        ax.set_ylabel("s(t)")
        ax.set_title(f"{lab} Δ = {D:g}, 1−R = {1 - p['R']:.2g}, β = {p['beta']:g}; "
                     f"t* = {ts:.3g}", fontsize=9)
        ax.legend(fontsize=7, loc="upper right", ncol=2, frameon=False)
    fig.suptitle("Fig. 3: s(t), t ∈ [0, t*], (C1, C2) = (1, 0); ε = 0.01; first-order "
                 "solutions, max error on [0, t*]", fontsize=11)
    return fig


@register_plot("fig5")
def plot_fig5(res: FigureResult, ax=None):
    fig, axes = _axes(ax, 11.0, 3.8, 1, 2)
    a, b, bp = res.data["fig5a"], res.data["fig5b"], res.data["fig5b_pred"]
    D, R = res.parameters["Delta"], res.parameters["R"]
    ax = axes[0, 0]
    ax.plot(a.z, a.Pi, label="Π(z) = arcsin(sin z)  (Eq. 24)", **_P1)
    ax.plot(a.z, a.M, color="C2", ls="--", lw=1.2, label="M(z) = dΠ/dz = sgn(cos z)")
    ax.set_xlabel("z")
    ax.set_ylabel("Π, M")
    ax.set_title("(a)", fontsize=10)
    ax.set_ylim(-1.75, 2.4)  # room above the curves for the legend
    ax.legend(fontsize=8, loc="upper center", ncol=2, frameon=False)
    ax = axes[0, 1]
    ax.plot(b.t, b.s_sim, label="s(t), simulation", **_SIM)
    ax.plot(b.t, b.z_sim, color="C2", lw=1.2, label="unfolding z(t) of the simulation (Eq. 25)")
    ax.plot(bp.t, bp.z_pred, label="z1(t), first-order prediction (31)", **_P1)
    for d in (-D, D):
        ax.axhline(d, color="0.5", lw=0.8)
    ax.set_xlabel("time t")
    ax.set_ylabel("s, z")
    ax.set_title(f"(b) mass in a clearance, R = {R:g}, Δ = {D:g}, s(0) = 0, s'(0) = 1",
                 fontsize=10)
    ax.legend(fontsize=8, loc="upper left")
    return fig


@register_plot("fig6")
def plot_fig6(res: FigureResult, ax=None):
    df = res.data["fig6"]
    R, D = res.parameters["R"], res.parameters["Delta"]
    fig, axes = _axes(ax, 11.0, 6.0, 2, 1, sharex=True)
    ax = axes[0, 0]
    ax.plot(df.t, df.s_pred, label="prediction (32), first order", **_P1)
    ax.plot(df.t, df.s_sim, label="simulation of (23)", **_SIM)
    for d in (-D, D):
        ax.axhline(d, color="0.5", lw=0.8)
    ax.set_ylabel("position s")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title(f"Fig. 6: mass in a clearance 2Δ, R = {R}, Δ = {D:g}, s(0) = 0, s'(0) = 1",
                 fontsize=10)
    ax = axes[1, 0]
    ax.plot(df.t, df.v_pred, label="prediction, first order", **_P1)
    ax.plot(df.t, df.v_sim, label="simulation", **_SIM)
    ax.set_ylabel("velocity ds/dt")
    ax.set_xlabel("time t")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


@register_plot("fig8")
def plot_fig8(res: FigureResult, ax=None):
    df = res.data["fig8"]
    D = res.parameters["Delta"]
    fig, axes = _axes(ax, 11.0, 6.0, 2, 1, sharex=True)
    ax = axes[0, 0]
    ax.plot(df.t, df.s, label="s(t)", **_SIM)
    ax.plot(df.t, df.z, color="C0", lw=1.2, label="z(t), s = Δ − |z|")
    ax.axhline(D, color="0.5", lw=0.8, label="stop s = Δ")
    ax.set_ylabel("displacement")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.set_title("Fig. 8: friction oscillator (33) with a near-elastic stop, parameters of "
                 "Fig. 9; simulation", fontsize=10)
    ax = axes[1, 0]
    ax.plot(df.t, df.v, label="ds/dt: jumps by (1 + R)|v−| at impacts", **_SIM)
    ax.plot(df.t, df.zdot, color="C0", lw=1.2, label="dz/dt: jumps by (1 − R)|v−| only")
    ax.set_ylabel("velocity")
    ax.set_xlabel("time t")
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


@register_plot("fig9")
def plot_fig9(res: FigureResult, ax=None):
    df = res.data["fig9"]
    t_a = res.numbers["t_a"]
    p = res.parameters
    fig, axes = _axes(ax, 11.0, 3.8)
    ax = axes[0, 0]
    ax.plot(df.t - t_a, df.s_pred1, label="first order (42)", **_P1)
    ax.plot(df.t - t_a, df.s_pred2, label="second order (81)", zorder=3, **_P2)
    ax.plot(df.t - t_a, df.s_sim, label="simulation of (33)", **_SIM)
    ax.axhline(p["Delta"], color="0.5", lw=0.8, label="stop s = Δ")
    ax.set_xlabel(f"time t − {t_a:.1f} (stationary motion; phase aligned at an impact)")
    ax.set_ylabel("displacement s")
    ax.set_title(f"Fig. 9: h1 = {p['h1']:g}, h2 = {p['h2']:g}, h3 = {p['h3']:g}, "
                 f"R = {p['R']:g}, Δ = {p['Delta']:g}".replace("-", "−"), fontsize=10)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


@register_plot("fig10")
def plot_fig10(res: FigureResult, ax=None):
    df, cv = res.data["fig10_sim"], res.data["fig10_pred"]
    p = res.parameters
    fig, axes = _axes(ax, 11.0, 4.2, 1, 2)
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
    fig.suptitle(f"Fig. 10: stationary amplitude against Δ; h1 = {p['h1']:g}, h2 = {p['h2']:g}, "
                 f"h3 = {p['h3']:g}, R = {p['R']:g}".replace("-", "−"), fontsize=11)
    return fig


@register_plot("fig11")
def plot_fig11(res: FigureResult, ax=None):
    cv, cv2, sd = res.data["fig11_pred"], res.data["fig11_pred2"], res.data["fig11_sim"]
    p = res.parameters
    fig, axes = _axes(ax, 7.5, 4.2)
    ax = axes[0, 0]
    ax.plot(-cv.h1, cv.omega_pred, label="first-order prediction (57)", **_P1)
    ax.plot(-cv2.h1, cv2.omega_pred2, color="C1", ls=":", lw=1.6,
            label="second order (numeric averaging)")
    ax.plot(-sd.h1, sd.omega_sim, "o", mfc="none", color="C3", ms=6,
            label="simulation of (43): π / mean impact interval")
    ax.set_xlabel("energy input −h1")
    ax.set_ylabel("stationary frequency ω̃")
    ax.set_title(f"Fig. 11: Δ = {p['Delta']:g}, R = {p['R']:g}, h2 = h3 = 0", fontsize=10)
    ax.legend(fontsize=8)
    return fig


@register_plot("fig12")
def plot_fig12(res: FigureResult, ax=None):
    df = res.data["fig12"]
    k = res.numbers
    d = df.Delta.to_numpy()
    fig, axes = _axes(ax, 11.0, 4.6, 1, 2)
    for ax, (e1, e2, k1, k2, what) in zip(axes.ravel(), [
            (k["p1"], k["p2"], k["peak1"], k["peak2"], "(i) peak distance max(Δ − s)"),
            (k["v1_values"], k["v2_values"], k["v1"], k["v2"], "(ii) impact speed |v−| = A(jπ−)")],
            strict=True):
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
    return fig
