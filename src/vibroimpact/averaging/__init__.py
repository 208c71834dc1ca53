"""Averaging of standard forms with small jumps (paper Sec. 3.3 and 5.1, generalized to order N).

``StandardForm`` (Eq. 9/58) --``average(sf, order)``--> ``SlowFlow`` (Eq. 60 with Eq. 59).
"""

from __future__ import annotations

from ..forms import StandardForm
from .core import average, clear_cache
from .nth_order import GAUGES
from .slow_flow import SlowFlow, SlowFlowSolution

__all__ = ["GAUGES", "SlowFlow", "SlowFlowSolution", "StandardForm", "average", "clear_cache"]
