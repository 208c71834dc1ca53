"""StandardForm: input forms, splitting at discontinuities, validation, hashing, caching."""

from __future__ import annotations

import time

import pytest
import sympy as sp

from test_averaging_support import A, Delta, R, beta, psi, sf_eq19, sf_eq72, theta
from vibroimpact.averaging import StandardForm, average
from vibroimpact.errors import AveragingError, VibroImpactError

c, s = sp.cos(psi), sp.sin(psi)


def test_pair_input_equals_abs_sign_input():
    # Eq. (19) written with explicit half-period pieces gives the same averages
    pair = StandardForm(
        x=(A, theta), phi=psi,
        f=[[(-2 * beta * A * c**2 + Delta * c, -2 * beta * A * c**2 - Delta * c),
            (2 * beta * s * c - Delta / A * s, 2 * beta * s * c + Delta / A * s)]],
        g=[[-(1 - R) * A, 0]], domain={A: (0.05, 10)})
    a, b = average(pair, 2), average(sf_eq19(), 2)
    for k in range(2):
        for i in range(2):
            assert sp.simplify(a.E[k][i] - b.E[k][i]) == 0


def test_sign_cos_is_split_at_half_pi():
    x = sp.Symbol("x")
    sf = StandardForm(x=(x,), phi=psi, f=[sp.sign(c) * c])
    assert list(sf.breakpoints) == [0, sp.pi / 2, sp.pi, 3 * sp.pi / 2, 2 * sp.pi]
    # <|cos|> = 2/pi
    assert sp.simplify(average(sf, 1).E[0][0] - 2 / sp.pi) == 0


def test_piecewise_and_heaviside_inputs():
    x = sp.Symbol("x")
    pw = StandardForm(x=(x,), phi=psi, f=[sp.Piecewise((x * s, psi < sp.pi), (0, True))])
    hv = StandardForm(x=(x,), phi=psi, f=[x * s * sp.Heaviside(s)])
    # (1/2pi) int_0^pi x sin = x/pi
    assert sp.simplify(average(pw, 1).E[0][0] - x / sp.pi) == 0
    assert sp.simplify(average(hv, 1).E[0][0] - x / sp.pi) == 0


def test_not_periodic_is_reported_with_the_term():
    x = sp.Symbol("x")
    with pytest.raises(AveragingError, match=r"sin\(psi/2\).*not 2\*pi-periodic"):
        StandardForm(x=(x,), phi=psi, f=[x * c + x * sp.sin(psi / 2)])
    with pytest.raises(AveragingError, match="not 2\\*pi-periodic"):
        StandardForm(x=(x,), phi=psi, f=[psi * x])


def test_unbounded_term_is_reported_with_a_fix():
    with pytest.raises(AveragingError, match=r"Delta\*Abs\(sin\(psi\)\)/A.*denominator A"):
        StandardForm(x=(A,), phi=psi, f=[-Delta / A * sp.Abs(s)])
    with pytest.raises(AveragingError, match="unbounded"):
        StandardForm(x=(A,), phi=psi, f=[-Delta / A * sp.Abs(s)], domain={A: (0.0, 1.0)})
    StandardForm(x=(A,), phi=psi, f=[-Delta / A * sp.Abs(s)], domain={A: (0.01, 1.0)})


@pytest.mark.parametrize("f, domain, fragment", [
    # poles hidden in tan / inside a Piecewise, log of 0, sqrt of a negative number: each was
    # accepted before and then averaged to a finite number (a divergent integral)
    (lambda x: x * sp.tan(psi) ** 2, None, r"denominator cos\(psi\)\*\*2 vanishes|"
                                           r"denominator cos\(psi\) vanishes"),
    (lambda x: sp.Piecewise((x / s, psi < sp.pi), (0, True)), None,
     r"on \(0, pi\): term x/sin\(psi\) is unbounded"),
    (lambda x: sp.log(x) * c, {"x": (0.0, 1.0)}, "logarithm argument x vanishes"),
    (lambda x: sp.sqrt(1 - x) * c, {"x": (0.1, 10.0)}, "is not real"),
    (lambda x: x * sp.sin(psi / 2) + sp.Piecewise((x, psi < sp.pi), (0, True)), None,
     r"sin\(psi/2\).*not 2\*pi-periodic"),
])
def test_hidden_poles_and_non_real_terms_are_refused(f, domain, fragment):
    x = sp.Symbol("x")
    kw = {"domain": {x: domain["x"]}} if domain else {}
    with pytest.raises(AveragingError, match=fragment):
        StandardForm(x=(x,), phi=psi, f=[f(x)], **kw)


