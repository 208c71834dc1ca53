"""TOML user model files: load, simulate, transform; mistakes name the key and the line."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from vibroimpact.errors import ModelError
from vibroimpact.model_file import load_model, parse_model_text, resolve_model

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "duffing_stop.toml"

GOOD = """\
name = "mine"
equation = "-2*beta*v - s"

[[stops]]
position = "-Delta"
side = "lower"
R = "R"

[parameters.beta]
value = 0.01
range = [0, "inf"]
small = true

[parameters.R]
value = 0.9
range = [0, 1]
open = ["low"]

[parameters.Delta]
value = 0.02
small = true
"""


def test_example_file_loads_simulates_and_transforms():
    m = load_model(EXAMPLE)
    assert m.name == "duffing-stop"
    assert {p.name for p in m.parameters if p.small} == {"beta", "k3", "Delta"}
    traj = vi.simulate(m, 0.8, 0.0, 30.0, method="scipy")
    assert traj.status == "done" and len(traj.impacts) > 5
    assert np.all(traj.s >= -m.values["Delta"] - 1e-9)
    tr = vi.transform(m)
    assert tr.chain == ("unfold-lower", "van-der-pol")
    assert tr.small == ("beta", "k3", "Delta", "R")


def test_same_model_as_the_catalogue():
    m = parse_model_text(GOOD, "good.toml")
    ref = vi.model("oscillator-stop", beta=0.01, R=0.9, Delta=0.02)
    assert m.F == ref.F and m.values == ref.values
    assert m.stops == ref.stops
    assert [p.small for p in m.parameters] == [True, False, True]


def test_resolve_model_by_name_and_by_path(tmp_path):
    assert resolve_model("oscillator-stop", {"beta": 0.03}).values["beta"] == 0.03
    f = tmp_path / "good.toml"
    f.write_text(GOOD)
    m = resolve_model(str(f), {"R": 0.8})
    assert m.values["R"] == 0.8 and m.name == "mine"
    with pytest.raises(ModelError, match="not found"):
        resolve_model(str(tmp_path / "missing.toml"), {})
    with pytest.raises(ModelError, match="unknown model 'nonsense'"):
        resolve_model("nonsense", {})
    with pytest.raises(ModelError, match="no parameter 'gamma'"):
        resolve_model(str(f), {"gamma": 1.0})


def _bad(text, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text(text)
    with pytest.raises(ModelError) as info:
        load_model(f)
    return str(info.value)


def test_syntax_error_names_the_line(tmp_path):
    msg = _bad(GOOD.replace('side = "lower"', 'side = lower'), tmp_path)
    assert "bad.toml" in msg and "invalid TOML" in msg and "line 6" in msg


def test_unknown_key_names_key_and_line(tmp_path):
    msg = _bad(GOOD.replace("value = 0.9", "valu = 0.9"), tmp_path)
    assert "line 15" in msg and "key 'parameters.R.valu'" in msg and "unknown key" in msg
    msg = _bad(GOOD.replace('name = "mine"', 'nmae = "mine"'), tmp_path)
    assert "line 1" in msg and "key 'nmae'" in msg


def test_bad_expression_names_key_and_line(tmp_path):
    msg = _bad(GOOD.replace('"-2*beta*v - s"', '"-2*beta*v - s + __import__(1)"'), tmp_path)
    assert "line 2" in msg and "key 'equation'" in msg
    msg = _bad(GOOD.replace('"-2*beta*v - s"', '"-2*gamma*v - s"'), tmp_path)
    assert "line 2" in msg and "gamma" in msg
    msg = _bad(GOOD.replace('position = "-Delta"', 'position = "-Delta +"'), tmp_path)
    assert "line 5" in msg and "key 'stops[0].position'" in msg


def test_restitution_out_of_range_names_key_and_line(tmp_path):
    msg = _bad(GOOD.replace('R = "R"', 'R = 1.5'), tmp_path)
    assert "line 7" in msg and "key 'stops[0].R'" in msg and "(0, 1]" in msg
    msg = _bad(GOOD.replace("value = 0.9", "value = 1.5"), tmp_path)
    assert "line 15" in msg and "key 'parameters.R.value'" in msg and "outside" in msg


def test_missing_and_mistyped_entries(tmp_path):
    msg = _bad(GOOD.replace('side = "lower"', 'side = "left"'), tmp_path)
    assert "line 6" in msg and "'lower' or 'upper'" in msg
    msg = _bad(GOOD.replace("small = true\n\n[parameters.R]", "small = 1\n\n[parameters.R]"),
               tmp_path)
    assert "key 'parameters.beta.small'" in msg and "line 12" in msg
    msg = _bad(GOOD.split("[[stops]]")[0] + GOOD.split('R = "R"\n')[1], tmp_path)
    assert "key 'stops'" in msg
    msg = _bad(GOOD.replace('equation = "-2*beta*v - s"\n', ""), tmp_path)
    assert "missing key 'equation'" in msg
    msg = _bad(GOOD.replace("value = 0.02", 'value = "small"'), tmp_path)
    assert "key 'parameters.Delta.value'" in msg and "must be a number" in msg


def test_short_parameter_form_and_unknown_table(tmp_path):
    text = GOOD.split("[parameters.beta]")[0] + "[parameters]\nbeta = 0.01\nR = 0.9\nDelta = 0.02\n"
    m = parse_model_text(text, "short.toml")
    assert m.values == {"beta": 0.01, "R": 0.9, "Delta": 0.02}
    assert not any(p.small for p in m.parameters)
    msg = _bad(GOOD.replace("[[stops]]", "[[stop]]"), tmp_path)
    assert "key 'stop'" in msg and "line 4" in msg


FORCED = """\
name = "my-forced"
equation = "-2*beta*v - s + q*cos(W*t)"
forcing_frequency = "W"

