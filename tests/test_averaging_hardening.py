"""Hardening of the averaging stage: parameter names that are also function names, overflow in
the quadrature jets, a complex jump phase."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from vibroimpact.averaging import StandardForm, average
from vibroimpact.errors import AveragingError

A, phi = sp.symbols("A phi", positive=True)
# parameters spelled like the functions lambdify prints: they must not shadow them
p_sqrt, p_cos, p_exp = sp.symbols("sqrt cos exp", positive=True)


def test_parameters_named_like_functions_do_not_shadow_them():
    # E1 = <sqrt(A) sqrt_p cos^2 phi> = sqrt(A) sqrt_p / 2 (closed form by sympy.integrate)
    sf = StandardForm(x=(A,), phi=phi, f=[[sp.sqrt(A) * p_sqrt * sp.cos(phi) ** 2]],
                      domain={A: (0.1, 10)}, validate=False)
    sl = average(sf, 1, method="generic")
    f = sl.lambdify()
    assert f(0.0, [4.0], 1.0, 0.3)[0] == pytest.approx(2.0 * 0.3 / 2, rel=1e-14)
    # quadrature: <-exp_p A cos^2 + cos_p A sin^2> = (cos_p - exp_p) A / 2
    sf2 = StandardForm(x=(A,), phi=phi,
                       f=[[-p_exp * A * sp.cos(phi) ** 2 + p_cos * A * sp.sin(phi) ** 2]],
                       domain={A: (0.1, 10)}, validate=False)
    for order in (1, 2):
        num = average(sf2, order, method="numeric")
        g = num.lambdify()
        vals = {p.name: v for p, v in zip(num.parameters, (0.7, 0.2), strict=True)}
        args = [vals[p.name] for p in num.parameters]
        ref = (vals["cos"] - vals["exp"]) * 1.5 / 2
        assert g(0.0, [1.5], 1.0, *args)[0] == pytest.approx(ref, rel=1e-10, abs=1e-14)


def test_complex_jump_phase_is_refused_in_one_line():
    with pytest.raises(AveragingError, match="jump_phase must be a real number") as exc:
        StandardForm(x=(A,), phi=phi, f=[[A * sp.cos(phi)]], jump_phase=sp.I)
    assert "\n" not in str(exc.value)


def test_overflow_in_a_term_gives_nan_like_an_undefined_term():
    # A**400 overflows a Python float at A = 1e3 (OverflowError inside the compiled jet): the
    # quadrature path returns NaN there, as where a term is undefined, never a traceback
    sf = StandardForm(x=(A,), phi=phi, f=[[A**400 * sp.cos(phi) ** 2 * 1e-300]], validate=False)
    f = average(sf, 2, method="numeric").lambdify()
    assert np.isnan(f(0.0, [1e3], 1.0)[0])
    # E1 = A**400 1e-300 / 2 at A = 1 (closed form)
    assert f(0.0, [1.0], 0.0)[0] == 0.0
    assert average(sf, 1, method="numeric").lambdify()(0.0, [1.0], 1.0)[0] == pytest.approx(
        0.5e-300, rel=1e-10)


def test_orders_above_the_maximum_are_refused_unless_asked_for(capsys):
    from vibroimpact.averaging import MAX_ORDER, clear_cache, estimate_seconds

    sf = StandardForm(x=(A,), phi=phi, f=[[A * sp.cos(phi) ** 2]], g=[[-A / 4]],
                      domain={A: (0.1, 10)})
    with pytest.raises(AveragingError, match=rf"above the maximum order {MAX_ORDER}.*"
                                             r"allow_long=True \(CLI: --force\)") as exc:
        average(sf, MAX_ORDER + 1)
    assert "\n" not in str(exc.value)
    assert estimate_seconds(sf, 8) > estimate_seconds(sf, 7) > 0
    clear_cache()
    sl = average(sf, MAX_ORDER + 1, allow_long=True)
    # x' = eps A cos^2 phi with x+ = (1 - eps/4) x- twice a period: the exact Floquet rate
    # over one period is (eps pi + 2 ln(1 - eps/4)) / (2 pi) A; its eps^k coefficients are
    # 1/2 - 1/(4 pi) at k = 1 and -2/(k 4^k)/(2 pi) for k >= 2 (the series of ln(1 - eps/4))
    for k in range(1, MAX_ORDER + 2):
        ref = (sp.Rational(1, 2) if k == 1 else 0) - sp.Rational(2, k * 4**k) / (2 * sp.pi)
        assert sp.simplify(sl.E[k - 1][0] - ref * A) == 0, k
    assert "averaging to order" in capsys.readouterr().err  # the progress bar


def test_cli_refuses_a_long_order_in_one_line(capsys):
    from vibroimpact.cli import main

    assert main(["average", "oscillator-stop", "--order", "7"]) == 2  # bad input
    err = capsys.readouterr().err
    assert "maximum order 6" in err and "--force" in err and err.count("\n") == 1
