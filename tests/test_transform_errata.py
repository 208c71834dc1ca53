"""Evidence for a disagreement with the print: the upper bound of Eq. (49).

Eq. (49) prints 1 < 8E/pi**2 < 1 + (v_b/Delta)**2 for pure slip (s' < v_b) in the clearance
(Sec. 4.4).  With s' = (2 Delta/pi) M z' and z'**2 = 2 (E - V(z)) (Eq. 44, 51), the upper bound
is s'**2 < v_b**2 evaluated at the stops, where V = pi**2/8 is largest; but s' is largest at
s = 0, where V = 0, so pure slip needs 8 E/pi**2 < (v_b/Delta)**2.  Between the two bounds
the mass reaches the belt speed although Eq. (49) as printed is satisfied.
"""

from __future__ import annotations

import numpy as np
import pytest

import vibroimpact as vi


def test_eq49_printed_upper_bound_admits_motions_that_reach_the_belt_speed():
    D, vb = 1.0, 1.2
    m = vi.model("friction-clearance", Delta=D, v_b=vb, h1=-0.01, R=0.95)
    tr = vi.transform(m, order=1)
    E = 2.5
    assert 1 < 8 * E / np.pi**2 < 1 + (vb / D) ** 2  # Eq. (49) as printed: admissible
    assert not 8 * E / np.pi**2 < (vb / D) ** 2  # the corrected bound: not admissible
    # start just inside the upper stop, moving away from it, with this energy
    z0 = np.pi / 2 + 1e-3  # M = -1: s' < 0
    t0, s0, v0 = tr.to_original(np.array([[E]]), np.array([z0]))
    assert v0[0] < 0 and abs(v0[0]) < vb  # the impact speed satisfies s' < v_b
    for method in ("auto", "dopri5"):  # auto: exact stitching (h2 = h3 = 0), checks v_b too
        traj = vi.simulate(m, float(s0[0]), float(v0[0]), 20.0, method=method)
        assert traj.status == "slip_limit"  # the mass reaches v_b near s = 0
    assert traj.v[-1] == pytest.approx(vb) and abs(traj.s[-1]) < D
    assert any("slip limit" in msg for msg in tr.validity(np.array([E])))
    # and just below the corrected bound the motion stays in pure slip for a while
    E_ok = 0.97 * (vb / D) ** 2 * np.pi**2 / 8
    _, s1, v1 = tr.to_original(np.array([[E_ok]]), np.array([z0]))
    traj = vi.simulate(vi.model("friction-clearance", Delta=D, v_b=vb, h1=0.0, R=0.95),
                       float(s1[0]), float(v1[0]), 20.0, method="dopri5")
    assert traj.status == "done"


def test_eq26_second_derivative_of_the_clearance_unfolding():
    # Eq. (26) prints s'' = (2 Delta/pi)(M'(z) z' + M(z) z''); the chain rule gives M'(z) z'**2.
    # Harmless (M' = 0 off z = pi/2 + j pi, where the unfolding is used), but not the formula.
    import sympy as sp

    t, x = sp.Symbol("t"), sp.Symbol("x")
    D = sp.Symbol("Delta", positive=True)
    z = sp.Function("z")(t)
    M = sp.Function("M")
    sdot = 2 * D / sp.pi * M(z) * sp.diff(z, t)  # Eq. (26), first part (M = dPi/dz)
    Mp = sp.Subs(sp.Derivative(M(x), x), x, z)
    printed = 2 * D / sp.pi * (Mp * sp.diff(z, t) + M(z) * sp.diff(z, t, 2))
    correct = 2 * D / sp.pi * (Mp * sp.diff(z, t) ** 2 + M(z) * sp.diff(z, t, 2))
    assert sp.simplify(sp.diff(sdot, t) - correct) == 0
    assert sp.simplify(sp.diff(sdot, t) - printed) != 0
