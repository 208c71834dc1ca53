"""The result of a sweep: one row per grid point, with the package's result convention."""

from __future__ import annotations

import json
import math
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._json import jsonable
from ..errors import VibroImpactError
from ..results import Provenance, Result

__all__ = ["SweepResult", "sweep_status", "short"]

#: columns left out of the text table (they are in the rows, the frame and the CSV)
_HIDDEN = ("index", "message", "elapsed", "worker", "attempts")
_HIDDEN_SUFFIXES = ("_message", "_drift", "_n_impacts", "_t_end", "_s0", "_v0",
                    "_n_solutions", "_valid", "_peak_distance", "_stationary")


def short(x) -> str:
    """A value as shown in the table (``.6g``; a grid value given as 0.02 shows as 0.02)."""
    if x is None:
        return ""
    if isinstance(x, bool | np.bool_):
        return "yes" if x else "no"
    if isinstance(x, float | np.floating):
        return "nan" if math.isnan(x) else f"{x:.6g}"
    return str(x)


def sweep_status(rows: Iterable[dict[str, Any]]) -> tuple[str, str]:
    """``(status, message)`` of a sweep from its rows: ``"ok"`` when every point is ok,
    ``"error"`` when every point failed, else ``"partial"``; the message counts the statuses
    and quotes the first point of each failure message."""
    counts: dict[str, int] = {}
    bad: dict[str, int] = {}
    n = 0
    for r in rows:
        n += 1
        counts[r["status"]] = counts.get(r["status"], 0) + 1
        if r["status"] != "ok" and r.get("message"):
            bad.setdefault(r["message"], r["index"])
    text = ", ".join(f"{c} {s}" for s, c in sorted(counts.items()))
    if counts.get("ok", 0) == n:
        return "ok", f"{n} points ({text})"
    status = "error" if counts.get("error", 0) == n else "partial"
    first = "; ".join(f"point {i}: {m}" for m, i in list(bad.items())[:3])
    return status, f"{n} points ({text})" + (f"; {first}" if first else "")


@dataclass(frozen=True, eq=False)
class SweepResult(Result):
    """The rows of a sweep, one per grid point, in grid order.

    Attributes
    ----------
    rows : tuple of dict
        ``index`` (position in the grid), the varied and fixed values, ``status``, ``message``,
        the task's columns, ``elapsed`` (seconds in the task), ``worker``, ``attempts``.
    varied : dict name -> tuple of values
    fixed : dict
    task : str
        ``"simulate"``, ``"stationary"``, ``"both"`` or ``module.function``.
    model : str or None
    out : str or None
        The CSV file written (and resumed from).
    n_computed, n_resumed : int
        Points computed in this call, and taken from ``out``.
    elapsed : float
        Wall-clock seconds of the call.
    executor : str
        What ran the points, e.g. ``"processes (2 workers)"``.
    columns : tuple of str
        The columns of every row, in order.
    status : str
        ``"ok"`` (every point ok), ``"partial"`` or ``"error"`` (every point failed).
    message : str
        The counts per point status and the first failures.
    provenance : Provenance
        The model (None for a function without one), ``method`` the task, ``order`` the
        highest averaging order of the stationary task, ``options`` the grid, the fixed
        values, the task options and the executor.
    """

    rows: tuple[dict[str, Any], ...]
    varied: dict[str, tuple]
    fixed: dict[str, Any]
    task: str
    model: str | None
    out: str | None
    n_computed: int
    n_resumed: int
    elapsed: float
    executor: str
    columns: tuple[str, ...] = ()
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance)

    def __len__(self) -> int:
        return len(self.rows)

    @property
    def status_counts(self) -> dict[str, int]:
        """Points per status."""
        out: dict[str, int] = {}
        for r in self.rows:
            out[r["status"]] = out.get(r["status"], 0) + 1
        return out

    @property
    def n_failed(self) -> int:
        return sum(1 for r in self.rows if r["status"] == "error")

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON: the shared keys, the sweep's counts and every row."""
        return {**self._base_dict(), "task": self.task, "model": self.model,
                "varied": {k: jsonable(list(v)) for k, v in self.varied.items()},
                "fixed": jsonable(self.fixed), "out": self.out, "executor": self.executor,
                "n_points": len(self.rows), "n_computed": self.n_computed,
                "n_resumed": self.n_resumed, "elapsed": self.elapsed,
                "status_counts": self.status_counts, "columns": list(self.columns),
                "rows": jsonable(list(self.rows))}

    def to_frame(self):
        """The rows as a :class:`pandas.DataFrame`."""
        import pandas as pd

        return pd.DataFrame(list(self.rows), columns=list(self.columns) or None)

    def to_xarray(self):
        """The rows on the rectangular grid as an :class:`xarray.Dataset` (needs xarray)."""
        try:
            import xarray  # noqa: F401
        except ImportError as exc:
            raise VibroImpactError("to_xarray() needs xarray: pip install xarray") from exc
        names = list(self.varied)
        df = self.to_frame().drop(columns=["index"]).set_index(names)
        ds = df.to_xarray()
        ds.attrs.update({"task": self.task, "model": self.model or "",
                         "fixed": json.dumps(self.fixed, default=str)})
        return ds

    def text(self, max_rows: int = 20) -> str:
        """A table of the results with the counts per status and the first failures."""
        counts = ", ".join(f"{n} {s}" for s, n in sorted(self.status_counts.items()))
        head = (f"sweep {self.task!r} of model {self.model or '-'} over "
                f"{' x '.join(f'{k} ({len(v)})' for k, v in self.varied.items())}: "
                f"{len(self.rows)} points ({counts}); {self.n_computed} computed, "
                f"{self.n_resumed} resumed; {self.elapsed:.2f} s on {self.executor}")
        lines = [head]
        if self.fixed:
            lines.append("fixed: " + ", ".join(f"{k}={short(v)}" for k, v in self.fixed.items()))
        cols = list(self.varied) + [c for c in self.columns if c not in self.varied
                                    and c not in _HIDDEN and not c.endswith(_HIDDEN_SUFFIXES)]
        rows: list[dict[str, Any] | None] = list(self.rows)
        if len(rows) > max_rows:
            k = max_rows // 2
            rows = rows[:k] + [None] + rows[-k:]
        table = [list(cols)]
        for r in rows:
            table.append(["..."] + [""] * (len(cols) - 1) if r is None
                         else [short(r.get(c)) for c in cols])
        widths = [max(len(row[i]) for row in table) for i in range(len(cols))]
        lines.append("")
        for row in table:
            lines.append("  ".join(x.rjust(w) for x, w in zip(row, widths, strict=True)))
        bad: dict[str, int] = {}
        for r in self.rows:
            if r["status"] != "ok" and r.get("message"):
                bad.setdefault(r["message"], r["index"])
        if bad:
            lines.append("")
            lines.append("failures (first point with each message):")
            for msg, idx in list(bad.items())[:5]:
                lines.append(f"  point {idx}: {msg}")
        if self.out:
            lines.append(f"wrote {self.out}")
        return "\n".join(lines)
