"""``average``: the one entry point of the averaging stage (Eq. 10, Sec. 5.1 and beyond)."""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import sympy as sp

from ..errors import AveragingError, IntegrationFailed, NotTrigPolynomial
from ..forms import StandardForm
from .generic import GenericBackend
from .nth_order import GAUGES, average_recursion
from .numeric import numeric_average, numeric_first_order
from .piecewise import TrigBackend
from .slow_flow import SlowFlow

__all__ = ["average", "clear_cache", "MAX_ORDER", "check_order", "estimate_seconds",
           "angle_variables"]

METHODS = ("auto", "structured", "generic", "numeric")

#: the highest order averaged without ``allow_long=True``: the cost of the recursion grows
#: about 2.8x per order (oscillator-stop, structured: order 5 ~ 11 s, 6 ~ 27 s, 7 ~ 80 s;
#: order 10 would take about half an hour)
MAX_ORDER = 6
#: orders from which a progress bar (tqdm, on stderr) is shown while averaging
PROGRESS_ORDER = 4


def estimate_seconds(sf, order: int) -> float:
    """A rough wall-time estimate of ``average(sf, order)`` with the structured backend.

    ``sf`` is a StandardForm or its number of states.  Scaled from the measured
    oscillator-stop (2 states): ~11 s at order 5 and a factor 2.8 per order, times
    (states/2)**2 for the larger sets of x-derivatives; the number and size of the terms change
    it by a small factor either way.
    """
    n = sf if isinstance(sf, int) else sf.n
    return 11.0 * 2.8 ** (order - 5) * max(n / 2, 1.0) ** 2


def check_order(order: int, *, allow_long: bool = False, states=2) -> None:
    """Refuse ``order > MAX_ORDER`` unless ``allow_long`` (an AveragingError with the estimate
    for a form of ``states`` states, or that StandardForm); callable before any work."""
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise AveragingError(f"order must be an integer >= 1, got {order!r}")
    if order > MAX_ORDER and not allow_long:
        raise AveragingError(
            f"order {order} is above the maximum order {MAX_ORDER}: it would take about "
            f"{_duration(estimate_seconds(states, order))} (the cost grows about 2.8x per "
            "order); pass allow_long=True (CLI: --force) to go on")