def test_bounded_terms_on_their_domain_are_accepted():
    x = sp.Symbol("x")
    StandardForm(x=(x,), phi=psi, f=[sp.log(x) * c], domain={x: (0.1, 1.0)})
    StandardForm(x=(x,), phi=psi, f=[sp.sqrt(1 - x) * c], domain={x: (0.1, 0.9)})
    StandardForm(x=(x,), phi=psi, f=[sp.Piecewise((x * s, psi < sp.pi), (0, True))])


def test_other_input_errors():
    x, y = sp.symbols("x y")
    eps = sp.Symbol("epsilon")
    with pytest.raises(AveragingError, match="components"):
        StandardForm(x=(x, y), phi=psi, f=[[x]])
    with pytest.raises(AveragingError, match="bookkeeping"):
        StandardForm(x=(x,), phi=psi, f=[eps * x], eps=eps)
    with pytest.raises(AveragingError, match="depends on psi"):
        StandardForm(x=(x,), phi=psi, f=[x], g=[x * s])
    with pytest.raises(AveragingError, match="also depends"):
        StandardForm(x=(x,), phi=psi, f=[sp.sign(x - c)])
    with pytest.raises(AveragingError, match="Symbol"):
        StandardForm(x=(x + 1,), phi=psi, f=[x])
    with pytest.raises(VibroImpactError):
        average(sf_eq19(), 0)
    with pytest.raises(AveragingError, match="gauge"):
        average(sf_eq19(), 1, gauge="nope")
    with pytest.raises(AveragingError, match="structured"):
        average(StandardForm(x=(x,), phi=psi, f=[sp.sqrt(2 + c)]), 1, method="structured")


def test_hashable_and_cached():
    a, b = sf_eq72(2), sf_eq72(2)
    assert a == b and hash(a) == hash(b)
    first = average(a, 2)
    t0 = time.perf_counter()
    again = average(b, 2)
    assert again is first
    assert time.perf_counter() - t0 < 1e-3


def test_from_series_matches_manual_orders():
    x = sp.Symbol("x")
    eps = sp.Symbol("epsilon")
    k = sp.Symbol("k")
    sf = StandardForm.from_series(x=(x,), phi=psi, rhs=[k * x * c**2 / (1 + k * s)],
                                  eps=eps, order=2, scaling={k: 1})
    assert sp.simplify(sf.f[0][0] - k * x * c**2) == 0
    assert sp.simplify(sf.f[1][0] + k**2 * x * c**2 * s) == 0
    with pytest.raises(AveragingError, match="eps\\*\\*0"):
        StandardForm.from_series(x=(x,), phi=psi, rhs=[x], eps=eps, order=1)


def test_non_trig_terms_fall_back_to_quadrature():
    x = sp.Symbol("x")
    sf = StandardForm(x=(x,), phi=psi, f=[x / (2 + c)], domain={x: (0.1, 2)})
    sl = average(sf, 1)
    assert sl.method == "numeric"
    # <1/(2 + cos)> = 1/sqrt(3)  (standard integral)
    assert sl.lambdify()(0.0, [1.5], 1.0)[0] == pytest.approx(1.5 / 3**0.5, rel=1e-10)


def test_domain_none_and_malformed_domains():
    x = sp.Symbol("x")
    StandardForm(x=(x,), phi=psi, f=[x * c], domain=None)
    for bad in (5, {x: 3}, {x: ("a", 1)}):
        with pytest.raises(AveragingError, match=r"domain must be a mapping \{symbol: \(low, "):
            StandardForm(x=(x,), phi=psi, f=[x * c], domain=bad)


def test_text_is_refused_never_executed(tmp_path):
    x = sp.Symbol("x")
    marker = tmp_path / "executed"
    attack = f"__import__('pathlib').Path({str(marker)!r}).touch()"
    for kw in ({"f": [attack]}, {"f": [x * c], "g": [attack]}, {"f": [x * c], "phi": attack}):
        kw = {"x": (x,), "phi": psi, **kw}
        with pytest.raises(AveragingError, match="text .* is not accepted in a StandardForm"):
            StandardForm(**kw)
    assert not marker.exists()
