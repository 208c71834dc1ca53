"""Helpers shared by the one-stop (closed-form) and clearance (quadrature) slow flows."""

from __future__ import annotations

import numpy as np

from ..errors import VibroImpactError


class ResponseError(VibroImpactError, ValueError):
    """Bad arguments of :func:`frequency_response`, :func:`periodic_orbits` and friends."""


def check_model(model):
    """Raise :class:`ResponseError` unless ``model`` is an ImpactOscillator."""
    from ..model import ImpactOscillator

    if not isinstance(model, ImpactOscillator):
        raise ResponseError("model must be an ImpactOscillator (see vibroimpact.model), got "
                            f"{type(model).__name__}")


def check_int(name, value, low, high=None):
    """``int(value)`` for an integer (not bool) in [low, high], else :class:`ResponseError`."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
            or value < low or (high is not None and value > high):
        rng = f"{low}..{high}" if high is not None else f">= {low}"
        raise ResponseError(f"{name} must be an integer {rng}, got {value!r}")
    return int(value)


def stationary_points(flow, W, lo, hi):
    """[(A, chi, stable)] of every stationary point of ``flow`` at one Omega, A in (lo, hi).

    ``flow`` provides ``roots(W, lo, hi)`` and ``point(A, W) -> (chi, eigenvalues, det, tr)``.
    """
    out = []
    for a in flow.roots(W, lo, hi):
        chi, eig, _, _ = flow.point(a, W)
        out.append((float(a), chi, bool(np.max(eig.real) < 0)))
    return out
