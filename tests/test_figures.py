"""Each reproduced figure's numbers within the tolerances the theory gives.

References: the simulator (event-driven, rtol 1e-10) for every "sim" value; the averaging
theorem (Sec. 3.3, 5.1) for the tolerances: first-order error <= C eps, second-order
<= C eps^2 on t <= t* = O(1/eps), with C = 2 fixed a priori (an O(1) constant); eps of a case is
the largest small parameter (its caption). Exact identities (Fig. 1: R = 1, Fig. 8: the jump
ratio (1 - R)/(1 + R)) are checked to round-off; Eq. (22) of Fig. 3 against its closed form
(Eqs. 20-22 of the paper, written out here).

The numbers are checked without matplotlib (the compute functions); the pictures separately.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys

import numpy as np
import pytest

from vibroimpact.errors import VibroImpactError
from vibroimpact.figures import FigureResult, compute, get, keys
from vibroimpact.results import PROVENANCE_KEYS, Provenance

PAPER_FIGURES = ["fig1", "fig3", "fig5", "fig6", "fig8", "fig9", "fig10", "fig11", "fig12"]


@pytest.fixture(scope="module")
def results():
    cache = {}

    def run(key):
        if key not in cache:
            cache[key] = compute(key)
        return cache[key]

    return run


def test_registry_has_the_paper_figures():
    assert keys() == PAPER_FIGURES
    assert get("3").key == "fig3"


def test_computing_a_figure_does_not_import_matplotlib():
    code = ("import sys\n"
            "from vibroimpact.figures import compute, keys\n"
            "keys()\n"
            "for k in ('fig1', 'fig5', 'fig8'):\n"
            "    r = compute(k)\n"
            "    assert r.data and r.numbers, k\n"
            "print('matplotlib' in sys.modules)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True)
    assert out.stdout.strip() == "False", out.stderr


@pytest.mark.parametrize("key", PAPER_FIGURES)
def test_figure_is_readable(results, key):
    res = results(key)
    fig = res.plot()
    for ax in fig.axes:
        shared = ax.get_shared_x_axes().get_siblings(ax)  # sharex: the bottom one is labeled
        assert any(a.get_xlabel() for a in shared) and ax.get_ylabel(), f"{key}: unlabeled"
        assert ax.get_legend() is not None, f"{key}: no legend"
    assert res.data and all(len(df) > 0 for df in res.data.values())
    assert res.table and res.parameters


@pytest.mark.parametrize("key", PAPER_FIGURES)
def test_figure_result_convention(results, key):
    res = results(key)
    assert isinstance(res, FigureResult) and isinstance(res.provenance, Provenance)
    assert res.status in ("ok", "warning") and res.message
    d = json.loads(res.to_json())
    assert list(d)[:4] == ["type", "status", "message", "provenance"]
    assert d["type"] == "FigureResult" and d["key"] == key
    assert list(d["provenance"]) == list(PROVENANCE_KEYS)
    assert d["table"] == json.loads(json.dumps(d["table"]))  # plain JSON
    assert d["data"] == {n: list(df.columns) for n, df in res.data.items()}
    table = res.to_frame()
    assert len(table) == len(res.table)
    name = next(iter(res.data))
    assert res.to_frame(name) is res.data[name]
    with pytest.raises(VibroImpactError, match="no data table"):
        res.to_frame("nothing")


def test_plot_into_given_axes(results):
    from matplotlib.figure import Figure

    res = results("fig5")  # two panels
    fig = Figure()
    axes = fig.subplots(1, 2)
    assert res.plot(ax=axes) is fig
    assert all(a.get_legend() is not None for a in axes)
    with pytest.raises(VibroImpactError, match="2 panel"):
        res.plot(ax=axes[0])


def test_fig1_elastic_is_exact(results):
    assert results("fig1").numbers["max_err"] < 1e-10


def test_fig3_errors_of_order_eps(results):
    n = results("fig3").numbers
    for lab in ("(a)", "(b)", "(c)", "(d)"):
        eps = n[lab]["eps"]  # 0.01 for (a, b), 0.1 for (c, d)
        assert n[lab]["err1"] < 2 * eps, (lab, n[lab])
        assert n[lab]["err22"] < 2 * eps, (lab, n[lab])  # Eq. (22) as printed
        assert n[lab]["err2"] < 2 * eps**2, (lab, n[lab])  # O(eps^2) on t* = O(1/eps)
        assert n[lab]["err2"] < n[lab]["err1"] / 5
    # the error scales with eps: (c) vs (a) and (d) vs (b), eps ten times larger
    for big, small in (("(c)", "(a)"), ("(d)", "(b)")):
        ratio = n[big]["err1"] / n[small]["err1"]
        assert 3 < ratio < 30, ratio


def test_fig3_eq22_is_the_printed_formula(results):
    res = results("fig3")
    for lab, D, r, b in (("(a)", 0.01, 0.01, 0.01), ("(b)", -0.01, 0.01, 0.01),
                         ("(c)", 0.1, 0.1, 0.1), ("(d)", -0.1, 0.1, 0.1)):
        df = res.data[f"fig3{lab[1]}"]
        t = df.t.to_numpy()
        # Eqs. (20)-(22) with (C1, C2) = (1, 0), written out from the paper
        bt = b + r / math.pi
        A1 = np.exp(-bt * t)
        th1 = -2 * D / (math.pi * bt) * np.exp(bt * t)
        s1 = A1 * np.abs(np.sin(t + th1)) - D
        assert res.numbers[lab]["beta_t"] == pytest.approx(bt, rel=1e-12)
        np.testing.assert_allclose(df.A1_eq22, A1, rtol=1e-8)
        np.testing.assert_allclose(df.theta1_eq22, th1, rtol=1e-8, atol=1e-10)
        np.testing.assert_allclose(df.s_eq22, s1, atol=1e-8)
        # the psi form differs from Eq. (22) by O(eps): visibly on panel (c), not on (a)
        gap = float(np.max(np.abs(df.s_eq22 - df.s_pred1)))
        assert gap < 2 * max(abs(D), r, b), (lab, gap)
        if lab == "(c)":
            assert gap > 0.02, gap
        if lab == "(a)":
            assert gap < 0.02, gap


def test_fig5_unfolding(results):
    n = results("fig5").numbers
    assert n["kink"] == pytest.approx(0.9, rel=1e-9)  # z' jumps by the factor R = 0.9
    # z1 - z: O(eps) per period 2 pi of the unfolded coordinate, C = 2, on [0, 2 t*]
    assert n["z_err"] < 2 * 0.1 * 2 * math.pi


def test_fig6_errors(results):
    n = results("fig6").numbers
    eps = 0.1  # 1 - R
    assert n["err1_tstar"] < 2 * eps
    assert n["verr1"] < 2 * eps      # velocity away from the impacts: O(1 - R), as in the paper
    assert n["err2"] < n["err1"] / 5


def test_fig8_jump_reduction(results):
    n = results("fig8").numbers
    R = 0.99
    assert n["jz"] / n["js"] == pytest.approx((1 - R) / (1 + R), rel=1e-8)


def test_fig9_first_and_second_order(results):
    n = results("fig9").numbers
    eps = 0.1 + 0.01  # largest |h| and 1 - R of the caption
    assert n["err1"] < eps * 0.6 * 2
    assert n["err2"] < n["err1"] / 5
    assert n["ferr2"] < n["ferr1"]
    assert n["serr2"] < n["serr1"] / 5


def test_fig10_second_order_follows_the_peak(results):
    n = results("fig10").numbers
    from vibroimpact.figures.compute_stationary import FIG10_DELTAS

    for D, e1, e2 in zip(FIG10_DELTAS, n["peak_err1"], n["peak_err2"], strict=True):
        eps = max(D, 0.1) + 0.01
        assert e1 < 2 * eps
        assert e2 < 2 * eps**2
        if D >= 0.05:
            assert e2 < e1 / 5


def test_fig11_frequency_error_of_order_eps(results):
    n = results("fig11").numbers
    for h1, rel, rel2 in zip(n["h1"], n["rel"], n["rel2"], strict=True):
        eps = (1 - 0.95**2) + abs(h1)
        assert rel < eps
        assert rel2 < eps**2 and rel2 < rel  # second order (numeric averaging): O(eps^2)


def test_fig12_fitted_orders(results):
    n = results("fig12").numbers
    # the paper's claim (errors ~ Delta and Delta^2) holds for the peak distance where the
    # Delta-terms dominate (Delta >= 0.05); see the report for the Delta-independent floors
    assert 0.8 < n["peak1_big"] < 1.5
    assert n["peak2_big"] > 1.7
    # the impact speed's first-order error is flat in Delta (the h, 1 - R part of A12)
    assert abs(n["v1"]) < 0.5
    assert abs(n["v1_values"][0] - n["floor_v"]) < 0.1 * n["floor_v"] + 0.002