def average(sf: StandardForm, order: int = 1, *, method: str = "auto",
            gauge: str = "zero-mean", allow_long: bool = False) -> SlowFlow:
    r"""Average a standard form with small jumps to order N.

    Computes the slow flow (Eq. 60) ``dx1/dphi = eps E_1(x1) + ... + eps**N E_N(x1)`` and the
    near-identity terms u_k = x_{k+1} of ``x = x1 + eps x_2(x1, phi) + ...`` (Eq. 59) for the
    standard form (58).  ``E_1 = <f_1> + g_1/pi`` (Eq. 10, 66); ``E_2`` is Eq. (67); the general
    recursion is in :mod:`vibroimpact.averaging.nth_order` and ``docs/averaging.md``.

    Parameters
    ----------
    sf : StandardForm
    order : int, optional
        N >= 1 (default 1).
    method : {"auto", "structured", "generic", "numeric"}, optional
        ``"structured"``: exact averaging of piecewise trigonometric polynomials with rational
        coefficients (fast); ``"generic"``: ``sympy.integrate`` on every smooth piece (slow, wider
        class); ``"numeric"``: quadrature at the requested point, any order (e.g. Eq. 54; E_k and,
        from order 2, the near-identity terms u_k as implemented functions, see
        :mod:`vibroimpact.averaging.numeric`).  ``"auto"`` (default) tries ``"structured"``;
        then, above first order and only if every phi-dependence of the terms is polynomial in
        phi, sin and cos of affine arguments (where ``sympy.integrate`` is likely to succeed),
        ``"generic"``; otherwise (and if that fails) ``"numeric"``.  The result says which one was
        used (:attr:`SlowFlow.method`).
    gauge : str, optional
        Convention for the free functions c_k(x1) of Eq. (68); default ``"zero-mean"``: every
        u_k has zero mean over a full period, jumps included.  See
        :data:`vibroimpact.averaging.nth_order.GAUGES`.
    allow_long : bool, optional
        Average above :data:`MAX_ORDER` (refused by default: the cost grows about 2.8x per
        order, see :func:`estimate_seconds`).  From order :data:`PROGRESS_ORDER` a progress
        bar (tqdm, on stderr) shows the orders done; Ctrl-C interrupts.

    Returns
    -------
    SlowFlow

    Raises
    ------
    AveragingError
        Bad arguments, or the requested method cannot average this standard form.

    Notes
    -----
    Results are cached on ``(sf, order, method, gauge)`` (a ``StandardForm`` is a hashable
    frozen dataclass), so a repeated call costs a dictionary look-up.
    """
    if not isinstance(sf, StandardForm):
        inner = getattr(sf, "standard_form", None)  # a Transformed (vibroimpact.transform)
        if not isinstance(inner, StandardForm):
            raise AveragingError(f"average needs a StandardForm (or the result of "
                                 f"vibroimpact.transform), got {type(sf).__name__}")
        sf = inner
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise AveragingError(f"order must be an integer >= 1, got {order!r}")
    if method not in METHODS:
        raise AveragingError(f"method must be one of {METHODS}, got {method!r}")
    if gauge not in GAUGES:
        raise AveragingError(f"gauge must be one of {GAUGES}, got {gauge!r}")
    check_order(order, allow_long=allow_long, states=sf)
    sl = _average_cached(sf, order, method, gauge)
    if sl.standard_form.provenance != sf.provenance:
        # an equal form from elsewhere (the provenance is not part of equality): the same
        # averages and compiled functions, this form's provenance
        sl = replace(sl, standard_form=sf, provenance=_provenance(sf, order, sl.method, gauge),
                     _cache=sl._cache)
    return sl


def _duration(sec: float) -> str:
    if sec < 120:
        return f"{sec:.0f} s"
    if sec < 7200:
        return f"{sec / 60:.0f} min"
    return f"{sec / 3600:.0f} h"


class _Progress:
    """A tqdm bar over the orders of the recursion, shown for long averaging only."""

    def __init__(self, sf, order):
        self.bar = None
        if order >= PROGRESS_ORDER:
            from tqdm.auto import tqdm

            est = _duration(estimate_seconds(sf, order))
            self.bar = tqdm(total=order, unit="order", leave=False,
                            desc=f"averaging to order {order} (about {est})")

    def __call__(self, k):
        if self.bar is not None:
            self.bar.update(1)

    def close(self):
        if self.bar is not None:
            self.bar.close()


def clear_cache() -> None:
    """Forget all cached slow flows."""
    _average_cached.cache_clear()


def _symbols(sf):
    return set(sf.x) | set(sf.parameters)


def angle_variables(sf: StandardForm) -> tuple:
    """The state variables that enter f and g only through cos and sin of integer multiples
    (e.g. the slow phase chi of a forced form): the structured backend averages them exactly
    with cos and sin as coefficients (their zero-mean gauge is the one of x itself)."""
    out = []
    terms = [sp.sympify(e) for row in sf.f + sf.jump_terms for e in row]
    for x in sf.x:
        seen = False
        for e in terms:
            if not e.has(x):
                continue
            trig = [t for t in e.atoms(sp.sin, sp.cos) if t.has(x)]
            if any(not sp.diff(t.args[0], x).is_Integer for t in trig):
                break
            if e.xreplace({t: sp.Dummy() for t in trig}).has(x):
                break
            seen = seen or bool(trig)
        else:
            if seen:
                out.append(x)
    return tuple(out)


def _provenance(sf, order, name, gauge):
    return sf.provenance.replace(method=name, order=order,
                                 options={"chain": sf.provenance.method, "gauge": gauge})


def _result(sf, order, E, u, name, gauge, message=""):
    return SlowFlow(standard_form=sf, order=order, E=E, u=u, method=name, gauge=gauge,
                    status="numeric" if name == "numeric" else "ok", message=message,
                    provenance=_provenance(sf, order, name, gauge))


