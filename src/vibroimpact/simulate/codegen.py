"""Compile a model's right-hand side, from its sympy form, into disk-cached numba kernels.

Three kinds of generated module, each written once to ``<cache>/models/<prefix>_<hash>.py`` and
imported, numba's ``cache=True`` storing the machine code beside it, so that a second process
(or a sweep worker) pays no JIT time:

- ``vi_<hash>``, the *specialised* kernel of a model and method (:func:`kernel_module`): the
  kernel template ``_kernels.py``, the generated ``rhs(t, s, v, p)`` and ``rate(t, s, v, p)``
  and the method lines, the model inlined into the steps;
- ``vi_generic_<hash>``, the *generic* kernel of a method (:func:`generic_module`), for every
  model: the same template and method lines, rewritten (:func:`with_model_arguments`) to take
  the addresses of the model's compiled functions as arguments;
- ``vi_rhs_<hash>``, the model's ``rhs`` and ``rate`` alone (:func:`rhs_module`), for it.

``_tiers`` chooses between the two kernels. Each hash covers the module's text and the numba
version, so a changed model or kernel never reuses stale code. Parameters enter through the
flat array ``p`` in the order of ``model.parameters``: one compiled kernel serves every
parameter value.

A damaged cache repairs itself: a generated module whose text no longer matches its hash (a
truncated write) is written again, and a numba cache file that cannot be loaded is removed and
the kernel recompiled (``_cache.call_repairing_cache``); both with a ``RuntimeWarning``.
"""

from __future__ import annotations

import ast
import functools
import hashlib
import importlib.util
import os
import re
import sys
import tempfile
import threading
import warnings
from pathlib import Path
from types import ModuleType

import numba
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from ..model import ImpactOscillator, s_sym, t_sym, v_sym
from . import _dopri5

_TEMPLATE = Path(__file__).with_name("_kernels.py")

#: the DOPRI5 tableau under the names the template gives it; its entries ``PA[i, j]`` are
#: written into the generated code as float literals (the same values, so the same numbers):
#: numba types and lowers each constant-array load of the template on its own, and the literals
#: make the step of a new model compile about three times faster
_TABLEAU = {"PA": _dopri5.A, "PB": _dopri5.B, "PC": _dopri5.C, "PD": _dopri5.D, "PE": _dopri5.E}
_ENTRY = re.compile(r"\b(P[ABCDE])\[(\d+)(?:, (\d+))?\]")


def _literal(match: re.Match) -> str:
    index = tuple(int(g) for g in match.groups()[1:] if g is not None)
    return f"({float(_TABLEAU[match.group(1)][index])!r})"


def template_source() -> str:
    """The kernel template ``_kernels.py`` with the DOPRI5 coefficients as literals."""
    return _ENTRY.sub(_literal, _TEMPLATE.read_text())


_LOADED: dict[str, ModuleType] = {}
_LOCK = threading.Lock()


