"""First-order resonances and the averaged slow flow of a forced model, to any order.

The standard form in (A, chi) comes from :func:`vibroimpact.transform.forced.forced_standard_form`;
Omega ~ n is a resonance when the slow phase chi survives in E_1 (the averaged forcing is
nonzero).  Above first order the embedded (A, cos chi, sin chi) form is averaged and mapped back.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..averaging import average
from ..errors import TransformError
from ..forms import StandardForm, chi_sym
from ..model import ImpactOscillator
from ..transform.forced import (
    C_sym,
    S_sym,
    chi_to_cs,
    embedded_standard_form,
    forced_standard_form,
    model_key,
)

__all__ = ["Resonance", "first_order", "resonances", "resonances_at", "slow_flow"]

_C, _S = sp.symbols("C_chi S_chi", real=True)
_FIRST: dict = {}
_SLOW: dict = {}


def first_order(sf: StandardForm) -> tuple:
    """E_1 = (E_A, E_chi) of a forced standard form, exact: cos chi, sin chi enter f_1
    linearly, so they are averaged as constants C, S by the structured engine and put back
    (first order only: the recursion at second order differentiates with respect to chi)."""
    if sf in _FIRST:
        return _FIRST[sf]

    f1 = [chi_to_cs(e, _C, _S, "f1 = {} is not linear in cos(chi), sin(chi)")
          for e in sf.f_k(1)]
    dom = dict(sf.domain)
    dom.update({_C: (-1, 1), _S: (-1, 1)})
    sf1 = StandardForm(sf.x[:1] + (sp.Dummy("chi_dummy"),), sf.phi, [f1], [sf.g_k(1)],
                       eps=sf.eps, domain=dom, jump_phase=sf.jump_phase, validate=False)
    sl = average(sf1, 1, method="structured")
    back = {_C: sp.cos(chi_sym), _S: sp.sin(chi_sym)}
    E1 = tuple(sp.expand(e.xreplace(back)) for e in sl.E[0])
    _FIRST[sf] = E1
    return E1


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
    """Reduce a rational function of C, S modulo C^2 + S^2 = 1, then write C, S as cos, sin."""
    num, den = sp.fraction(sp.together(e))
    G = [C_sym**2 + S_sym**2 - 1]
    _, num_r = sp.reduced(sp.expand(num), G, S_sym, C_sym)
    _, den_r = sp.reduced(sp.expand(den), G, S_sym, C_sym)
    back = {C_sym: sp.cos(chi_sym), S_sym: sp.sin(chi_sym)}
    return sp.expand(num_r.xreplace(back)) / sp.factor(den_r.xreplace(back))


def slow_flow(model: ImpactOscillator, n: int, order: int = 1) -> tuple:
    """Averaged equations ``((E_A1, E_chi1), (E_A2, E_chi2), ...)`` up to ``order``.

    In A, chi and the model's own symbols (eps = 1, nu = n - Omega, r = 1 - R put back).
    Order 1 is the exact structured average of the (A, chi) form; order >= 2 averages the
    embedded (A, cos chi, sin chi) form (:func:`embedded_standard_form`) and maps back with
    ``E_chi = C E_S - S E_C``.
    """
    ff = forced_standard_form(model, n, order=1)
    key = ("slow", ff.standard_form, order)
    if key in _SLOW:
        return _SLOW[key]
    out = [tuple(sp.expand(ff.to_physical(e)) for e in first_order(ff.standard_form))]
    if order >= 2:
        sl = average(embedded_standard_form(ff, order), order, method="structured")
        for k in range(2, order + 1):
            EA, EC, ES = sl.E[k - 1]
            EA = _reduce_circle(EA)
            EX = _reduce_circle(C_sym * ES - S_sym * EC)
            out.append((ff.to_physical(EA), ff.to_physical(EX)))
    _SLOW[key] = tuple(out)
    return _SLOW[key]
