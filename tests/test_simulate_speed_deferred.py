"""A trajectory of the compiled backends builds its provenance at its first read: whatever is
read first, and however it is copied, it holds the same numbers and the same provenance."""

from __future__ import annotations

import copy
import dataclasses
import pickle

import numpy as np
import pytest

import vibroimpact as vi
from vibroimpact.simulate import Trajectory

FIELDS = [f.name for f in dataclasses.fields(Trajectory)]


def run(method, **kw):
    m = vi.model("oscillator-stop", beta=0.05, R=0.5, Delta=0.01)
    return vi.simulate(m, 0.5, 0.5, 40.0, method=method, rtol=1e-8, **kw)


def same(a, b):
    """Field by field: arrays bitwise, the rest by equality (provenance without its time)."""
    for name in FIELDS:
        x, y = getattr(a, name), getattr(b, name)
        if name == "impacts":
            assert all(np.array_equal(getattr(x, k), getattr(y, k))
                       for k in ("t", "v_minus", "v_plus", "stop")), name
        elif name == "_interp":
            tq = np.linspace(a.t[0], a.t[-1], 101)
            assert all(np.array_equal(p, q) for p, q in zip(x(tq), y(tq), strict=True))
        elif isinstance(x, np.ndarray):
            assert x.dtype == y.dtype and np.array_equal(x, y), name
        else:
            assert x == y, name


@pytest.mark.parametrize("method", ["stitch", "dopri5", "dop853"])
@pytest.mark.parametrize("first", ["message", "impacts", "provenance", "t", "a", "counters"])
def test_any_field_read_first_gives_the_same_trajectory(method, first):
    ref = run(method)
    for name in FIELDS:  # the reference: read in the order of the fields
        getattr(ref, name)
    tr = run(method)
    getattr(tr, first)
    same(tr, ref)
    assert "_pending" not in vars(tr)  # everything built: the raw buffers released


@pytest.mark.parametrize("kw", [{"max_impacts": 3}, {"max_records": 40}, {"dense_output": False}])
def test_bounded_runs_read_in_any_order_agree(kw):
    a, b = run("dopri5", **kw), run("dopri5", **kw)
    assert a.status == b.status and (a.status != "done") == ("dense_output" not in kw)
    assert a.message and b.t.size  # message first (it needs records and impacts), records first
    same(a, b)
    assert len(a.impacts) == a.counters["impacts"] and a.t.shape[0] == a.counters["records"]


def test_a_deferred_trajectory_pickles_copies_and_compares_as_a_built_one():
    tr = run("dopri5")
    back = pickle.loads(pickle.dumps(tr))
    assert "_pending" not in vars(back)
    same(back, tr)
    same(copy.deepcopy(run("stitch")), run("stitch"))
    assert dataclasses.replace(run("stitch"), status="x").status == "x"
    assert repr(run("stitch")).startswith("Trajectory(t=array(")
    assert run("dopri5").to_dict() | {"provenance": None} == tr.to_dict() | {"provenance": None}


def test_an_unknown_attribute_is_an_attribute_error():
    tr = run("stitch")
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        _ = tr.nope
    assert getattr(tr, "_repr_latex_", None) is None
    assert tr.t_end == 40.0


def test_threads_reading_one_trajectory_get_the_same_fields():
    from concurrent.futures import ThreadPoolExecutor

    ref = run("dopri5")
    for name in FIELDS:
        getattr(ref, name)
    for _ in range(20):
        tr = run("dopri5")
        with ThreadPoolExecutor(4) as ex:
            got = list(ex.map(lambda name, tr=tr: (name, getattr(tr, name)),
                              ["message", "t", "impacts", "provenance"] * 2))
        assert all(value is getattr(tr, name) for name, value in got)
        same(tr, ref)
