"""Figures of Thomsen & Fidlin (2008), reproduced: one registered function per paper figure.

Used by the CLI (``vibroimpact reproduce``), the tests and the docs::

    from vibroimpact.figures import reproduce, keys, get
    reproduce("figures", ["fig3", "fig9"])
    res = get("fig3").func()          # FigureResult: figure, data, table, conventions, notes
"""

from .registry import FIGURES, FigureResult, FigureSpec, get, keys, register
from .reproduce import render_report, reproduce

__all__ = ["FIGURES", "FigureResult", "FigureSpec", "get", "keys", "register", "reproduce",
           "render_report"]