[[stops]]
position = "-Delta"
side = "lower"
R = "R"

[parameters]
beta = {value = 0.01, small = true}
q = {value = 0.01, small = true}
W = {value = 2.0, range = [0, "inf"], open = ["low"]}
R = {value = 0.99, range = [0, 1], open = ["low"]}
Delta = {value = 0.01, small = true}
"""


def test_forced_model_file_declares_its_frequency():
    from vibroimpact.model import forcing_frequency
    from vibroimpact.transform.forced import forced_standard_form

    m = parse_model_text(FORCED, "forced.toml")
    assert str(m.forcing_frequency) == "W"
    P, c = forcing_frequency(m)
    assert (str(P), c) == ("W", 1)
    # the same transformed equations as the catalogue's forced-stop, with Omega renamed W
    cat = vi.model("forced-stop")
    fm, fc = forced_standard_form(m, 2), forced_standard_form(cat, 2)
    mine, ref = (fm.A_dot, fm.theta_dot), (fc.A_dot, fc.theta_dot)
    ren = {cat.symbols["Omega"]: m.symbols["W"]}
    for k in ("beta", "q", "R", "Delta"):
        ren[cat.symbols[k]] = m.symbols[k]
    for a, b in zip(mine, ref, strict=True):
        assert sp.simplify(a - b.xreplace(ren)) == 0
    # a frequency 2 pi f (a number times one parameter) is accepted by the transform
    m2 = parse_model_text(FORCED.replace("cos(W*t)", "cos(2*pi*f*t)")
                          .replace('"W"', '"2*pi*f"').replace("W = {", "f = {"), "f.toml")
    assert forcing_frequency(m2) == (m2.symbols["f"], 2 * sp.pi)


@pytest.mark.parametrize("change, fragment", [
    (("cos(W*t)", "cos(1.5*W*t)"), r"1\.5\*W .* is not an integer multiple of the declared"),
    (("q*cos(W*t)", "q"), "declared, but the equation .* does not depend on t"),
    (('"W"', '"W*q"'), "must be one parameter times a positive number"),
    (('"W"', '"Omega"'), "unknown symbol|undeclared|not defined|Omega"),
])
def test_forcing_frequency_mistakes_name_the_key_and_line(change, fragment):
    with pytest.raises(ModelError, match=fr"forced.toml: line 3: key 'forcing_frequency': "
                                         fr".*{fragment}"):
        parse_model_text(FORCED.replace(*change), "forced.toml")


TWO_STOPS = """\
equation = "-2*beta*v - s"

