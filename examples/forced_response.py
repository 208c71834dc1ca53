"""Frequency responses of a harmonically forced oscillator with a stop.

    python examples/forced_response.py [out.png]

(a) ``forced-stop`` with a gap (Delta > 0, softening) near Omega ~ 2: first-order branches
    (stable solid, unstable dashed), fold, backbone, exact period-1 orbits (+, x) and simulated
    sweeps up (filled circles) and down (open circles): sweeping up, the motion follows the
    stable impacting branch to the fold and drops to the coexisting non-impacting motion.
(b) a pre-loaded stop (Delta < 0, hardening): sweeping down follows the branch to the fold and
    drops to a low-velocity chattering motion (grey), sweeping up jumps back later.
(d) ``forced-clearance`` (two stops, Delta = 1): the energy-angle response hugging the hardening
    backbone Omega = omega(a), its fold, exact symmetric orbits and a simulated sweep up.
(c) error of the averaged amplitude against the exact orbits when beta, q, 1 - R, Delta and the
    detuning 2 - Omega are scaled together by eps: slope 1 at first order, 2 at second order.
"""

from __future__ import annotations

import sys

import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import NullFormatter

import vibroimpact as vi
from vibroimpact.analysis.response import frequency_response
from vibroimpact.analysis.validation import exact_errors


def error_scaling(order, eps_values=(0.02, 0.01, 0.005, 0.0025), kappa=6.0):
    """|A_averaged - A_exact| on both branches at Omega = 2 - kappa eps."""
    out = {"stable": [], "unstable": []}
    for eps in eps_values:
        m = vi.model("forced-stop", beta=eps, q=eps, R=1 - eps, Delta=eps)
        for r in exact_errors(m, [2 - kappa * eps], order=order):
            out["stable" if r["stable_pred"] else "unstable"].append(r["error_A"])
    return np.array(eps_values), out


def main(path="forced_response.png"):
    gap = frequency_response(vi.model("forced-stop", beta=0.01, q=0.01, R=0.99, Delta=0.01),
                             (1.8, 2.05), exact=12, simulate=21)
    pre = frequency_response(vi.model("forced-stop", beta=0.01, q=0.02, R=0.99, Delta=-0.01),
                             (1.95, 2.2), exact=8, simulate=21)
    clr = frequency_response(vi.model("forced-clearance"), (1.2, 1.8), exact=6, simulate=13)
    fig = Figure(figsize=(13, 8.4), layout="constrained")
    (ax1, ax2), (ax3, ax4) = fig.subplots(2, 2)
    gap.plot(ax1)
    pre.plot(ax2, legend=False)
    clr.plot(ax4, legend=False)
    ax4.set_ylim(0.95, 1.3)
    ax1.set_title("(a) " + ax1.get_title(), fontsize=9)
    ax2.set_title("(b) " + ax2.get_title(), fontsize=9)
    ax4.set_title("(d) " + ax4.get_title(), fontsize=9)
    for order, mk in ((1, "o"), (2, "s")):
        eps, sc = error_scaling(order)
        for key, ls in (("stable", "-"), ("unstable", "--")):
            e = np.array(sc[key])
            slope = np.polyfit(np.log(eps), np.log(e), 1)[0]
            ax3.loglog(eps, e, mk + ls, ms=4, label=f"order {order}, {key}: slope {slope:.2f}")
    ax3.loglog(eps, 0.25 * eps, ":", color="0.5", label=r"$\propto\varepsilon$")
    ax3.loglog(eps, 1.0 * eps**2, "-.", color="0.5", label=r"$\propto\varepsilon^2$")
    ax3.set_xlabel(r"$\varepsilon$  ($\beta=q=1-R=\Delta=\varepsilon$, $\Omega=2-6\varepsilon$)")
    ax3.set_ylabel(r"$|A_\mathrm{averaged} - A_\mathrm{exact}|$")
    ax3.set_title("(c) error against exact periodic orbits", fontsize=9)
    ax3.legend(fontsize=7)
    ax3.grid(alpha=0.3, which="both")
    ax3.xaxis.set_minor_formatter(NullFormatter())
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")
    for r in (gap, pre, clr):
        print(f"{r.parameters}: folds {[round(f.omega, 6) for f in r.folds]}, peak {r.peak}")
        print("  " + "\n  ".join(r.warnings))
    return gap, pre, clr


if __name__ == "__main__":
    main(*sys.argv[1:2])
