"""First-order resonances of forced one-stop models (``vibroimpact.analysis.resonance``).

Reference values: the chi-part of E_1 is checked against an independent numerical quadrature
of the unfolded model's own forcing (after s = -Delta + |z|, z = A sin psi, psi = t + theta,
chi = n psi - Omega t: A' = h cos psi, theta' = -h sin psi / A with the forcing part of h
``q cos(Omega t) sgn(sin psi)``, and E_chi = nu + n <theta'>); the whole E_1 is checked
against the averaging engine applied to the standard form of each n.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import quad

import vibroimpact as vi
from vibroimpact.analysis.resonance import MAX_SCAN_INDEX, first_order, resonances, resonances_at
from vibroimpact.forms import A_sym, chi_sym
from vibroimpact.model import ImpactOscillator, Parameter, Stop, s_sym, t_sym, v_sym
from vibroimpact.transform.forced import forced_standard_form

q_sym = sp.Symbol("q", real=True)


@pytest.fixture(scope="module")
def stop():
    return vi.model("forced-stop")


@pytest.fixture(scope="module")
def found(stop):
    return resonances(stop, max_index=32)


def _average(fun):
    """(1/2 pi) int_0^{2 pi} fun dpsi, split at the impact psi = pi (sgn(sin psi) jumps)."""
    return quad(fun, 0.0, 2 * math.pi, points=[math.pi], limit=400, epsabs=1e-13)[0] / (2 * math.pi)


def _chi_parts_by_quadrature(n, chi, A=0.7):
    # the forcing part of h is q cos(Omega t) sgn(sin psi) with Omega t = n psi - chi (q = 1)
    def h(p):
        return math.cos(n * p - chi) * np.sign(math.sin(p))
    EA = _average(lambda p: h(p) * math.cos(p))
    Echi = n * _average(lambda p: -h(p) * math.sin(p) / A)
    return EA, Echi


def test_forced_stop_resonates_exactly_at_even_indices(found):
    # sgn(sin psi) cos psi has only even harmonics: n = 2, 4, ..., 32 and no other
    assert [r.n for r in found] == list(range(2, 33, 2))
    assert [r.frequency for r in found] == [float(n) for n in range(2, 33, 2)]


@pytest.mark.parametrize("n", [1, 2, 3, 4, 7, 10, 31, 32])
def test_chi_part_against_quadrature(stop, found, n):
    by_n = {r.n: r for r in found}
    assert resonances_at(stop, n) == (n in by_n)
    for chi in (0.0, 0.9, math.pi / 2):
        EA, Echi = _chi_parts_by_quadrature(n, chi)
        if n not in by_n:
            assert abs(EA) < 1e-12 and abs(Echi) < 1e-12
            continue
        fA, fchi = by_n[n].forcing
        vals = {q_sym: 1, chi_sym: chi, A_sym: 0.7}
        assert float(fA.subs(vals)) == pytest.approx(EA, rel=1e-10, abs=1e-13)
        assert float(fchi.subs(vals)) == pytest.approx(Echi, rel=1e-10, abs=1e-13)
        assert abs(EA) + abs(Echi) > 1e-3  # resonant: the forcing survives


@pytest.mark.parametrize("n", [2, 4, 6, 8, 32])
def test_E1_is_the_engine_average_of_the_form_of_n(stop, found, n):
    r = next(r for r in found if r.n == n)
    E = first_order(forced_standard_form(stop, n).standard_form)
    assert all(sp.simplify(a - b) == 0 for a, b in zip(E, r.E1, strict=True))


def test_odd_indices_have_no_forcing_in_the_engine_average(stop):
    # the other side of the scan: the engine finds chi absent at odd n as well
    for n in (1, 3, 5):
        E = first_order(forced_standard_form(stop, n).standard_form)
        assert not any(e.has(chi_sym) for e in E)


def test_cached_per_structure_not_per_parameter_value(stop, found):
    other = resonances(vi.model("forced-stop", q=0.02, beta=0.05, Omega=4.1), max_index=32)
    assert all(a is b for a, b in zip(found, other, strict=True))


def _forced(name, F, params):
    ps = tuple(Parameter(p, v, small=small) for p, v, small in params)
    R = Parameter("R", 0.9, 0.0, 1.0, low_open=True)
    return ImpactOscillator(name, F(*[p.symbol for p in ps]), (Stop(-ps[-1].symbol, "lower",
                                                                    R.symbol),),
                            (*ps, R), forcing_frequency=ps[1].symbol)


@pytest.mark.parametrize("case", ["harmonics", "omega_in_amplitude"])
def test_other_forcings_agree_with_the_engine(case):
    # cos(2 Omega t) and sin(Omega t): the shift handles every harmonic; q Omega^2 cos(Omega t)
    # (base excitation): Omega enters A' itself, so each n is transformed and averaged
    if case == "harmonics":
        def F(q, W, b, d):
            return (-2 * b * v_sym - s_sym + q * sp.cos(2 * W * t_sym)
                    + q * s_sym * sp.sin(W * t_sym))
    else:
        def F(q, W, b, d):
            return -2 * b * v_sym - s_sym + q * W**2 * sp.cos(W * t_sym)
    m = _forced(case, F, [("q", 0.01, True), ("W", 2.0, False), ("b", 0.01, True),
                          ("d", 0.01, True)])
    by_n = {r.n: r for r in resonances(m, max_index=5)}
    for n in range(1, 6):
        E = first_order(forced_standard_form(m, n).standard_form)
        if n in by_n:
            assert all(sp.simplify(a - b) == 0 for a, b in zip(E, by_n[n].E1, strict=True))
        else:
            assert not any(e.has(chi_sym) for e in E)
    assert by_n  # some n resonate


@pytest.mark.parametrize("bad", [0, -1, 2.5, True, "8", MAX_SCAN_INDEX + 1, 10**9])
def test_bad_max_index(stop, bad):
    # a documented bound: 10**9 indices would run for days
    with pytest.raises(vi.TransformError, match=r"max_index must be an integer in \[1, 256\]"):
        resonances(stop, max_index=bad)
