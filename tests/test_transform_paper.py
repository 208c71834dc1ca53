"""The transformed systems derived from the catalogue models equal the paper's.

References (Thomsen & Fidlin, JSV 311, 2008), typed in below with their equation numbers and
read through the artefacts of the paper's OCR text (OCR "A/A" is Delta/A in Eq. 17, 37, 71; the
line "theta' = -(1 - R)A-" of Eq. 37 is the jump A+ - A- = -(1 - R)A-).  The derivation in
vibroimpact.transform starts from the model's F and stops only; nothing below is fed into it.
"""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from test_transform_support import PI, branch_equal, sym_equal
from vibroimpact.transform import transform
from vibroimpact.transform.slow_variables import A_sym as A
from vibroimpact.transform.slow_variables import E_sym as E
from vibroimpact.transform.slow_variables import psi_sym as psi
from vibroimpact.transform.slow_variables import w_sym as vz
from vibroimpact.transform.unfold import z_sym as z
from vibroimpact.transform.unfold import zdot_sym as zd

beta, Delta, R, h1, h2, h3, v_b = sp.symbols("beta Delta R h1 h2 h3 v_b", real=True)
c, s = sp.cos(psi), sp.sin(psi)
sgn, absin = sp.sign(s), sp.Abs(s)
M, Pi = sp.sign(sp.cos(z)), sp.asin(sp.sin(z))
VALS = {beta: 0.013, Delta: 0.031, R: 0.93, h1: -0.021, h2: -0.11, h3: 0.052, A: 0.77,
        zd: 0.41, E: 2.3, vz: 1.3}


@pytest.fixture(scope="module")
def osc():
    return transform(vi.model("oscillator-stop"), order=1)


@pytest.fixture(scope="module")
def fric():
    return transform(vi.model("friction-stop"), order=2)


@pytest.fixture(scope="module")
def clr():
    return transform(vi.model("mass-clearance"), order=1)


@pytest.fixture(scope="module")
def fclr():
    return transform(vi.model("friction-clearance"), order=1)


# ------------------------------------------------------------------ Sec. 4.1, Eq. (13)-(20)
def test_eq13_eq14_unfolded_oscillator_with_stop(osc):
    u = osc.z_system
    assert osc.chain == ("unfold-lower", "van-der-pol")
    assert sym_equal(u.unfolding.rhs, sp.Abs(z) - Delta, {z: -0.3, Delta: 0.1})  # Eq. (13)
    # Eq. (14): z'' + 2 beta z' + z = Delta sgn z, z'+ - z'- = -(1 - R) z'-
    assert branch_equal(u.equation, Delta * sp.sign(z) - 2 * beta * zd - z, "z", VALS)
    assert sym_equal(u.jump, -(1 - R) * zd, VALS)
    assert u.where == "z = 0"


def test_eq16_van_der_pol_identities(osc):
    d = osc.details
    Adot, thdot = d["Adot"], d["thetadot"]
    # Eq. (16): A theta' = -A' tan psi; z'' = A'/cos psi - A sin psi (with psi' = 1 + theta')
    assert branch_equal(A * thdot, -Adot * sp.tan(psi), "psi", VALS)
    zdd = Adot * c - A * s * (1 + thdot)  # d/dt (A cos psi)
    assert branch_equal(zdd, Adot / c - A * s, "psi", VALS)


def test_eq17_eq19_standard_form_of_oscillator_with_stop(osc):
    sf = osc.standard_form
    Adot17 = -2 * beta * A * c**2 + Delta * c * sgn
    thdot17 = 2 * beta * s * c - Delta / A * absin
    assert branch_equal(osc.details["Adot"], Adot17, "psi", VALS)  # Eq. (17)
    assert branch_equal(osc.details["thetadot"], thdot17, "psi", VALS)
    assert sf.x == (A, sp.Symbol("theta", real=True)) and sf.phi == psi
    assert len(sf.f) == 1  # order=1: Eq. (19) has only the first order
    assert branch_equal(sf.f[0][0], Adot17, "psi", VALS)  # Eq. (19)
    assert branch_equal(sf.f[0][1], thdot17, "psi", VALS)
    assert sym_equal(sf.g[0][0], -(1 - R) * A, VALS) and sf.g[0][1] == 0
    assert sf.jump_phase == 0


