"""First-order resonances and the averaged slow flow of a forced model, to any order.

The standard form in (A, chi) comes from :func:`vibroimpact.transform.forced.forced_standard_form`
(the chain unfold -> van der Pol -> slow phase); Omega ~ n is a resonance when the slow phase chi
survives in E_1 (the averaged forcing is nonzero).  The scan over n averages one form, that of
n = 1, and shifts its chi part to each n (exact integrals, see ``_scan``).  Every order is the
exact structured average of the form of n (chi enters through cos chi, sin chi only).
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from ..averaging import average
from ..errors import TransformError
from ..forms import StandardForm, chi_sym, psi_sym
from ..model import ImpactOscillator
from ..transform.forced import C_sym, S_sym, forced_standard_form, model_key, nu_sym

__all__ = ["MAX_INDEX", "MAX_SCAN_INDEX", "Resonance", "first_order", "resonances",
           "resonances_at", "slow_flow"]

#: the highest resonance index accepted anywhere (``average --n``, the response of a forced model)
MAX_INDEX = 12
#: the highest ``max_index`` of :func:`resonances` (about 10 ms per index)
MAX_SCAN_INDEX = 256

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
_SCAN: dict = {}


def _resonance(model, n):
    """The :class:`Resonance` at index n, or None when the averaged forcing vanishes."""
    key = (model_key(model), n)
    if key not in _RES:
        scan = _scan(model)
        if scan is None:  # the general route: the standard form of this n, averaged
            ff = forced_standard_form(model, n, order=1)
            E1, c = first_order(ff.standard_form), ff.omega_factor
            forcing = tuple(_chi_part(e) for e in E1)
        else:
            E1, forcing, c = scan(n)
        _RES[key] = (Resonance(n, float(sp.Integer(n) / c), E1, forcing)
                     if any(f != 0 for f in forcing) else None)
    return _RES[key]


def _scan(model):
    """E_1 as a function of n from the form of n = 1, or None when it does not apply.

    With ``Omega t = psi - chi_1`` (n = 1) and ``Omega t = n psi - chi`` (index n), the exact
    right-hand sides of index n are those of n = 1 with ``chi_1 = chi - (n - 1) psi``, provided
    Omega itself does not appear in A', theta' (only through Omega t): then
    ``f_1 = (A', nu + n theta')`` at first order
    (:func:`vibroimpact.transform.forced.slow_phase`).  Averaging splits into the chi-free
    part, ``E_1(1)`` with the theta' share of E_chi scaled by n, and the chi part: on each
    piece ``psi in (0, pi), (pi, 2 pi)`` (where ``sgn(sin psi) = +-1``) it is a sum
    ``c e^{i s chi_1} e^{i m psi}``, whose average after the shift is the exact integral of
    ``e^{i (m - s (n - 1)) psi}`` over the piece.
    """
    key = model_key(model)
    if key not in _SCAN:
        _SCAN[key] = _build_scan(model)
    return _SCAN[key]


_PIECES = ((sp.Integer(0), sp.pi, 1), (sp.pi, 2 * sp.pi, -1))


def _build_scan(model):
    ff = forced_standard_form(model, 1, order=1)
    sf = ff.standard_form
    if ff.omega in (ff.A_dot.free_symbols | ff.theta_dot.free_symbols) or len(sf.f) != 1:
        return None
    fA, fC = sf.f[0]
    if sp.expand(fC - _chi_part(fC)).coeff(nu_sym) != 1:
        return None
    sgn, absin = sp.sign(sp.sin(psi_sym)), sp.Abs(sp.sin(psi_sym))
    parts = []  # per component: [(a, b, {(s, m): coefficient})] over the pieces
    for f in (_chi_part(fA), _chi_part(fC)):
        pieces = []
        for a, b, sg in _PIECES:
            e = f.xreplace({sgn: sg, absin: sg * sp.sin(psi_sym)})
            terms = _exponentials(e)
            if terms is None:
                return None
            pieces.append((a, b, terms))
        parts.append(pieces)
    c = ff.omega_factor

    def chi_part(n):
        out = []
        for k, pieces in enumerate(parts):
            total = sp.S.Zero
            for a, b, terms in pieces:
                for (s, m), coef in terms.items():
                    j = m - s * (n - 1)  # psi frequency after chi_1 = chi - (n - 1) psi
                    integral = (b - a) if j == 0 else (sp.exp(sp.I * j * b)
                                                       - sp.exp(sp.I * j * a)) / (sp.I * j)
                    total += coef * integral * sp.exp(sp.I * s * chi_sym)
            # E_chi holds n theta' (f_chi = nu + n theta')
            total *= n if k == 1 else 1
            out.append(sp.expand(sp.expand(total / (2 * sp.pi)).rewrite(sp.cos), complex=True))
        return tuple(out)

    # the chi-free part of E_1(1): the engine's average minus the chi part (chi-free once the
    # products of cos chi, sin chi are reduced); theta' scaled by n in E_chi
    E1A, E1C = first_order(sf)
    chi1 = chi_part(1)
    free = tuple(sp.expand(sp.expand_trig(e - x)) for e, x in zip((E1A, E1C - nu_sym), chi1,
                                                                  strict=True))
    if any(f.has(chi_sym, psi_sym) for f in free):
        return None

    def at(n):
        chi = chi_part(n)
        E1 = (sp.expand(free[0] + chi[0]), sp.expand(nu_sym + n * free[1] + chi[1]))
        return E1, chi, c

    return at


def _exponentials(e):
    """``{(s, m): c}`` with ``e = sum c e^{i s chi} e^{i m psi}`` (c free of psi, chi), or None
    when e is not a trigonometric polynomial in psi, chi."""
    out: dict = {}
    for term in sp.Add.make_args(sp.expand(sp.expand(e).rewrite(sp.exp))):
        s = m = 0
        coef = sp.S.One
        for fac in sp.Mul.make_args(term):
            base, ex = fac.as_base_exp()
            if isinstance(base, sp.exp) or base == sp.E:
                arg = sp.expand((base.args[0] if base != sp.E else 1) * ex / sp.I)
                ks, km = arg.coeff(chi_sym), arg.coeff(psi_sym)
                if sp.expand(arg - ks * chi_sym - km * psi_sym) != 0 or not (
                        ks.is_integer and km.is_integer):
                    return None
                s, m = s + int(ks), m + int(km)
            elif fac.has(psi_sym, chi_sym):
                return None
            else:
                coef *= fac
        out[(s, m)] = out.get((s, m), sp.S.Zero) + coef
    return out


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

    n is resonant when the slow phase chi survives in E_1 (the averaged forcing is nonzero);
    ``Resonance.E1`` equals the first-order average of ``forced_standard_form(model, n)``.  For
    ``forced-stop`` this finds n = 2, 4, 6, ...: the unfolding multiplies the forcing by sgn z,
    and ``sgn(sin psi) cos psi`` has only even harmonics.  Cached per model structure
    (equation, stops, parameter declarations), not per parameter value.

    Parameters
    ----------
    max_index : int
        Highest index scanned, 1 <= max_index <= :data:`MAX_SCAN_INDEX` (``MAX_INDEX`` is the
        limit of the command line and of the response).
    """
    if (isinstance(max_index, bool) or not isinstance(max_index, int)
            or not 1 <= max_index <= MAX_SCAN_INDEX):
        raise TransformError(f"max_index must be an integer in [1, {MAX_SCAN_INDEX}], got "
                             f"{max_index!r}")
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
