"""Each reproduced figure's numbers within the tolerances the theory gives.

References: the simulator (event-driven, rtol 1e-10) for every "sim" value; the averaging
theorem (Sec. 3.3, 5.1) for the tolerances: first-order error <= C eps, second-order
<= C eps^2 on t <= t* = O(1/eps), with C = 2 fixed a priori (an O(1) constant); eps of a case is
the largest small parameter (its caption). Exact identities (Fig. 1: R = 1, Fig. 8: the jump
ratio (1 - R)/(1 + R)) are checked to round-off.
"""

from __future__ import annotations

import math

import pytest

from vibroimpact.figures import get, keys

PAPER_FIGURES = ["fig1", "fig3", "fig5", "fig6", "fig8", "fig9", "fig10", "fig11", "fig12"]


@pytest.fixture(scope="module")
def results():
    cache = {}

    def run(key):
        if key not in cache:
            cache[key] = get(key).func()
        return cache[key]

    return run


def test_registry_has_the_paper_figures():
    assert keys() == PAPER_FIGURES
    assert get("3").key == "fig3"


@pytest.mark.parametrize("key", PAPER_FIGURES)
def test_figure_is_readable(results, key):
    res = results(key)
    for ax in res.figure.axes:
        shared = ax.get_shared_x_axes().get_siblings(ax)  # sharex: the bottom one is labeled
        assert any(a.get_xlabel() for a in shared) and ax.get_ylabel(), f"{key}: unlabeled"
        assert ax.get_legend() is not None, f"{key}: no legend"
    assert res.data and all(len(df) > 0 for df in res.data.values())
    assert res.table and res.params


def test_fig1_elastic_is_exact(results):
    assert results("fig1").numbers["max_err"] < 1e-10


def test_fig3_errors_of_order_eps(results):
    n = results("fig3").numbers
    for lab in ("(a)", "(b)", "(c)", "(d)"):
        eps = n[lab]["eps"]  # 0.01 for (a, b), 0.1 for (c, d)
        assert n[lab]["err1"] < 2 * eps, (lab, n[lab])
        assert n[lab]["err2"] < 2 * eps**2, (lab, n[lab])  # O(eps^2) on t* = O(1/eps)
        assert n[lab]["err2"] < n[lab]["err1"] / 5
    # the error scales with eps: (c) vs (a) and (d) vs (b), eps ten times larger
    for big, small in (("(c)", "(a)"), ("(d)", "(b)")):
        ratio = n[big]["err1"] / n[small]["err1"]
        assert 3 < ratio < 30, ratio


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
    from vibroimpact.figures.paper import FIG10_DELTAS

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
