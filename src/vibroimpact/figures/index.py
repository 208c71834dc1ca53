"""The paper's figures by key: ``keys()``, ``get(key)``, ``compute(key)``.

Importing this module registers every figure: the compute modules first, then the plot
functions into their entries (``plot`` imports matplotlib only when it draws).
"""

from __future__ import annotations

from ..errors import VibroImpactError
from . import compute_stationary, compute_transient, plot  # noqa: F401  (they register)
from .registry import FIGURES, FigureResult, FigureSpec

__all__ = ["keys", "get", "compute"]


def keys() -> list[str]:
    """The registered figure keys in paper order."""
    return sorted(FIGURES, key=lambda k: int(k[3:]))


def get(key: str) -> FigureSpec:
    """The :class:`FigureSpec` of ``key`` (``"fig3"``, ``"3"``)."""
    known = keys()
    k = str(key).lower().strip()
    if not k.startswith("fig"):
        k = "fig" + k
    if k not in FIGURES:
        raise VibroImpactError(f"unknown figure {key!r}; available: {', '.join(known)}")
    return FIGURES[k]


def compute(key: str, progress=None) -> FigureResult:
    """The numbers of figure ``key`` (no matplotlib)."""
    return get(key).compute(progress=progress)
