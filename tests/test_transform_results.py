"""The result convention for Transformed, StandardForm, SlowFlow and SlowFlowSolution:
status, message, provenance (outside equality and hash), to_dict (plain JSON), to_frame."""

from __future__ import annotations

import dataclasses
import json

import pandas as pd
import pytest

import vibroimpact as vi
from vibroimpact.averaging import average
from vibroimpact.results import PROVENANCE_KEYS, Provenance, Result
from vibroimpact.transform import transform


@pytest.fixture(scope="module")
def tr():
    return transform(vi.model("oscillator-stop"), order=2)


def _plain(d):
    return json.loads(json.dumps(d, allow_nan=False)) == d


def test_transformed_and_standard_form(tr):
    sf = tr.standard_form
    for r in (tr, sf):
        assert isinstance(r, Result) and r.status == "ok" and isinstance(r.message, str)
        d = r.to_dict()
        assert _plain(d) and list(d)[:4] == ["type", "status", "message", "provenance"]
        assert tuple(d["provenance"]) == PROVENANCE_KEYS
        assert d["provenance"]["model"] == "oscillator-stop"
        assert d["provenance"]["method"] == "unfold-lower -> van-der-pol"
        assert d["provenance"]["order"] == 2
        assert isinstance(r.to_frame(), pd.DataFrame)
    assert tr.to_dict()["standard_form"]["f"][0] == [str(e) for e in sf.f[0]]
    assert len(sf.to_frame()) == 2 * (len(sf.f) + len(sf.g))  # terms x components
    assert "\\frac{dA}{d\\psi}" in sf._repr_latex_()


def test_provenance_is_outside_equality_and_hash(tr):
    sf = tr.standard_form
    other = dataclasses.replace(sf, provenance=Provenance(model="elsewhere"), message="x")
    assert other == sf and hash(other) == hash(sf)
    # so the averaging cache still recognises the form (the same averages, not recomputed),
    # and each slow flow carries the provenance of its own form
    a, b = average(other, 1), average(sf, 1)
    assert a.E is b.E and a._cache is b._cache
    assert a.provenance.model == "elsewhere" and b.provenance.model == sf.provenance.model


def test_slow_flow_and_solution(tr):
    sl = average(tr.standard_form, 2)
    d = sl.to_dict()
    assert _plain(d) and d["type"] == "SlowFlow" and d["status"] == "ok"
    assert d["provenance"]["method"] == "structured" and d["provenance"]["order"] == 2
    assert d["provenance"]["options"]["chain"] == "unfold-lower -> van-der-pol"
    assert d["E"][1] == [str(e) for e in sl.E[1]]
    assert list(sl.to_frame()["variable"]) == ["A", "theta", "A", "theta"]
    assert "aligned" in sl._repr_latex_()
    sol = sl.integrate([1.0, 0.0], (0.0, 5.0), params={"beta": 0.01, "Delta": 0.02, "R": 0.95},
                       t_eval=[0.0, 2.5, 5.0])
    assert sol.status == "ok" and sol.provenance.options["span"] == [0.0, 5.0]
    ds = sol.to_dict()
    assert _plain(ds) and ds["x1"]["A"][0] == 1.0
    assert list(sol.to_frame().columns) == ["phi", "A_1", "A", "theta_1", "theta"]


def test_numeric_slow_flow_says_so():
    sf = transform(vi.model("friction-clearance"), order=1).standard_form
    sl = average(sf, 1)
    assert sl.method == "numeric" and sl.status == "numeric" and "quadrature" in sl.message