def _run(sf, order, backend, gauge, name):
    bar = _Progress(sf, order)
    try:
        E, u = average_recursion(sf, order, backend, gauge=gauge, progress=bar)
    finally:
        bar.close()
    E_expr = tuple(tuple(backend.scalar_expr(c) for c in row) for row in E)
    u_expr = tuple(tuple(tuple(backend.piece_expr(pc) for pc in comp) for comp in uk)
                   for uk in u)
    return _result(sf, order, E_expr, u_expr, name, gauge)


def _not_trig_polynomial_in_phi(sf, order):
    """Why sympy.integrate is unlikely to give the averages in closed form, or None.

    The generic backend is worth trying (above first order) only when every piece of f_1..f_N
    is a polynomial in phi, sin(a phi + b) and cos(a phi + b) (any coefficients in x and the
    parameters: e.g. sqrt(A) cos(phi) or cos(phi + pi/3), outside the structured class).  A
    square root, power or quotient of a phi-dependent expression (Eq. 54's sqrt(2E - z**2),
    1/(2 + cos phi)) sends ``"auto"`` straight to quadrature instead of a minutes-long
    ``sympy.integrate`` that would most likely fail.
    """
    phi = sf.phi
    for m in range(1, order + 1):
        for p, row in enumerate(sf.pieces(m)):
            for i, e in enumerate(row):
                e = sp.sympify(e)
                if not e.has(phi):
                    continue
                reps = {}
                for t in e.atoms(sp.sin, sp.cos):
                    if not t.has(phi):
                        continue
                    arg = t.args[0]
                    slope = sp.diff(arg, phi)
                    if slope.free_symbols or sp.diff(slope, phi) != 0:
                        return f"f{m}[{sf.names[i]}] has {t}, not of an affine argument in {phi}"
                    reps[t] = sp.Dummy()
                if not e.xreplace(reps).is_polynomial(phi, *reps.values()):
                    return (f"f{m}[{sf.names[i]}] on {sf.intervals[p]} is not a polynomial in "
                            f"{phi}, sin and cos: {e}")
    return None


@lru_cache(maxsize=256)
def _average_cached(sf, order, method, gauge):
    reasons = []
    if method in ("auto", "structured"):
        try:
            backend = TrigBackend(sf.phi, _symbols(sf), angles=angle_variables(sf))
            return _run(sf, order, backend, gauge, "structured")
        except NotTrigPolynomial as exc:
            if method == "structured":
                raise AveragingError(f"structured averaging impossible: {exc}") from exc
            reasons.append(f"structured: {exc}")
    # "auto" goes to quadrature at first order (sympy.integrate rarely succeeds where the
    # structured class fails, e.g. Eq. 54, and may take long); above first order it tries sympy
    # only on polynomial-trigonometric terms (fast, and likely to integrate in closed form).
    skip = None
    if method == "auto" and order > 1:
        skip = _not_trig_polynomial_in_phi(sf, order)
        if skip is not None:
            reasons.append(f"generic: not tried, {skip}")
    if method == "generic" or (method == "auto" and order > 1 and skip is None):
        try:
            return _run(sf, order, GenericBackend(sf.phi, _symbols(sf)), gauge, "generic")
        except IntegrationFailed as exc:
            if method == "generic":
                raise AveragingError(f"generic symbolic averaging failed: {exc}") from exc
            reasons.append(f"generic: {exc}")
    try:
        if order == 1:
            E, u = numeric_first_order(sf, 1), ()
        else:
            E, u = numeric_average(sf, order, gauge)
    except AveragingError as exc:
        raise AveragingError(f"{exc}; tried: {'; '.join(reasons)}") from exc
    u = tuple(tuple(tuple(comp) for comp in uk) for uk in u)
    why = "; ".join(reasons) or "quadrature asked for"
    return _result(sf, order, tuple(tuple(r) for r in E), u, "numeric", gauge,
                   message=f"E_k by quadrature at the requested point (no closed form: {why})")
