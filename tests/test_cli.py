"""The command line: output of each command, files written, one-line errors, exit codes."""

from __future__ import annotations

import csv
import json
import subprocess
import sys
import textwrap

import pytest

import vibroimpact as vi
from vibroimpact.cli import main

P1 = ["simulate", "oscillator-stop", "--set", "beta=0.01", "--s0", "0.5", "--v0", "0.5",
      "--t-end", "200"]


def run(capsys, argv):
    code = main(argv)
    out, err = capsys.readouterr()
    return code, out, err


def assert_one_line_error(code, err, expected_code, *fragments):
    assert code == expected_code
    assert "Traceback" not in err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("vibroimpact: error: ")
    for frag in fragments:
        assert frag in lines[0], (frag, lines[0])


def test_import_does_nothing(capsys):
    import vibroimpact.cli  # noqa: F401

    out, err = capsys.readouterr()
    assert out == err == ""


def test_models_lists_all_four(capsys):
    code, out, err = run(capsys, ["models"])
    assert code == 0 and err == ""
    for name in vi.models():
        assert name in out
    assert set(vi.models()) == {"oscillator-stop", "mass-clearance", "friction-stop",
                                "friction-clearance", "forced-stop", "forced-clearance"}
    assert "(0, 1]" in out  # R's range is shown with the defaults


def test_models_json(capsys):
    code, out, _ = run(capsys, ["models", "--json"])
    assert code == 0
    data = json.loads(out)
    assert set(data) == set(vi.models())
    params = {p["name"]: p for p in data["oscillator-stop"]["parameters"]}
    assert params["R"]["default"] == 0.99 and params["R"]["range"] == "(0, 1]"
    assert set(params) == {"beta", "R", "Delta"}


def test_models_one(capsys):
    code, out, _ = run(capsys, ["models", "mass-clearance"])
    assert code == 0 and "stop 1" in out


def test_simulate_json_p1_has_61_impacts(capsys):
    # Reference: P1 by exact closed-form stitching (benchmarks/bench_simulate.py), 61 impacts on
    # [0, 200]; the same count from scipy DOP853 in tests/test_simulate.py
    code, out, err = run(capsys, [*P1, "--json"])
    assert code == 0, err
    summ = json.loads(out)
    assert summ["impacts"] == 61
    assert summ["status"] == "done"
    assert summ["provenance"]["model"] == "oscillator-stop"
    assert summ["provenance"]["parameters"]["beta"] == 0.01
    assert summ["t_end"] == 200


def test_simulate_human_summary(capsys):
    code, out, _ = run(capsys, P1)
    assert code == 0
    assert "status     done" in out
    assert "impacts    61" in out
    assert "counters" in out and "final" in out
    assert "..." in out  # first and last impacts, elided in between
    assert "    61 " in out


def test_simulate_writes_csv_and_png(capsys, tmp_path):
    csv_path, png_path = tmp_path / "traj.csv", tmp_path / "traj.png"
    code, out, err = run(capsys, [*P1, "--out", str(csv_path), "--plot", str(png_path),
                                  "--json"])
    assert code == 0, err
    assert json.loads(out)["files"] == [str(csv_path), str(png_path)]
    with open(csv_path) as fh:
        rows = [r for r in csv.reader(line for line in fh if not line.startswith("#"))]
    assert rows[0] == ["t", "s", "v", "a", "impact", "stop"]
    assert len(rows) > 1 + 2 * 61  # header, both sides of every impact, flight ends
    assert sum(1 for r in rows[1:] if r[4] == "1") == 61
    assert png_path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_set_repeats_and_last_wins(capsys):
    code, out, _ = run(capsys, ["simulate", "oscillator-stop", "--set", "R=0.5", "--set",
                                "R=0.9", "--set", "Delta=0", "--s0", "0", "--v0", "1",
                                "--t-end", "1", "--json"])
    assert code == 0
    assert json.loads(out)["provenance"]["parameters"] == {"beta": 0.01, "R": 0.9, "Delta": 0.0}


