"""The comparison of methods: the exact answer, the describing function and the result type,
each against an independent reference (closed forms, sympy, simulation)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad
from scipy.optimize import brentq

import vibroimpact as vi
from vibroimpact.analysis.measure import simulate_to_stationarity
from vibroimpact.analysis.methods import compare_methods, describing_function, exact
from vibroimpact.analysis.methods.describing import smooth_harmonics, stop_harmonics
from vibroimpact.analysis.methods.result import QUANTITIES, first_harmonic
from vibroimpact.errors import InputError


def _clearance_orbit(h1, R, D):
    """Symmetric period-1 orbit of s'' = -s - h1 s' in |s| <= D, in closed form: from -D at
    speed V the flight s = -D e^{at} (cos wt - (a/w) sin wt) + V e^{at} sin(wt)/w (a = -h1/2,
    w = sqrt(1 - a^2)) reaches +D at t1 with speed u; the orbit has R u = V."""
    a = -h1 / 2
    w = math.sqrt(1 - a * a)

    def state(V, t):
        e = math.exp(a * t)
        s = -D * e * (math.cos(w * t) - a / w * math.sin(w * t)) + V * e * math.sin(w * t) / w
        v = (-D * e * (a * math.cos(w * t) - a * a / w * math.sin(w * t) - w * math.sin(w * t)
                       - a * math.cos(w * t))
             + V * e * (a * math.sin(w * t) / w + math.cos(w * t)))
        return s, v

    def t_hit(V):
        grid = np.linspace(1e-6, math.pi / w, 2000)
        s = np.array([state(V, t)[0] - D for t in grid])
        i = int(np.flatnonzero(s > 0)[0])
        return brentq(lambda t: state(V, t)[0] - D, grid[i - 1], grid[i], xtol=1e-15)

    V = brentq(lambda V: R * state(V, t_hit(V))[1] - V, 1.0, 5.0, xtol=1e-14)
    return V / R, math.pi / t_hit(V)


def test_exact_orbit_of_the_linear_clearance_matches_its_closed_form():
    m = vi.model("friction-clearance")  # h2 = h3 = 0: linear flights
    speed, freq = _clearance_orbit(m.values["h1"], m.values["R"], m.values["Delta"])
    ans = exact(m)
    assert ans.status == "ok" and len(ans.solutions) == 1
    assert ans.values["impact_speed"] == pytest.approx(speed, rel=1e-9)
    assert ans.values["frequency"] == pytest.approx(freq, rel=1e-9)
    assert ans.values["stable"] is True


def test_exact_orbit_is_the_attractor_of_a_long_simulation():
    m = vi.model("friction-stop")
    ans = exact(m)
    v = ans.values["impact_speed"]
    # start 5 % off the orbit, at the stop moving away from it
    _, meas = simulate_to_stationarity(m, m.stop_position(0), -1.05 * v * m.numeric_R(0),
                                       t_chunk=400.0, t_max=8000.0, tol=1e-7, window=100)
    assert meas.stationary
    assert v == pytest.approx(meas.impact_speed, rel=2e-5)
    assert ans.values["frequency"] == pytest.approx(meas.frequency, rel=2e-5)
    assert ans.values["peak_distance"] == pytest.approx(meas.peak_distance, rel=1e-4)


def test_exact_forced_orbit_values_are_those_of_the_closed_form_orbit():
    m = vi.model("forced-stop", Omega=1.98, Delta=0.005)
    ans = exact(m)
    orb = max((o for o in vi.periodic_orbits(m) if o.stable), key=lambda o: abs(o.v_minus))
    assert ans.values["impact_speed"] == pytest.approx(abs(orb.v_minus), rel=1e-12)
    assert ans.values["frequency"] == pytest.approx(1.98 / 2, rel=1e-12)


def test_first_harmonic_of_a_rectified_sine_is_4_over_3pi():
    # |sin t| = 2/pi - (4 / (3 pi)) cos 2t - ...: period pi, first harmonic 4 / (3 pi)
    t = np.linspace(0, math.pi, 512, endpoint=False)
    assert first_harmonic(np.abs(np.sin(t)), math.pi) == pytest.approx(4 / (3 * math.pi),
                                                                        rel=1e-5)


def test_describing_function_of_the_stop_against_a_numerical_projection():
    # the impulse train g I sum delta(t - t_j) projected on 1, cos: by sympy (DiracDelta) and by
    # the quadrature of a narrow Gaussian pulse of the same impulse (width -> 0)
    d, g, R = -0.1, 1.0, 0.8
    a0, a, w = 0.05, 0.3, 1.7
    c = (d - a0) / a
    v = a * w * math.sqrt(1 - c * c)
    I = (1 + R) * v
    mean, cos, damp = stop_harmonics([(d, g, R)], a0, a, w)
    th = sp.symbols("theta", real=True)
    # f(theta) = I w delta(theta - pi) in theta = w t (an impulse I in time)
    f = I * w * sp.DiracDelta(th - sp.pi)
    m_sym = sp.integrate(f, (th, 0, 2 * sp.pi)) / (2 * sp.pi)
    c_sym = sp.integrate(f * sp.cos(th), (th, 0, 2 * sp.pi)) / sp.pi
    assert mean == pytest.approx(float(m_sym), rel=1e-12)
    assert cos == pytest.approx(float(c_sym), rel=1e-12)
    sig = 1e-3
    def pulse(x):
        return I * w * math.exp(-0.5 * ((x - math.pi) / sig) ** 2) / (sig * math.sqrt(2 * math.pi))

    lo, hi = math.pi - 12 * sig, math.pi + 12 * sig  # the pulse is < 1e-31 of its peak outside
    num_m = quad(pulse, lo, hi, epsabs=0, epsrel=1e-12)[0] / (2 * math.pi)
    num_c = quad(lambda x: pulse(x) * math.cos(x), lo, hi, epsabs=0, epsrel=1e-12)[0] / math.pi
    assert mean == pytest.approx(num_m, rel=1e-6)
    assert cos == pytest.approx(num_c, rel=1e-5)
    # the equivalent damping dissipates the impact loss (1 - R^2) v^2 / 2 per period:
    # int c_eq s'^2 dt over 2 pi / w is pi c_eq a^2 w
    c_eq = damp / (a * w)
    assert math.pi * c_eq * a * a * w == pytest.approx((1 - R * R) * v * v / 2, rel=1e-12)


def test_describing_function_of_a_smooth_nonlinearity_against_sympy():
    h1, h2, h3 = -0.02, -0.1, 0.05
    F = (lambda s, v, t: -s - (h1 * v + h2 * v ** 2 + h3 * v ** 3))  # noqa: E731
    a0, a, w = 0.1, 0.4, 1.3
    m, c, s = smooth_harmonics(F, a0, a, w)
    th = sp.symbols("theta", real=True)
    x = a0 + a * sp.cos(th)
    xd = -a * w * sp.sin(th)
    rho = -a * w ** 2 * sp.cos(th) + x + h1 * xd + h2 * xd ** 2 + h3 * xd ** 3
    ref = [sp.integrate(rho, (th, 0, 2 * sp.pi)) / (2 * sp.pi),
           sp.integrate(rho * sp.cos(th), (th, 0, 2 * sp.pi)) / sp.pi,
           sp.integrate(rho * sp.sin(th), (th, 0, 2 * sp.pi)) / sp.pi]
    assert [m, c, s] == pytest.approx([float(r) for r in ref], rel=1e-12, abs=1e-15)
    # the classical describing function of the cubic: (3/4) h3 (a w)^3 in the sine part
    assert s == pytest.approx(-(h1 * a * w + 0.75 * h3 * (a * w) ** 3), rel=1e-12)


def test_describing_function_improves_towards_grazing_against_the_exact_orbit():
    # weak impacts (A just above Delta = 0.3): the regime the harmonic linearization is made
    # for. Its error has no small parameter of its own (the impact's higher harmonics are
    # dropped, not expanded), so the claim tested is the trend: against the exact orbit, the
    # impact speed's relative error falls as the forcing q, and with it the penetration
    # A - Delta, falls (A = 0.376, 0.345, 0.328 here)
    errors = []
    for q in (0.08, 0.05, 0.03):
        m = vi.model("forced-stop", Omega=1.02, Delta=0.3, q=q)
        df, ex = describing_function(m), exact(m)
        assert df.status == "ok" and ex.status == "ok"
        assert df.values["frequency"] == pytest.approx(ex.values["frequency"], rel=1e-12)
        errors.append(abs(df.values["impact_speed"] / ex.values["impact_speed"] - 1))
    assert errors[0] > errors[1] > errors[2]


def test_a_method_that_does_not_apply_says_why():
    m = vi.model("forced-stop")
    ans = describing_function(m, n=4)
    assert ans.status == "not_applicable" and "n = 2" in ans.message
    none = exact(vi.model("oscillator-stop"))
    assert none.status == "no_stationary_motion" and "decays" in none.message


def test_comparison_result_and_errors():
    cmp = compare_methods(vi.model("friction-clearance"), ("averaging-1", "describing-function"))
    d = json.loads(cmp.to_json())
    assert d["type"] == "MethodComparison" and d["status"] == "ok"
    a1 = cmp.answer("averaging-1")
    ref = cmp.exact.values["impact_speed"]
    assert a1.errors["impact_speed_error"] == pytest.approx(
        abs(a1.values["impact_speed"] - ref) / ref, rel=1e-12)
    assert a1.wall_time > 0 and set(QUANTITIES) <= set(a1.values)
    assert list(cmp.to_frame()["method"]) == ["exact", "averaging-1", "describing-function"]
    with pytest.raises(InputError, match="unknown method"):
        compare_methods(vi.model("friction-clearance"), ("simulation",))


def _forced_duffing_stop():
    # a user model with nonlinear forced flights: no closed form, the exact answer by shooting
    from vibroimpact.model import ImpactOscillator, Parameter

    return ImpactOscillator.from_strings(
        "forced-duffing-stop", "-2*beta*v - s - k3*s**3 + q*cos(Omega*t)",
        [("-Delta", "lower", "R")],
        [Parameter("beta", 0.01, small=True), Parameter("k3", 0.02, small=True),
         Parameter("q", 0.01, small=True), Parameter("Omega", 1.98), Parameter("R", 0.99),
         Parameter("Delta", 0.005, small=True)], forcing_frequency="Omega")


def test_exact_forced_orbit_with_nonlinear_flights_is_the_attractor_of_a_simulation():
    m = _forced_duffing_stop()
    ans = exact(m)
    assert ans.status == "ok" and ans.values["stable"] is True
    # the simulated motion (compiled integrator, not the shooting) started 5 % off the orbit
    v = ans.values["impact_speed"]
    _, meas = simulate_to_stationarity(m, -0.005, 1.05 * 0.99 * v, t_chunk=400.0,
                                       t_max=4000.0, tol=1e-8, window=40, rtol=1e-11)
    assert meas.stationary
    assert v == pytest.approx(meas.impact_speed, rel=1e-6)
    assert ans.values["frequency"] == pytest.approx(meas.frequency, rel=1e-8)
    assert ans.values["peak_distance"] == pytest.approx(meas.peak_distance, rel=1e-5)
    # an unstable orbit is found as well (from the small start), and k3 = 0 gives the closed
    # form of the linear forced stop
    assert any(s["stable"] is False for s in ans.solutions)
    lin = exact(m.with_params(k3=0.0))
    orb = max((o for o in vi.periodic_orbits(m.with_params(k3=0.0)) if o.stable),
              key=lambda o: abs(o.v_minus))
    assert lin.values["impact_speed"] == pytest.approx(abs(orb.v_minus), rel=1e-12)


def test_exact_forced_clearance_orbit_is_the_attractor_of_a_simulation():
    m = vi.model("forced-clearance")
    ans = exact(m, n=1)
    assert ans.status == "ok" and ans.values["stable"] is True
    v = ans.values["impact_speed"]
    # started at the orbit's phase (an impact at the lower stop), 5 % off its speed
    from vibroimpact.analysis.orbits import clearance_orbits

    t0 = next(o.t0 for o in clearance_orbits(m, 1) if o.stable)
    _, meas = simulate_to_stationarity(m, -1.0, 1.05 * 0.95 * v, t0=t0, t_chunk=400.0,
                                       t_max=4000.0, tol=1e-8, window=40, rtol=1e-11)
    assert meas.stationary
    assert v == pytest.approx(meas.impact_speed, rel=1e-6)
    assert ans.values["frequency"] == pytest.approx(meas.frequency, rel=1e-8)
    # a motion between the stops passes their midpoint: the peak distance is Delta
    assert ans.values["peak_distance"] == pytest.approx(1.0, rel=1e-7)
    bad = exact(m, n=2)
    assert bad.status == "not_applicable" and "odd index" in bad.message
