"""Compile a model's right-hand side, from its sympy form, into a disk-cached numba kernel.

The kernel template ``_kernels.py`` and the generated ``rhs(t, s, v, p)`` are written together to
``<cache>/models/vi_<hash>.py`` and imported; numba's ``cache=True`` then stores the machine code
beside it, so a second process (or a sweep worker) pays no JIT time. The hash covers the template,
the generated code and the numba version, so a changed model or kernel never reuses stale code.
Parameters enter through the flat array ``p`` in the order of ``model.parameters``: one compiled
kernel serves every parameter value.

A damaged cache repairs itself: a generated module whose text no longer matches its hash (a
truncated write) is written again, and a numba cache file that cannot be loaded is removed and
the kernel recompiled (``_cache.call_repairing_cache``); both with a ``RuntimeWarning``.
"""

from __future__ import annotations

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


#: appended for an autonomous F: the kernel never scans for a release from a stop (with no
#: forcing the contact force does not change while the mass rests, see ``integrate``), so the
#: scan is not compiled (a stub with its result for a force that never lets go)
_AUTONOMOUS = """

@njit(cache=True, error_model="numpy")
def _release_time(t, t_end, pos, sign, p, dt):
    return t_end
"""


def kernel_module(model: ImpactOscillator, order: int = 5) -> ModuleType:
    """The compiled kernel module for ``model`` and the method of ``order`` (5: DOPRI5,
    8: DOP853), generated and imported once per process.

    Keyed by the symbolic structure (F and the parameter order) and the method, not by
    parameter values.
    """
    return _kernel_module(model.F, model.param_names, model.name, order)


@functools.lru_cache(maxsize=128)
def _kernel_module(F, param_names, name, order) -> ModuleType:
    body = template_source() + "\n\n# ---- generated for model " + repr(name) + "\n"
    body += rhs_source(F, param_names) + "\n\n" + _METHOD[order]
    if t_sym not in F.free_symbols:
        body += _AUTONOMOUS
    key = hashlib.sha1((body + numba.__version__).encode()).hexdigest()[:20]
    with _LOCK:
        mod = _LOADED.get(key)
        if mod is not None:
            return mod
        folder = cache_dir() / "models"
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"vi_{key}.py"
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
        name = f"vibroimpact._generated.vi_{key}"
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[name] = mod
        spec.loader.exec_module(mod)
        _LOADED[key] = mod
        return mod


def _intact(path: Path, key: str) -> bool:
    """Whether ``path`` exists and holds the text whose hash is ``key``."""
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError):
        return False
    return hashlib.sha1((text + numba.__version__).encode()).hexdigest()[:20] == key
