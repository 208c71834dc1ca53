"""``reproduce``: files, report and the time budget (2 minutes with a warm JIT cache)."""

from __future__ import annotations

import json
import time

import pytest

from vibroimpact.cli import main
from vibroimpact.errors import VibroImpactError
from vibroimpact.figures import ReproduceResult, keys, reproduce


def test_reproduce_two_figures(tmp_path):
    res = reproduce(tmp_path, ["8", "fig1"], progress=False)
    assert isinstance(res, ReproduceResult) and res.status == "ok"
    files = res.files
    names = [p.name for p in files]
    assert names == ["fig1.csv", "fig1.png", "fig1.svg", "fig8.csv", "fig8.png", "fig8.svg",
                     "report.md"]
    assert (tmp_path / "fig1.svg").read_text().lstrip().startswith("<?xml")
    rep = (tmp_path / "report.md").read_text()
    assert rep.index("## Fig. 1:") < rep.index("## Fig. 8:")  # paper order
    assert "![fig8](fig8.png)" in rep and "Conventions:" in rep
    # the errata of docs/errata.md are listed
    assert "Errata" in rep and "Eq. (79)" in rep
    header = (tmp_path / "fig8.csv").read_text().splitlines()[0]
    assert header == "t,s,v,z,zdot"
    assert [r.key for r in res.figures] == ["fig1", "fig8"]
    assert list(res.to_frame().key) == ["fig1", "fig8"]
    assert set(res.timings["fig8"]) == {"compute", "plot"}


def test_reproduce_json_is_to_dict(tmp_path, capsys):
    assert main(["reproduce", "fig1", "--out", str(tmp_path), "--no-progress", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert list(d)[:4] == ["type", "status", "message", "provenance"]
    assert d["type"] == "ReproduceResult"
    assert [f["key"] for f in d["figures"]] == ["fig1"]
    assert d["figures"][0]["numbers"]["max_err"] < 1e-10
    assert sorted(d["files"]) == sorted(str(tmp_path / n) for n in
                                        ("fig1.csv", "fig1.png", "fig1.svg", "report.md"))


def test_unknown_figure(tmp_path):
    with pytest.raises(VibroImpactError, match="fig99.*available"):
        reproduce(tmp_path, ["fig99"], progress=False)


@pytest.mark.slow
@pytest.mark.ci
def test_reproduce_everything_within_two_minutes(tmp_path):
    t0 = time.perf_counter()
    files = reproduce(tmp_path, progress=False).files
    elapsed = time.perf_counter() - t0
    assert elapsed < 120, elapsed
    for k in keys():
        assert (tmp_path / f"{k}.png").stat().st_size > 10_000
    rep = (tmp_path / "report.md").read_text()
    for k in keys():
        assert f"## Fig. {k[3:]}:" in rep
    assert "fitted slope" in rep
    assert len(files) >= 3 * len(keys()) + 1


def test_out_that_is_a_file_is_refused_before_any_figure(tmp_path, capsys):
    from vibroimpact.cli import main

    f = tmp_path / "a-file"
    f.write_text("")
    assert main(["reproduce", "fig1", "--out", str(f), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "is a file; give a directory" in err and err.count("\n") == 1
    assert f.read_text() == ""
