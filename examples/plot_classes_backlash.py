"""
A backlash under a static force: alternating jumps
==================================================

Run as a script: ``python examples/plot_classes_backlash.py [out.png]``.

``examples/backlash_self_excited.toml``: s'' + s = f0 - h1 s' in -D1 <= s <= D2 (negative
damping h1 feeds energy in, the impacts take it out). The static force moves the equilibrium
to s = f0, off the centre of the backlash: the potential differs at the two stops, and so do
the energy jumps of Eq. (53) at them. The energy form then has alternating jumps, averaged at
every order. Lines: the stationary impact speeds at each stop of the first- (dashed) and
second-order (solid) slow flows against f0; dots: the exact periodic orbit with one impact on
each stop (``find_orbit``).
"""

from __future__ import annotations

import sys
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import vibroimpact as vi

# the directory of the model files: beside this script (run as a script or by the gallery)
HERE = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()


def main(path=None):
    base = vi.load_model(HERE / "backlash_self_excited.toml")
    f0s = np.linspace(-0.6, 0.6, 7)
    speeds = {1: [], 2: []}
    exact = []
    for f0 in f0s:
        m = base.with_params(f0=float(f0))
        for order in (1, 2):
            (sol,) = [s for s in vi.stationary(m, order=order).solutions
                      if s.kind == "nontrivial"]
            speeds[order].append((sol.impact_speed_lower, sol.impact_speed))
        imp = vi.find_orbit(m, v0=2.0, transient=2000.0).to_frame()
        exact.append([float(np.abs(imp.v_minus[imp.stop == k]).iloc[0]) for k in (0, 1)])
    exact = np.array(exact)
    fig = plt.figure(figsize=(6, 4))
    ax = fig.subplots()
    for k, (name, color) in enumerate((("lower stop", "C0"), ("upper stop", "C3"))):
        for order, style in ((1, "--"), (2, "-")):
            ax.plot(f0s, [v[k] for v in speeds[order]], style, color=color,
                    label=f"{name}, averaging order {order}")
        ax.plot(f0s, exact[:, k], "o", color=color, label=f"{name}, exact orbit")
    ax.set_xlabel("static force f0 (equilibrium at s = f0)")
    ax.set_ylabel("impact speed |s'-|")
    ax.set_title("self-excited oscillator in a backlash, h1 = -0.05, R = 0.95")
    ax.legend(fontsize=7)
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=120)
    return fig


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else None)
