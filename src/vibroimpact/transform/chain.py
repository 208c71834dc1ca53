"""``transform(model)``: from an impact oscillator to the standard form (9)/(58) and back.

A chain is an unfolding (``unfold-lower``, ``unfold-upper``, ``clearance``) followed by a
slow-variable transformation (``van-der-pol``, ``velocity``, ``energy``); see
:mod:`~vibroimpact.transform.unfold` and :mod:`~vibroimpact.transform.slow_variables`.  A forced
model (t in F) adds the slow phase ``chi = n psi - Omega t`` for the resonance index n
(:mod:`~vibroimpact.transform.forced`).
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field, replace

import numpy as np
import sympy as sp

from ..catalog.multibody import MultibodyOscillator
from ..errors import TransformError, TransformInputError
from ..forms import StandardForm, eps_sym, safe_lambdify
from ..model import ImpactOscillator, t_sym
from ..results import Provenance, Result
from .ballistic import BALLISTIC_CHAINS, ballistic_form, is_ballistic
from .forced import forced_standard_form
from .forced_clearance import clearance_slow_form, clearance_standard_form
from .free_clearance import free_clearance_slow_form, free_clearance_standard_form, is_free_flight
from .ordering import auto_chain, ordering_of
from .slow_variables import BUILDERS, SLOW_FORMS, SlowForm, make_standard_form
from .unfold import UNFOLDINGS, Unfolded, centre_clearance, unfold

__all__ = ["Transformed", "transform", "CHAINS", "CLEARANCE_CHAIN", "FREE_CLEARANCE_CHAIN"]

#: the chain of a forced symmetric clearance (:mod:`vibroimpact.transform.forced_clearance`)
CLEARANCE_CHAIN = ("clearance", "action-angle", "slow-phase")
#: the chain of a forced free mass in a clearance (:mod:`vibroimpact.transform.free_clearance`)
FREE_CLEARANCE_CHAIN = ("clearance", "velocity", "slow-phase")

#: the chains that make sense, with the model class each is meant for
CHAINS = {
    ("unfold-lower", "van-der-pol"): "one lower stop near the equilibrium, quasi-linear flight "
                                     "(Sec. 4.1)",
    ("unfold-upper", "van-der-pol"): "one upper stop near the equilibrium, quasi-linear flight "
                                     "(Sec. 4.3, 5.2)",
    ("clearance", "velocity"): "symmetric clearance, (nearly) free flight (Sec. 4.2)",
    ("clearance", "energy"): "symmetric clearance, quasi-conservative flight (Sec. 4.4)",
    ("unfold-lower", "van-der-pol", "slow-phase"): "forced, one lower stop: slow phase "
                                                   "chi = n psi - Omega t (Omega near n)",
    ("unfold-upper", "van-der-pol", "slow-phase"): "forced, one upper stop: slow phase "
                                                   "chi = n psi - Omega t (Omega near n)",
    CLEARANCE_CHAIN: "forced, symmetric clearance: action-angle (alpha, phi) of the unfolded "
                     "flight, slow phase chi = n phi - Omega t, resonance zone "
                     "alpha = alpha_r + eps xi (eps = sqrt(small), Omega near n omega(a))",
    **{c: f"forced, one {side} stop, ballistic flight (a ball on a vibrating table): take-off "
          "speed V and the angle phi of each flight, slow phase chi = 2 n phi - Omega t, "
          "resonance zone V = V_r + eps xi (eps = sqrt(small), flight time near n T)"
       for side, c in BALLISTIC_CHAINS.items()},
    FREE_CLEARANCE_CHAIN: "forced free mass in a symmetric clearance (e.g. a moving clearance): "
                          "velocity w = z', slow phase chi = n z - Omega t, resonance zone "
                          "w = Omega/n + eps xi (eps = sqrt(small))",
}

_GL_X, _GL_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True, eq=False)
class Transformed(Result):
    """A model brought to the standard form (9)/(58), with the maps back to (t, s, s').

    Attributes
    ----------
    model : ImpactOscillator
    chain : tuple of str
        E.g. ``("unfold-lower", "van-der-pol")``.
    standard_form : StandardForm
        ``dx/dphi = eps f1 + eps**2 f2 + ...``, ``x+ - x- = eps g1 + ...`` at phi0 + j pi, in the
        model's parameter symbols ``Symbol(name, real=True)`` (evaluate with eps = 1).
    eps : sympy.Symbol
        The bookkeeping symbol.
    small : tuple of str
        The parameters declared small (a restitution name R means 1 - R is small).
    z_system : Unfolded
        The unfolded system: ``z_system.unfolding`` (s = ...), ``z_system.equation`` (z''),
        ``z_system.jump`` (z'+ - z'-), ``z_system.text()``.
    inverse : dict
        ``{"s": ..., "v": ...}``: s and s' as sympy expressions of x and phi.
    time : tuple
        ``("explicit", t(x, phi))`` or ``("rate", dt/dphi(x, phi))``.
    rhs, jump : tuple of sympy.Expr
        The *exact* transformed system (before the eps-expansion): ``dx/dphi = rhs`` between
        jumps and ``x+ - x- = jump(x-)`` at ``phi = jump_phase + j pi``.
    jump_phase : sympy.Expr
    order : int
        Number of eps-orders kept in the standard form.
    details : dict
        Intermediate results for display (A', theta', V(z), ...).
    jump_odd : tuple of sympy.Expr or None
        Alternating jumps: the exact jump at ``jump_phase + (2 j + 1) pi``, ``jump`` being the
        one at ``jump_phase + 2 j pi`` (e.g. a clearance with different potentials at its
        stops); None when every jump is ``jump``.
    status, message : str
        The result convention (``"ok"``).
    provenance : Provenance
        The model, the chain as ``method`` (e.g. ``"unfold-lower -> van-der-pol"``), the order,
        and ``options`` ``small`` (and ``n`` for a forced model).
    """

    model: ImpactOscillator
    chain: tuple
    standard_form: StandardForm
    eps: sp.Symbol
    small: tuple
    z_system: Unfolded
    inverse: dict
    time: tuple
    rhs: tuple
    jump: tuple
    jump_phase: sp.Expr
    order: int
    details: dict = field(default_factory=dict)
    jump_odd: tuple | None = None
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, repr=False)
    _form: SlowForm | None = field(default=None, repr=False)
    _cache: dict = field(default_factory=dict, repr=False)

    # ------------------------------------------------------------------ numeric helpers
    @property
    def x(self) -> tuple:
        return self.standard_form.x

    @property
    def phi(self) -> sp.Symbol:
        return self.standard_form.phi

    def _values(self) -> dict:
        return {p.symbol: float(self.model.values[p.name]) for p in self.model.parameters}

    def _fn(self, key, expr):
        """``f(*x, phi)`` of ``expr`` at the model's parameter values.

        The expression is compiled once with the parameters as trailing arguments; the cache
        is shared by every rebinding of this transformation to new values (same structure,
        see :func:`vibroimpact.analysis.predict.transformed`), so a parameter sweep does not
        compile again.
        """
        f = self._cache.get(key)
        if f is None:
            syms = tuple(p.symbol for p in self.model.parameters)
            f = self._cache[key] = safe_lambdify((*self.x, self.phi, *syms), expr,
                                                 modules=[{"sign": _sign_right}, "numpy"])
        pv = tuple(float(self.model.values[p.name]) for p in self.model.parameters)

        def bound(*a):
            return f(*a, *pv)

        return bound

    def _eval(self, key, expr, x, phi):
        out = self._fn(key, expr)(*x, phi)
        return np.broadcast_to(np.asarray(out, dtype=float), np.shape(phi)).copy()

    def numeric_rhs(self):
        """``f(phi, x) -> dx/dphi`` of the exact transformed system (parameters bound)."""
        fs = [self._fn(("rhs", i), r) for i, r in enumerate(self.rhs)]

        def f(phi, x):
            return np.array([float(fi(*x, phi)) for fi in fs])

        return f

    def numeric_jump(self, odd: bool = False):
        """``j(x-) -> x+ - x-`` of the exact transformed system (parameters bound); with
        ``odd`` the jump at ``jump_phase + (2 j + 1) pi`` (the same unless ``jump_odd``)."""
        if odd and self.jump_odd is not None:
            fs = [self._fn(("jump_odd", i), r) for i, r in enumerate(self.jump_odd)]
        else:
            fs = [self._fn(("jump", i), r) for i, r in enumerate(self.jump)]

        def j(x):
            return np.array([float(fi(*x, 0.0)) for fi in fs])

        return j

    def to_original(self, x, phi, t0: float = 0.0):
        """Map standard-form states back to ``(t, s, v)`` of the model (parameters bound).

        Parameters
        ----------
        x : array_like, shape (n_state, N)
        phi : array_like, shape (N,), monotone
        t0 : float
            Time at ``phi[0]`` for the "rate" kind (ignored by the "explicit" kind).

        Returns
        -------
        t, s, v : ndarray, shape (N,)

        Notes
        -----
        For the "rate" kind, ``t = t0 + int dt/dphi`` with 8-point Gauss-Legendre on every
        sample interval, x interpolated (cubic spline) inside every smooth piece between the
        jumps; a sample interval that contains a jump is split at it.  Accuracy needs at least a
        few samples per piece; exact when x is constant on each piece.
        """
        phi = np.atleast_1d(np.asarray(phi, dtype=float))
        x = np.asarray(x, dtype=float).reshape(len(self.x), -1)
        if x.shape[1] != phi.shape[0]:
            raise TransformError(f"x has {x.shape[1]} samples but phi has {phi.shape[0]}")
        s = self._eval("s", self.inverse["s"], x, phi)
        v = self._eval("v", self.inverse["v"], x, phi)
        kind, expr = self.time
        if kind == "explicit":
            t = self._eval("t", expr, x, phi)
        else:
            t = self._integrate_time(x, phi, float(t0))
        return t, s, v

    def _integrate_time(self, x, phi, t0):
        n = phi.shape[0]
        if n == 1:
            return np.array([t0])
        d = np.diff(phi)
        if np.all(d >= 0):
            return t0 + self._time_increasing(x, phi)
        if np.all(d <= 0):
            tr = self._time_increasing(x[:, ::-1], phi[::-1])[::-1]
            return t0 - (tr[0] - tr)
        raise TransformError("phi must be monotone for to_original")

    def _time_increasing(self, x, phi):
        from scipy.interpolate import CubicSpline, make_interp_spline

        phi0 = float(self.jump_phase)
        rate = self._fn("rate", self.time[1])
        piece = np.floor((phi - phi0) / np.pi + 1e-12).astype(int)
        interps = {}
        for j in np.unique(piece):
            idx = np.nonzero(piece == j)[0]
            pj, xj = phi[idx], x[:, idx]
            keep = np.concatenate(([True], np.diff(pj) > 0))
            pj, xj = pj[keep], xj[:, keep]
            if len(pj) >= 6:
                interps[j] = make_interp_spline(pj, xj, k=5, axis=1)
            elif len(pj) >= 4:
                interps[j] = CubicSpline(pj, xj, axis=1, extrapolate=True)
            elif len(pj) >= 2:
                interps[j] = _Linear(pj, xj)
            else:
                interps[j] = (lambda p, c=xj[:, 0]: np.repeat(c[:, None], np.size(p), axis=1))

        def quad(j, a, b):
            """int_a^b rate(x_j(phi), phi) dphi, vectorized over arrays a, b."""
            a, b = np.atleast_1d(a), np.atleast_1d(b)
            nodes = (a[:, None] + (b - a)[:, None] * (_GL_X[None, :] + 1) / 2).ravel()
            xs = np.asarray(interps[j](nodes)).reshape(x.shape[0], -1)
            r = np.broadcast_to(np.asarray(rate(*xs, nodes), dtype=float), nodes.shape)
            return ((b - a) / 2) * (r.reshape(len(a), -1) @ _GL_W)

        dt = np.zeros(len(phi) - 1)
        same = piece[1:] == piece[:-1]
        for j in np.unique(piece[:-1][same]):
            sel = np.nonzero(same & (piece[:-1] == j))[0]
            dt[sel] = quad(j, phi[sel], phi[sel + 1])
        for i in np.nonzero(~same)[0]:
            ja, jb = piece[i], piece[i + 1]
            b1 = phi0 + (ja + 1) * np.pi
            bm = phi0 + jb * np.pi
            tot = quad(ja, phi[i], b1)[0] + quad(jb, bm, phi[i + 1])[0]
            if jb > ja + 1:  # whole pieces without samples: x of the left sample, frozen
                tot += quad(ja, b1, bm)[0]
            dt[i] = tot
        return np.concatenate(([0.0], np.cumsum(dt)))

    def from_original(self, t, s, v, *, phi_ref=None):
        """Map model states ``(t, s, s')`` to standard-form ``(x, phi)`` (parameters bound).

        The branch: for a one-sided unfolding z >= 0 (psi in [0, pi]) unless ``phi_ref`` is
        given, then the branch psi + k pi nearest to ``phi_ref`` (k odd flips the sign of z,
        keeping z- z+ < 0 at impacts); for the clearance z' > 0 (z increases), z in
        [-pi/2, 3pi/2) or the 2 pi-shift nearest to ``phi_ref``.

        Returns
        -------
        x : ndarray, shape (n_state, N); shape (n_state,) for scalar inputs
        phi : ndarray, shape (N,); float for scalar inputs
        """
        scalar = all(np.ndim(a) == 0 for a in (t, s, v))
        t = np.atleast_1d(np.asarray(t, dtype=float))
        s = np.atleast_1d(np.asarray(s, dtype=float))
        v = np.atleast_1d(np.asarray(v, dtype=float))
        t, s, v = np.broadcast_arrays(t, s, v)
        if phi_ref is not None:
            phi_ref = np.broadcast_to(np.asarray(phi_ref, dtype=float), t.shape)
        x, phi = self._form.forward(self._values(), t, s, v, phi_ref)
        x = np.asarray(x, dtype=float).reshape(len(self.x), -1)
        phi = np.asarray(phi, dtype=float).reshape(-1)
        if scalar:
            return x[:, 0], float(phi[0])
        return x, phi

    def rate(self, x, phi):
        """dt/dphi at ``(x, phi)`` (numeric, parameters bound), for the "rate" kind of time."""
        if self.time[0] != "rate":
            raise TransformError(f"chain {self.chain}: time is explicit, t = {self.time[1]}")
        x = np.asarray(x, dtype=float)
        scalar = x.ndim == 1 and np.ndim(phi) == 0
        x = x.reshape(len(self.x), -1)
        phi = np.broadcast_to(np.asarray(phi, dtype=float), (x.shape[1],))
        out = self._eval("rate", self.time[1], x, phi)
        return float(out[0]) if scalar else out

    def validity(self, x) -> list[str]:
        """Messages for the states ``x`` (shape (n_state,) or (n_state, N)) where an assumption
        of the transformation fails (A not >> |Delta|, energy outside Eq. 49, s' >= v_b, ...);
        empty when all hold."""
        x = np.asarray(x, dtype=float).reshape(len(self.x), -1)
        return list(self._form.checks(self._values(), x))

    # ------------------------------------------------------------------ display
    def to_dict(self) -> dict:
        """Plain JSON: the chain, the unfolded system, the standard form and the inverse maps
        as text."""
        u = self.z_system
        return {**self._base_dict(), "chain": list(self.chain), "small": list(self.small),
                "order": self.order,
                "unfolded": {"unfolding": f"s = {u.unfolding.rhs}",
                             "equation": f"z'' = {u.equation}",
                             "jump": f"z'+ - z'- = {u.jump}", "at": u.where},
                "standard_form": self.standard_form.to_dict(),
                "inverse": {k: str(e) for k, e in self.inverse.items()},
                "time": {"kind": self.time[0], "expression": str(self.time[1])}}

    def to_frame(self):
        """The standard form's terms, one row each (:meth:`StandardForm.to_frame`)."""
        return self.standard_form.to_frame()

    def _repr_latex_(self) -> str:
        return self.standard_form._repr_latex_()

    def text(self) -> str:
        lines = [f"model      {self.model.name}", f"chain      {' -> '.join(self.chain)}",
                 f"small      {', '.join(self.small)}"]
        lines += ["", "unfolded system:", *("  " + ln for ln in self.z_system.text().splitlines())]
        lines += ["", "standard form:", *("  " + ln for ln in str(self.standard_form).splitlines())]
        lines += ["", "inverse:"] + [f"  {k} = {e}" for k, e in self.inverse.items()]
        lines.append(f"  {'t' if self.time[0] == 'explicit' else 'dt/d' + str(self.phi)} = "
                     f"{self.time[1]}")
        return "\n".join(lines)

    def __str__(self) -> str:
        return self.text()


def _sign_right(x):
    """sgn with sgn(0) = 1: at psi = j pi exactly, the state after the jump (right limit)."""
    x = np.asarray(x, dtype=float)
    return np.where(x == 0, 1.0, np.sign(x))


class _Linear:
    """Linear interpolation of the rows of ``xj`` over ``pj``, extrapolated linearly."""

    def __init__(self, pj, xj):
        self.pj, self.xj = pj, xj

    def __call__(self, p):
        p = np.asarray(p, dtype=float)
        pj, xj = self.pj, self.xj
        i = np.clip(np.searchsorted(pj, p) - 1, 0, len(pj) - 2)
        w = (p - pj[i]) / (pj[i + 1] - pj[i])
        return xj[:, i] * (1 - w) + xj[:, i + 1] * w


def transform(model: ImpactOscillator, *, small: Sequence[str] | None = None,
              chain: Sequence[str] | None = None, order: int = 2,
              n: int | None = None) -> Transformed:
    r"""Bring an impact oscillator to the standard form with small jumps (Eq. 9, 58).

    Parameters
    ----------
    model : ImpactOscillator or str
        A catalogue model or a user model (e.g. :func:`vibroimpact.load_model`); a string is a
        catalogue name or the path of a TOML model file (default parameter values).  A
        :class:`~vibroimpact.catalog.multibody.MultibodyOscillator` (e.g. the impact damper) is
        transformed through its light-mass limit
        (:meth:`~vibroimpact.catalog.multibody.MultibodyOscillator.light_mass_limit`, a moving
        clearance; ``small`` then names its parameters Xc, Xs, R): the conditions of the limit
        that fail are in the status (``"warning"``) and the message, the limit in
        ``details["light_mass_limit"]``.
    small : sequence of str, optional
        The parameters that are small (the eps-ordering).  Default: the parameters the model
        marks ``small=True`` plus the restitution R of the stops (meaning 1 - R << 1).
    chain : pair of str, optional
        ``(unfolding, slow variables)``, one of :data:`CHAINS`; default chosen from the model:
        one stop -> (unfold-lower/upper, van-der-pol); two stops and F free of s, s' ->
        (clearance, velocity); two stops otherwise -> (clearance, energy).
    order : int, optional
        Number of eps-orders kept in the standard form (default 2: enough for
        ``average(sf, 2)``, which needs the factor 1/(1 + theta') of Eq. 71-72; use
        ``order=1`` for the printed first-order forms (19), (29), (37), (54)).  Averaging to
        order N needs ``order >= N``.
    n : int, optional
        Forced models only (and required for them): the resonance index, Omega near n/c for
        the forcing frequency c P; the chain ends in the slow phase ``chi = n psi - c P t`` and
        the standard form is in ``(A, chi)`` with the detuning ``nu = n - c P`` and ``r = 1 - R``
        (those of :func:`~vibroimpact.transform.forced.forced_standard_form`).  The
        first-order resonances are listed by :func:`vibroimpact.analysis.resonance.resonances`.
        A forced symmetric clearance takes the chain :data:`CLEARANCE_CHAIN` instead, for
        Omega near n omega(a) (:mod:`vibroimpact.transform.forced_clearance`): x = (xi, chi),
        phi independent, with the small parameter eps = sqrt(small) of the resonance zone;
        with a free flight (s'' small, e.g. a moving clearance) the chain
        :data:`FREE_CLEARANCE_CHAIN`, for z' near Omega/n
        (:mod:`vibroimpact.transform.free_clearance`): x = (xi, chi), z independent.
        A forced one-stop model with a ballistic flight (a constant acceleration towards the
        stop: a ball on a vibrating table) takes ``BALLISTIC_CHAINS`` for the flight time near
        n forcing periods (:mod:`vibroimpact.transform.ballistic`): x = (xi, chi) likewise.

    Returns
    -------
    Transformed
        In the model's own coordinate s.  An asymmetric clearance (stops at d_lo, d_hi) is
        transformed in ``u = s - c``, c = (d_lo + d_hi)/2 (``model.centred()``, exact); its
        inverse and forward maps add and remove c, ``details["centre"]`` holds c.

    Raises
    ------
    TransformError
        With the reason: wrong stop layout for the chain, a stop far from the equilibrium for
        the one-sided unfolding, a flight that is not quasi-linear/quasi-conservative, a
        restitution not declared small, a forced model without ``n``
        (or an autonomous one with ``n``)...

    Examples
    --------
    >>> import vibroimpact as vi
    >>> tr = vi.transform(vi.model("oscillator-stop"), order=1)
    >>> tr.chain
    ('unfold-lower', 'van-der-pol')
    >>> sl = vi.average(tr.standard_form, 1)     # Eq. (20)
    """
    if isinstance(model, (str, os.PathLike)):  # a catalogue name or a TOML model file
        from ..model_file import resolve_model

        model = resolve_model(model, {})
    if isinstance(model, MultibodyOscillator):
        return _transform_light_mass(model, small, chain, order, n)
    if not isinstance(model, ImpactOscillator):
        raise TransformError(f"transform needs an ImpactOscillator, got {type(model).__name__}")
    if isinstance(order, bool) or not isinstance(order, int) or order < 1:
        raise TransformInputError(f"order must be an integer >= 1, got {order!r}")
    centred = centre_clearance(model)
    if centred is not model:
        return _shifted(transform(centred, small=small, chain=chain, order=order, n=n), model)
    eps = eps_sym
    forced = model.F.has(t_sym)
    if forced:
        return _transform_forced(model, small, chain, order, n)
    if n is not None:
        raise TransformError(f"n (the resonance index) applies to forced models only; "
                             f"model {model.name!r} is autonomous (s'' = {model.F})")
    ordering = ordering_of(model, small, eps)
    if chain is None:
        chain = auto_chain(model)
    chain = tuple(chain)
    if len(chain) != 2 or chain[0] not in UNFOLDINGS or chain[1] not in SLOW_FORMS:
        raise TransformError(f"chain must be (unfolding, slow variables) with an unfolding in "
                             f"{UNFOLDINGS} and slow variables in {SLOW_FORMS}; got {chain}")
    if chain not in CHAINS:
        raise TransformError(f"chain {chain} is not supported; supported chains: "
                             + "; ".join(f"{c} ({d})" for c, d in CHAINS.items()))
    u = unfold(model, chain[0])
    form = BUILDERS[chain[1]](u, ordering, order, model)
    prov = Provenance.of(model, method=" -> ".join(chain), order=order,
                         options={"small": list(ordering.names)})
    sf = make_standard_form(form, ordering, prov)
    return Transformed(model=model, chain=chain, standard_form=sf, eps=eps,
                       small=ordering.names, z_system=u, inverse=form.inverse, time=form.time,
                       rhs=form.rhs, jump=form.jump, jump_odd=form.jump_odd,
                       jump_phase=form.jump_phase, order=order, details=form.display,
                       provenance=prov, _form=form)


def _shifted(tr: Transformed, model: ImpactOscillator) -> Transformed:
    """``tr`` of ``model.centred()`` with its maps in the coordinate s of ``model``.

    The shift ``u = s - c`` to the centre of an asymmetric clearance is exact (the impact law is
    unchanged, s' = u'), so the standard form is that of the centred model; only s in the
    inverse and forward maps moves by c.
    """
    c = sp.expand(tr.model.origin - (model.origin if model.origin is not None else 0))
    form = tr._form
    inverse = {**tr.inverse, "s": tr.inverse["s"] + c}

    def forward(values, t, s_, v, phi_ref):
        return form.forward(values, t, np.asarray(s_, dtype=float) - float(c.xreplace(values)),
                            v, phi_ref)

    prov = Provenance.of(model, method=tr.provenance.method, order=tr.order,
                         options={**tr.provenance.options, "centre": str(c)})
    u = tr.z_system
    return replace(tr, model=model, inverse=inverse, provenance=prov,
                   standard_form=_stamped(tr.standard_form, prov),
                   z_system=replace(u, s_of=u.s_of + c, offset=u.offset + c),
                   details={**tr.details, "centre": c,
                            "centred": f"u = s - ({c}): the clearance centred (exact)"},
                   _form=replace(form, forward=forward, inverse=inverse), _cache={})


def _stamped(sf: StandardForm, prov: Provenance) -> StandardForm:
    """A form cached per model structure, with this model's provenance (not part of equality:
    the averaging cache still recognises it)."""
    return sf if sf.provenance == prov else replace(sf, provenance=prov, validate=False)


def _transform_forced(model, small, chain, order, n) -> Transformed:
    """unfold -> van der Pol -> slow phase for the resonance index ``n`` (Omega ~ n/c)."""
    if n is None:
        raise TransformError(
            f"model {model.name!r} is forced (s'' = {model.F} depends on t): give the resonance "
            "index n (the slow phase chi = n psi - Omega t, Omega near n), e.g. "
            "transform(model, n=2); the first-order resonances are listed by "
            "vibroimpact.analysis.resonance.resonances(model)")
    if len(model.stops) == 2:
        return _transform_clearance(model, small, chain, order, n)
    if is_ballistic(model, small):
        return _transform_ballistic(model, small, chain, order, n)
    default = auto_chain(model, forced=True)
    if chain is not None and tuple(chain) != default:
        raise TransformError(f"model {model.name!r} is forced: its chain is {default}, got "
                             f"{tuple(chain)}")
    ordering = ordering_of(model, small, eps_sym)
    ff = forced_standard_form(model, n, order=order, small=small)
    form = ff.slow_form
    # the form is cached per model structure: the provenance is this model's
    prov = Provenance.of(model, method=" -> ".join(default), order=order,
                         options={"small": list(ordering.names), "n": n})
    return Transformed(model=model, chain=default, standard_form=_stamped(ff.standard_form, prov),
                       eps=eps_sym,
                       small=ordering.names, z_system=ff.z_system, inverse=form.inverse,
                       time=form.time, rhs=form.rhs, jump=form.jump,
                       jump_odd=form.jump_odd, jump_phase=form.jump_phase, order=order,
                       details=form.display, provenance=prov, _form=form)


def _transform_clearance(model, small, chain, order, n) -> Transformed:
    """clearance unfolding -> action-angle -> slow phase (resonance zone) for Omega ~ n omega(a);
    for a free flight clearance unfolding -> velocity -> slow phase for z' ~ Omega/n."""
    free = is_free_flight(model, small)
    expected = FREE_CLEARANCE_CHAIN if free else CLEARANCE_CHAIN
    if chain is not None and tuple(chain) != expected:
        what = "forced free mass in a clearance" if free else "forced clearance"
        raise TransformError(f"model {model.name!r} is a {what}: its chain is {expected}, got "
                             f"{tuple(chain)}")
    ordering = ordering_of(model, small, eps_sym)
    if free:
        cf = free_clearance_standard_form(model, n, order=order, small=small)
        form = free_clearance_slow_form(cf, small)
    else:
        cf = clearance_standard_form(model, n, order=order, small=small)
        form = clearance_slow_form(cf)
    return _zone_transformed(model, expected, cf.standard_form, form, ordering, order, n,
                             unfold(model, "clearance"))


def _zone_transformed(model, chain, sf, form, ordering, order, n, z_system) -> Transformed:
    """The Transformed of a resonance-zone chain (clearance, free clearance, ballistic): the
    form is cached per model structure, the provenance and the checks are this model's."""
    prov = Provenance.of(model, method=" -> ".join(chain), order=order,
                         options={"small": list(ordering.names), "n": n})
    values = {p.symbol: model.values[p.name] for p in model.parameters}
    notes = form.checks(values, np.zeros((2, 1)))
    return Transformed(model=model, chain=chain, standard_form=_stamped(sf, prov), eps=eps_sym,
                       small=ordering.names, z_system=z_system, inverse=form.inverse,
                       time=form.time, rhs=form.rhs, jump=form.jump, jump_odd=form.jump_odd,
                       jump_phase=form.jump_phase, order=order, details=form.display,
                       status="warning" if notes else "ok", message="; ".join(notes),
                       provenance=prov, _form=form)


def _transform_ballistic(model, small, chain, order, n) -> Transformed:
    """unfold -> ballistic action-angle -> slow phase for the flight time near n T."""
    bf = ballistic_form(model, n, order=order, small=small)
    if chain is not None and tuple(chain) != bf.chain:
        raise TransformError(f"model {model.name!r} has a ballistic flight: its chain is "
                             f"{bf.chain}, got {tuple(chain)}")
    ordering = ordering_of(model, small, eps_sym)
    return _zone_transformed(model, bf.chain, bf.standard_form, bf.slow_form, ordering, order,
                             n, unfold(model, bf.chain[0]))


def _transform_light_mass(model, small, chain, order, n) -> Transformed:
    """An N-DOF model through its light-mass limit (a moving clearance), the conditions of the
    limit that fail in the status and message."""
    lim = model.light_mass_limit()
    tr = transform(lim.model, small=small, chain=chain, order=order, n=n)
    return replace(tr, status="warning" if lim.conditions or tr.message else tr.status,
                   message=lim.summary(tr.message),
                   details={**tr.details, "light_mass_limit": lim})
