"""Averaging of standard forms with small jumps (paper Sec. 3.3 and 5.1, generalized to order N).

``StandardForm`` (Eq. 9/58) --``average(sf, order)``--> ``SlowFlow`` (Eq. 60 with Eq. 59).
"""

from __future__ import annotations

from ..forms import StandardForm
from .core import MAX_ORDER, average, check_order, clear_cache, estimate_seconds
from .nth_order import GAUGES
from .slow_flow import SlowFlow, SlowFlowSolution

__all__ = ["GAUGES", "MAX_ORDER", "SlowFlow", "SlowFlowSolution", "StandardForm", "average",
           "check_order", "clear_cache", "estimate_seconds"]
