"""CLI: ``vibroimpact average`` for every catalogue model and the example TOML file (text, --json,
--latex), and ``vibroimpact simulate`` with a model file."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from vibroimpact.cli import main

EXAMPLE = str(Path(__file__).resolve().parents[1] / "examples" / "duffing_stop.toml")
CATALOGUE = ["oscillator-stop", "mass-clearance", "friction-stop", "friction-clearance"]
CHAINS = {"oscillator-stop": "unfold-lower -> van-der-pol",
          "mass-clearance": "clearance -> velocity",
          "friction-stop": "unfold-upper -> van-der-pol",
          "friction-clearance": "clearance -> energy",
          EXAMPLE: "unfold-lower -> van-der-pol"}


@pytest.mark.parametrize("model", [*CATALOGUE, EXAMPLE])
def test_average_text(model, capsys):
    assert main(["average", model]) == 0
    out = capsys.readouterr().out
    assert CHAINS[model] in out
    assert "unfolded system:" in out and "standard form:" in out and "slow flow, order 1" in out


@pytest.mark.parametrize("model", [*CATALOGUE, EXAMPLE])
def test_average_json(model, capsys):
    assert main(["average", model, "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert " -> ".join(data["chain"]) == CHAINS[model]
    assert data["slow_flow"]["order"] == 1 and data["slow_flow"]["E"]
    assert set(data) >= {"model", "parameters", "small", "unfolded", "standard_form", "inverse",
                         "time", "slow_flow"}


def test_average_second_order_with_set_and_latex(capsys):
    assert main(["average", "friction-stop", "--order", "2", "--set", "Delta=0.02",
                 "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["parameters"]["Delta"] == 0.02 and len(data["slow_flow"]["E"]) == 2
    assert data["slow_flow"]["E_at_values"] is not None
    assert main(["average", EXAMPLE, "--order", "2", "--latex"]) == 0
    out = capsys.readouterr().out
    assert r"\begin{aligned}" in out and r"\frac{dA}{d\psi}" in out


def test_average_explicit_chain_and_small(capsys):
    assert main(["average", "mass-clearance", "--chain", "clearance,energy", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["chain"] == ["clearance", "energy"]
    assert main(["average", "oscillator-stop", "--small", "beta", "--small", "R"]) == 1
    err = capsys.readouterr().err
    assert err.startswith("vibroimpact: error:") and "far from the equilibrium" in err
    assert len(err.strip().splitlines()) == 1


def test_average_bad_input(capsys, tmp_path):
    assert main(["average", "nonsense"]) == 2
    assert "unknown model 'nonsense'" in capsys.readouterr().err
    bad = tmp_path / "bad.toml"
    bad.write_text(Path(EXAMPLE).read_text().replace('R = "R"', 'R = 2'))
    assert main(["average", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "key 'stops[0].R'" in err and "line" in err
    assert main(["average", "oscillator-stop", "--order", "0"]) == 2


def test_simulate_accepts_a_model_file(capsys):
    assert main(["simulate", EXAMPLE, "--s0", "0.8", "--v0", "0", "--t-end", "10", "--set",
                 "k3=0.1", "--json", "--method", "scipy"]) == 0
    data = json.loads(capsys.readouterr().out)
    prov = data["provenance"]
    assert prov["model"] == "duffing-stop" and prov["parameters"]["k3"] == 0.1


def test_average_second_order_without_closed_form_is_numeric(capsys):
    # Eq. (54) has no closed-form second-order average: quadrature (flagged numeric) at once,
    # never the slow sympy path unless asked for with --method generic
    assert main(["average", "friction-clearance", "--order", "2"]) == 0
    out = capsys.readouterr().out
    assert "slow flow, order 2 (numeric" in out and "E2[E] = E2_E(" in out


FORCED_TOML = '''
name = "forced-upper"
equation = "-2*beta*v - s + q*sin(W*t)"
[[stops]]
position = "Delta"
side = "upper"
R = "R"
[parameters.beta]
value = 0.01
small = true
[parameters.q]
value = 0.02
small = true
[parameters.W]
value = 1.9
range = [0, "inf"]
open = ["low"]
[parameters.R]
value = 0.95
range = [0, 1]
open = ["low"]
[parameters.Delta]
value = 0.03
small = true
'''


def test_average_forced_third_order(capsys):
    from vibroimpact.analysis.resonance import slow_flow
    from vibroimpact.catalog import model

    assert main(["average", "forced-stop", "--order", "3", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["chain"] == ["unfold-lower", "van-der-pol", "slow-phase"]
    assert data["slow_phase"] == "chi = 2*psi - Omega*t"
    assert data["slow_flow"]["method"] == "structured" and len(data["slow_flow"]["E"]) == 3
    # the printed rows are the library's slow flow (checked against quadrature in
    # test_averaging_angles.py)
    assert data["slow_flow"]["E"] == [[str(e) for e in row]
                                      for row in slow_flow(model("forced-stop"), 2, 3)]
    assert main(["average", "forced-stop", "--order", "3"]) == 0
    out = capsys.readouterr().out
    assert "slow-phase" in out and "E3: dA/dpsi" in out and "chi = 2*psi - Omega*t" in out


def test_average_forced_user_model_names_its_own_slow_phase(tmp_path, capsys):
    path = tmp_path / "forced_upper.toml"
    path.write_text(FORCED_TOML)
    assert main(["average", str(path), "--n", "2"]) == 0
    out = capsys.readouterr().out
    assert "unfold-upper -> van-der-pol -> slow-phase" in out
    assert "chi = 2*psi - W*t" in out and "Omega" not in out


def test_average_resonance_index_bounded(capsys):
    assert main(["average", "forced-stop", "--n", "13"]) == 2
    err = capsys.readouterr().err
    assert "--n must be an integer in 1..12" in err and err.count("\n") == 1
