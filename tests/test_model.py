"""Models: construction from sympy and from safe-parsed strings, validation, numeric views."""

from __future__ import annotations

import pytest
import sympy as sp

import vibroimpact as vi
from vibroimpact.expressions import ALLOWED_FUNCTIONS
from vibroimpact.model import ImpactOscillator, Parameter, Stop, s_sym, t_sym, v_sym
from vibroimpact.model_file import parse_model_text

BETA = Parameter("beta", 0.02, 0.0, None)
DELTA = Parameter("Delta", 0.05)
R = Parameter("R", 0.9, 0.0, 1.0, low_open=True)


def test_from_strings_builds_the_same_model_as_sympy():
    m = ImpactOscillator.from_strings("mine", "-2*beta*v - s", [("-Delta", "lower", "R")],
                                      [BETA, DELTA, R])
    assert sp.simplify(m.F - (-2 * BETA.symbol * v_sym - s_sym)) == 0
    assert m.stops[0].position == -DELTA.symbol and m.stop_position(0) == -0.05
    assert m.numeric_R(0) == 0.9
    # the same simulation as the catalogue model with those values (exact stitching both)
    cat = vi.model("oscillator-stop", beta=0.02, R=0.9, Delta=0.05)
    a = vi.simulate(m, 0.3, 0.0, 50.0)
    b = vi.simulate(cat, 0.3, 0.0, 50.0)
    assert len(a.impacts) == len(b.impacts) > 5
    assert abs(a.impacts.t - b.impacts.t).max() < 1e-13


@pytest.mark.parametrize("text", [
    "__import__('os').system('echo hi')",
    "s.__class__",
    "eval('1')",
    "open('f')",
    "lambda: s",
])
def test_from_strings_rejects_unsafe_text(text):
    with pytest.raises(vi.ExpressionError, match="equation of motion"):
        ImpactOscillator.from_strings("bad", text, [("-Delta", "lower", "R")], [DELTA, R])


def test_from_strings_rejects_state_in_stop_position():
    with pytest.raises(vi.ExpressionError, match="stop 0 position"):
        ImpactOscillator.from_strings("bad", "-s", [("s - Delta", "lower", "R")], [DELTA, R])


def test_undeclared_symbol():
    k = sp.Symbol("k", real=True)
    with pytest.raises(vi.ModelError, match=r"undeclared symbol\(s\) \['k'\]"):
        ImpactOscillator("bad", -k * s_sym, (Stop(0, "lower", 1),))


def test_stops_that_leave_no_room():
    with pytest.raises(vi.ModelError, match="lower stop at 1 is not below the upper stop at -1"):
        ImpactOscillator("bad", sp.Integer(0), (Stop(1, "lower", 1), Stop(-1, "upper", 1)))


def test_reserved_and_duplicate_parameter_names():
    with pytest.raises(vi.ModelError, match="reserved"):
        ImpactOscillator("bad", -s_sym, (Stop(0, "lower", 1),), (Parameter("s", 1.0),))
    with pytest.raises(vi.ModelError, match="duplicate"):
        ImpactOscillator("bad", -s_sym, (Stop(0, "lower", 1),), (BETA, BETA))


def test_restitution_range_on_a_fixed_stop():
    with pytest.raises(vi.ModelError, match=r"R \(stop 0 of model 'bad'\) = 1.2 is outside .*"
                                            r"\(0, 1\]"):
        ImpactOscillator("bad", -s_sym, (Stop(0, "lower", 1.2),))


def test_linear_coefficients_detect_linear_flights():
    assert vi.model("oscillator-stop", beta=0.05).linear_coefficients() == (0.0, 1.0, 0.1)
    assert vi.model("friction-stop").linear_coefficients() is None
    assert vi.model("friction-clearance", h1=-0.1, h2=0.0, h3=0.0).linear_coefficients() == (
        0.0, 1.0, -0.1)
    forced = ImpactOscillator("f", -s_sym + sp.cos(t_sym), (Stop(-1, "lower", 1),))
    assert forced.linear_coefficients() is None and not forced.is_autonomous


def test_with_params_validates_and_is_a_copy():
    m = vi.model("oscillator-stop")
    m2 = m.with_params(beta=0.2)
    assert m.values["beta"] == 0.01 and m2.values["beta"] == 0.2
    with pytest.raises(vi.ModelError, match="beta = -1 is outside"):
        m.with_params(beta=-1)


def test_catalogue_lists_all_models_with_references():
    names = vi.models()
    assert set(names) == {"oscillator-stop", "mass-clearance", "friction-stop",
                          "friction-clearance", "forced-stop", "forced-clearance"}
    for name in names:
        m = vi.model(name)
        assert "Thomsen & Fidlin 2008" in m.reference and "Eq." in m.reference
        assert name in m.describe()


