"""Exception hierarchy: every error a user can provoke is a :class:`VibroImpactError`.

Messages name the offending argument, its valid range and, where possible, the fix.
"""

from __future__ import annotations


class VibroImpactError(Exception):
    """Base class of all vibroimpact errors."""


class ModelError(VibroImpactError, ValueError):
    """A model, stop or parameter is ill-defined (unknown name, value out of range, ...)."""


class ExpressionError(ModelError):
    """A user-supplied expression string does not parse or uses a forbidden construct."""


class SimulationError(VibroImpactError, ValueError):
    """Bad simulation input (initial state beyond a stop, t_end <= 0, non-finite values, ...)."""


class TransformError(VibroImpactError, ValueError):
    """A model cannot be brought to the standard form (9)/(58) of the paper."""


class AveragingError(VibroImpactError, ValueError):
    """A standard form cannot be averaged (not 2*pi-periodic, unbounded, ...)."""


def check_range(name: str, value: float, low: float | None = None, high: float | None = None,
                *, low_open: bool = False, high_open: bool = False,
                error: type[VibroImpactError] = ModelError) -> float:
    """Return ``float(value)`` if it is finite and inside the interval, else raise ``error``.

    The message states the parameter and the valid range, e.g. ``R = 1.5 is outside (0, 1]``.
    """
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise error(f"{name} must be a real number, got {value!r}") from None
    finite = x - x == 0.0  # False for nan and +-inf
    bad_low = low is not None and (x <= low if low_open else x < low)
    bad_high = high is not None and (x >= high if high_open else x > high)
    if finite and not (bad_low or bad_high):
        return x
    interval = format_interval(low, high, low_open, high_open)
    if not finite:
        raise error(f"{name} = {value!r} is not finite; valid range is {interval}")
    raise error(f"{name} = {x:g} is outside the valid range {interval}")


def format_interval(low: float | None, high: float | None, low_open: bool = False,
                    high_open: bool = False) -> str:
    """``(0, 1]``-style text of an interval; ``None`` bounds are infinite (and open)."""
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    return f"{left}{lo}, {hi}{right}"


class SweepError(VibroImpactError, ValueError):
    """A sweep cannot start: bad grid, unknown option, unusable executor or output file."""


class SweepInterrupted(KeyboardInterrupt):
    """A sweep stopped by Ctrl-C (SIGINT): a ``KeyboardInterrupt`` saying what was kept.

    Attributes: ``done`` (points with a row, resumed ones included), ``total`` (grid points),
    ``out`` (the CSV holding the finished rows, or None).
    """

    def __init__(self, done: int, total: int, out: str | None):
        self.done, self.total, self.out = done, total, out
        if out is not None:
            kept = (f"the finished rows are in {out}; run the same sweep again (same output "
                    "file) to resume")
        else:
            kept = ("nothing was saved (give an output file, --out or out=, to make a sweep "
                    "resumable)")
        super().__init__(f"the sweep stopped with {done} of {total} points done; {kept}")

    def __reduce__(self):
        return type(self), (self.done, self.total, self.out)