[[stops]]
position = "-Delta"
side = "lower"
R = "R"

[[stops]]
position = "POS"
side = "SIDE"
R = "R"

[parameters]
beta = {value = 0.01, small = true}
R = {value = 0.99, range = [0, 1], open = ["low"]}
Delta = {value = 0.01, small = true}
"""


@pytest.mark.parametrize("pos, side, fragment", [
    ("-2*Delta", "upper", "the lower stop at -0.01 is not below the upper stop at -0.02"),
    ("-2*Delta", "lower", "2 lower and 0 upper stops; .* at most one lower and one upper"),
])
def test_stop_layout_mistakes_name_the_stops_key_and_line(pos, side, fragment):
    text = TWO_STOPS.replace("POS", pos).replace("SIDE", side)
    with pytest.raises(ModelError, match=fr"s.toml: line 3: key 'stops': .*{fragment}"):
        parse_model_text(text, "s.toml")
    # a proper clearance loads
    m = parse_model_text(TWO_STOPS.replace("POS", "Delta").replace("SIDE", "upper"), "s.toml")
    assert [m.stop_position(i) for i in range(2)] == [-0.01, 0.01]


def test_stop_at_a_fixed_distance_gets_a_sensible_fix():
    text = TWO_STOPS.split("[[stops]]\nposition = \"POS\"")[0].replace('"-Delta"', "-1")
    text += TWO_STOPS.split('R = "R"\n\n', 2)[2]
    m = parse_model_text(text, "far.toml")
    with pytest.raises(vi.TransformError, match=r"stop at s = -1 is far from the equilibrium"
                                                r".*write its position with a parameter "
                                                r"declared small") as info:
        vi.transform(m)
    assert "declare -1 small" not in str(info.value)


@pytest.mark.parametrize("text", [
    "x = " + "[" * 100_000,          # tomllib recurses once per level: RecursionError
    "x = " + "{a = " * 100_000,
])
def test_deeply_nested_toml_is_a_model_file_error(text, tmp_path):
    msg = _bad(text, tmp_path)
    assert msg.startswith(str(tmp_path / "bad.toml")) and "nested too deeply" in msg


def test_oversized_model_file_is_refused_before_parsing(tmp_path):
    from vibroimpact.model_file import MAX_FILE_BYTES

    msg = _bad(GOOD + "#" * MAX_FILE_BYTES, tmp_path)
    assert "larger than" in msg and str(MAX_FILE_BYTES) in msg


@pytest.mark.parametrize("name", ['"evil\\nname"', '"evil\\rname"', '"x\\u001b[2Jy"'])
def test_model_name_with_control_characters_names_the_key(name, tmp_path):
    msg = _bad(GOOD.replace('name = "mine"', f"name = {name}"), tmp_path)
    assert "line 1: key 'name'" in msg and "control character" in msg
    assert not any(c in msg for c in "\n\r\x1b")


def test_error_keys_come_from_the_model_not_from_words_in_the_message():
    # the error key comes from the model, not from words in its name ("my-stop")
    text = FORCED.replace('name = "my-forced"', 'name = "my-stop"').replace("cos(W*t)",
                                                                            "cos(1.5*W*t)")
    with pytest.raises(ModelError, match=r"f.toml: line 3: key 'forcing_frequency': model "
                                         r"'my-stop': .* not an integer multiple"):
        parse_model_text(text, "f.toml")


def test_resolve_model_is_the_one_boundary(tmp_path):
    from vibroimpact.catalog import is_model_name, names

    f = tmp_path / "mine.toml"
    f.write_text(GOOD)
    # a catalogue name, a path given as str or as Path: the same resolver, the same model
    assert resolve_model(f).name == resolve_model(str(f)).name == "mine"
    assert all(is_model_name(n) and resolve_model(n).name == n for n in names())
    assert not is_model_name(f) and not is_model_name(None)
    with pytest.raises(ModelError, match="neither a catalogue model"):
        resolve_model("oscillator_stop")
