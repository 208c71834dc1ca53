"""
The bouncing ball averaged: the slow flow against the simulator and the closed form
===================================================================================

Run as a script: ``python examples/plot_classes_bouncing_ball_averaging.py [out.png]``.

``examples/bouncing_ball.toml`` with 1 - R = eps and a = 2 a_1 (g = Omega = 1), near the
period-1 orbits (flight time T). ``vibroimpact.transform(model, n=1)`` takes the ballistic chain
(take-off speed V and the angle phi of each flight, slow phase chi = 2 phi - Omega t, resonance
zone V = V_r + sqrt(eps) xi), averaged at orders 1-3 by ``vibroimpact.average``.

Left: the take-off speed relative to the table after each impact, from a start off the orbit:
the simulator (dots) and the averaged flows (lines). The first-order flow is conservative and
circles the orbit; from the second order the loss at the impacts draws it in, as the simulator.
Right: the error of the averaged stable period-1 motion (relative take-off speed, table phase
at the impact, impact-map multipliers) against the closed form, as eps -> 0: the slopes are
at least those of the resonance-zone theory, eps^((N+1)/2) for the speed and the multipliers
and eps^(N/2) for the phase (at order 2 the phase is that of order 1: its O(eps) error is
corrected at order 3).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vibroimpact as vi
from vibroimpact.analysis.ballistic_flow import ballistic_stationary, ballistic_transient

# the directory of the model files: beside this script (run as a script or by the gallery)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()


def ball(eps):
    """1 - R = eps, a = 2 a_1 with a_1 = (1 - R) pi g/((1 + R) Omega^2)."""
    R = 1 - eps
    return vi.load_model(HERE / "bouncing_ball.toml").with_params(
        g=1.0, Omega=1.0, R=R, a=2 * (1 - R) * np.pi / (1 + R))


def closed_form(m):
    """(theta, relative take-off speed, multipliers) of the stable period-1 orbit: V = g T/2,
    a Omega^2 cos(theta) = (1 - R) pi g/(1 + R), det = R^2,
    trace = 1 + R^2 - (1 + R)^2 a Omega^2 sin(theta)/g."""
    g, a, W, R = (m.values[k] for k in ("g", "a", "Omega", "R"))
    th = np.arccos((1 - R) * np.pi * g / ((1 + R) * a * W**2))
    lam = np.roots([1.0, -(1 + R**2 - (1 + R) ** 2 * a * W**2 * np.sin(th) / g), R**2])
    return th, g * np.pi / W - a * W * np.cos(th), lam


def main(path=None):
    fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
    # left: the approach to the orbit
    m = ball(0.02)
    th, v_orbit, _ = closed_form(m)
    v0, K = 1.07 * v_orbit, 150
    sim = vi.simulate(m, 0.0, v0, th + (K + 0.5) * 2 * np.pi, t0=th)
    ax.plot(np.arange(1, K + 1), sim.impacts.v_plus[:K], "k.", ms=3, label="simulator")
    for N, style in ((1, ":"), (2, "--"), (3, "-")):
        p = ballistic_transient(m, th, v0, K, order=N)
        ax.plot(np.arange(1, len(p.t) + 1), p.take_off_speed, style, lw=1.2,
                label=f"averaged, order {N}")
    ax.axhline(v_orbit, color="0.6", lw=0.8, label="closed-form orbit")
    ax.set_xlabel("impact k")
    ax.set_ylabel("take-off speed u'+ relative to the table")
    ax.set_title("approach to the period-1 orbit, 1 - R = 0.02, a = 2 a_1", fontsize=9)
    ax.legend(fontsize=7)
    # right: the stationary errors as eps -> 0
    eps = np.array([0.04, 0.02, 0.01, 0.005])
    marks = {"take-off speed": "o", "phase": "s", "multipliers": "^"}
    for N, color in ((1, "C0"), (2, "C1"), (3, "C2")):
        err = {k: [] for k in marks}
        for e in eps:
            mm = ball(e)
            th, v_rel, lam = closed_form(mm)
            s = next(s for s in ballistic_stationary(mm, 1, N).solutions if np.sin(s.theta) > 0)
            err["take-off speed"].append(abs(s.take_off_speed - v_rel))
            err["phase"].append(abs(np.angle(np.exp(1j * (s.theta - th)))))
            err["multipliers"].append(max(min(abs(np.array(s.multipliers) - r)) for r in lam))
        for k, mk in marks.items():
            bx.loglog(eps, err[k], mk + "-", color=color, ms=4,
                      label=f"order {N}, {k}" if N == 1 or k == "take-off speed" else None)
    for q, c in ((1.0, 1.5e-1), (1.5, 3e-3), (2.0, 1.5e-4)):
        ref = c * (eps / eps[0]) ** q
        bx.loglog(eps, ref, color="0.7", lw=0.7, zorder=0)
        bx.text(eps[0] * 1.05, ref[0], f"eps^{q:g}", fontsize=7, color="0.4", va="center")
    bx.set_xlabel("eps (1 - R = eps, a = 2 a_1)")
    bx.set_xlim(eps[-1] / 1.2, eps[0] * 1.6)
    bx.set_xticks(eps, [f"{e:g}" for e in eps], minor=False)
    bx.set_xticks([], minor=True)
    bx.set_ylabel("error against the closed form")
    bx.set_title("stationary motion: o speed, s phase, ^ multipliers", fontsize=9)
    bx.legend(fontsize=6, ncol=2)
    fig.tight_layout()
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
    return fig


if __name__ == "__main__":
    main(*sys.argv[1:])