def test_eq20_first_order_average_of_oscillator_with_stop(osc):
    sl = vi.average(osc.standard_form, 1)
    beta_t = beta + (1 - R) / PI
    assert sym_equal(sl.E[0][0], -beta_t * A, VALS)  # Eq. (20)
    assert sym_equal(sl.E[0][1], -2 * Delta / (PI * A), VALS)


def test_eq15_inverse_and_time(osc):
    theta = osc.standard_form.x[1]
    assert branch_equal(osc.inverse["s"], A * absin - Delta, "psi", VALS)  # Eq. (13), (15)
    assert branch_equal(osc.inverse["v"], sgn * A * c, "psi", VALS)
    assert osc.time[0] == "explicit" and sym_equal(osc.time[1], psi - theta)


# ------------------------------------------------------------------ Sec. 4.2, Eq. (25)-(30)
def test_eq25_eq27_unfolded_mass_in_clearance(clr):
    u = clr.z_system
    assert clr.chain == ("clearance", "velocity")
    assert sym_equal(u.unfolding.rhs, 2 * Delta / PI * Pi, {z: 2.0, Delta: 0.7})  # Eq. (25)
    assert u.equation == 0  # Eq. (27)
    assert sym_equal(u.jump, -(1 - R) * zd, VALS)
    assert u.where == "z = pi/2 + j*pi"


def test_eq28_eq29_velocity_form(clr):
    sf = clr.standard_form
    assert sf.x == (vz,) and sf.phi == z
    assert sf.f == ()  # dv/dz = 0 (Eq. 29): no f terms at all
    assert sym_equal(sf.g[0][0], -(1 - R) * vz, VALS)
    # jumps at z = pi/2 + j pi (Eq. 29): the engine's jump_phase is -pi/2 = pi/2 - pi
    assert sp.simplify((sf.jump_phase - PI / 2) / PI).is_integer
    assert clr.time == ("rate", 1 / vz)  # v1 = dz1/dt (Eq. 30)
    assert branch_equal(clr.inverse["v"], 2 * Delta / PI * M * vz, "clearance", VALS)  # Eq. (26)


def test_eq30_first_order_average_of_mass_in_clearance(clr):
    sl = vi.average(clr.standard_form, 1)
    assert sym_equal(sl.E[0][0], -(1 - R) / PI * vz, VALS)  # Eq. (30)


# ------------------------------------------------------------------ Sec. 4.3, Eq. (35)-(38)
def test_eq35_eq36_unfolded_friction_oscillator_with_stop(fric):
    u = fric.z_system
    assert fric.chain == ("unfold-upper", "van-der-pol")
    assert sym_equal(u.unfolding.rhs, Delta - sp.Abs(z), {z: -0.3, Delta: 0.1})  # Eq. (35)
    eq36 = (Delta * sp.sign(z) - h1 * zd + h2 * zd**2 * sp.sign(z) - h3 * zd**3 - z)  # Eq. (36)
    assert branch_equal(u.equation, eq36, "z", VALS)
    assert sym_equal(u.jump, -(1 - R) * zd, VALS)


def _eq37():
    Adot = (Delta + h2 * A**2 * c**2) * c * sgn - (h1 + h3 * A**2 * c**2) * A * c**2
    thdot = -(Delta / A + h2 * A * c**2) * absin + (h1 + h3 * A**2 * c**2) * c * s
    return Adot, thdot


def test_eq37_van_der_pol_form_of_friction_oscillator(fric):
    Adot, thdot = _eq37()
    assert branch_equal(fric.details["Adot"], Adot, "psi", VALS)  # Eq. (37)
    assert branch_equal(fric.details["thetadot"], thdot, "psi", VALS)
    sf = fric.standard_form
    assert branch_equal(sf.f[0][0], Adot, "psi", VALS)
    assert branch_equal(sf.f[0][1], thdot, "psi", VALS)
    assert sym_equal(sf.g[0][0], -(1 - R) * A, VALS) and sf.g[0][1] == 0


