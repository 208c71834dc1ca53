"""The registry of paper figures: one function per figure, used by the CLI, the tests and the docs.

A figure function takes ``progress`` (a callable ``progress(text)`` or None) and returns a
:class:`FigureResult`: the matplotlib Figure, the data behind it (pandas DataFrames, written as
CSV), a table of prediction-versus-simulation numbers for the report, the parameters and the
conventions chosen where the paper leaves them open.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..errors import VibroImpactError

__all__ = ["FigureResult", "FigureSpec", "FIGURES", "register", "get", "keys"]


@dataclass(frozen=True)
class FigureResult:
    """What a figure function returns.

    Attributes
    ----------
    key : str
        ``"fig3"``.
    figure : matplotlib.figure.Figure
    data : dict
        CSV name stem -> pandas DataFrame (the numbers plotted).
    table : list of dict
        Rows of the report table (column -> value).
    params : dict
        Parameters used (by panel or case when they differ).
    conventions : list of str
        Choices made where the paper is open, and how the comparison is defined.
    notes : list of str
        Findings (e.g. deviations from the paper's claims, with the reason).
    numbers : dict
        Headline numbers for tests (e.g. ``{"(a) max |s err|": 0.012}``).
    """

    key: str
    figure: Any
    data: dict
    table: list
    params: dict
    conventions: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    numbers: dict = field(default_factory=dict)


@dataclass(frozen=True)
class FigureSpec:
    key: str
    title: str
    func: Callable[..., FigureResult]


FIGURES: dict[str, FigureSpec] = {}


def register(key: str, title: str):
    """Decorator: register ``func`` as the reproduction of paper figure ``key``."""

    def deco(func):
        FIGURES[key] = FigureSpec(key, title, func)
        return func

    return deco


def keys() -> list[str]:
    """The registered figure keys in paper order."""
    from . import paper  # noqa: F401 - registers the figures

    return sorted(FIGURES, key=lambda k: int(k[3:]))


def get(key: str) -> FigureSpec:
    known = keys()
    k = key.lower().strip()
    if not k.startswith("fig"):
        k = "fig" + k
    if k not in FIGURES:
        raise VibroImpactError(f"unknown figure {key!r}; available: {', '.join(known)}")
    return FIGURES[k]
