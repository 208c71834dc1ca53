"""From a model to its standard form: unfolding and slow-variable transformations.

``transform(model) -> Transformed``: paper Sec. 2 and 4.1-4.4 (unfolding, van der Pol, velocity
and energy forms) and Sec. 5.2 (second order, Eq. 71-73).  See ``docs/transform.md``.
"""

from __future__ import annotations

from .chain import CHAINS, Transformed, transform
from .slow_variables import SLOW_FORMS
from .unfold import UNFOLDINGS, Unfolded, unfold

__all__ = ["transform", "Transformed", "CHAINS", "UNFOLDINGS", "SLOW_FORMS", "Unfolded", "unfold"]
