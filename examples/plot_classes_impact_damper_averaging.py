"""
The impact damper averaged: the light-mass limit, its slow flow and where it holds
==================================================================================

Run as a script: ``python examples/plot_classes_impact_damper_averaging.py [out.png]``.

``examples/impact_damper.toml`` with a light free mass. ``vi.transform(damper, n=1)`` reduces it
to its light-mass limit (``MultibodyOscillator.light_mass_limit``: the free mass in the
clearance moving with the primary's steady motion) and transforms that with the chain
clearance -> velocity -> slow phase ``chi = z - Omega t``; ``vi.average`` gives the slow flow.
Left: the relative impact speed of the symmetric motion with one impact on each wall per forcing
period against Omega (mu = 1e-3, zeta = 0.05, f = 0.03, d = 2, R = 0.9): the closed form of the
damper (``symmetric_orbits``: dots stable, crosses unstable) and the averaged flow of order 2
(lines: solid stable, dashed unstable); shaded where a condition of the limit fails (near the
primary's resonance the clearance's motion is not small against the clearance; at high Omega the
forcing cannot sustain the 1:1 bouncing, X < (1 - R) Delta/pi). Right: the error of the averaged
impact speed of the stable motion against the closed form as eps -> 0 (X = 2 eps Delta,
1 - R = eps, Omega = 1.2, mu = 1e-8): order 1 as eps, orders 2 and 3 as eps**2.
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vibroimpact as vi
from vibroimpact.analysis.free_clearance_flow import FreeClearanceSlowFlow
from vibroimpact.analysis.stationary import stability
from vibroimpact.simulate.multibody_orbits import symmetric_orbits

# the directory of the model files: beside this script (run as a script or by the gallery)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()


def averaged(damper, W, order):
    """[(impact speed, stable, sin(chi + phi_s))] of the averaged flow of the damper's
    light-mass limit, the stops moving with X cos(Omega t - phi_s) (at order 1 the Jacobian has
    a zero trace: the stable root is the one with sin(chi + phi_s) > 0, decided at order 2)."""
    tr = vi.transform(damper, n=1, order=order)
    fl = FreeClearanceSlowFlow(tr.model, 1, order)
    phi_s = np.arctan2(tr.model.values["Xs"], tr.model.values["Xc"])
    return [(fl.observables(a, c, W)[0], stability(fl.jacobian(a, c, W))[1], np.sin(c + phi_s))
            for a, c in fl.points(W)], tr.status


def main(path=None):
    base = vi.load_model(HERE / "impact_damper.toml")
    fig = plt.figure(figsize=(10, 4))
    ax1, ax2 = fig.subplots(1, 2)
    m = base.with_params(mu=1e-3, zeta=0.05, f=0.03, d=2.0, R=0.9)
    Ws = np.linspace(0.5, 1.7, 21)
    curves = {True: [], False: []}
    for W in Ws:
        mm = m.with_params(Omega=W)
        for o in symmetric_orbits(mm):
            if o.admissible:
                ax1.plot(W, o.relative_speed, "C0." if o.stable else "C3x", ms=4)
        pts, status = averaged(mm, W, 2)
        if status != "ok":
            ax1.axvspan(W - 0.03, W + 0.03, color="0.9", lw=0)
        for v, stable, _ in pts:
            curves[stable].append((W, v))
    for stable, style in ((True, "C0-"), (False, "C3--")):
        c = np.array(curves[stable])
        ax1.plot(c[:, 0], c[:, 1], style, lw=1,
                 label=f"averaged, order 2, {'stable' if stable else 'unstable'}")
    ax1.plot([], [], "C0.", label="closed form, stable")
    ax1.plot([], [], "C3x", label="closed form, unstable")
    ax1.set_xlabel("forcing frequency Omega")
    ax1.set_ylabel("relative impact speed |r'|")
    ax1.set_title("mu = 1e-3; shaded: the light-mass limit does not hold", fontsize=9)
    ax1.legend(fontsize=7)
    eps = np.array([0.04, 0.02, 0.01])
    W, H = 1.2, np.hypot(1 - 1.2**2, 2 * 0.05 * 1.2)
    err = {1: [], 2: [], 3: []}
    for e in eps:
        mm = base.with_params(mu=1e-8, zeta=0.05, f=2 * e * H, Omega=W, d=2.0, R=1 - e)
        (ref,) = [o.relative_speed for o in symmetric_orbits(mm) if o.admissible and o.stable]
        for N in err:
            pts, _ = averaged(mm, W, N)
            err[N].append(abs(next(v for v, _, s in pts if s > 0) - ref))
    for N, style in ((1, "C0o-"), (2, "C1s-"), (3, "C2^-")):
        ax2.loglog(eps, err[N], style, label=f"order {N}")
    ax2.loglog(eps, 0.5 * err[1][0] * eps / eps[0], "k:", lw=0.8, label="slope 1")
    ax2.loglog(eps, 0.5 * err[2][0] * (eps / eps[0]) ** 2, "k--", lw=0.8, label="slope 2")
    ax2.set_xlabel("eps (X = 2 eps Delta, 1 - R = eps)")
    ax2.set_ylabel("error of the impact speed")
    ax2.set_title("stable motion, Omega = 1.2, against the closed form", fontsize=9)
    ax2.legend(fontsize=7)
    if path is not None:
        fig.savefig(path, dpi=120, bbox_inches="tight")
    return fig


if __name__ == "__main__":
    main(*sys.argv[1:])
