"""Frequency response of a harmonically forced oscillator with a stop (issue 7).

    python examples/forced_response.py [out.png]

Left: the first-order response of ``forced-stop`` near Omega ~ 2 (stable branch solid, unstable
dashed, fold, backbone), exact period-1 orbits (+, x) and simulated sweeps up (filled circles)
and down (open circles) in Omega: sweeping up, the motion follows the stable impacting branch to
the fold and jumps down to the coexisting non-impacting motion; sweeping down it stays there.
Right: the error of the first-order amplitude against the exact orbits when beta, q, 1 - R,
Delta and the detuning 2 - Omega are scaled together by eps: slope 1 (the averaging theorem).
"""

from __future__ import annotations

import sys

import numpy as np
from matplotlib.figure import Figure

import vibroimpact as vi
from vibroimpact.forced import frequency_response, periodic_orbits
from vibroimpact.forced.response import _Flow, _match, _predicted_at


def error_scaling(eps_values=(0.04, 0.02, 0.01, 0.005, 0.0025), kappa=6.0):
    """|A_averaged - A_exact| on both branches at Omega = 2 - kappa eps."""
    out = {"eps": np.array(eps_values), "stable": [], "unstable": []}
    for eps in eps_values:
        m = vi.model("forced-stop", beta=eps, q=eps, R=1 - eps, Delta=eps)
        w = 2 - kappa * eps
        rows = _match(w, 2, _predicted_at(_Flow(m, 2), w, 1e-6, 10.0),
                      periodic_orbits(m.with_params(Omega=w), 2))
        for r in rows:
            out["stable" if r["stable_pred"] else "unstable"].append(r["error_A"])
    return out


def main(path="forced_response.png"):
    m = vi.model("forced-stop", beta=0.01, q=0.01, R=0.99, Delta=0.01)
    r = frequency_response(m, (1.8, 2.05), exact=12, simulate=21)
    fig = Figure(figsize=(11, 4.2), layout="constrained")
    ax1, ax2 = fig.subplots(1, 2, width_ratios=(1.6, 1))
    r.plot(ax1)
    sc = error_scaling()
    for key, mk in (("stable", "o-"), ("unstable", "s--")):
        e = np.array(sc[key])
        slope = np.polyfit(np.log(sc["eps"]), np.log(e), 1)[0]
        ax2.loglog(sc["eps"], e, mk, label=f"{key} branch, slope {slope:.2f}")
    ax2.loglog(sc["eps"], 0.2 * sc["eps"], ":", color="0.5", label="slope 1")
    ax2.set_xlabel(r"$\varepsilon$  ($\beta=q=1-R=\Delta=\varepsilon$, $\Omega=2-6\varepsilon$)")
    ax2.set_ylabel(r"$|A_1 - A_\mathrm{exact}|$")
    ax2.set_title("first-order error vs exact periodic orbits", fontsize=9)
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3, which="both")
    from matplotlib.ticker import NullFormatter

    ax2.xaxis.set_minor_formatter(NullFormatter())
    ax2.yaxis.set_minor_formatter(NullFormatter())
    fig.savefig(path, dpi=130)
    print(f"wrote {path}")
    print("\n".join(r.warnings))
    return r


if __name__ == "__main__":
    main(*sys.argv[1:2])
