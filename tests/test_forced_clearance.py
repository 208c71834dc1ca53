"""Forced clearance |s| <= Delta (Delta = O(1)): energy-angle slow form, exact symmetric orbits.

Independent route for the averages: quadrature in time t along the unperturbed arc
s = a sin(t - alpha) (t in (0, 2 alpha)), with the angle derivative phi_a by finite differences
of phi(s, a) = pi (asin(s/a) + alpha(a)) / (2 alpha(a)) -- not the closed expressions of the
module.  Errors against exact orbits when beta, q, 1 - R scale with eps at fixed Omega: the
amplitude error is O(eps^2) (a is pinned to the backbone), the phase error O(eps).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

import vibroimpact as vi
from vibroimpact.analysis.clearance_flow import ClearanceSlowFlow, clearance_resonances
from vibroimpact.analysis.orbits import clearance_orbits
from vibroimpact.analysis.response import frequency_response
from vibroimpact.analysis.stationary import stationary_points
from vibroimpact.analysis.validation import match_clearance


@pytest.fixture(scope="module")
def clr():
    return vi.model("forced-clearance")


def test_resonances_are_odd(clr):
    assert clearance_resonances(clr, max_index=7) == (1, 3, 5, 7)


def _phi_of(s, a, D=1.0):
    alp = math.asin(D / a)
    return math.pi * (math.asin(s / a) + alp) / (2 * alp)


def _direct_averages(m, a, chi, W, D=1.0):
    """E_a, E_chi by quadrature in t on the two unperturbed arcs (n = 1)."""
    q, c, r = m.values["q"], 2 * m.values["beta"], 1 - m.values["R"]
    al = math.asin(D / a)
    om = math.pi / (2 * al)

    def f(t, sgn):
        tau = t - al
        s, v = sgn * a * math.sin(tau), sgn * a * math.cos(tau)
        phi = om * (t + (0 if sgn > 0 else 2 * al))
        force = -c * v + q * math.cos(phi - chi)          # Omega t = n phi - chi, n = 1
        h = 1e-6
        pa = (_phi_of(sgn * s, a + h) - _phi_of(sgn * s, a - h)) / (2 * h)
        return v * force / a, pa * v * force / a

    T = 4 * al
    EA = sum(quad(lambda t, g=g: f(t, g)[0], 0, 2 * al, epsabs=1e-13)[0] for g in (1, -1)) / T
    EP = sum(quad(lambda t, g=g: f(t, g)[1], 0, 2 * al, epsabs=1e-12)[0] for g in (1, -1)) / T
    return EA / om - r * (a * a - D * D) / (math.pi * a), 1 - W / om + W / om**2 * EP


def test_averages_against_time_quadrature(clr):
    fl = ClearanceSlowFlow(clr, 1)
    for a, chi, W in ((1.1, 0.7, 1.4), (1.3, -2.0, 1.6), (2.0, 2.5, 2.1)):
        assert fl.E(a, chi, W) == pytest.approx(_direct_averages(clr, a, chi, W), abs=1e-9)


def test_exact_orbits_are_fixed_points_of_the_simulator(clr):
    m = clr.with_params(Omega=1.5)
    orbs = clearance_orbits(m, 1)
    assert len(orbs) == 2 and {o.stable for o in orbs} == {True, False}
    for o in orbs:
        T = math.pi / 1.5
        tr = vi.simulate(m, -1.0, o.v_plus, o.t0 + 2.5 * T, t0=o.t0, rtol=1e-12)
        assert tr.impacts.t[0] == pytest.approx(o.t0 + T, abs=1e-8)
        assert tr.impacts.t[1] == pytest.approx(o.t0 + 2 * T, abs=1e-8)
        assert tr.impacts.v_plus[1] == pytest.approx(o.v_plus, abs=1e-8)


@pytest.mark.parametrize("W", [1.4, 1.5])
def test_errors_against_exact_orbits(W):
    eps_values = (0.04, 0.02, 0.01)
    eA, eP = [], []
    for e in eps_values:
        m = vi.model("forced-clearance", beta=0.2 * e, q=e, R=1 - e, Omega=W)
        fl = ClearanceSlowFlow(m, 1)
        rows = match_clearance(W, stationary_points(fl, W, 1.0001, 50), clearance_orbits(m, 1))
        rows = [r for r in rows if np.isfinite(r["error_A"])]
        assert len(rows) == 2 and all(r["stable_pred"] == r["stable_exact"] for r in rows)
        rows.sort(key=lambda r: r["stable_pred"])
        eA.append([r["error_A"] for r in rows])
        eP.append([r["error_phase"] for r in rows])
    for b in range(2):
        sA = np.polyfit(np.log(eps_values), np.log(np.array(eA)[:, b]), 1)[0]
        sP = np.polyfit(np.log(eps_values), np.log(np.array(eP)[:, b]), 1)[0]
        assert 1.8 < sA < 2.2 and 0.85 < sP < 1.15, (sA, sP)


def test_clearance_response_fold_and_sweep(clr):
    r = frequency_response(clr, (1.2, 1.8), exact=4, simulate=9)
    assert r.status == "ok" and r.n == 1 and r.kind == "clearance"
    (fold,) = r.folds
    valid = [b for b in r.branches if not all("near-grazing" in f for f in b.flags)]
    assert {b.stable for b in valid} == {True, False}
    assert max(b.omega.max() for b in valid) == pytest.approx(fold.omega, abs=1e-5)
    # the backbone Omega = omega(a) = pi/(2 asin(Delta/a)) passes next to the fold
    bb = np.interp(fold.A, r.backbone["A"], r.backbone["omega"])
    assert abs(bb - fold.omega) < 0.02
    ok = [x for x in r.exact if np.isfinite(x["error_A"])]
    assert ok and all(x["stable_pred"] == x["stable_exact"] for x in ok)
    assert max(x["error_A"] for x in ok) < 2e-3
    # sweep up: on the stable branch, jump off beyond the fold; reported near-grazing branch
    up = [p for p in r.simulated if p["direction"] == "up"]
    below = [p for p in up if p["omega"] < fold.omega]
    above = [p for p in up if p["omega"] > fold.omega]
    assert all(p["period1"] and p["error_A"] < 2e-3 for p in below)
    assert all(not p["impacting"] for p in above)
    assert any(w.startswith("near-grazing") for w in r.warnings)
    assert any(w.startswith("strongly nonlinear") for w in r.warnings)


def test_clearance_cli(capsys):
    from vibroimpact.cli import main

    rc = main(["response", "forced-clearance", "--omega", "1.3:1.7:40", "--exact", "3"])
    out = capsys.readouterr().out
    assert rc == 0 and "fold (saddle-node)" in out and "omega(a)" in out
