"""The paper's averaged results re-derived by the engine from the paper's standard forms.

Inputs: the standard forms (19), (29), (37), (54), (72)-(73) typed in (test_averaging_support).
References: the printed results (20), (30), (38), (55), (76), (77)-(78), (79), typed in below with
their equation numbers.  Where the print is wrong, the test asserts the *engine's* result, states
the difference, and the independent evidence is in test_averaging_restitution.py and
test_averaging_convergence.py (see docs/errata.md).
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from test_averaging_support import (
    A,
    Delta,
    E,
    R,
    beta,
    f_eq54_pieces,
    h1,
    h2,
    h3,
    psi,
    sf_eq19,
    sf_eq29,
    sf_eq37,
    sf_eq54,
    sf_eq72,
    sym_equal,
    v,
)
from vibroimpact.averaging import average

PI = sp.pi
VALUES = {A: 0.7, Delta: 0.03, R: 0.93, beta: 0.02, h1: -0.02, h2: -0.1, h3: 0.05}


def test_eq20_damped_oscillator_with_stop():
    sl = average(sf_eq19(), 1)
    assert sl.method == "structured"
    beta_t = beta + (1 - R) / PI  # Eq. (20), beta tilde
    assert sym_equal(sl.E[0][0], -beta_t * A, VALUES)
    assert sym_equal(sl.E[0][1], -2 * Delta / (PI * A), VALUES)


def test_eq30_mass_in_clearance():
    sl = average(sf_eq29(), 1)
    assert sym_equal(sl.E[0][0], -(1 - R) / PI * v, {v: 1.3, R: 0.9})  # Eq. (30)


def test_eq38_friction_oscillator_one_stop():
    sl = average(sf_eq37(), 1)
    beta_hat = h1 / 2 + (1 - R) / PI  # Eq. (38)
    assert sym_equal(sl.E[0][0], -beta_hat * A - 3 * h3 * A**3 / 8, VALUES)
    assert sym_equal(sl.E[0][1], -2 / PI * (Delta / A + h2 * A / 3), VALUES)


def test_eq76_first_order_of_sec52():
    sl = average(sf_eq72(2), 2)
    assert sym_equal(sl.E[0][0], -(h1 / 2 + (1 - R) / PI) * A - sp.Rational(3, 8) * h3 * A**3,
                     VALUES)  # Eq. (76)


def test_eq77_eq78_near_identity_in_the_paper_gauge():
    # Eq. (77)-(78) as printed; the paper fixes c by the mean of the continuous formula (78),
    # i.e. jumps not accumulated: gauge="paper".
    sl = average(sf_eq72(2), 2, gauge="paper")
    c77 = -2 / PI * Delta - sp.Rational(14, 9) / PI * h2 * A**2 - (1 - R) * A
    x2_78 = ((Delta + sp.Rational(5, 6) * h2 * A**2 * (1 + sp.cos(2 * psi) / 5)) * sp.sin(psi)
             - sp.Rational(1, 4) * (h1 * A + (1 + sp.cos(2 * psi) / 4) * h3 * A**3)
             * sp.sin(2 * psi) + (1 - R) / PI * A * psi + c77)  # on (0, pi), |sin| = sin
    first, second = sl.u[0][0]
    vals = {**VALUES, psi: 0.4}
    assert sym_equal(first, x2_78, vals)
    # on (pi, 2 pi): |sin| = -sin and the jump -(1-R)A of (78) has been passed
    x2_78_second = x2_78.subs(sp.sin(psi), -sp.sin(psi)) - (1 - R) * A
    assert sym_equal(second, sp.expand(x2_78_second), {**VALUES, psi: 4.0})


def test_zero_mean_gauge_differs_from_eq77_by_half_the_jump():
    # With jumps included, the sawtooth (1-R)A psi/pi - (1-R)A [psi > pi] has mean (1-R)A/2
    # less than the continuous formula: the default gauge shifts c by +(1-R)A/2.
    zm = average(sf_eq72(2), 2).u[0][0][0]
    pg = average(sf_eq72(2), 2, gauge="paper").u[0][0][0]
    assert sym_equal(zm - pg, (1 - R) * A / 2, VALUES)


def test_e2_sec52_against_eq79():
    sl = average(sf_eq72(2), 2)
    e2_79 = (Delta / PI * (-h1 + h3 * A**2 / 4 + 2 / PI * (1 - R)) - h1 * h2 * A**2 / PI
             - sp.Rational(7, 20) / PI * h2 * h3 * A**4
             + (1 - R) / PI * A * ((1 - R) / 2 - sp.Rational(14, 9) / PI * h2 * A))  # Eq. (79)
    # Erratum (docs/errata.md, E2): all terms agree except the (1-R)**2 one, whose sign is
    # wrong in print: -(1-R)**2 A/(2 pi) is right (exact decay per impact R, see
    # test_averaging_restitution.py), i.e. the printed (79) evaluated the jump term of (70)
    # with x2 after the jumps (x2+) instead of before (x2-).
    assert sym_equal(sl.E[1][0] - e2_79, -(1 - R) ** 2 * A / PI, VALUES)
    corrected = e2_79 - (1 - R) ** 2 * A / PI
    assert sym_equal(sl.E[1][0], corrected, VALUES)


def test_eq70_shortcut_is_exact_only_in_the_zero_mean_gauge():
    # Eq. (70) drops <dx2/dx1 E1>, which vanishes iff x2 has zero mean (jumps included).
    # In the paper's own gauge (77), u_1 = u_1(zero mean) + a, a = -(1-R)A/2, so
    # x1(paper) = x1(zero mean) - eps a and the consistent E2 of that gauge is
    # E2(zero mean) - (a' E1 - E1' a): not what (70) gives, which is why the gauge matters.
    zm = average(sf_eq72(2), 2).E[1][0]
    pg = average(sf_eq72(2), 2, gauge="paper").E[1][0]
    E1 = -(h1 / 2 + (1 - R) / PI) * A - sp.Rational(3, 8) * h3 * A**3
    shift = -(1 - R) * A / 2
    bracket = sp.diff(shift, A) * E1 - sp.diff(E1, A) * shift
    assert sym_equal(pg - zm, -bracket, VALUES)


def _q55_printed(E1, hb1, hb3):
    root = sp.sqrt(2 * E1 - PI**2 / 4)
    asn = sp.asin(PI / (2 * sp.sqrt(2 * E1)))
    return (-hb1 * (root / 2 + 2 / PI * E1 * asn) - (1 - R**2) / PI * (E1 - PI**2 / 8)
            - hb3 * ((2 * E1 - PI**2 / 4) ** sp.Rational(3, 2) + sp.Rational(3, 4) * E1 * root
                     + 3 / PI * E1**2 * asn))  # Eq. (55) as printed


def test_eq55_energy_form_by_quadrature():
    sl = average(sf_eq54(), 1)
    assert sl.method == "numeric" and sl.numeric
    _, (hb1, hb2, hb3) = f_eq54_pieces()
    fn = sl.lambdify()
    names = [s.name for s in sl.parameters]
    assert names == ["R", "hb1", "hb2", "hb3"]
    for e_val, pars in [(2.0, (0.9, 0.1, 0.3, 0.2)), (4.5, (0.95, -0.05, 0.0, 0.01)),
                        (1.3, (0.8, 0.2, -0.1, 0.0))]:
        subs = {E: e_val, R: pars[0], hb1: pars[1], hb2: pars[2], hb3: pars[3]}
        got = fn(0.0, [e_val], 1.0, *pars)[0]
        printed = float(_q55_printed(E, hb1, hb3).subs(subs))
        # Erratum (docs/errata.md, Eq. 55): the (2E - pi^2/4)^(3/2) term has coefficient 1/4,
        # from int_{-pi/2}^{pi/2} (2E - z^2)^(3/2) dz / pi (closed form by parts).
        corrected = printed + float((sp.Rational(3, 4) * hb3
                                     * (2 * E - PI**2 / 4) ** sp.Rational(3, 2)).subs(subs))
        assert got == pytest.approx(corrected, rel=1e-10, abs=1e-12)
        if pars[3] != 0:
            assert abs(got - printed) > 1e-4


def test_eq55_corrected_closed_form_symbolically():
    # Independent of the engine: the h3 average of Eq. (54) on one inter-impact interval,
    # (1/pi) int_{-pi/2}^{pi/2} (2E - z^2)^(3/2) dz, from the antiderivative of (a^2-z^2)^(3/2).
    Ep = sp.Symbol("E", positive=True)
    a = sp.sqrt(2 * Ep)
    zz = sp.Symbol("z")
    F = (zz * (a**2 - zz**2) ** sp.Rational(3, 2) / 4
         + 3 * a**2 * zz * sp.sqrt(a**2 - zz**2) / 8 + 3 * a**4 / 8 * sp.asin(zz / a))
    assert sp.simplify(sp.diff(F, zz) - (a**2 - zz**2) ** sp.Rational(3, 2)) == 0
    avg = (F.subs(zz, PI / 2) - F.subs(zz, -PI / 2)) / PI
    expected = ((2 * Ep - PI**2 / 4) ** sp.Rational(3, 2) / 4
                + sp.Rational(3, 4) * Ep * sp.sqrt(2 * Ep - PI**2 / 4)
                + 3 / PI * Ep**2 * sp.asin(PI / (2 * sp.sqrt(2 * Ep))))
    for e_val in (1.3, 2.0, 7.0):
        assert float(avg.subs(Ep, e_val)) == pytest.approx(float(expected.subs(Ep, e_val)),
                                                             rel=1e-13)


def test_eq55_numeric_matches_engine_on_trig_part():
    # the h2 term of (54) is odd between stops (M changes sign) and averages to zero: the numeric
    # E1 does not depend on hb2 (a structural check on the quadrature path).
    fn = average(sf_eq54(), 1).lambdify()
    a = fn(0.0, [2.5], 1.0, 0.9, 0.1, 0.0, 0.2)[0]
    b = fn(0.0, [2.5], 1.0, 0.9, 0.1, 0.7, 0.2)[0]
    assert a == pytest.approx(b, abs=1e-12)
    assert np.isfinite(a)
