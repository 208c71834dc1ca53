"""The grid of a sweep: the Cartesian product of the varied axes, never materialised.

Point ``i`` is computed from its index (mixed radix, the last axis varying fastest), and a row
read back from a file finds its index from its values, so the memory of a grid is that of its
axes. A sweep's rows are kept, though: the number of points is limited to :data:`MAX_POINTS`,
checked before anything is computed or allocated.
"""

from __future__ import annotations

import itertools
import math
from collections import Counter
from collections.abc import Iterable, Mapping
from typing import Any

import numpy as np

from ..errors import SweepError

__all__ = ["Grid", "MAX_POINTS", "ROW_BYTES", "value_key", "decimal_axis", "check_size"]

#: the most points one sweep takes (its rows are kept in memory and in the result)
MAX_POINTS = 1_000_000
#: memory of one point while the sweep runs: a row of the built-in ``"both"`` task (34
#: columns, ~1.2 kB measured with tracemalloc) and its copy in the result
ROW_BYTES = 2_500


def value_key(v) -> Any:
    """What a grid value is matched on: numbers as floats, the rest as text."""
    if isinstance(v, bool | np.bool_):
        return str(bool(v))
    if isinstance(v, int | float | np.integer | np.floating):
        return float(v)
    return str(v)


def check_size(counts: Mapping[str, int]) -> int:
    """The number of points of axes with ``counts`` values, or a :class:`SweepError` naming
    :data:`MAX_POINTS` and the memory the rows would need."""
    n = math.prod(counts.values())
    if n > MAX_POINTS:
        dims = " x ".join(f"{k} ({c})" for k, c in counts.items())
        raise SweepError(
            f"the grid {dims} has {n} points, more than the limit of {MAX_POINTS} points per "
            f"sweep (vibroimpact.sweep.MAX_POINTS; their rows would need about "
            f"{_size(n * ROW_BYTES)} of memory): use fewer values, or split the grid into "
            "several sweeps")
    return n


def _size(nbytes: float) -> str:
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if nbytes < 1000 or unit == "PB":
            return f"{nbytes:.3g} {unit}"
        nbytes /= 1000
    return ""  # pragma: no cover


def _axis(name: str, values) -> tuple:
    """The values of one axis as a tuple, refused (before it is built) above MAX_POINTS."""
    if isinstance(values, str | bytes) or not isinstance(values, Iterable):
        values = [values]
    if hasattr(values, "__len__"):
        if len(values) > MAX_POINTS:
            check_size({name: len(values)})
        vals = np.atleast_1d(np.asarray(values)).tolist()
    else:  # an iterator: read at most one value past the limit
        vals = list(itertools.islice(values, MAX_POINTS + 1))
        if len(vals) > MAX_POINTS:
            raise SweepError(f"varied[{name!r}] has more than {MAX_POINTS} values (the limit "
                             "of points per sweep, vibroimpact.sweep.MAX_POINTS)")
        vals = [v.item() if isinstance(v, np.generic) else v for v in vals]
    if not vals:
        raise SweepError(f"varied[{name!r}] has no values")
    return tuple(vals)


class Grid:
    """The Cartesian product of ``varied`` (the last name varies fastest).

    Attributes
    ----------
    axes : dict name -> tuple
    size : int
        Number of points.
    """

    def __init__(self, varied: Mapping[str, Iterable]):
        if not isinstance(varied, Mapping) or not varied:
            raise SweepError("varied must be a non-empty mapping {name: values}, e.g. "
                             "varied={'Delta': np.linspace(0.0025, 0.2, 40)}")
        self.axes: dict[str, tuple] = {}
        self._pos: dict[str, dict[Any, int]] = {}
        for name, values in varied.items():
            name = str(name)
            vals = _axis(name, values)
            pos = {value_key(v): j for j, v in enumerate(vals)}
            if len(pos) != len(vals):
                keys = [value_key(v) for v in vals]
                dup = sorted({k for k, c in Counter(keys).items() if c > 1}, key=str)
                raise SweepError(f"varied[{name!r}] repeats values {dup[:5]}; each grid point "
                                 "must be unique")
            self.axes[name] = vals
            self._pos[name] = pos
            check_size({k: len(v) for k, v in self.axes.items()})
        self.names = list(self.axes)
        self.shape = tuple(len(v) for v in self.axes.values())
        self.size = math.prod(self.shape)

    def __len__(self) -> int:
        return self.size

    def point(self, i: int) -> dict[str, Any]:
        """The varied values of point ``i``."""
        out: dict[str, Any] = {}
        for name, n in zip(reversed(self.names), reversed(self.shape), strict=True):
            i, j = divmod(i, n)
            out[name] = self.axes[name][j]
        return {name: out[name] for name in self.names}

    def index(self, values: Mapping[str, Any]) -> int | None:
        """The index of the point with these varied values, None if one is not on its axis
        (a missing name raises KeyError)."""
        i = 0
        for name, n in zip(self.names, self.shape, strict=True):
            j = self._pos[name].get(value_key(values[name]))
            if j is None:
                return None
            i = i * n + j
        return i


def decimal_axis(start: float, stop: float, num: int, log: bool = False, *,
                 name: str = "values") -> list[float]:
    """``num`` values from ``start`` to ``stop`` (ends included, geometric with ``log``), each
    the shortest decimal within rounding of the exact value: ``0.01:0.05:5`` gives 0.02, not
    the 0.020000000000000004 of ``numpy.linspace``.

    ``num`` is checked against :data:`MAX_POINTS` before anything is allocated (``name``, the
    axis, is named in the error).
    """
    check_size({name: num})
    values = np.geomspace(start, stop, num) if log else np.linspace(start, stop, num)
    # linspace/geomspace are exact to a few ulp of the axis' scale: round within that
    tol = 8 * np.finfo(float).eps * max(abs(start), abs(stop))
    out = []
    for v in values.tolist():
        for digits in range(1, 18):
            r = float(f"{v:.{digits}g}")
            if abs(r - v) <= tol * (abs(v) / max(abs(start), abs(stop), 1e-300) if log
                                    else 1.0):
                break
        out.append(r)
    return out
