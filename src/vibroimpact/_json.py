"""Strict JSON for every ``--json`` output and ``to_json``: no NaN/Infinity literals.

Non-finite floats become ``null`` (NaN) or the strings ``"inf"``/``"-inf"``; numpy scalars and
arrays become Python numbers and lists; complex numbers become ``[re, im]``.
"""

from __future__ import annotations

import json
import math
import sys
from typing import Any

__all__ = ["jsonable", "dumps"]


def jsonable(x: Any) -> Any:
    """``x`` with every value made representable in standard JSON (RFC 8259)."""
    if isinstance(x, dict):
        return {str(k): jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [jsonable(v) for v in x]
    # numpy is not imported for this: a numpy value exists only once numpy has been imported
    np = sys.modules.get("numpy")
    if np is not None:
        if isinstance(x, np.ndarray):
            return jsonable(x.tolist())
        if isinstance(x, np.generic):
            x = x.item()
    if isinstance(x, bool):
        return x
    if isinstance(x, int):
        return int(x)
    if isinstance(x, float):
        if math.isnan(x):
            return None
        return float(x) if math.isfinite(x) else ("inf" if x > 0 else "-inf")
    if isinstance(x, complex):
        return [jsonable(x.real), jsonable(x.imag)]
    return x


def dumps(obj: Any, **kw) -> str:
    """``json.dumps`` of :func:`jsonable` ``(obj)``, refusing NaN literals."""
    kw.setdefault("default", str)
    return json.dumps(jsonable(obj), allow_nan=False, **kw)