def test_text_given_to_the_constructors_is_parsed_safely_never_executed(tmp_path):
    import sympy as sp

    from vibroimpact.errors import ExpressionError
    from vibroimpact.model import ImpactOscillator, Parameter, Stop, s_sym

    marker = tmp_path / "executed"
    attack = f"__import__('pathlib').Path({str(marker)!r}).touch() or -1"
    with pytest.raises(ExpressionError, match="stop position: .* not allowed"):
        Stop(attack, "lower", 0.9)
    with pytest.raises(ExpressionError, match="F: .* not allowed"):
        ImpactOscillator("x", attack, (Stop(-1, "lower", 1),))
    with pytest.raises(ExpressionError, match="stop R must be a sympy expression, a real "
                                              "number or a text expression, got list"):
        Stop(-1, "lower", [0.9])
    assert not marker.exists()
    # text and plain (assumption-free) symbols bind to the model's own symbols
    params = (Parameter("Delta", 0.1), Parameter("beta", 0.01), Parameter("R", 0.9, 0, 1))
    m1 = ImpactOscillator("x", "-s - 2*beta*v", (Stop("-Delta", "lower", "R"),), params)
    m2 = ImpactOscillator("x", -s_sym - 2 * sp.Symbol("beta") * sp.Symbol("v"),
                          (Stop(-sp.Symbol("Delta"), "lower", sp.Symbol("R")),), params)
    for m in (m1, m2):
        assert m.stop_position(0) == -0.1 and m.numeric_R(0) == 0.9
        assert m.F == vi.model("oscillator-stop").F


RESERVED = sorted({*ALLOWED_FUNCTIONS, "pi", "E", "I", "oo", "zoo", "nan"})


@pytest.mark.parametrize("name", RESERVED)
def test_a_parameter_may_not_be_named_like_a_function_or_constant(name):
    # such a name shadows the function inside lambdify ("'numpy.ndarray' object is not
    # callable" when averaging) or makes the printed equation ambiguous
    with pytest.raises(vi.ModelError, match=f"parameter name '{name}' is reserved"):
        Parameter(name, 1.0)
    # the same refusal through a model file, naming the key and its line
    text = f'equation = "-s"\n[[stops]]\nposition = 0\nside = "lower"\nR = 1\n' \
           f'[parameters.{name}]\nvalue = 1.0\n'
    with pytest.raises(vi.ModelError, match=f"m.toml: line 6: key 'parameters.{name}': "
                                            f"parameter name '{name}' is reserved"):
        parse_model_text(text, "m.toml")


@pytest.mark.parametrize("name", ["", "2x", "a b", "lambda", "class", "s", "v", "t", 3])
def test_a_parameter_name_is_an_identifier_and_not_the_state(name):
    with pytest.raises(vi.ModelError, match="parameter name"):
        Parameter(name, 1.0)


@pytest.mark.parametrize("label", ["name", "description", "reference"])
@pytest.mark.parametrize("char", ["\n", "\r", "\x1b", "\x00", "\u202e", "\x85"])
def test_model_texts_refuse_control_characters(label, char):
    # echoed raw into a terminal, "\r" or an escape sequence could rewrite what is shown
    kw = {"name": "ok", label: f"evil{char}text"}
    with pytest.raises(vi.ModelError, match="control character") as info:
        ImpactOscillator(kw.pop("name"), -s_sym, (Stop(0, "lower", 1),), **kw)
    assert char not in str(info.value) and info.value.key == label


def test_declared_forcing_frequency_is_checked_on_construction():
    q, W = Parameter("q", 0.01), Parameter("W", 2.0, 0.0, None, low_open=True)
    F = -s_sym + q.symbol * sp.cos(W.symbol * t_sym)
    m = ImpactOscillator("ok", F, (Stop(-1, "lower", 1),), (q, W), forcing_frequency=W.symbol)
    assert m.forcing_frequency == W.symbol
    # cos(1.5 W t) is not a harmonic of W: the same check as for a model file
    F_bad = -s_sym + q.symbol * sp.cos(sp.Rational(3, 2) * W.symbol * t_sym)
    with pytest.raises(vi.ModelError, match="not an integer multiple of the declared") as info:
        ImpactOscillator("bad", F_bad, (Stop(-1, "lower", 1),), (q, W),
                         forcing_frequency=W.symbol)
    assert info.value.key == "forcing_frequency"
    with pytest.raises(vi.ModelError, match="one parameter times a positive number"):
        ImpactOscillator("bad", F, (Stop(-1, "lower", 1),), (q, W),
                         forcing_frequency=W.symbol * q.symbol)
    # a valid declared frequency stays valid for every parameter value
    assert m.with_params(W=3.0).values["W"] == 3.0


@pytest.mark.parametrize("name", ["friction-stop", "forced-stop"])
def test_catalogue_models_are_new_at_each_call(name):
    # the simulator memoises its compiled kernels on the instance, which then cannot be
    # pickled (for a process pool): a catalogue model handed out before must not be shared
    import pickle

    m = vi.model(name)
    vi.simulate(m, 0.0, 0.1, 1.0)
    fresh = vi.model(name)
    assert fresh is not m and fresh == m
    assert pickle.loads(pickle.dumps(fresh)) == m
