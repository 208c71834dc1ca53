"""Strict JSON for every ``--json`` output and ``to_json``: no NaN/Infinity literals.

Non-finite floats become ``null`` (NaN) or the strings ``"inf"``/``"-inf"``; numpy scalars and
arrays become Python numbers and lists; complex numbers become ``[re, im]``.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

__all__ = ["jsonable", "dumps"]


def jsonable(x: Any) -> Any:
    """``x`` with every value made representable in standard JSON (RFC 8259)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    if isinstance(x, np.ndarray):
        return jsonable(x.tolist())
    if isinstance(x, (bool, np.bool_)):
        return bool(x)
    if isinstance(x, (int, np.integer)):
        return int(x)
    if isinstance(x, (float, np.floating)):
        v = float(x)
        if math.isnan(v):
            return None
        return v if math.isfinite(v) else ("inf" if v > 0 else "-inf")
    if isinstance(x, (complex, np.complexfloating)):
        return [jsonable(x.real), jsonable(x.imag)]
    return x


def dumps(obj: Any, **kw) -> str:
    """``json.dumps`` of :func:`jsonable` ``(obj)``, refusing NaN literals."""
    kw.setdefault("default", str)
    return json.dumps(jsonable(obj), allow_nan=False, **kw)
