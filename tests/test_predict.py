"""Predicted time histories (slow flow + back-transformation) against simulation.

References: the simulator (vibroimpact.simulate, rtol 1e-10) from the same initial state.
Tolerances follow from the averaging theorem (Sec. 3.3, 5.1): on phi = O(1/eps) the first-order
error is O(eps) and the second-order one O(eps^2), so the fitted error orders against eps
(all small parameters scaled together) must be close to 1 and 2.
"""

from __future__ import annotations

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.analysis import compare, fit_order, predict
from vibroimpact.errors import VibroImpactError

EPS = (0.04, 0.02, 0.01)


def _errors(name, params_of, s0_of, v0, horizon_of):
    out = {1: [], 2: []}
    for e in EPS:
        m = vi.model(name, **params_of(e))
        s0 = s0_of(m)
        T = horizon_of(e)
        sim = vi.simulate(m, s0, v0, T)
        t = np.linspace(0.0, T, 3001)
        for order in (1, 2):
            out[order].append(compare(predict(m, s0, v0, t, order=order), sim).s_err_max)
    return out


@pytest.mark.parametrize("name, params_of, v0", [
    ("oscillator-stop", lambda e: dict(Delta=e, R=1 - e, beta=e), 1.0),       # Sec. 4.1
    ("friction-stop", lambda e: dict(h1=-2 * e, h2=-e, h3=e, R=1 - e, Delta=e), -1.0),  # 4.3
])
def test_error_orders_on_the_slow_time_scale(name, params_of, v0):
    err = _errors(name, params_of, lambda m: m.stop_position(0), v0, lambda e: 1 / e)
    k1, k2 = fit_order(EPS, err[1]), fit_order(EPS, err[2])
    assert 0.85 < k1 < 1.15, err
    assert 1.8 < k2 < 2.2, err
    assert max(err[1][i] / EPS[i] for i in range(3)) < 3   # C eps with an O(1) constant
    assert max(err[2][i] / EPS[i] ** 2 for i in range(3)) < 3


def test_mass_in_clearance_fixed_horizon():
    # the clearance forms have z, not time, as the independent variable: t = int dz/v carries
    # the O(eps) error of v, so on a fixed horizon (not 1/eps) the first-order error is O(eps)
    err = _errors("mass-clearance", lambda e: dict(R=1 - e, Delta=1.0), lambda m: 0.0, 1.0,
                  lambda e: 10.0)
    assert fit_order(EPS, err[1]) > 0.9
    assert all(b < a / 10 for a, b in zip(err[1], err[2], strict=True))


def test_prediction_reports_validity():
    m = vi.model("oscillator-stop", Delta=0.1, R=0.9, beta=0.1)
    p = predict(m, -0.1, 1.0, np.linspace(0, 30, 301))
    assert p.status == "warning"
    assert any("t*" in c for c in p.validity)            # horizon beyond t* = O(1/eps)
    assert any("Delta" in c for c in p.validity)         # A no longer >> |Delta|
    ok = predict(vi.model("oscillator-stop"), -0.01, 1.0, np.linspace(0, 20, 201))
    assert ok.status == "ok" and ok.validity == ()


def test_elastic_case_is_exact():
    m = vi.model("oscillator-stop", beta=0.0, R=1.0, Delta=0.0)
    t = np.linspace(0, 20, 401)
    p = predict(m, 0.0, 1.0, t)
    assert np.max(np.abs(p.s - np.abs(np.sin(t)))) < 1e-12  # Eq. (2), (A, theta) = (1, 0)


def test_bad_times_are_rejected():
    with pytest.raises(VibroImpactError, match="increasing"):
        predict(vi.model("oscillator-stop"), 0.0, 1.0, [3.0, 1.0])
