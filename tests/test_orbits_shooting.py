"""Exact periodic orbits by multiple shooting (vibroimpact.analysis.shooting).

References, each independent of the shooting code:
- forced stop: the (1, n) orbits in closed form (derived below from the linear flight, after
  Shaw & Holmes 1983) and the closed-form finder ``periodic_orbits``;
- linear friction clearance: the symmetric orbit from the explicit flight solved by brentq;
- every model: long simulation (``vibroimpact.simulate``), whose impacts converge to the orbit's
  impact points, and the Floquet multipliers against central differences of the simulated
  impact map.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import vibroimpact as vi
from test_orbits_support import (
    clearance_orbit,
    impact_map,
    map_jacobian,
    one_stop_orbit,
    shaw_holmes_orbits,
)
from vibroimpact.analysis.orbits import periodic_orbits
from vibroimpact.analysis.shooting import ImpactOrbit, find_orbit
from vibroimpact.errors import OrbitError


@pytest.mark.parametrize("Omega, n, q", [(1.95, 1, 0.01), (3.9, 2, 0.05)])
def test_forced_stop_orbits_match_the_closed_form(Omega, n, q):
    m = vi.model("forced-stop", Omega=Omega, q=q)
    p = m.values
    ref = shaw_holmes_orbits(p["beta"], p["q"], Omega, p["R"], p["Delta"], n)
    assert len(ref) == 2
    found = [o for o in periodic_orbits(m, 2 * n)]
    assert len(found) == 2
    for (t0, V), po in zip(ref, sorted(found, key=lambda o: o.v_plus), strict=True):
        o = find_orbit(m, guess=po)
        assert o.status == "ok" and o.impacts == 1 and o.n == n
        assert o.residual < 1e-12
        Tf = 2 * math.pi / Omega
        dt = (o.t[0] - t0 + Tf / 2) % Tf - Tf / 2
        assert abs(dt) < 1e-9 and o.v_plus[0] == pytest.approx(V, rel=1e-9)
        assert o.period == pytest.approx(n * Tf, rel=1e-14)
        np.testing.assert_allclose(np.sort_complex(o.multipliers),
                                   np.sort_complex(po.multipliers), rtol=1e-5, atol=1e-6)


def test_forced_stop_orbit_from_simulation_and_its_multipliers():
    m = vi.model("forced-stop", Omega=1.95)
    o = find_orbit(m, v0=0.5, transient=300.0)
    assert o.status == "ok" and o.stable and o.impacts == 1
    # the long simulation's impacts converge to the orbit's impact point
    tr = vi.simulate(m, 0.0, 0.5, 3000.0, rtol=1e-12)
    Tf = 2 * math.pi / 1.95
    assert (tr.impacts.t[-1] - o.t[0]) % Tf == pytest.approx(0.0, abs=1e-6) or \
        (tr.impacts.t[-1] - o.t[0]) % Tf == pytest.approx(Tf, abs=1e-6)
    assert tr.impacts.v_plus[-1] == pytest.approx(o.v_plus[0], rel=1e-6)
    # Floquet multipliers: eigenvalues of the central-difference Jacobian of the simulated map
    J = map_jacobian(m, float(o.t[0]), float(o.v_plus[0]))
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(J)),
                               np.sort_complex(o.multipliers), atol=1e-6)


def test_the_period_of_the_simulated_start_is_detected():
    """At the catalogue's defaults (Omega = 2) the forced stop settles on an orbit with two
    impacts in three forcing periods; without n the shooting takes that period."""
    m = vi.model("forced-stop")
    o = find_orbit(m)
    assert o.status == "ok" and o.n == 3 and o.impacts == 2
    # the simulator started just after the orbit's first impact repeats its impacts
    Tf = math.pi  # 2 pi/Omega
    tr = vi.simulate(m, float(m.numeric.pos[0]), float(o.v_plus[0]),
                     float(o.t[0]) + 10 * 3 * Tf, t0=float(o.t[0]), rtol=1e-12)
    t, v = np.asarray(tr.impacts.t), np.asarray(tr.impacts.v_minus)
    assert len(t) == 19   # 10 periods of 2 impacts, less the start on the stop
    assert t[0] == pytest.approx(o.t[1], abs=1e-8)
    np.testing.assert_allclose(t[2:] - t[:-2], 3 * Tf, atol=1e-8)
    np.testing.assert_allclose(v[:2], o.v_minus[[1, 0]], rtol=1e-7)
    # an explicit n is kept
    assert find_orbit(m, n=1).n == 1


def test_without_an_impacting_motion_the_closed_form_orbit_is_the_start():
    """At the catalogue's defaults the forced stop's motion from rest does not impact; the
    stable (1, 1) orbit of the closed-form finder is found instead."""
    m = vi.model("forced-stop", Omega=1.95)
    (ref,) = [p for p in periodic_orbits(m, 2) if p.stable]
    o = find_orbit(m)
    assert o.status == "ok" and o.stable
    assert o.t[0] == pytest.approx(ref.t0, abs=1e-9) and o.v_plus[0] == pytest.approx(ref.v_plus)
    with pytest.raises(OrbitError, match="0 impact"):
        find_orbit(vi.model("oscillator-stop"))


def test_friction_stop_orbit_against_simulation_and_the_impact_map():
    """The nonlinear friction law (numerical flights): a self-excited orbit with one impact."""
    m = vi.model("friction-stop")
    o = find_orbit(m, s0=0.05, v0=-0.6, transient=200.0)
    assert o.status == "ok" and o.provenance.method == "shooting-numeric"
    assert o.impacts == 1 and o.v_max < m.values["v_b"]
    tr = vi.simulate(m, 0.05, -0.6, 1500.0, rtol=1e-12)
    assert tr.impacts.v_minus[-1] == pytest.approx(o.v_minus[0], rel=1e-6)
    assert tr.impacts.t[-1] - tr.impacts.t[-2] == pytest.approx(o.period, rel=1e-6)
    # the nontrivial multiplier is the slope of the 1-D impact map V -> V'
    V, h = float(o.v_plus[0]), 1e-6
    slope = (impact_map(m, 0.0, V + h, 0, 1)[1] - impact_map(m, 0.0, V - h, 0, 1)[1]) / (2 * h)
    assert o.multipliers[0] == pytest.approx(slope, abs=1e-6)
    assert 0 < o.multipliers[0] < 1 and o.stable


def test_linear_friction_clearance_orbit_matches_the_explicit_flight():
    """h2 = h3 = 0: the symmetric orbit of the explicit flight (test_orbits_support)."""
    m = vi.model("friction-clearance")
    p = m.values
    h1, R = p["h1"], p["R"]
    V, tau = clearance_orbit(h1, R, p["Delta"])
    o = find_orbit(m)
    assert o.status == "ok" and o.provenance.method == "shooting-closed_form"
    assert o.impacts == 2 and o.stop.tolist() in ([0, 1], [1, 0])
    assert np.abs(o.v_plus) == pytest.approx([V, V], rel=1e-10)
    assert o.period == pytest.approx(2 * tau, rel=1e-10)
    # autonomous: det M = R^4 exp(-h1 T) (det S = R^2, det Phi = exp(int F_v dt))
    assert o.multipliers[0] == pytest.approx(R ** 4 * math.exp(-h1 * o.period), rel=1e-9)
    assert np.trace(o.monodromy) - o.multipliers[0] == pytest.approx(1.0, abs=1e-9)


def test_linear_friction_stop_orbit_matches_the_explicit_flight():
    m = vi.model("friction-stop", h2=0.0, h3=0.0, v_b=10.0, h1=-0.05, R=0.9)
    V, tau = one_stop_orbit(-0.05, 0.9, 0.05)
    o = find_orbit(m, s0=0.0, v0=0.1, transient=300.0)
    assert o.status == "ok" and o.provenance.method == "shooting-closed_form"
    assert o.v_plus[0] == pytest.approx(-V, rel=1e-10) and o.period == pytest.approx(tau, 1e-10)
    assert o.multipliers[0] == pytest.approx(0.9 ** 2 * math.exp(0.05 * tau), rel=1e-9)


def test_a_failed_shooting_says_so():
    m = vi.model("forced-stop", Omega=1.95)
    o = find_orbit(m, v0=0.5, transient=50.0, maxit=1)
    assert o.status == "not_converged" and not o.admissible and not o.stable
    assert o.residual > 1e-8 and "did not converge" in o.message
    assert np.all(np.isnan(o.multipliers))
    d = o.to_dict()
    assert d["status"] == "not_converged" and d["residual"] == pytest.approx(o.residual)


def test_a_conservative_model_has_no_isolated_orbit():
    """beta = 0, R = 1: every impacting motion of the oscillator with a stop is periodic (a
    family), so the shooting Jacobian is singular: reported, not returned as an orbit."""
    o = find_orbit(vi.model("oscillator-stop", beta=0.0, R=1.0), v0=0.5, transient=10.0)
    assert o.status == "not_converged" and not o.admissible and "singular" in o.message


def test_bad_arguments_are_refused():
    with pytest.raises(OrbitError, match="autonomous"):
        find_orbit(vi.model("friction-stop"), n=1)
    with pytest.raises(OrbitError, match="impacts must be an integer"):
        find_orbit(vi.model("forced-stop"), impacts=0)
    with pytest.raises(OrbitError, match="guess"):
        find_orbit(vi.model("forced-stop"), guess="x")


def test_the_orbit_is_a_result():
    o = find_orbit(vi.model("friction-clearance"))
    assert isinstance(o, ImpactOrbit)
    d = o.to_dict()
    assert d["type"] == "ImpactOrbit" and d["impacts"] == 2 and len(d["t"]) == 2
    assert list(o.to_frame().columns) == ["t", "stop", "v_minus", "v_plus"]


def test_numerical_flights_of_a_forced_model():
    """The numerical flights with their t0-sensitivity (w' = A w + (0, F_t)): (i) the linear
    forced stop shot with them gives the closed-form orbit; (ii) a forced Duffing oscillator with
    a stop (no closed form): impacts against long simulation, multipliers against the simulated
    impact map."""
    from vibroimpact.analysis.flights import NumericFlight
    from vibroimpact.analysis.shooting import Shooting
    from vibroimpact.model import ImpactOscillator, Parameter

    m = vi.model("forced-stop", beta=0.0, q=1.0, Delta=0.0, R=0.8, Omega=2.5)
    (po,) = periodic_orbits(m, 2)
    ref = find_orbit(m, guess=po)
    sh = Shooting(m, [0], 1, flight=NumericFlight(m))
    y, ok = sh.solve(sh.unknowns(ref) * 1.001)
    o = sh.orbit(y, ok, ref.provenance)
    assert o.status == "ok"
    assert o.v_plus[0] == pytest.approx(ref.v_plus[0], rel=1e-9)
    assert o.t[0] == pytest.approx(ref.t[0], abs=1e-9)
    np.testing.assert_allclose(o.monodromy, ref.monodromy, atol=1e-8)

    duff = ImpactOscillator.from_strings(
        "forced-duffing-stop", "-2*beta*v - s - k3*s**3 + q*cos(Omega*t)",
        [("0", "lower", "0.8")],
        [Parameter("beta", 0.05), Parameter("k3", 0.5), Parameter("q", 1.0),
         Parameter("Omega", 2.4)], forcing_frequency="Omega")
    o = find_orbit(duff, v0=1.0, transient=100.0)
    assert o.status == "ok" and o.provenance.method == "shooting-numeric" and o.impacts == 1
    tr = vi.simulate(duff, 0.0, 1.0, 400.0, rtol=1e-12)
    assert tr.impacts.v_plus[-1] == pytest.approx(o.v_plus[0], rel=1e-7)
    J = map_jacobian(duff, float(o.t[0]), float(o.v_plus[0]))
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(J)),
                               np.sort_complex(o.multipliers), atol=1e-6)
