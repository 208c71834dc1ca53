"""The eps-ordering of a model (which parameters are small) and its default chain."""

from __future__ import annotations

import numpy as np
import sympy as sp

from ..errors import TransformError, TransformInputError
from ..model import ImpactOscillator, s_sym, v_sym
from .slow_variables import Ordering

__all__ = ["auto_chain", "ordering_of", "model_key", "small_key", "zone_index"]


def model_key(model) -> tuple:
    """What a form cached per model structure depends on: equation, stops and parameter
    declarations (not the parameter values)."""
    return model.F, model.stops, model.parameters


def small_key(small) -> tuple | None:
    """``small`` as a hashable cache key (the names in order, repeats dropped; None for the
    model's default), or a TransformInputError."""
    try:
        return None if small is None else \
            tuple(dict.fromkeys([small] if isinstance(small, str) else small))
    except TypeError:
        raise TransformInputError(f"small must be a parameter name or a sequence of names, got "
                                  f"{small!r}") from None


def zone_index(n, order, max_order: int | None = None, meaning: str = "") -> tuple[int, int]:
    """``(n, order)`` of a resonance-zone form as ints: the resonance index n >= 1 (``meaning``
    says what it counts) and the order in 1..max_order (>= 1 without a bound), or a
    TransformInputError naming the valid range."""
    def integer(x):
        return not isinstance(x, bool) and isinstance(x, (int, np.integer))

    if not integer(n) or n < 1:
        raise TransformInputError(f"resonance index n must be an integer >= 1{meaning}, "
                                  f"got {n!r}")
    if not integer(order) or order < 1 or (max_order is not None and order > max_order):
        valid = ">= 1" if max_order is None else f"in 1..{max_order}"
        raise TransformInputError(f"order must be an integer {valid}, got {order!r}")
    return int(n), int(order)


def _check_one_stop_flight(m: ImpactOscillator) -> None:
    """Refuse a one-stop model whose flight has no restoring force (F free of s, e.g. the
    bouncing ball s'' = -g): its flights are ballistic, not the quasi-linear oscillations of
    the van der Pol variables (Eq. 15)."""
    if not m.F.has(s_sym):
        raise TransformError(
            f"model {m.name!r}: the flight s'' = {m.F} has no restoring force: flights between "
            "impacts with one stop are ballistic (as for a ball on a table), not near-elastic "
            "oscillations about an equilibrium near the stop; the engine cannot transform this "
            "class yet (simulate it, and compare its periodic orbits with their closed forms)")


def auto_chain(m: ImpactOscillator, forced: bool = False) -> tuple:
    """The default chain of ``m``; ``forced``: ends in the slow phase (one stop only)."""
    if len(m.stops) == 1:
        _check_one_stop_flight(m)
    if forced:
        if len(m.stops) != 1:
            raise TransformError(
                f"model {m.name!r} is forced and has {len(m.stops)} stops; the slow phase "
                "chi = n psi - Omega t follows the van der Pol variables of a one-sided "
                "unfolding (one stop, e.g. forced-stop); the forced clearance is averaged in its "
                "energy-angle form by vibroimpact.frequency_response")
        side = "unfold-lower" if m.stops[0].side == "lower" else "unfold-upper"
        return (side, "van-der-pol", "slow-phase")
    if len(m.stops) == 1:
        return ("unfold-lower" if m.stops[0].side == "lower" else "unfold-upper", "van-der-pol")
    if len(m.stops) == 2:
        if not m.F.has(s_sym, v_sym):
            return ("clearance", "velocity")
        return ("clearance", "energy")
    raise TransformError(f"model {m.name!r} has {len(m.stops)} stops; the transformations handle "
                         "one stop (unfolding) or two (a clearance)")


def ordering_of(m: ImpactOscillator, small, eps) -> Ordering:
    """The eps-ordering of ``m``: the parameters named in ``small`` (default: those the model
    marks small, and the restitution R meaning 1 - R small) are scaled by eps."""
    names = {p.name: p for p in m.parameters}
    R = m.stops[0].R
    r_names = sorted({str(s) for st in m.stops for s in st.R.free_symbols})
    if small is None:
        chosen = [p.name for p in m.parameters if p.small]
        chosen += [n for n in r_names if n not in chosen]
    else:
        if isinstance(small, str):
            small = [small]
        try:
            chosen = list(dict.fromkeys(small))
        except TypeError:
            raise TransformInputError(f"small must be a parameter name or a sequence of names, got "
                                 f"{small!r}") from None
        bad = [n for n in chosen if n not in names]
        if bad:
            raise TransformInputError(f"small: model {m.name!r} has no parameter(s) {bad}; its "
                                 f"parameters are {list(names)}")
    Rs = list(dict.fromkeys(st.R for st in m.stops))
    small_R = {_restitution_small(m, Ri, names, chosen) for Ri in Rs}
    if len(small_R) > 1:
        raise TransformError(f"model {m.name!r}: the stops' restitutions {Rs} are one a "
                             "parameter, one a number; write both as parameters")
    restitution_small = small_R.pop()
    scaled = tuple(names[n].symbol for n in chosen if n not in r_names)
    return Ordering(eps=eps, small=scaled, restitution=R, restitution_small=restitution_small,
                    names=tuple(chosen), restitutions=tuple(Rs) if len(Rs) > 1 else ())


def _restitution_small(m, R, names, chosen) -> bool:
    """True for a restitution parameter declared small, False for a near-elastic number."""
    if isinstance(R, sp.Symbol) and R.name in names:
        if R.name not in chosen:
            raise TransformError(
                f"small: the restitution {R.name} is not declared small, so the jump "
                f"z'+ - z'- = -(1 - {R.name}) z'- is O(1) and no standard form (9) exists; add "
                f"{R.name!r} to small (it means 1 - {R.name} << 1)")
        return True
    if R.free_symbols:
        raise TransformError(
            f"model {m.name!r}: the restitution R = {R} is an expression of parameters; write it "
            "as one parameter so that 1 - R can be declared small")
    rv = float(R)
    if not 0.5 < rv <= 1.0:
        raise TransformError(f"model {m.name!r}: R = {rv:g} is not near-elastic "
                             "(the standard form needs 1 - R small)")
    return False
