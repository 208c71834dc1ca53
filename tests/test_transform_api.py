"""transform(): chain selection, the eps-ordering, refusals with their reasons, validity."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from vibroimpact.errors import TransformError
from vibroimpact.model import ImpactOscillator, Parameter
from vibroimpact.transform import CHAINS, Transformed, transform


def _user(F, stops, params, name="user"):
    return ImpactOscillator.from_strings(name, F, stops, params)


OSC_PARAMS = (Parameter("beta", 0.01, 0.0, None, small=True),
              Parameter("R", 0.95, 0.0, 1.0, low_open=True),
              Parameter("Delta", 0.02, small=True))


@pytest.mark.parametrize("name, chain", [
    ("oscillator-stop", ("unfold-lower", "van-der-pol")),
    ("friction-stop", ("unfold-upper", "van-der-pol")),
    ("mass-clearance", ("clearance", "velocity")),
    ("friction-clearance", ("clearance", "energy")),
])
def test_automatic_chain_and_contract(name, chain):
    tr = transform(vi.model(name))
    assert isinstance(tr, Transformed) and tr.chain == chain and chain in CHAINS
    assert tr.eps == tr.standard_form.eps
    params = {p.symbol for p in tr.model.parameters}
    assert set(tr.standard_form.parameters) <= params  # Symbol(name, real=True)
    assert set(tr.inverse) == {"s", "v"}
    assert tr.time[0] in ("explicit", "rate")
    assert "R" in tr.small
    with pytest.raises(dataclasses.FrozenInstanceError):
        tr.chain = ()


def test_default_order_supports_second_order_averaging():
    tr = transform(vi.model("friction-stop"))
    assert tr.order == 2 and len(tr.standard_form.f) == 2
    sl = vi.average(tr.standard_form, order=2)
    assert sl.E[1][0] != 0


def test_explicit_small_changes_the_ordering():
    m = vi.model("oscillator-stop")
    tr = transform(m, small=["beta", "Delta", "R"], order=1)
    assert tr.small == ("beta", "Delta", "R")
    with pytest.raises(TransformError, match="no parameter"):
        transform(m, small=["gamma", "R"])


def test_refuses_stop_far_from_equilibrium():
    with pytest.raises(TransformError, match="far from the equilibrium.*declare Delta small"):
        transform(vi.model("oscillator-stop"), small=["beta", "R"])


def test_refuses_flight_not_quasi_linear():
    with pytest.raises(TransformError, match="not quasi-linear"):
        transform(vi.model("oscillator-stop"), small=["Delta", "R"])  # beta is O(1)
    params = (*OSC_PARAMS, Parameter("k3", 0.5))  # strong cubic spring, not declared small
    m = _user("-2*beta*v - s - k3*s**3", [("-Delta", "lower", "R")], params)
    with pytest.raises(TransformError, match="not quasi-linear"):
        transform(m)


def test_refuses_restitution_not_small():
    with pytest.raises(TransformError, match="restitution R is not declared small"):
        transform(vi.model("oscillator-stop"), small=["beta", "Delta"])


def test_forced_model_needs_the_resonance_index():
    params = (*OSC_PARAMS, Parameter("a", 0.01, small=True))
    m = _user("-2*beta*v - s + a*cos(t)", [("-Delta", "lower", "R")], params)
    with pytest.raises(TransformError, match=r"resonance index n .*resonances\(model\)"):
        transform(m)
    with pytest.raises(TransformError, match="n .*applies to forced models only"):
        transform(vi.model("oscillator-stop"), n=2)


def test_centres_an_asymmetric_clearance_and_takes_unequal_restitutions():
    params = (Parameter("R", 0.9, 0.0, 1.0, low_open=True), Parameter("Q", 0.8, 0.0, 1.0),
              Parameter("a", 1.0, 0.0, None, low_open=True),
              Parameter("b", 2.0, 0.0, None, low_open=True))
    m = _user("0", [("-a", "lower", "R"), ("b", "upper", "R")], params)
    # the exact shift u = s - (b - a)/2: the standard form of the centred model, the maps in s
    tr, tc = transform(m), transform(m.centred())
    assert tr.chain == ("clearance", "velocity") and tr.standard_form == tc.standard_form
    a, b = (tr.model.symbols[k] for k in "ab")
    assert sp.simplify(tr.inverse["s"] - tc.inverse["s"] - (b - a) / 2) == 0
    assert tr.model is m and tr.provenance.model == m.name
    # a state at s = 0.5 + c (c = 0.5) is u = 0.5 of the centred model, and back
    x, phi = tr.from_original(0.0, 1.0, 0.7)
    xc, phic = tc.from_original(0.0, 0.5, 0.7)
    assert np.allclose(x, xc) and phi == pytest.approx(phic)
    _, s_back, v_back = tr.to_original(x.reshape(-1, 1), np.array([phi]))
    assert s_back[0] == pytest.approx(1.0) and v_back[0] == pytest.approx(0.7)
    # stops of different restitution: alternating jumps (tests/test_clearance_alternating.py);
    # each restitution must be declared small
    m = _user("0", [("-a", "lower", "R"), ("a", "upper", "Q")], params)
    assert transform(m, small=["R", "Q"]).standard_form.alternating
    with pytest.raises(TransformError, match="restitution Q is not declared small"):
        transform(m, small=["R"])


def test_refuses_wrong_chain_for_the_stops():
    with pytest.raises(TransformError, match="needs exactly one lower stop"):
        transform(vi.model("mass-clearance"), chain=("unfold-lower", "van-der-pol"))
    with pytest.raises(TransformError, match="not supported"):
        transform(vi.model("oscillator-stop"), chain=("unfold-lower", "energy"))
    with pytest.raises(TransformError, match="chain must be"):
        transform(vi.model("oscillator-stop"), chain=("fold", "van-der-pol"))


def test_velocity_form_refuses_a_restoring_force():
    with pytest.raises(TransformError, match="not free"):
        transform(vi.model("friction-clearance"), chain=("clearance", "velocity"))


def test_energy_chain_on_a_free_mass():
    # explicit chain: the energy form also covers V = 0 (E = z'**2/2, E+ = R**2 E-)
    tr = transform(vi.model("mass-clearance"), chain=("clearance", "energy"), order=1)
    E = tr.standard_form.x[0]
    R = sp.Symbol("R", real=True)
    assert sp.simplify(tr.standard_form.g[0][0] + (1 - R**2) * E) == 0
    sl = vi.average(tr.standard_form, 1)
    assert sp.simplify(sl.E[0][0] + (1 - R**2) / sp.pi * E) == 0


def test_user_cubic_stiffness_first_order():
    params = (*OSC_PARAMS, Parameter("k3", 0.05, small=True))
    m = _user("-2*beta*v - s - k3*s**3", [("-Delta", "lower", "R")], params)
    tr = transform(m, order=1)
    sl = vi.average(tr.standard_form, 1)
    A = tr.standard_form.x[0]
    beta, R, Delta, k3 = (sp.Symbol(n, real=True) for n in ("beta", "R", "Delta", "k3"))
    # amplitude equation unchanged (the cubic spring is conservative)
    assert sp.simplify(sl.E[0][0] + (beta + (1 - R) / sp.pi) * A) == 0
    # phase: -2 Delta/(pi A) plus the Duffing shift 3 k3 <(A|sin| - Delta)^3 |sin|>/A ...
    th = sl.E[0][1]
    assert th.has(k3) and th.has(Delta)
    # the Duffing frequency correction 3 k3 A**2/8 of a free cubic oscillator at Delta = 0
    assert sp.simplify(th.subs(Delta, 0) - 3 * k3 * A**2 / 8) == 0


def test_validity_messages():
    tr = transform(vi.model("oscillator-stop", Delta=0.05))
    assert tr.validity(np.array([[1.0], [0.0]])) == []
    msgs = tr.validity(np.array([[0.1, 1.0], [0.0, 0.0]]))
    assert any("not >> |Delta|" in m for m in msgs)
    assert any("<= |Delta|" in m for m in tr.validity(np.array([0.04, 0.0])))
    tf = transform(vi.model("friction-stop"))
    assert any("slip limit" in m for m in tf.validity(np.array([0.9, 0.0])))
    te = transform(vi.model("friction-clearance", v_b=1.2))
    assert any("does not reach the stops" in m for m in te.validity(np.array([1.0])))
    assert te.validity(np.array([1.5])) == []
    # Eq. (49) as printed allows 8E/pi**2 < 1 + (v_b/Delta)**2, i.e. E < 3.01 here; the largest
    # speed (at s = 0) needs 8E/pi**2 < (v_b/Delta)**2, E < 1.78 (test_transform_errata.py)
    assert any("slip limit" in m for m in te.validity(np.array([2.5])))


def test_text_shows_chain_and_forms():
    text = transform(vi.model("oscillator-stop")).text()
    assert "unfold-lower -> van-der-pol" in text and "dA/dpsi" in text and "s = " in text


def test_numeric_restitution_is_first_order_as_a_whole():
    m = _user("-2*beta*v - s", [("-Delta", "lower", "0.95")], OSC_PARAMS[::2])
    tr = transform(m, order=2)
    A = tr.standard_form.x[0]
    assert float(tr.standard_form.g[0][0].subs(A, 1.0)) == pytest.approx(-0.05, abs=1e-15)
    assert len(tr.standard_form.g) == 1
    with pytest.raises(TransformError, match="not near-elastic"):
        transform(_user("-2*beta*v - s", [("-Delta", "lower", "0.3")], OSC_PARAMS[::2]))


def test_transform_accepts_a_name_or_a_file():
    from pathlib import Path

    assert transform("mass-clearance").chain == ("clearance", "velocity")
    example = Path(__file__).resolve().parents[1] / "examples" / "duffing_stop.toml"
    assert transform(example).model.name == "duffing-stop"


def test_bad_small_and_amplitude_range_are_one_line():
    from vibroimpact.transform.forced import forced_standard_form

    with pytest.raises(TransformError, match="small must be a parameter name or a sequence"):
        vi.transform(vi.model("oscillator-stop"), small=3)
    with pytest.raises(TransformError, match=r"A_range must be \(low, high\), got 5"):
        forced_standard_form(vi.model("forced-stop"), 2, A_range=5)
