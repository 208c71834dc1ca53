"""The two tiers of the Runge-Kutta kernels: the generic kernel (compiled once for every model,
the model's functions called by address) and the model's specialised kernel (its functions
inlined) give bitwise the same runs; the switch between them; their on-disk caches.

The reference of every comparison is the other tier: both execute the same statements of the
kernel template (the generic module is a mechanical rewrite of its text), without fastmath, so
every floating-point operation, hence every number, must agree exactly.
"""

from __future__ import annotations

import ast
import math
import os
import shutil
import subprocess
import sys

import numpy as np
import pytest
import sympy as sp

import vibroimpact as vi
from vibroimpact.model import ImpactOscillator, Stop, s_sym, t_sym, v_sym
from vibroimpact.simulate import _tiers, codegen
from vibroimpact.simulate._backends import prepared


def _run(model, path, method, *args, **kw):
    """vi.simulate on a fresh instance of ``model`` through the tier ``path``."""
    m = model.with_params()  # a new instance: a new Prepared, no kernel chosen yet
    order = 8 if method == "dop853" else 5
    tier = prepared(m).kernels[order] = _tiers.Tier(m, order, generic=(path == "generic"))
    tr = vi.simulate(m, *args, method=method, **kw)
    if path == "generic":
        assert tier.fast is None and tier.spent > 0.0
    else:
        assert tier.fast is not None and tier.spent == 0.0
    return tr