def cache_dir() -> Path:
    """Where generated kernels live: ``$VIBROIMPACT_CACHE_DIR`` or ``~/.cache/vibroimpact``."""
    env = os.environ.get("VIBROIMPACT_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(base) / "vibroimpact"


class _Printer(PythonCodePrinter):
    """Python/math code that numba compiles: ``math.sin``, ``abs``, ``math.copysign``."""

    def _print_Heaviside(self, expr):  # H(0) = 1/2, as sympy's default
        x = self._print(expr.args[0])
        return f"(1.0 if {x} > 0 else (0.0 if {x} < 0 else 0.5))"


@functools.lru_cache(maxsize=128)
def rhs_source(F: sp.Expr, param_names: tuple[str, ...]) -> str:
    """Source of ``rhs(t, s, v, p)`` for the acceleration ``F`` (parameter i as ``p[i]``), and of
    ``rate(t, s, v, p)``, the local time scale that bounds the integrator's step."""
    names = {s_sym: sp.Symbol("s"), v_sym: sp.Symbol("v"), t_sym: sp.Symbol("t")}
    lines = ["@njit(cache=True, error_model=\"numpy\")", "def rhs(t, s, v, p):"]
    for i, name in enumerate(param_names):
        local = sp.Symbol(f"_p{i}")
        names[sp.Symbol(name, real=True)] = local
        lines.append(f"    {local} = p[{i}]")
    printer = _Printer({"fully_qualified_modules": True, "standard": "python3"})
    body = lines[2:]
    lines.append(f"    return float({printer.doprint(F.xreplace(names))})")
    # local rate sqrt|dF/ds| + |dF/dv|: the kernel keeps rate * h <= 2 < pi, so the motion
    # turns through less than half a period per step (one velocity zero at most: grazing)
    dFs = sp.diff(F, s_sym).replace(sp.DiracDelta, lambda *a: sp.Integer(0))
    dFv = sp.diff(F, v_sym).replace(sp.DiracDelta, lambda *a: sp.Integer(0))
    rate = sp.sqrt(sp.Abs(dFs)) + sp.Abs(dFv)
    lines += ["", "", '@njit(cache=True, error_model="numpy")', "def rate(t, s, v, p):"]
    lines += body
    lines.append(f"    return float({printer.doprint(rate.xreplace(names))})")
    return "\n".join(lines) + "\n"


#: the method lines appended to the template for each order (see ``_kernels.py``)
_METHOD = {5: "_step = _step5\nM_DENSE, N_EVAL, EXPO = 4, 6, -0.2\n",
           8: "_step = _step8\nM_DENSE, N_EVAL, EXPO = 7, 15, -1.0 / 8.0\n"}


def method_source(order: int) -> str:
    """The lines appended to the template (after the model's functions) for the method of
    ``order``: the same text in the specialised and in the generic kernel module."""
    return _METHOD[order]


#: appended for an autonomous F: the kernel never scans for a release from a stop (with no
#: forcing the contact force does not change while the mass rests, see ``integrate``), so the
#: scan is not compiled (a stub with its result for a force that never lets go)
_AUTONOMOUS = """

@njit(cache=True, error_model="numpy")
def _release_time(t, t_end, pos, sign, p, dt):
    return t_end
"""

#: the model's functions: generated per model, arguments of the generic kernel
MODEL_FUNCTIONS = ("rhs", "rate")

_RHS_HEADER = "import math\n\nfrom numba import njit\n\n\n"


def kernel_source(model: ImpactOscillator, order: int = 5) -> str:
    """The text of the specialised kernel module of ``model`` for the method of ``order``."""
    return _kernel_source(model.F, model.param_names, model.name, order)


@functools.lru_cache(maxsize=128)
def _kernel_source(F, param_names, name, order) -> str:
    body = template_source() + "\n\n# ---- generated for model " + repr(name) + "\n"
    body += rhs_source(F, param_names) + "\n\n" + method_source(order)
    if t_sym not in F.free_symbols:
        body += _AUTONOMOUS
    return body


def kernel_module(model: ImpactOscillator, order: int = 5) -> ModuleType:
    """The compiled kernel module for ``model`` and the method of ``order`` (5: DOPRI5,
    8: DOP853), generated and imported once per process: the template with the model's
    ``rhs`` and ``rate`` inlined into the steps (the fastest run, the longest compilation).

    Keyed by the symbolic structure (F and the parameter order) and the method, not by
    parameter values.
    """
    return load(kernel_source(model, order), "vi")


def rhs_module(model: ImpactOscillator) -> ModuleType:
    """The module of the model's ``rhs`` and ``rate`` alone (the same text as in
    :func:`kernel_module`): what the generic kernel needs of a new model."""
    return _rhs_module(model.F, model.param_names, model.name)


@functools.lru_cache(maxsize=128)
def _rhs_module(F, param_names, name) -> ModuleType:
    body = _RHS_HEADER + "# ---- generated for model " + repr(name) + "\n"
    return load(body + rhs_source(F, param_names), "vi_rhs")


@functools.lru_cache(maxsize=4)
def generic_source(order: int) -> str:
    """The text of the generic kernel module of the method of ``order``: the template and the
    method lines, rewritten by :func:`with_model_arguments`, so that ``integrate(rhs, rate,
    state, ...)`` takes the addresses of the model's compiled functions as leading arguments.
    The same statements as in the specialised module, hence the same arithmetic."""
    return with_model_arguments(template_source() + "\n\n" + method_source(order))


def generic_module(order: int) -> ModuleType:
    """The generic kernel module of the method of ``order``, compiled once for every model
    (per cache directory and numba version)."""
    return load(generic_source(order), "vi_generic")


def with_model_arguments(source: str, names: tuple[str, ...] = MODEL_FUNCTIONS) -> str:
    """``source`` (a kernel module) with the model functions ``names`` turned into arguments.

    Their definitions are removed. Every top-level function that calls one of them, directly
    or through other functions (or a module-level alias such as ``_step = _step5``), gets the
    addresses of the ones it needs as leading parameters, in the order of ``names``; a call
    ``rhs(t, s, v, p)`` becomes ``call_at(rhs, t, s, v, p)`` (``_fnptr.call_at``), and a call
    of a function that needs them passes them on. Any other use of these names raises
    ``ValueError``: the rewrite must see every path by which a model function is reached.
    """
    tree = ast.parse(source)
    defs = [n for n in tree.body if isinstance(n, ast.FunctionDef) and n.name not in names]
    nodes = {id(fn): list(ast.walk(fn)) for fn in defs}  # one walk of each function
    # what each name calls: a function (all its definitions: a later one rebinds the name) or
    # a module-level alias (all the functions it is bound to)
    callees: dict[str, set[str]] = {}
    for fn in defs:
        callees.setdefault(fn.name, set()).update(
            c.func.id for c in nodes[id(fn)]
            if isinstance(c, ast.Call) and isinstance(c.func, ast.Name))
    for n in tree.body:
        if (isinstance(n, ast.Assign) and len(n.targets) == 1
                and isinstance(n.targets[0], ast.Name) and isinstance(n.value, ast.Name)):
            callees.setdefault(n.targets[0].id, set()).add(n.value.id)
    need = {name: called & set(names) for name, called in callees.items()}
    changed = True
    while changed:  # the transitive closure over the call graph
        changed = False
        for name, called in callees.items():
            for c in called:
                extra = need.get(c, set()) - need[name]
                if extra:
                    need[name] |= extra
                    changed = True

    def passed(name):
        return [ast.Name(x, ast.Load()) for x in names if x in need.get(name, ())]

    for fn in defs:
        calls = [c for c in nodes[id(fn)]
                 if isinstance(c, ast.Call) and isinstance(c.func, ast.Name)]
        callee = {id(c.func) for c in calls}
        for node in nodes[id(fn)]:
            if isinstance(node, ast.Name) and id(node) not in callee and (
                    node.id in names or need.get(node.id)):
                raise ValueError(f"{fn.name} uses {node.id!r} other than by a call: the model "
                                 "functions cannot be made arguments")
        for c in calls:
            if c.func.id in names:
                c.args[:0] = [ast.Name(c.func.id, ast.Load())]
                c.func = ast.Name("call_at", ast.Load())
            else:
                c.args[:0] = passed(c.func.id)
        fn.args.args[:0] = [ast.arg(x.id) for x in passed(fn.name)]
    body = [n for n in tree.body if not (isinstance(n, ast.FunctionDef) and n.name in names)]
    first = next(i for i, n in enumerate(body) if isinstance(n, (ast.Import, ast.ImportFrom)))
    body.insert(first, ast.ImportFrom("vibroimpact.simulate._fnptr", [ast.alias("call_at")], 0))
    tree.body = body
    return ast.unparse(tree) + "\n"


def module_path(body: str, prefix: str) -> Path:
    """Where :func:`load` writes the module of text ``body``: ``<cache>/models/<prefix>_<hash>.py``
    (the hash covers the text and the numba version)."""
    return cache_dir() / "models" / f"{prefix}_{_key(body)}.py"


def kernel_path(model: ImpactOscillator, order: int = 5) -> Path:
    """The file of :func:`kernel_module` (neither written nor imported here)."""
    return module_path(kernel_source(model, order), "vi")


def load(body: str, prefix: str) -> ModuleType:
    """The module of text ``body``, written once to :func:`module_path` and imported once per
    process."""
    key = _key(body)
    with _LOCK:
        mod = _LOADED.get(key)
        if mod is not None:
            return mod
        path = module_path(body, prefix)
        folder = path.parent
        folder.mkdir(parents=True, exist_ok=True)
        if not _intact(path, key):
            if path.exists():
                warnings.warn(f"vibroimpact: the generated kernel {str(path)!r} was damaged "
                              "(its text does not match its hash); it is written again",
                              RuntimeWarning, stacklevel=4)
            # atomic write: concurrent workers may generate the same file
            fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
            with os.fdopen(fd, "w") as fh:
                fh.write(body)
            os.replace(tmp, path)
        name = f"vibroimpact._generated.{path.stem}"
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        _LOADED[key] = mod
        return mod


def _key(body: str) -> str:
    return hashlib.sha1((body + numba.__version__).encode()).hexdigest()[:20]


def _intact(path: Path, key: str) -> bool:
    """Whether ``path`` exists and holds the text whose hash is ``key``."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):
        return False
    return _key(text) == key
