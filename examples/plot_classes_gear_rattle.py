"""
Gear rattle: the rattle / no-rattle boundary and the frequency response off-centre
==================================================================================

Run as a script: ``python examples/plot_classes_gear_rattle.py [out.png]``.

``examples/gear_rattle.toml``: s'' + 2 beta s' + s = f0 + q cos(Omega t) in the backlash
-D1 <= s <= D2.

Left, :func:`vibroimpact.analysis.rattle.rattle_boundary` at Omega = 2: the exact no-rattle
boundary ``q*(f0) = |D(Omega)| min(D2 - f0, D1 + f0)`` (above it no impact-free motion exists, every
motion rattles) and the fold q_fold(f0) of the two-sided rattling branch from first-order
averaging (above it a rattling motion exists; shaded: both coexist).  Markers: simulations
started on the linear steady motion (o: stays impact-free, x: rattles) and on the averaged
rattling motion (+: keeps rattling, square: rattling dies out).

Right, :func:`vibroimpact.frequency_response` with the equilibrium at the centre of the backlash
(f0 = 0.25) and off-centre by 0.25 (f0 = 0: stop distances 1 and 1.5, alternating jumps),
stable (solid) and unstable (dashed) branches, the backbones Omega = omega(a) (dotted), and a
quasi-static simulated sweep up in Omega for f0 = 0 (dots).  Where the arc nearly grazes a stop
(impact speed below a/4) the averaged branches are left out: the theory does not hold there.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vibroimpact as vi
from vibroimpact.analysis.rattle import rattle_boundary

# the directory of the model files: beside this script (run as a script or by the gallery)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()


def _lower(sol):
    """|s'-| at the lower stop, where the simulations start (one speed when centred)."""
    return sol.impact_speed if sol.impact_speed_lower is None else sol.impact_speed_lower


def _rattles(m, s0, v0, t0, t_end):
    """True when the simulated motion still impacts in the last third of [t0, t_end]."""
    tr = vi.simulate(m, s0, v0, t_end, t0=t0)
    return bool(np.any(tr.impacts.t > t0 + 2 * (t_end - t0) / 3))


def boundary_panel(ax, m, W):
    b = m.values["beta"]
    rb = rattle_boundary(m, Omega=W, points=41)
    rb.plot(ax, legend=False)
    ax.set_yscale("log")
    ax.set_ylim(0.02, 8)
    H = np.hypot(1 - W**2, 2 * b * W)
    lag = np.arctan2(2 * b * W, 1 - W**2)
    ts = (np.pi / 2 + lag) / W          # the linear steady motion passes s = f0 downwards
    rate = m.values["beta"] + (1 - m.values["R"]) / np.pi
    settle = 30 / rate
    for f in (-0.6, -0.2, 0.25, 0.7, 1.1):
        qf = float(rattle_boundary(m, [f], Omega=W).q_fold[0])
        for q in np.geomspace(0.03, 6, 7):
            mq = m.with_params(f0=f, q=q, Omega=W)
            X = q / H
            lin = _rattles(mq, f, -X * W, ts, ts + settle)
            ax.plot(f - 0.03, q, "rx" if lin else "bo", ms=4, mfc="none")
            if not math.isfinite(qf):
                continue
            st = vi.stationary(mq.with_params(q=max(q, 1.1 * qf)))
            stable = [s for s in st.solutions if s.stable]
            if not stable:
                continue
            s = stable[0]
            t0 = (-s.x["chi"] / W) % (2 * np.pi / W)
            keep = _rattles(mq, -m.values["D1"], m.values["R"] * _lower(s), t0, t0 + settle)
            ax.plot(f + 0.03, q, "m+" if keep else "gs", ms=5, mfc="none")
    for mk, lab in (("rx", "linear start: rattles"), ("bo", "linear start: no impact"),
                    ("m+", "rattling start: keeps rattling"),
                    ("gs", "rattling start: dies out")):
        ax.plot([], [], mk, mfc="none", label=lab)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=2)


def response_panel(ax, m):
    for f0, col in ((0.25, "C0"), (0.0, "C3")):
        mf = m.with_params(f0=f0)
        fr = vi.frequency_response(mf, omega=(1.45, 2.2))
        for br in fr.branches:
            # the parts where the arc nearly grazes a stop are outside the theory: left out
            ok = np.array(["near-grazing" not in f for f in br.flags])
            ax.plot(np.where(ok, br.omega, np.nan), br.A, "-" if br.stable else "--",
                    color=col, lw=1.4)
        bb = fr.backbone
        ax.plot(bb["omega"], bb["A"], ":", color=col, lw=0.8)
        ax.plot([], [], "-", color=col, label=f"f0 = {f0:g} (d1 = {1 + f0:g}, d2 = {1.5 - f0:g})")
    # the simulated sweep at f0 = 0, from the averaged stable motion at the first Omega
    mf = m.with_params(f0=0.0)
    Ws = np.arange(1.6, 2.1501, 0.05)
    (s,) = [s for s in vi.stationary(mf.with_params(Omega=Ws[0])).solutions if s.stable]
    t0 = (-s.x["chi"] / Ws[0]) % (2 * np.pi / Ws[0])
    s0, v0 = -mf.values["D1"], mf.values["R"] * _lower(s)
    settle = 40 / (mf.values["beta"] + (1 - mf.values["R"]) / np.pi)
    for w in Ws:
        tr = vi.simulate(mf.with_params(Omega=float(w)), s0, v0, t0 + settle, t0=t0)
        te, T = float(tr.t[-1]), 2 * np.pi / w
        sv = tr(np.linspace(te - 20 * T, te, 2001))
        ax.plot(w, np.mean(np.hypot(sv[0], sv[1])), "k.", ms=5)
        t0, s0, v0 = w * te / (w + 0.05), float(tr.s[-1]), float(tr.v[-1])   # Omega t continuous
    ax.plot([], [], "k.", label="simulated sweep up, f0 = 0")
    ax.set_xlabel(r"$\Omega$")
    ax.set_ylabel(r"amplitude $a = |(s - f_0, \dot s)|$ (time mean)")
    ax.set_title(f"frequency response, beta = {m.values['beta']:g}, q = {m.values['q']:g}, "
                 f"R = {m.values['R']:g}", fontsize=9)
    ax.set_ylim(1.2, 2.0)
    ax.legend(fontsize=7, loc="upper left")


def main(path=None):
    m = vi.load_model(HERE / "gear_rattle.toml")
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(12, 4.6), layout="constrained")
    boundary_panel(a1, m.with_params(R=0.97), 2.0)
    response_panel(a2, m.with_params(beta=0.01, q=0.075, R=0.985))
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
    return fig


if __name__ == "__main__":
    main(*sys.argv[1:])