def _assert_identical(a, b):
    assert a.status == b.status and a.message == b.message
    assert a.counters == b.counters
    for name in ("t", "s", "v", "a"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    for name in ("t", "v_minus", "v_plus", "stop"):
        assert np.array_equal(getattr(a.impacts, name), getattr(b.impacts, name)), name
    assert a.sticking == b.sticking


FORCED_BALL = ImpactOscillator("forced-ball", -1 + 2 * sp.sin(t_sym), (Stop(0, "lower", 0.5),))

# (model, s0, v0, t_end, options, what the case exercises)
CASES = {
    "friction-stop": (vi.model("friction-stop"), 0.0, 0.1, 300.0, {}, "done"),
    "forced-stop": (vi.model("forced-stop", R=0.9), 0.0, 0.1, 200.0, {"rtol": 1e-9}, "done"),
    "forced-clearance": (vi.model("forced-clearance", Delta=0.2), 0.0, 0.3, 200.0,
                         {"dense_output": True}, "done"),
    # at rest on the floor until the forcing lifts it (release scan), then chatter sequences
    # summed to rest on the stop again
    "forced-ball": (FORCED_BALL, 0.0, 0.0, 40.0, {}, "done"),
    "slip-limit": (vi.model("friction-stop", v_b=0.3), 0.0, 0.1, 3000.0, {}, "slip_limit"),
}
FAST = [("dopri5", c) for c in CASES] + [("dop853", "friction-stop"), ("dop853", "forced-ball")]
SLOW = [("dop853", c) for c in CASES if ("dop853", c) not in FAST]


@pytest.fixture
def never_switch(monkeypatch):
    monkeypatch.setattr(_tiers, "SWITCH_SECONDS", math.inf)


def _check_case(method, case):
    model, s0, v0, t_end, kw, status = CASES[case]
    gen = _run(model, "generic", method, s0, v0, t_end, **kw)
    spec = _run(model, "specialised", method, s0, v0, t_end, **kw)
    assert gen.status == status and len(gen.impacts) > 3
    _assert_identical(gen, spec)
    if kw.get("dense_output"):
        ts = np.linspace(0.0, t_end, 2001)
        assert all(np.array_equal(x, y) for x, y in zip(gen(ts), spec(ts), strict=True))
    if case == "forced-ball":
        assert gen.sticking and gen.sticking[0][0] == 0.0  # starts resting, then released


@pytest.mark.parametrize("method, case", FAST)
def test_generic_and_specialised_kernels_agree_bitwise(never_switch, method, case):
    _check_case(method, case)


@pytest.mark.slow
@pytest.mark.parametrize("method, case", SLOW)
def test_generic_and_specialised_kernels_agree_bitwise_dop853(never_switch, method, case):
    _check_case(method, case)


def test_switch_to_the_specialised_kernel_after_the_threshold(monkeypatch):
    m = vi.model("friction-stop", Delta=0.07)
    tier = _tiers.Tier(m, 5, generic=True)
    prepared(m).kernels[5] = tier
    tier.marker.unlink(missing_ok=True)
    monkeypatch.setattr(_tiers, "SWITCH_SECONDS", 1e-3)
    first = vi.simulate(m, 0.0, 0.1, 3000.0, method="dopri5")
    assert tier.spent >= 1e-3 and tier.specialised is None  # generic: switched between calls
    second = vi.simulate(m, 0.0, 0.1, 3000.0, method="dopri5")
    mod = tier.specialised
    assert mod is not None and tier.marker.exists()
    assert tier.select() == (mod.integrate, (mod,)) and mod.integrate.signatures
    spent = tier.spent
    third = vi.simulate(m, 0.0, 0.1, 3000.0, method="dopri5")
    assert tier.spent == spent  # no longer on the generic kernel
    _assert_identical(first, second)
    _assert_identical(first, third)
    # the marker present: a new tier (a new process) starts on the specialised kernel
    fresh = _tiers.Tier(m.with_params(), 5)
    assert fresh.select() == (mod.integrate, (mod,)) and fresh.rhs is mod.rhs


def test_a_new_model_starts_on_the_generic_kernel(never_switch):
    # a model of its own (never switched, so never compiled specialised in any cache directory)
    m = ImpactOscillator("tiers-new", -s_sym + 0.02 * v_sym - 0.05 * v_sym**3,
                         (Stop(-0.05, "lower", 0.9),))
    tier = _tiers.tier(m, 5)
    assert tier.fast is None and not tier.marker.exists()
    assert tier.select()[1] == (codegen.generic_module(5), codegen.rhs_module(m))
    tr = vi.simulate(m, 0.0, 0.1, 50.0, method="dopri5")
    assert tr.status == "done" and len(tr.impacts) > 3 and tier.spent > 0.0
    assert tier.specialised is None and not codegen.kernel_path(m, 5).exists()
    # one compiled generic kernel serves every model
    _run(FORCED_BALL, "generic", "dopri5", 0.0, 0.0, 10.0)
    assert len(codegen.generic_module(5).integrate.signatures) == 1


def test_rewrite_passes_the_model_functions_through_the_call_graph():
    src = ("import math\n\ndef rhs(t, s, v, p):\n    return 0.0\n\n"
           "def rate(t, s, v, p):\n    return 0.0\n\n"
           "def f(t, s, v, p):\n    return rhs(t, s, v, p) + 1.0\n\n"
           "def g(x, p):\n    return f(x, x, x, p) * rate(x, x, x, p)\n\n"
           "def h(x):\n    return 2.0 * x\n\nk = g\n\n"
           "def top(x, p):\n    return k(x, p) + h(x)\n")
    out = codegen.with_model_arguments(src)
    ns = {"call_at": lambda fn, *a: fn(*a)}  # the addresses: plain callables here
    exec(compile(out.replace("from vibroimpact.simulate._fnptr import call_at\n", ""), "x",
                 "exec"), ns)
    assert "def rhs" not in out and "def rate" not in out
    assert "def f(rhs, t, s, v, p)" in out and "def g(rhs, rate, x, p)" in out
    assert "def h(x)" in out and "def top(rhs, rate, x, p)" in out
    # top(x) = g(x) + 2 x with g = (rhs + 1) * rate
    assert ns["top"](lambda t, s, v, p: 3.0 * t, lambda t, s, v, p: p, 2.0, 5.0) == (7.0 * 5 + 4)
    with pytest.raises(ValueError, match="other than by a call"):
        codegen.with_model_arguments(src + "\ndef bad(p):\n    q = rhs\n    return q\n")


def test_generic_modules_have_the_template_statements():
    for order in (5, 8):
        text = codegen.generic_source(order)
        assert "def integrate(rhs, rate, state, p, stops, fopt, iopt, rec, imp, cnt, dco)" in text
        assert "\ndef rhs(" not in text and "\ndef rate(" not in text
        assert text.count("call_at(rhs,") >= 8 and "call_at(rate," in text
        assert ast.unparse(ast.parse(codegen.method_source(order))) in text


def _env(cache):
    env = dict(os.environ, VIBROIMPACT_CACHE_DIR=str(cache), MPLBACKEND="Agg")
    return env


_REPORT = ("import vibroimpact as vi\n"
           "from vibroimpact.simulate._backends import kernels\n"
           "m = vi.model('friction-stop')\n"
           "tr = vi.simulate(m, 0.0, 0.1, 50.0, method='dopri5')\n"
           "k = kernels(m, 5)\n"
           "hits = [sum(d.stats.cache_hits.values()) for d in k.dispatchers()]\n"
           "print('specialised' if k.specialised else 'generic', hits[0], hits[-1], tr.status,"
           " len(tr.impacts), repr(float(tr.s[-1])))\n")


def _report(cache):
    p = subprocess.run([sys.executable, "-c", _REPORT], env=_env(cache), capture_output=True,
                       text=True, timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout.split(), p.stderr


def _seed_generic(cache):
    """The dopri5 generic kernel of this session's cache directory copied to ``cache`` (with
    its numba cache, times kept: still valid), as if compiled there before."""
    _run(vi.model("friction-stop"), "generic", "dopri5", 0.0, 0.1, 1.0)  # compiled here
    src = codegen.module_path(codegen.generic_source(5), "vi_generic")
    dst = cache / "models"
    (dst / "__pycache__").mkdir(parents=True)
    shutil.copy2(src, dst / src.name)
    for f in (src.parent / "__pycache__").glob(src.stem + ".*"):
        shutil.copy2(f, dst / "__pycache__" / f.name)


def test_generic_kernel_and_model_functions_are_cached_on_disk(tmp_path):
    _seed_generic(tmp_path)
    (first, err1), (second, err2) = _report(tmp_path), _report(tmp_path)
    assert first[0] == second[0] == "generic" and "Warning" not in err1 + err2
    assert int(first[1]) >= 1 and first[2] == "0"  # the generic kernel loaded, rate compiled
    assert int(second[1]) >= 1 and int(second[2]) >= 1  # then both loaded: no compilation
    assert first[3:] == second[3:]
    assert len(list((tmp_path / "models").glob("vi_rhs_*.py"))) == 1
    # a truncated module of the model's functions (an interrupted write) is written again
    for f in (tmp_path / "models").glob("vi_rhs_*.py"):
        f.write_text(f.read_text()[:-40])
    out, err = _report(tmp_path)
    assert "RuntimeWarning" in err and "damaged" in err
    assert out[0] == "generic" and out[3:] == first[3:]


@pytest.mark.slow
def test_damaged_caches_of_both_tiers_are_rebuilt(tmp_path):
    first, err = _report(tmp_path)
    assert first[0] == "generic"
    models = tmp_path / "models"

    def damage():
        nb = [f for f in models.rglob("*") if f.suffix in (".nbi", ".nbc")]
        assert nb
        for f in nb:
            f.write_bytes(os.urandom(64))

    damage()
    out, err = _report(tmp_path)
    assert "RuntimeWarning" in err and "damaged" in err and out[0] == "generic"
    assert out[3:] == first[3:]
    # the specialised kernel marked as compiled (as a long run would): used at once
    env = _env(tmp_path)
    code = ("from vibroimpact.simulate import _tiers\nimport vibroimpact as vi\n"
            "print(_tiers.marker(vi.model('friction-stop'), 5))\n")
    marker = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                            text=True, check=True).stdout.strip()
    open(marker, "w").close()
    out, err = _report(tmp_path)
    assert out[0] == "specialised" and "Warning" not in err and out[3:] == first[3:]
    damage()
    out, err = _report(tmp_path)
    assert "RuntimeWarning" in err and "damaged" in err and out[0] == "specialised"
    assert out[3:] == first[3:]
    for f in models.glob("vi_*.py"):  # truncated modules (interrupted writes)
        f.write_text(f.read_text()[:-200])
    out, err = _report(tmp_path)
    assert "RuntimeWarning" in err and "damaged" in err and out[3:] == first[3:]