def test_eq38_first_order_average_of_friction_oscillator():
    sl = vi.average(transform(vi.model("friction-stop"), order=1).standard_form, 1)
    beta_hat = h1 / 2 + (1 - R) / PI
    assert sym_equal(sl.E[0][0], -beta_hat * A - 3 * h3 * A**3 / 8, VALS)  # Eq. (38)
    assert sym_equal(sl.E[0][1], -2 / PI * (Delta / A + h2 * A / 3), VALS)


# ------------------------------------------------------------------ Sec. 5.2, Eq. (71)-(79)
def test_eq71_exact_quotient(fric):
    num = ((Delta + h2 * A**2 * c**2) * c * sgn - (h1 + h3 * A**2 * c**2) * A * c**2)
    den = 1 - (Delta / A + h2 * A * c**2) * absin + (h1 + h3 * A**2 * c**2) * c * s
    assert branch_equal(fric.rhs[0], num / den, "psi", VALS)  # Eq. (71)
    assert sym_equal(fric.jump[0], -(1 - R) * A, VALS)


def test_eq72_eq73_second_order_standard_form(fric):
    sf = fric.standard_form
    f1 = ((Delta + h2 * A**2 * c**2) * c * sgn - (h1 + h3 * A**2 * c**2) * A * c**2)  # Eq. (72)
    f2 = f1 * ((Delta / A + h2 * A * c**2) * absin - (h1 + h3 * A**2 * c**2) * c * s)
    assert len(sf.f) == 2
    assert branch_equal(sf.f[0][0], f1, "psi", VALS)
    assert branch_equal(sf.f[1][0], f2, "psi", VALS)
    assert sym_equal(sf.g[0][0], -(1 - R) * A, VALS)  # Eq. (73)
    assert len(sf.g) == 1  # g2 = 0 (Eq. 73)


def test_eq76_eq79_second_order_average_of_friction_oscillator(fric):
    sl = vi.average(fric.standard_form, 2)
    E1 = -(h1 / 2 + (1 - R) / PI) * A - sp.Rational(3, 8) * h3 * A**3  # Eq. (76)
    assert sym_equal(sl.E[0][0], E1, VALS)
    e2_79 = (Delta / PI * (-h1 + h3 * A**2 / 4 + 2 / PI * (1 - R)) - h1 * h2 * A**2 / PI
             - sp.Rational(7, 20) / PI * h2 * h3 * A**4
             + (1 - R) / PI * A * ((1 - R) / 2 - sp.Rational(14, 9) / PI * h2 * A))  # Eq. (79)
    # docs/errata.md item 1: the (1 - R)**2 term has the wrong sign in print
    assert sym_equal(sl.E[1][0], e2_79 - (1 - R) ** 2 * A / PI, VALS)


# ------------------------------------------------------------------ Sec. 4.4, Eq. (44)-(55)
def test_eq44_eq45_unfolded_friction_oscillator_in_clearance(fclr):
    u = fclr.z_system
    assert fclr.chain == ("clearance", "energy")
    hb1, hb2, hb3 = h1, 2 * Delta * h2 / PI, 4 * Delta**2 * h3 / PI**2  # below Eq. (45)
    eq45 = -M * Pi - hb1 * zd - hb2 * zd**2 * M - hb3 * zd**3
    assert branch_equal(u.equation, eq45, "clearance", VALS)
    assert sym_equal(u.jump, -(1 - R) * zd, VALS)


def test_eq47_eq48_potential(fclr):
    V = fclr.details["V"]  # on (-pi/2, pi/2), V(z) = int_0^z M Pi = z**2/2 (Eq. 47)
    assert sym_equal(V, z**2 / 2)
    assert sym_equal(fclr.details["V_stop"], PI**2 / 8)  # max V = V(pi/2) (below Eq. 48)


def test_eq53_energy_rate_and_jump(fclr):
    hb1, hb2, hb3 = h1, 2 * Delta * h2 / PI, 4 * Delta**2 * h3 / PI**2
    # Eq. (53): E' = -hb1 z'^2 - hb2 z'^3 M - hb3 z'^4 = z' G
    Edot = zd * fclr.details["G"]
    assert branch_equal(Edot, -hb1 * zd**2 - hb2 * zd**3 * M - hb3 * zd**4, "clearance", VALS)
    assert sym_equal(fclr.jump[0], -(1 - R**2) * (E - PI**2 / 8), VALS)


