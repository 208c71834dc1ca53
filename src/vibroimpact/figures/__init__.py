"""Figures of Thomsen & Fidlin (2008), reproduced: a compute and a plot function per paper figure.

Used by the CLI (``vibroimpact reproduce``), the tests and the docs::

    from vibroimpact.figures import compute, reproduce
    res = compute("fig3")            # FigureResult: data, table, numbers (numpy/pandas only)
    res.to_frame()                   # the report table; res.to_frame("fig3a"): a data table
    fig = res.plot()                 # the matplotlib Figure
    reproduce("figures", ["fig3", "fig9"])   # PNG, SVG, CSV and report.md
"""

from .index import compute, get, keys
from .registry import FIGURES, FigureResult, FigureSpec, register, register_plot
from .reproduce import ReproduceResult, render_report, reproduce

__all__ = ["FIGURES", "FigureResult", "FigureSpec", "ReproduceResult", "compute", "get", "keys",
           "register", "register_plot", "reproduce", "render_report"]
