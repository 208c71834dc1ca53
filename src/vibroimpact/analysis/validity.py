"""Where the theory holds: the checks shared by every analysis (predictions, stationary
solutions, frequency responses).

The averaging theorem (Sec. 3 and 5 of the paper) bounds the error by O(eps) on times O(1/eps)
only when the declared small parameters and 1 - R are << 1; these helpers say so, in words.
"""

from __future__ import annotations

from ..errors import SimulationError

__all__ = ["SMALL_THRESHOLD", "check_model", "small_parameter_conditions"]

#: a declared small parameter (Parameter.small, and 1 - R) above this is reported as not small
SMALL_THRESHOLD = 0.2


def check_model(model, what: str = "model"):
    """Raise unless ``model`` is an :class:`ImpactOscillator` (the style of ``simulate``)."""
    from ..model import ImpactOscillator

    if not isinstance(model, ImpactOscillator):
        hint = (f"; for a catalogue name use vibroimpact.model({model!r})"
                if isinstance(model, str) else "")
        raise SimulationError(f"{what} must be an ImpactOscillator (see vibroimpact.model), "
                              f"got {type(model).__name__}{hint}")
    return model


def small_parameter_conditions(model, threshold: float = SMALL_THRESHOLD) -> list[str]:
    """Messages for the declared small parameters (``Parameter.small``, and 1 - R of every stop)
    whose magnitude exceeds ``threshold`` (default 0.2): the averaging theorem assumes them
    << 1, so its O(eps) error bounds say nothing there."""
    vals = model.values
    r_names = {str(x) for st in model.stops for x in st.R.free_symbols}
    assumed, big = [], []
    for p in model.parameters:
        if p.small:
            neg = p.low is None or p.low < 0
            assumed.append(f"|{p.name}|" if neg else p.name)
            if abs(float(vals[p.name])) > threshold:
                big.append(f"{p.name} = {float(vals[p.name]):g}")
        elif p.name in r_names and "1 - R" not in assumed:
            assumed.append("1 - R")
    for i in range(len(model.stops)):
        one_minus = 1.0 - model.numeric_R(i)
        if "1 - R" not in assumed:
            assumed.append("1 - R")
        if abs(one_minus) > threshold:
            where = "" if len(model.stops) == 1 else f" (stop {i})"
            item = f"1 - R{where} = {one_minus:g}"
            if item not in big:
                big.append(item)
    return [f"{item} is not small (> {threshold:g}): the averaging theorem assumes "
            f"{', '.join(assumed)} << 1, so its O(eps) error bounds do not hold"
            for item in big]
