"""``average``: the one entry point of the averaging stage (Eq. 10, Sec. 5.1 and beyond)."""

from __future__ import annotations

from functools import lru_cache

from vibroimpact.errors import AveragingError

from .generic import GenericBackend, IntegrationFailed
from .nth_order import GAUGES, average_recursion
from .numeric import numeric_first_order
from .piecewise import NotTrigPolynomial, TrigBackend
from .slow_flow import SlowFlow
from .standard_form import StandardForm

__all__ = ["average", "clear_cache"]

METHODS = ("auto", "structured", "generic", "numeric")


def average(sf: StandardForm, order: int = 1, *, method: str = "auto",
            gauge: str = "zero-mean") -> SlowFlow:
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
        class); ``"numeric"``: quadrature (order 1 only; e.g. Eq. 54).  ``"auto"`` (default)
        tries ``"structured"``, then ``"numeric"`` at order 1 or ``"generic"`` above.  The
        result says which one was used (:attr:`SlowFlow.method`).
    gauge : str, optional
        Convention for the free functions c_k(x1) of Eq. (68); default ``"zero-mean"``: every
        u_k has zero mean over a full period, jumps included.  See
        :data:`vibroimpact.averaging.nth_order.GAUGES`.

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
    return _average_cached(sf, order, method, gauge)


def clear_cache() -> None:
    """Forget all cached slow flows."""
    _average_cached.cache_clear()


def _symbols(sf):
    return set(sf.x) | set(sf.parameters)


def _run(sf, order, backend, gauge, name):
    E, u = average_recursion(sf, order, backend, gauge=gauge)
    E_expr = tuple(tuple(backend.scalar_expr(c) for c in row) for row in E)
    u_expr = tuple(tuple(tuple(backend.piece_expr(pc) for pc in comp) for comp in uk)
                   for uk in u)
    return SlowFlow(standard_form=sf, order=order, E=E_expr, u=u_expr, method=name, gauge=gauge)


@lru_cache(maxsize=256)
def _average_cached(sf, order, method, gauge):
    reasons = []
    if method in ("auto", "structured"):
        try:
            return _run(sf, order, TrigBackend(sf.phi, _symbols(sf)), gauge, "structured")
        except NotTrigPolynomial as exc:
            if method == "structured":
                raise AveragingError(f"structured averaging impossible: {exc}") from exc
            reasons.append(f"structured: {exc}")
    # "auto" goes to quadrature at first order (sympy.integrate rarely succeeds where the
    # structured class fails, e.g. Eq. 54, and may take long); above first order it tries sympy.
    if method == "generic" or (method == "auto" and order > 1):
        try:
            return _run(sf, order, GenericBackend(sf.phi, _symbols(sf)), gauge, "generic")
        except IntegrationFailed as exc:
            if method == "generic":
                raise AveragingError(f"generic symbolic averaging failed: {exc}") from exc
            reasons.append(f"generic: {exc}")
    try:
        E = numeric_first_order(sf, order)
    except AveragingError as exc:
        raise AveragingError(f"{exc}; tried: {'; '.join(reasons)}") from exc
    return SlowFlow(standard_form=sf, order=order, E=tuple(tuple(r) for r in E), u=(),
                    method="numeric", gauge=gauge)
