"""Quadrature fallback: first-order averages (Eq. 10) of terms with no usable closed form.

When neither the structured backend nor ``sympy.integrate`` produce a closed form, the averages
``E_1 = <f_1> + g_1/pi`` are returned as sympy *implemented functions* of the slow variables and the
parameters: they print as ``E1_A(A, h1, ...)``, and :meth:`SlowFlow.lambdify` evaluates them by
adaptive Gauss-Kronrod quadrature (``scipy.integrate.quad``) over every smooth piece.
"""

from __future__ import annotations

import numpy as np
import sympy as sp
from scipy import integrate as _integrate
from sympy.utilities.lambdify import implemented_function

from vibroimpact.errors import AveragingError

__all__ = ["numeric_first_order"]


def numeric_first_order(sf, order: int):
    """Numeric E_1 as implemented sympy functions; no near-identity terms.

    Parameters
    ----------
    sf : StandardForm
    order : int
        Must be 1 (higher orders need x-derivatives of the quadratures; not implemented).

    Returns
    -------
    E : list of list of sympy expressions (calls of implemented functions)
    """
    if order != 1:
        raise AveragingError(
            f"order={order}: the quadrature fallback is implemented for order 1 only; terms of "
            "this standard form have no closed-form average (bring them to trigonometric-"
            "polynomial form, or average to first order)")
    phi = sf.phi
    args = tuple(sf.x) + tuple(sf.parameters)
    pieces = sf.pieces(1)
    intervals = [(float(lo), float(hi)) for lo, hi in sf.intervals]
    g1 = sf.g_k(1)
    E = []
    for i, name in enumerate(sf.names):
        fns = [sp.lambdify((phi, *args), pc[i], "math") for pc in pieces]
        gfn = sp.lambdify(args, g1[i], "math")

        def scalar(*vals, _fns=fns, _gfn=gfn):
            tot = 2.0 * float(_gfn(*vals))
            for fn, (lo, hi) in zip(_fns, intervals, strict=True):
                val, _err = _integrate.quad(lambda p, _fn=fn: _fn(p, *vals), lo, hi,
                                            epsabs=1e-13, epsrel=1e-12, limit=200)
                tot += val
            return tot / (2.0 * np.pi)

        vec = np.vectorize(scalar, otypes=[float])

        def impl(*vals, _vec=vec, _scalar=scalar):
            if all(np.ndim(v) == 0 for v in vals):
                return _scalar(*(float(v) for v in vals))
            return _vec(*vals)

        fn = implemented_function(sp.Function(f"E1_{name}"), impl)
        E.append(fn(*args))
    return [E]