@pytest.mark.parametrize("argv, code, fragments", [
    (["simulate", "no-such-model", "--s0", "0", "--v0", "1", "--t-end", "1"], 2,
     ["no-such-model", "oscillator-stop"]),
    (["simulate", "oscillator-stop", "--set", "gamma=1", "--s0", "0", "--v0", "1",
      "--t-end", "1"], 2, ["gamma", "beta, R, Delta"]),
    (["simulate", "oscillator-stop", "--set", "R=1.5", "--s0", "0", "--v0", "1",
      "--t-end", "1"], 2, ["R", "(0, 1]"]),
    (["simulate", "oscillator-stop", "--set", "beta", "--s0", "0", "--v0", "1",
      "--t-end", "1"], 2, ["--set", "NAME=VALUE", "'beta'"]),
    (["simulate", "oscillator-stop", "--set", "beta=abc", "--s0", "0", "--v0", "1",
      "--t-end", "1"], 2, ["beta", "number", "'abc'"]),
    # the stop of the default model is at s = -Delta = -0.01
    (["simulate", "oscillator-stop", "--s0", "-0.5", "--v0", "1", "--t-end", "1"], 2,
     ["s0", "-0.5", "stop"]),
    (["simulate", "oscillator-stop", "--s0", "0", "--v0", "1", "--t-end", "0"], 2,
     ["t_end"]),
    (["simulate", "oscillator-stop", "--s0", "0", "--v0", "1", "--t-end", "-3"], 2,
     ["t_end"]),
    (["simulate", "oscillator-stop", "--s0", "zero", "--v0", "1", "--t-end", "1"], 2,
     ["--s0", "'zero'"]),
    (["simulate", "oscillator-stop", "--s0", "0", "--v0", "1"], 2, ["--t-end"]),
    (["simulate", "oscillator-stop", "--s0", "0", "--v0", "1", "--t-end", "1",
      "--method", "rk4"], 2, ["--method", "rk4"]),
    (["frobnicate"], 2, ["frobnicate"]),
    ([], 2, ["command"]),
    (["reproduce", "--only", "fig99"], 1, ["fig99", "fig3"]),
])
def test_errors_are_one_line(capsys, argv, code, fragments):
    got, out, err = run(capsys, argv)
    assert_one_line_error(got, err, code, *fragments)
    assert out == ""


def test_missing_output_directory_is_created(capsys, tmp_path):
    target = tmp_path / "missing-dir" / "traj.csv"
    got, _, err = run(capsys, [*P1, "--out", str(target)])
    assert got == 0, err
    assert target.stat().st_size > 0


def test_unwritable_output_is_one_line(capsys, tmp_path):
    blocker = tmp_path / "a-file"
    blocker.write_text("")
    got, _, err = run(capsys, [*P1, "--out", str(blocker / "traj.csv")])
    assert_one_line_error(got, err, 2, "a-file")


