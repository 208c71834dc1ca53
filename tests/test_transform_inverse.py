"""Property tests: from_original and to_original are inverse maps (hypothesis).

(x, phi) -> (t, s, s') -> (x, phi) with the branch picked by ``phi_ref`` (the unfoldings are
many-to-one: psi and psi + pi give the same s, s' with z -> -z), and
(t, s, s') -> (x, phi) -> (t, s, s') for admissible states.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import vibroimpact as vi
from vibroimpact.transform import transform

TR = {name: transform(vi.model(name), order=1) for name in
      ("oscillator-stop", "friction-stop", "mass-clearance", "friction-clearance")}
SETTINGS = settings(max_examples=60, deadline=None)


def _away(phi, p0, gap=1e-6):
    r = np.mod(phi - p0, np.pi)
    return gap < r < np.pi - gap


@pytest.mark.parametrize("name", ["oscillator-stop", "friction-stop"])
@SETTINGS
@given(A=st.floats(0.05, 3.0), theta=st.floats(-5.0, 5.0), psi=st.floats(-10.0, 30.0))
def test_vdp_forward_after_inverse(name, A, theta, psi):
    tr = TR[name]
    if not _away(psi, 0.0):
        return
    t, s, v = tr.to_original(np.array([[A], [theta]]), np.array([psi]))
    x, phi = tr.from_original(t, s, v, phi_ref=psi)
    assert phi[0] == pytest.approx(psi, abs=1e-10)
    assert x[0, 0] == pytest.approx(A, rel=1e-10)
    assert x[1, 0] == pytest.approx(theta, abs=1e-9)


@pytest.mark.parametrize("name", ["oscillator-stop", "friction-stop"])
@SETTINGS
@given(t=st.floats(-10.0, 10.0), gap=st.floats(0.0, 2.0), v=st.floats(-2.0, 2.0))
def test_vdp_inverse_after_forward(name, t, gap, v):
    tr = TR[name]
    d = tr.model.stop_position(0)
    s = d + gap if tr.model.stops[0].side == "lower" else d - gap
    if np.hypot(gap, v) < 1e-6:
        return
    x, phi = tr.from_original(t, s, v)
    assert 0.0 <= phi <= np.pi  # default branch z >= 0
    tt, ss, vv = tr.to_original(x[:, None], np.array([phi]))
    assert (tt[0], ss[0], vv[0]) == pytest.approx((t, s, v), abs=1e-10)


@SETTINGS
@given(w=st.floats(0.05, 5.0), z=st.floats(-20.0, 20.0), t0=st.floats(-5.0, 5.0))
def test_velocity_form_roundtrip(w, z, t0):
    tr = TR["mass-clearance"]
    if not _away(z, -np.pi / 2):
        return
    t, s, v = tr.to_original(np.array([[w]]), np.array([z]), t0=t0)
    assert t[0] == t0
    x, phi = tr.from_original(t, s, v, phi_ref=z)
    assert phi[0] == pytest.approx(z, abs=1e-9)
    assert x[0, 0] == pytest.approx(w, rel=1e-10)


@SETTINGS
@given(E=st.floats(1.3, 20.0), z=st.floats(-20.0, 20.0))
def test_energy_form_roundtrip(E, z):
    tr = TR["friction-clearance"]
    if not _away(z, -np.pi / 2, 1e-4):
        return
    t, s, v = tr.to_original(np.array([[E]]), np.array([z]), t0=1.5)
    x, phi = tr.from_original(t, s, v, phi_ref=z)
    assert phi[0] == pytest.approx(z, abs=1e-8)
    assert x[0, 0] == pytest.approx(E, rel=1e-10)


@pytest.mark.parametrize("name", ["mass-clearance", "friction-clearance"])
@SETTINGS
@given(u=st.floats(-0.999, 0.999), v=st.floats(-3.0, 3.0))
def test_clearance_inverse_after_forward(name, u, v):
    tr = TR[name]
    D = tr.model.values["Delta"]
    s = u * D
    if abs(v) < 1e-3:
        return
    x, phi = tr.from_original(0.0, s, v)
    assert -np.pi / 2 <= phi <= 3 * np.pi / 2
    _, ss, vv = tr.to_original(x[:, None], np.array([phi]))
    assert (ss[0], vv[0]) == pytest.approx((s, v), abs=1e-10)
