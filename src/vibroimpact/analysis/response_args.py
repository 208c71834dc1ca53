"""Argument checks of the forced analyses (frequency responses, exact orbits, validation).

Every bad value gets a one-line :class:`~vibroimpact.errors.ResponseError` naming the argument
and its valid range, before any work is done.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ResponseError, check_range
from .resonance import MAX_INDEX

__all__ = ["MAX_INDEX", "MAX_FREQUENCIES", "check_int", "check_order", "omega_grid",
           "count_arg", "check_options", "candidate_indices"]


#: most forcing frequencies of one response, its exact comparison or simulated sweep
MAX_FREQUENCIES = 20_000


def check_int(name, value, low, high=None):
    """``int(value)`` for an integer (not bool) in [low, high], else :class:`ResponseError`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < low or (high is not None and value > high):
        rng = f"{low}..{high}" if high is not None else f">= {low}"
        raise ResponseError(f"{name} must be an integer {rng}, got {value!r}")
    return int(value)


def check_order(order, highest: int = 2) -> int:
    """The averaging order of a forced response, 1..``highest``."""
    if isinstance(order, (bool, np.bool_)) or order not in range(1, highest + 1):
        ks = [str(k) for k in range(1, highest + 1)]
        choices = ", ".join(ks[:-1]) + " or " + ks[-1] if len(ks) > 1 else ks[0]
        raise ResponseError(f"order must be {choices}, got {order!r}")
    return int(order)


def omega_grid(omega) -> np.ndarray:
    """The forcing frequencies: ``(lo, hi)`` (121 points) or an array of positive values."""
    if isinstance(omega, (str, bytes)):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi or an array of positive "
                            f"frequencies, got the string {omega!r} (the LO:HI:NUM form is for "
                            "the command line, --omega)")
    try:
        w = np.asarray(omega, float).ravel()
    except (TypeError, ValueError):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi or an array of positive "
                            f"frequencies, got {omega!r}") from None
    if w.size > MAX_FREQUENCIES:
        raise ResponseError(f"omega has {w.size} frequencies, more than the limit "
                            f"{MAX_FREQUENCIES}: the curve is continued between min and max, "
                            "a few hundred frequencies are plenty")
    if w.size < 2 or not all(math.isfinite(x) for x in w.tolist()) or np.any(w <= 0):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi (finite) or an array of "
                            f"at least two finite positive frequencies, got {omega!r}")
    if w.size == 2:
        if not w[0] < w[1]:
            raise ResponseError(f"omega = (lo, hi) needs lo < hi, got {omega!r}")
        return np.linspace(w[0], w[1], 121)
    return np.sort(w)


def count_arg(name, value):
    """``exact`` / ``simulate``: a bool or an integer 0..MAX_FREQUENCIES (frequencies)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and 0 <= value <= MAX_FREQUENCIES:
        return int(value)
    raise ResponseError(f"{name} must be a bool or an integer >= 0 (number of frequencies, at "
                        f"most {MAX_FREQUENCIES}), got {value!r}")


def check_options(A_range, sim_time, grazing_ratio, detuning_tol):
    """``(A_range, sim_time, grazing_ratio, detuning_tol)`` checked and as floats."""
    if A_range is not None:
        try:
            lo, hi = (float(x) for x in A_range)
        except (TypeError, ValueError):
            raise ResponseError(f"A_range must be (lo, hi) with 0 < lo < hi, got "
                                f"{A_range!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise ResponseError(f"A_range must be (lo, hi) with 0 < lo < hi (finite), got "
                                f"{A_range!r}")
        A_range = (lo, hi)
    if sim_time is not None:
        sim_time = check_range("sim_time", sim_time, 0, None, low_open=True,
                               error=ResponseError)
    grazing_ratio = check_range("grazing_ratio", grazing_ratio, 0, 1, error=ResponseError)
    detuning_tol = check_range("detuning_tol", detuning_tol, 0, 1, low_open=True,
                               high_open=True, error=ResponseError)
    return A_range, sim_time, grazing_ratio, detuning_tol


def candidate_indices(wlo, whi, tol, kmax):
    """Resonance indices n whose resonance Omega ~ n (within the relative detuning ``tol``)
    can meet [wlo, whi], nearest to the centre first; and whether the range needs n > kmax."""
    centre = 0.5 * (wlo + whi)
    lo_n = max(1, math.ceil(wlo / (1 + tol) - 1e-12))
    hi_n = math.floor(whi / (1 - tol) + 1e-12)
    cand = sorted(range(lo_n, min(hi_n, kmax) + 1), key=lambda k: (abs(k - centre), k))
    return cand, hi_n > kmax and lo_n > kmax