def test_version_in_subprocess():
    res = subprocess.run([sys.executable, "-m", "vibroimpact", "--version"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == f"vibroimpact {vi.__version__}"
    assert "Traceback" not in res.stderr


def test_error_in_subprocess_has_no_traceback():
    res = subprocess.run([sys.executable, "-m", "vibroimpact", "simulate", "oscillator-stop",
                          "--set", "R=1.5", "--s0", "0", "--v0", "1", "--t-end", "1"],
                         capture_output=True, text=True, timeout=120)
    assert res.returncode == 2
    assert res.stderr.strip() == ("vibroimpact: error: R = 1.5 is outside the valid range "
                                  "(0, 1]")


def test_reproduce_one_figure(capsys, tmp_path):
    code, out, err = run(capsys, ["reproduce", "fig1", "--out", str(tmp_path), "--no-progress"])
    assert code == 0, err
    assert out.split() == [str(tmp_path / n) for n in
                           ("fig1.csv", "fig1.png", "fig1.svg", "report.md")]
    assert (tmp_path / "fig1.png").read_bytes()[:4] == b"\x89PNG"
    assert "Fig. 1" in (tmp_path / "report.md").read_text()


@pytest.mark.slow
@pytest.mark.ci
def test_reproduce_all(capsys, tmp_path):
    out_dir = tmp_path / "figs"
    code, out, err = run(capsys, ["reproduce", "--out", str(out_dir)])
    assert code == 0, err
    written = out.split()
    names = {p.rsplit("/", 1)[-1] for p in written}
    for k in (1, 3, 5, 6, 8, 9, 10, 11, 12):
        assert {f"fig{k}.png", f"fig{k}.svg"} <= names
    assert {"fig3a.csv", "fig3d.csv", "fig6.csv", "fig9.csv", "fig11_sim.csv", "fig12.csv",
            "report.md"} <= names
    for p in written:
        assert (out_dir / p.rsplit("/", 1)[-1]).stat().st_size > 0
    assert "reproduce" in err  # the tqdm progress bar goes to stderr


@pytest.mark.parametrize("argv", [
    ["simulate", "oscillator-stop", "--s0", "0.5", "--v0", "0", "--t-end", "1", "--plot",
     "PLOT.xyz"],
    ["response", "forced-stop", "--omega", "1.9:2.1:10", "--exact", "0", "--plot", "PLOT.xyz"],
])
def test_unsupported_plot_format_is_one_line(argv, tmp_path, capsys):
    # found by review: matplotlib's "Format 'xyz' is not supported" used to surface as a traceback
    argv = [a.replace("PLOT", str(tmp_path / "p")) for a in argv]
    code = main(argv)
    err = capsys.readouterr().err
    assert code == 2 and "unsupported format .xyz" in err and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1


def _strict_json(text):
    """json.loads that refuses the NaN/Infinity literals standard JSON does not have."""
    def refuse(c):
        raise ValueError(f"non-standard JSON constant {c}")
    return json.loads(text, parse_constant=refuse)


@pytest.mark.parametrize("argv", [
    ["models", "--json"],
    ["simulate", "friction-stop", "--s0", "0", "--v0", "0.1", "--t-end", "20", "--json"],
    ["average", "oscillator-stop", "--order", "2", "--json"],
    # the trivial stationary solution has no frequency (NaN): it must print as null
    ["stationary", "friction-stop", "--order", "1,2", "--json"],
    ["sweep", "friction-stop", "--vary", "Delta=0.02:0.05:2", "--what", "stationary",
     "--workers", "1", "--json"],
])
def test_every_json_output_is_standard_json(capsys, tmp_path, argv):
    if argv[0] == "sweep":
        argv = [*argv, "--out", str(tmp_path / "sweep.csv")]
    code, out, err = run(capsys, argv)
    assert code == 0, err
    data = _strict_json(out)
    assert isinstance(data, dict) and data
    if argv[0] == "stationary":
        assert "null" in out and "NaN" not in out


@pytest.mark.parametrize("argv, fragments", [
    (["simulate", "oscillator-stop", "--set", "R=nan", "--s0", "0", "--v0", "1",
      "--t-end", "1"], ["R = nan is not finite", "(0, 1]"]),
    (["simulate", "oscillator-stop", "--set", "Delta=inf", "--s0", "0", "--v0", "1",
      "--t-end", "1"], ["Delta = inf is not finite"]),
    (["simulate", "oscillator-stop", "--s0", "nan", "--v0", "1", "--t-end", "1"],
     ["s0 = nan is not finite"]),
])
def test_non_finite_values_say_not_finite(capsys, argv, fragments):
    got, out, err = run(capsys, argv)
    assert_one_line_error(got, err, 2, *fragments)
    # no "valid range (-inf, inf)" for a parameter without bounds
    assert "(-inf, inf)" not in err and "valid range" not in err


def test_model_file_errors_exit_with_2(capsys, tmp_path):
    f = tmp_path / "bad.toml"
    f.write_text('equation = "-s + "\n[[stops]]\nposition = 0\nside = "lower"\nR = 1\n')
    got, _, err = run(capsys, ["simulate", str(f), "--s0", "0.5", "--v0", "0", "--t-end", "1"])
    assert_one_line_error(got, err, 2, "bad.toml", "equation")


def test_ctrl_c_while_the_science_is_imported():
    # A real SIGINT, sent by the process to itself at the moment sympy starts to be imported
    # (an import hook), i.e. inside main(): one line and exit code 130, no traceback.
    code = textwrap.dedent("""
        import os, signal, sys

        class Interrupt:
            def find_spec(self, name, path=None, target=None):
                if name == "sympy":
                    os.kill(os.getpid(), signal.SIGINT)
                return None

        sys.meta_path.insert(0, Interrupt())
        from vibroimpact.cli import main
        sys.argv = ["vibroimpact", "models", "oscillator-stop"]
        raise SystemExit(main())
        """)
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         timeout=120)
    assert res.returncode == 130, res.stderr
    assert res.stderr.strip() == "vibroimpact: error: interrupted"
    assert res.stdout == ""


@pytest.mark.parametrize("change, fragments", [
    # a parameter named like a function would shadow it inside lambdify
    (("beta", "sin"), ["key 'parameters.sin'", "parameter name 'sin' is reserved"]),
    # a carriage return in a name could rewrite the terminal line
    (('name = "mine"', 'name = "ok\\rvibroimpact: all fine"'),
     ["key 'name'", "control character '\\r'"]),
])
def test_hostile_model_files_are_refused_in_one_line(capsys, tmp_path, change, fragments):
    f = tmp_path / "m.toml"
    f.write_text('name = "mine"\nequation = "-2*beta*v - s"\n[[stops]]\nposition = "-Delta"\n'
                 'side = "lower"\nR = 0.9\n[parameters]\nbeta = 0.01\nDelta = 0.02\n'
                 .replace(*change))
    for command in (["simulate", str(f), "--s0", "0.5", "--v0", "0", "--t-end", "1"],
                    ["average", str(f)]):
        got, out, err = run(capsys, command)
        assert_one_line_error(got, err, 2, *fragments)
        assert "\r" not in err and out == ""


def test_unknown_model_name_is_escaped(capsys):
    got, out, err = run(capsys, ["models", "x\x1b[2J\ry"])
    assert_one_line_error(got, err, 2, r"'x\x1b[2J\ry'")
    assert "\x1b" not in err and "\r" not in err