def test_eq54_energy_standard_form(fclr):
    hb1, hb2, hb3 = h1, 2 * Delta * h2 / PI, 4 * Delta**2 * h3 / PI**2
    sf = fclr.standard_form
    assert sf.x == (E,) and sf.phi == z
    pw = sf.f[0][0]
    assert isinstance(pw, sp.Piecewise)
    first, second = pw.args[0][0], pw.args[1][0]

    def eq54(V, Mv):
        return (-hb1 * sp.sqrt(2 * (E - V)) - 2 * hb2 * (E - V) * Mv
                - hb3 * (2 * (E - V)) ** sp.Rational(3, 2))  # Eq. (54)

    for got, V, Mv, zv in ((first, z**2 / 2, 1, 0.3), (second, (z - PI) ** 2 / 2, -1, 2.2)):
        ref = eq54(V, Mv)
        vals = {**VALS, z: zv}
        assert float((got - ref).subs(vals)) == pytest.approx(0, abs=1e-13)
        assert sp.simplify(sp.expand(got - ref)) == 0
    assert sym_equal(sf.g[0][0], -(1 - R**2) * (E - PI**2 / 8), VALS)
    assert float(sf.jump_phase) == pytest.approx(-np.pi / 2)
    assert sym_equal(fclr.time[1], 1 / sp.sqrt(2 * (E - sp.asin(sp.sin(z)) ** 2 / 2)),
                     {E: 2.0, z: 0.4})  # Eq. (51)


def test_eq55_first_order_average_of_energy_form(fclr):
    # the engine's quadrature of the derived (54) against the closed form (55), corrected in
    # its h3 term (docs/errata.md item 2)
    sl = vi.average(fclr.standard_form, 1)
    fn = sl.lambdify()
    names = [str(p) for p in sl.parameters]
    hb1, hb3 = h1, 4 * Delta**2 * h3 / PI**2
    root = sp.sqrt(2 * E - PI**2 / 4)
    asn = sp.asin(PI / (2 * sp.sqrt(2 * E)))
    q55 = (-hb1 * (root / 2 + 2 / PI * E * asn) - (1 - R**2) / PI * (E - PI**2 / 8)
           - hb3 * ((2 * E - PI**2 / 4) ** sp.Rational(3, 2) / 4 + sp.Rational(3, 4) * E * root
                    + 3 / PI * E**2 * asn))
    for ev, pars in [(2.0, {Delta: 1.0, R: 0.95, h1: -0.05, h2: 0.0, h3: 0.0}),
                     (3.1, {Delta: 0.8, R: 0.9, h1: 0.02, h2: -0.1, h3: 0.05})]:
        got = fn(0.0, [ev], 1.0, *[pars[sp.Symbol(n, real=True)] for n in names])[0]
        assert got == pytest.approx(float(q55.subs({**pars, E: ev})), rel=1e-9, abs=1e-12)


def test_second_order_forms_equal_the_hand_expanded_quotients():
    # Independent route: the paper's (17) and (37) typed in (test_averaging_support), the exact
    # quotients x'/(1 + theta') expanded by StandardForm.from_series with every small parameter
    # scaled by eps; at eps = 1 (b = beta, d = Delta, r = 1 - R) the f_k must agree.
    from test_averaging_support import A as A0
    from test_averaging_support import psi as psi0
    from test_averaging_support import scaled_sec41

    ref = scaled_sec41(2)
    tr = transform(vi.model("oscillator-stop"), order=2)
    b, d, r = sp.symbols("b d r")
    back = {b: beta, d: Delta, r: 1 - R, A0: A, psi0: psi, ref.x[1]: tr.standard_form.x[1]}
    for k in (1, 2):
        for i in (0, 1):
            mine = tr.standard_form.f_k(k)[i]
            theirs = ref.f_k(k)[i].xreplace(back)
            assert branch_equal(mine, theirs, "psi", VALS), (k, i)
    sl, sl_ref = vi.average(tr.standard_form, 2), vi.average(ref, 2)
    for k in (0, 1):
        for i in (0, 1):
            assert sym_equal(sl.E[k][i], sl_ref.E[k][i].xreplace(back), VALS)
