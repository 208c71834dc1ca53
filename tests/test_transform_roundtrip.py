"""Round trips: the exact transformed system, integrated with its small jumps and mapped back by
``to_original``, reproduces the simulator's trajectory of the original model.

Two independent routes: (1) ``vibroimpact.simulate`` of s'' = F with s'+ = -R s'- (event-driven,
rtol 1e-13); (2) ``Transformed.rhs``/``jump`` integrated in phi by scipy ``solve_ivp`` (DOP853,
rtol 1e-12) with the jump applied at every phi = phi0 + j pi (test_transform_support), then
``to_original`` (explicit t for van der Pol, t = t0 + int dt/dphi for the clearance forms).
Samples avoid the impact instants (phi at least pi/60 away from the jump points), where a
difference of 1e-10 in the impact time would show as an O(1) velocity difference.
"""

from __future__ import annotations

import numpy as np
import pytest

import vibroimpact as vi
from test_transform_support import integrate_exact
from vibroimpact.model import ImpactOscillator, Parameter
from vibroimpact.transform import transform

TOL = 1e-8


def _phi_grid(phi0, n_pieces, p0, per_piece=30):
    """Sample points in (phi0, phi0 + n_pieces pi), none on a jump point p0 + j pi; and the mask
    of those at least pi/60 away from the jump points (where s, s' are compared)."""
    j0 = np.floor((phi0 - p0) / np.pi)
    frac = np.linspace(0.004, 0.996, per_piece)
    pts = np.concatenate([p0 + (j0 + j + frac) * np.pi for j in range(n_pieces + 1)])
    keep = (pts > phi0 + 1e-9) & (pts < phi0 + n_pieces * np.pi)
    pts = pts[keep]
    rel = np.mod(pts - p0, np.pi) / np.pi
    return pts, (rel > 1 / 60) & (rel < 1 - 1 / 60)


def roundtrip(m, s0, v0, n_pieces=12, per_piece=30, method="auto"):
    tr = transform(m, order=1)
    x0, phi0 = tr.from_original(0.0, s0, v0)
    pts, away = _phi_grid(phi0, n_pieces, float(tr.jump_phase), per_piece)
    x = integrate_exact(tr, x0, phi0, pts[-1], pts)
    phi = np.concatenate([[phi0], pts])
    x = np.concatenate([x0[:, None], x], axis=1)
    t, s, v = tr.to_original(x, phi, t0=0.0)
    assert t[0] == pytest.approx(0.0, abs=1e-14)
    assert np.all(np.diff(t) > 0)
    assert s[0] == pytest.approx(s0, abs=1e-14) and v[0] == pytest.approx(v0, abs=1e-14)
    traj = vi.simulate(m, s0, v0, float(t[-1]) + 0.5, rtol=1e-12 if method == "scipy" else 1e-13,
                       method=method)
    assert traj.status == "done", traj.message
    assert len(traj.impacts) >= n_pieces - 2  # impacts really happened
    t, s, v = t[1:][away], s[1:][away], v[1:][away]
    S, V = traj(t)
    return tr, np.max(np.abs(s - S)), np.max(np.abs(v - V)), t


def _user(name, F, stops, params):
    return ImpactOscillator.from_strings(name, F, stops, params)


def test_roundtrip_oscillator_stop():
    m = vi.model("oscillator-stop", beta=0.02, Delta=0.05, R=0.9)
    _, es, ev, _ = roundtrip(m, 0.6, 0.1)
    assert es < TOL and ev < TOL


def test_roundtrip_oscillator_stop_precompressed():
    m = vi.model("oscillator-stop", beta=0.01, Delta=-0.1, R=0.95)  # Fig. 3(d)-like, Delta < 0
    _, es, ev, _ = roundtrip(m, 0.8, -0.3)
    assert es < TOL and ev < TOL


def test_roundtrip_friction_stop():
    m = vi.model("friction-stop")  # Fig. 9 parameters
    _, es, ev, _ = roundtrip(m, -0.3, 0.2)
    assert es < TOL and ev < TOL


def test_roundtrip_mass_clearance():
    m = vi.model("mass-clearance", R=0.8, Delta=0.7)
    _, es, ev, _ = roundtrip(m, 0.1, -0.9)
    assert es < TOL and ev < TOL


def test_roundtrip_friction_clearance():
    m = vi.model("friction-clearance", h1=-0.05, h2=0.02, h3=0.01, R=0.95, Delta=1.0)
    _, es, ev, _ = roundtrip(m, 0.3, 1.4, method="scipy")
    assert es < TOL and ev < TOL


def test_roundtrip_user_oscillator_stop_with_cubic_stiffness():
    params = (Parameter("beta", 0.02, 0.0, None, small=True),
              Parameter("k3", 0.05, small=True),
              Parameter("R", 0.92, 0.0, 1.0, low_open=True),
              Parameter("Delta", 0.04, small=True))
    m = _user("duffing-stop", "-2*beta*v - s - k3*s**3", [("-Delta", "lower", "R")], params)
    tr, es, ev, _ = roundtrip(m, 0.7, 0.0, method="scipy")
    assert tr.chain == ("unfold-lower", "van-der-pol")
    assert es < TOL and ev < TOL


def test_roundtrip_user_friction_law_with_other_coefficients():
    # mu(v_r) with a linear and a quintic term: h(v) = c1 v + c5 v**5, stop above at Delta
    params = (Parameter("c1", -0.03, small=True), Parameter("c5", 0.2, small=True),
              Parameter("R", 0.97, 0.0, 1.0, low_open=True), Parameter("Delta", 0.03, small=True))
    m = _user("friction-quintic", "-s - (c1*v + c5*v**5)", [("Delta", "upper", "R")], params)
    tr, es, ev, _ = roundtrip(m, -0.4, 0.3, method="scipy")
    assert tr.chain == ("unfold-upper", "van-der-pol")
    assert es < TOL and ev < TOL


def test_roundtrip_user_hardening_spring_in_clearance():
    # a strong cubic spring (k3 not small) in a clearance: energy form with a quartic potential
    params = (Parameter("h1", -0.01, small=True), Parameter("k3", 0.8),
              Parameter("R", 0.97, 0.0, 1.0, low_open=True), Parameter("Delta", 1.2, 0.0, None))
    m = _user("hardening-clearance", "-s - k3*s**3 - h1*v", [("-Delta", "lower", "R"),
                                                             ("Delta", "upper", "R")], params)
    tr, es, ev, _ = roundtrip(m, -0.2, 2.0, method="scipy")
    assert tr.chain == ("clearance", "energy")
    assert es < TOL and ev < TOL
