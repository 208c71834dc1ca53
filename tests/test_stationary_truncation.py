"""Second-order stationary observables and roots: the eps^2 truncation and the root search.

References:
* the simulated stationary motion of the friction-stop (Fig. 9 caption, Delta varied as in
  Fig. 10) by ``simulate_to_stationarity`` at rtol = 1e-10: the impact speed |v-| is the mean
  over the last 100 impacts (measure.py docstring); its error at this rtol is far below the
  differences compared here (~1e-4 and more);
* the root of E1 + eps E2 and the roots of E1 found here by an independent scan: a 2000-point
  grid of the slow flow's right-hand side eps E1 + eps^2 E2 (``SlowFlow.lambdify``; E1 + E2 at
  eps = 1, E1 = 4 rhs(1/2) - rhs(1)) and Brent's method on every sign change.
"""

from __future__ import annotations

from functools import cache

import numpy as np
import pytest
from scipy.optimize import brentq

import vibroimpact as vi
from vibroimpact.analysis import simulate_to_stationarity, stationary
from vibroimpact.errors import VibroImpactError

FIG9 = dict(h1=-0.02, h2=-0.1, h3=0.05, R=0.99, Delta=0.05)  # Fig. 9 caption
FIG11 = dict(Delta=1.0, R=0.95, h2=0.0, h3=0.0)  # Fig. 11 caption (h1 varied)


@cache
def simulated_impact_speed(delta: float) -> float:
    """|v-| of the stationary friction-stop motion at Delta = delta, simulated at rtol 1e-10."""
    m = vi.model("friction-stop", **dict(FIG9, Delta=delta))
    _, meas = simulate_to_stationarity(m, delta, -0.6, t_chunk=1000.0, t_max=8000.0, tol=1e-7,
                                       window=100, rtol=1e-10)
    assert meas.stationary, meas.message
    return meas.impact_speed


@cache
def both(delta: float):
    m = vi.model("friction-stop", **dict(FIG9, Delta=delta))
    return (stationary(m, 2).nontrivial[0],
            stationary(m, 2, observables="at_amplitude").nontrivial[0])


def test_the_two_truncations_differ_by_more_than_the_error_at_delta_005():
    consistent, at_amplitude = both(0.05)
    assert consistent.x == at_amplitude.x  # same amplitude A11 + eps A12, only x2 moves
    sim = simulated_impact_speed(0.05)
    err_default = abs(consistent.impact_speed - sim)
    diff = abs(consistent.impact_speed - at_amplitude.impact_speed)
    # the O(eps^2) difference of the two expansions is > 10x the error of the consistent one
    # (measured: 1.85e-3 against 4.8e-5), and as large as the error of the other
    assert diff > 10 * err_default
    assert diff > 0.5 * abs(at_amplitude.impact_speed - sim)


@pytest.mark.parametrize("delta", [0.05, 0.1, 0.3])
def test_the_default_impact_speed_is_nearer_the_simulation(delta):
    consistent, at_amplitude = both(delta)
    sim = simulated_impact_speed(delta)
    assert abs(consistent.impact_speed - sim) < abs(at_amplitude.impact_speed - sim)


def test_observables_is_validated():
    m = vi.model("friction-stop", **FIG9)
    with pytest.raises(VibroImpactError, match="observables must be 'consistent'"):
        stationary(m, 2, observables="mean")
    assert stationary(m, 2).provenance.options["observables"] == "consistent"


def _scan_roots(fun, lo, hi, n=2000):
    grid = np.geomspace(lo, hi, n)
    vals = np.array([fun(g) for g in grid])
    return [brentq(fun, a, b, xtol=1e-15, rtol=1e-15)
            for a, b, fa, fb in zip(grid[:-1], grid[1:], vals[:-1], vals[1:], strict=True)
            if fa * fb < 0]


@pytest.mark.parametrize("name, values", [
    ("friction-stop", FIG9),
    ("friction-stop", dict(FIG9, Delta=0.3)),
    ("friction-clearance", dict(FIG11, h1=-0.02)),
    ("friction-clearance", dict(FIG11, h1=-0.15)),
])
def test_second_order_roots_match_an_independent_scan(name, values):
    m = vi.model(name, **values)
    st = stationary(m, 2, second_order="root")
    sl = st.slow_flow
    fn = sl.lambdify()
    pv = [float(m.values[s.name]) for s in sl.parameters]
    ia = next(i for i, x in enumerate(sl.x) if str(x) in st.nontrivial[0].x)

    def rhs(a, eps):
        x = np.zeros(len(sl.x))
        x[ia] = a
        return float(fn(0.0, x, eps, *pv)[ia])

    def e1(a):  # rhs = eps E1 + eps^2 E2: E1 = 4 rhs(1/2) - rhs(1)
        return 4.0 * rhs(a, 0.5) - rhs(a, 1.0)

    def e12(a):  # E1 + E2
        return rhs(a, 1.0)

    for sol in st.nontrivial:
        (key, a11), = sol.x_first.items()
        r1 = _scan_roots(e1, 0.5 * a11, 2 * a11)
        r2 = _scan_roots(e12, 0.5 * a11, 2 * a11)
        assert min(abs(r - a11) for r in r1) <= 1e-10 * a11
        nearest = min(r2, key=lambda r: abs(r - a11))
        assert sol.x_root[key] == pytest.approx(nearest, rel=1e-10)
        assert sol.x[key] == sol.x_root[key]


def test_the_bracket_finds_the_near_root_and_leaves_an_even_pair_to_the_grid():
    from vibroimpact.analysis.roots import root_near, roots_1d

    # a simple root 1.02 near the estimate 1.0 (first-order root 0.9), another far at 3
    assert root_near(lambda x: (x - 1.02) * (x - 3.0), 1.0, 0.9, 0.45, 1.8) == \
        pytest.approx(1.02, rel=1e-13)
    # an even pair 1.4, 1.6 with no sign change at the window's ends: no bracket (None), and
    # the grid scan (the fallback in stationary()) finds both
    pair = lambda x: (x - 1.5) ** 2 - 0.01  # noqa: E731
    assert root_near(pair, 1.0, 1.0, 0.5, 2.0) is None
    assert roots_1d(pair, 0.5, 2.0, n=200) == pytest.approx([1.4, 1.6], rel=1e-12)
