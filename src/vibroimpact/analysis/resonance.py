"""First-order resonances and the averaged slow flow of a forced model, to any order.

The standard form in (A, chi) comes from :func:`vibroimpact.transform.forced.forced_standard_form`
(the chain unfold -> van der Pol -> slow phase); Omega ~ n is a resonance when the slow phase chi
survives in E_1 (the averaged forcing is nonzero).  Every order is the exact structured average
of that form (chi enters through cos chi, sin chi only).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..averaging import average
from ..errors import TransformError
from ..forms import StandardForm, chi_sym
from ..model import ImpactOscillator
from ..transform.forced import C_sym, S_sym, forced_standard_form, model_key

__all__ = ["MAX_INDEX", "Resonance", "first_order", "resonances", "resonances_at", "slow_flow"]

#: the highest resonance index accepted anywhere (``average --n``, the response of a forced model)
MAX_INDEX = 12

_FIRST: dict = {}
_SLOW: dict = {}


def first_order(sf: StandardForm) -> tuple:
    """E_1 = (E_A, E_chi) of a forced standard form, exact (the structured engine averages
    the slow phase chi with cos chi, sin chi as coefficients)."""
    if sf not in _FIRST:
        sl = average(sf, 1, method="structured")
        _FIRST[sf] = tuple(sp.expand(e) for e in sl.E[0])
    return _FIRST[sf]


@dataclass(frozen=True)
class Resonance:
    """A first-order resonance ``Omega ~ n / c`` found by averaging.

    ``E1`` are the averaged equations (A, chi) at that n, ``forcing`` the part of E1 that
    depends on chi (nonzero: resonant).
    """

    n: int
    frequency: float
    E1: tuple
    forcing: tuple


_RES: dict = {}


def _resonance(model, n):
    """The :class:`Resonance` at index n, or None when the averaged forcing vanishes."""
    key = (model_key(model), n)
    if key not in _RES:
        ff = forced_standard_form(model, n, order=1)
        E1 = first_order(ff.standard_form)
        forcing = tuple(_chi_part(e) for e in E1)
        _RES[key] = (Resonance(n, float(sp.Integer(n) / ff.omega_factor), E1, forcing)
                     if any(f != 0 for f in forcing) else None)
    return _RES[key]


def _resonances_cached(model, max_index):
    return tuple(r for r in (_resonance(model, n) for n in range(1, max_index + 1))
                 if r is not None)


def resonances_at(model: ImpactOscillator, n: int) -> bool:
    """Whether Omega ~ n is a first-order resonance (the slow phase chi survives in E_1)."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise TransformError(f"resonance index n must be an integer >= 1, got {n!r}")
    return _resonance(model, n) is not None


def _chi_part(e):
    e = sp.expand(e)
    return sp.Add(*[t for t in sp.Add.make_args(e) if t.has(chi_sym)])


def resonances(model: ImpactOscillator, *, max_index: int = 8) -> tuple[Resonance, ...]:
    """All first-order resonances ``n <= max_index`` of a forced one-stop model.

    For each n the standard form is averaged; n is resonant when the slow phase chi survives
    in E_1 (the averaged forcing is nonzero).  For ``forced-stop`` this finds n = 2, 4, 6, ...:
    the unfolding multiplies the forcing by sgn z, and ``sgn(sin psi) cos psi`` has only even
    harmonics.
    """
    if isinstance(max_index, bool) or not isinstance(max_index, int) or max_index < 1:
        raise TransformError(f"max_index must be an integer >= 1, got {max_index!r}")
    return _resonances_cached(model, max_index)


def _reduce_circle(e):
    """Reduce a rational function of cos chi, sin chi modulo cos**2 + sin**2 = 1."""
    to_cs = {sp.cos(chi_sym): C_sym, sp.sin(chi_sym): S_sym}
    num, den = sp.fraction(sp.together(sp.sympify(e).xreplace(to_cs)))
    G = [C_sym**2 + S_sym**2 - 1]
    _, num_r = sp.reduced(sp.expand(num), G, S_sym, C_sym)
    _, den_r = sp.reduced(sp.expand(den), G, S_sym, C_sym)
    back = {C_sym: sp.cos(chi_sym), S_sym: sp.sin(chi_sym)}
    return sp.expand(num_r.xreplace(back)) / sp.factor(den_r.xreplace(back))


def slow_flow(model: ImpactOscillator, n: int, order: int = 1, *, method: str = "auto",
              allow_long: bool = False) -> tuple:
    """Averaged equations ``((E_A1, E_chi1), (E_A2, E_chi2), ...)`` up to ``order``.

    In A, chi and the model's own symbols (eps = 1, nu = n - Omega, r = 1 - R put back): the
    average (:func:`vibroimpact.averaging.average` with ``method``, zero-mean gauge) of the
    (A, chi) standard form :func:`~vibroimpact.transform.forced.forced_standard_form` of that
    order; ``"auto"`` gives the exact structured average (chi enters through cos chi, sin chi),
    reduced modulo cos**2 chi + sin**2 chi = 1.  Order 3 of ``forced-stop`` takes about 10 s;
    above :data:`vibroimpact.averaging.MAX_ORDER` it needs ``allow_long=True``.
    """
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise TransformError(f"order must be an integer >= 1, got {order!r}")
    ff = forced_standard_form(model, n, order=order)
    key = ("slow", ff.standard_form, order, method)
    if key not in _SLOW:
        sl = average(ff.standard_form, order, method=method, allow_long=allow_long)
        exact = sl.method == "structured"
        out = []
        for k, row in enumerate(sl.E, start=1):
            tidy = sp.expand if k == 1 or not exact else _reduce_circle
            out.append(tuple(tidy(ff.to_physical(e)) for e in row))
        _SLOW[key] = tuple(out)
    return _SLOW[key]
