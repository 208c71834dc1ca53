"""The slow phase: the last step of the chain of a harmonically forced one-stop model.

The chain is the one of an autonomous model, ``unfold-lower``/``unfold-upper`` then
``van-der-pol`` (:mod:`~vibroimpact.transform.unfold`,
:mod:`~vibroimpact.transform.slow_variables`), with t kept in the perturbation::

    s = d + g |z|,  g = +1 (lower) / -1 (upper)                                      (Eq. 13, 35)
    z'' = -z + h(z, z', sigma, t),   z'+ = R z'-  at z = 0                            (Eq. 14)
    z = A sin psi,  z' = A cos psi,  psi = t + theta:  A' = h cos psi,  theta' = -h sin psi / A

with ``h`` small (the model's small parameters, 1 - R).  The forcing depends on
``Omega t = Omega (psi - theta)``, which is not 2 pi-periodic in psi; for the resonance index n
(an integer) the slow phase::

    chi = n psi - Omega t            (so Omega t = n psi - chi)

turns the system into the standard form (58) in ``x = (A, chi)`` with psi independent::

    dA/dpsi   = A' / (1 + theta')
    dchi/dpsi = n - Omega / (1 + theta')    = (n - Omega) + Omega theta' + O(eps^2)
    A+ - A- = -(1 - R) A-,  chi+ = chi-     at psi = j pi

The detuning ``nu = n - Omega`` is O(eps) (written ``Omega = n - eps nu`` while expanding).
The unfolding multiplies the forcing by ``sgn(sin psi)``; which n give a first-order averaged
forcing term is computed by averaging (:func:`vibroimpact.analysis.resonance.resonances`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..errors import TransformError
from ..forms import A_sym, StandardForm, chi_sym, eps_sym, psi_sym
from ..model import ImpactOscillator, forcing_frequency, t_sym
from ..results import Provenance, Result
from . import series as ser
from .ordering import auto_chain, model_key, ordering_of, small_key, zone_index
from .slow_variables import SlowForm, van_der_pol
from .unfold import Unfolded, sigma_sym, unfold, z_sym

__all__ = ["ForcedForm", "forced_standard_form", "embedded_standard_form", "chi_to_cs",
           "nu_sym", "r_sym", "C_sym", "S_sym", "model_key"]

#: detuning nu = n - Omega and inelasticity r = 1 - R (the symbols used inside E_k)
nu_sym = sp.Symbol("nu", real=True)
r_sym = sp.Symbol("r", real=True)
#: cos chi, sin chi as state variables of the embedded standard form
C_sym, S_sym = sp.symbols("C S", real=True)


@dataclass(frozen=True)
class ForcedForm(Result):
    """The forced one-stop system in the standard form (58), for resonance index ``n``.

    Attributes
    ----------
    model : ImpactOscillator
    n : int
        Resonance index: chi = n psi - Omega t; the form is for Omega near n.
    omega : sympy.Symbol
        The forcing-frequency parameter P (frequency ``c P``).
    omega_factor : sympy.Rational
        c.
    side : {"lower", "upper"}
    offset : sympy.Expr
        The stop position d.
    h : sympy.Expr
        The perturbation ``z'' + z`` in z, zdot, sigma, t.
    A_dot, theta_dot : sympy.Expr
        ``A'``, ``theta'`` in A, psi, chi, with sigma = sgn(sin psi) and Omega t = n psi - chi.
    standard_form : StandardForm
        In x = (A, chi), independent psi, small parameters scaled by eps (detuning
        ``nu = n - Omega``, inelasticity ``r = 1 - R``).
    small : tuple of sympy.Symbol
        The model parameters declared small (plus r and nu).
    order : int
        Highest power of eps kept.
    z_system : Unfolded
        The unfolded system (the first step of the chain).
    slow_form : SlowForm
        The last step of the chain (exact right-hand sides, inverse map, time t(A, chi, psi)),
        for :func:`vibroimpact.transform.transform`.
    status, message, provenance
        The result convention (the standard form's provenance); outside equality.
    """

    model: ImpactOscillator
    n: int
    omega: sp.Symbol
    omega_factor: sp.Rational
    side: str
    offset: sp.Expr
    h: sp.Expr
    A_dot: sp.Expr
    theta_dot: sp.Expr
    standard_form: StandardForm
    small: tuple
    order: int
    z_system: Unfolded | None = field(default=None, compare=False, repr=False)
    slow_form: SlowForm | None = field(default=None, compare=False, repr=False)
    status: str = field(default="ok", compare=False)
    message: str = field(default="", compare=False)
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        """Plain JSON: the resonance index, the slow phase and the standard form (text)."""
        return {**self._base_dict(), "n": self.n, "omega": str(self.omega_factor * self.omega),
                "slow_phase": self.chi_definition, "side": self.side,
                "offset": str(self.offset), "h": str(self.h), "order": self.order,
                "standard_form": self.standard_form.to_dict()}

    def to_frame(self):
        """The standard form's terms, one row each."""
        return self.standard_form.to_frame()

    @property
    def chi_definition(self) -> str:
        """The slow phase of this model as text, e.g. ``chi = 2*psi - Omega*t``."""
        return f"chi = {self.n}*psi - {self.omega_factor * self.omega}*t"

    def to_physical(self, expr: sp.Expr) -> sp.Expr:
        """Replace eps -> 1, nu -> n - c P, r -> 1 - R (the model's symbols)."""
        R = self.model.stops[0].R
        return sp.sympify(expr).xreplace(
            {eps_sym: 1, nu_sym: self.n - self.omega_factor * self.omega, r_sym: 1 - R})

    def text(self) -> str:
        return (f"s = {self.offset} {'+' if self.side == 'lower' else '-'} |z|,  z = A sin psi,"
                f"  chi = {self.n} psi - {self.omega_factor * self.omega} t\n"
                f"z'' + z = {self.h.xreplace({sigma_sym: sp.sign(z_sym)})}\n"
                + str(self.standard_form))


_FORMS: dict = {}


def forced_standard_form(model: ImpactOscillator, n: int, *, order: int = 1,
                         A_range: tuple[float, float] = (1e-3, 1e3),
                         small=None) -> ForcedForm:
    """Transform a forced one-stop model to the standard form (58) for resonance ``Omega ~ n``.

    The chain unfold -> van der Pol -> slow phase (see the module docstring), derived from the
    model's own F and stop; :func:`vibroimpact.transform.transform` with ``n`` gives the same
    standard form.

    Parameters
    ----------
    model : ImpactOscillator
        One stop, ``s'' = F(s, s', t)`` with harmonic forcing (see :func:`forcing_frequency`);
        the parameters declared ``small`` and ``1 - R`` are the small parameters.
    n : int
        Resonance index (>= 1).
    order : int
        Expansion order in eps (>= 1).
    A_range : (float, float)
        Domain of A declared to the averaging engine (terms Delta/A need A > 0).
    small : sequence of str, optional
        The small parameters (default: those the model marks small, and R meaning 1 - R small),
        as in :func:`vibroimpact.transform.transform`.

    Raises
    ------
    TransformError
        Not one stop, forcing not harmonic, unperturbed flight not ``z'' + z = 0``.
    """
    n, order = zone_index(n, order)
    try:
        A_range = (float(A_range[0]), float(A_range[1]))
    except (TypeError, ValueError, IndexError):
        raise TransformError(f"A_range must be (low, high), got {A_range!r}") from None
    small = small_key(small)
    key = (model_key(model), n, order, A_range, small)
    if key not in _FORMS:
        _FORMS[key] = _build(model, n, order, A_range, small)
    return _FORMS[key]


def _chi_args(e: sp.Expr) -> sp.Expr:
    """sin/cos of arguments with chi expanded (``cos(2 psi - chi)``, not a product form)."""
    return e.replace(lambda a: isinstance(a, (sp.sin, sp.cos)) and a.args[0].has(chi_sym),
                     lambda a: a.func(sp.expand(a.args[0])))


def _build(model, n, order, A_range, small):
    P, c = forcing_frequency(model)
    kind = auto_chain(model, forced=True)
    ordering = ordering_of(model, small, eps_sym)
    u = unfold(model, kind[0])
    vdp = van_der_pol(u, ordering, 1, model)
    omega = vdp.display["omega"]
    if sp.simplify(omega - 1) != 0:
        raise TransformError(
            f"model {model.name!r}: with the small parameters {list(ordering.names)} set to 0 "
            f"the unfolded flight is z'' = -({omega**2}) z, not z'' = -z; the slow phase "
            "chi = n psi - Omega t needs a unit natural frequency (rescale time)")
    prov = Provenance.of(model, method=" -> ".join(kind), order=order,
                         options={"small": list(ordering.names), "n": n})
    return slow_phase(model, u, vdp, ordering, n, order, A_range, P, c, prov)


def slow_phase(model, u: Unfolded, vdp: SlowForm, ordering, n: int, order: int,
               A_range, P: sp.Symbol, c, provenance=None) -> ForcedForm:
    """The slow-phase step: the van der Pol form (A, theta) of a forced model -> (A, chi).

    Takes the exact ``A'``, ``theta'`` of the van der Pol step (in A, psi and t), puts
    ``Omega t = n psi - chi`` and expands in eps with every small parameter p -> eps p,
    ``R -> 1 - eps r`` and ``Omega -> n - eps nu`` (the module docstring).
    """
    small = [s for s in ordering.small if s != P]
    c_om = c * P
    on_phase = {t_sym: (n * psi_sym - chi_sym) / c_om}
    A_dot = _chi_args(sp.expand(vdp.display["Adot"].xreplace(on_phase)))
    th_dot = _chi_args(sp.expand(vdp.display["thetadot"].xreplace(on_phase)))
    # scaling: small -> eps*small, R -> 1 - eps r, P -> (n - eps nu)/c
    scale = {s: eps_sym * s for s in small}
    scale[P] = (n - eps_sym * nu_sym) / c
    R = model.stops[0].R
    if sp.simplify(u.rho - R) != 0:
        raise TransformError(f"model {model.name!r}: unfolded impact law z'+ = {u.rho} z'-")
    Rsyms = R.free_symbols
    if len(Rsyms) == 1:
        (Rs,) = Rsyms
        scale[Rs] = sp.solve(sp.Eq(R, 1 - eps_sym * r_sym), Rs)[0]
        jumpA = -eps_sym * r_sym * A_sym
    else:
        jumpA = (R - 1) * A_sym  # numeric R: not scaled
    Ae = A_dot.xreplace(scale)
    Te = th_dot.xreplace(scale)
    if order == 1:
        rhsA = Ae
        rhsC = (n - scale[P] * c) + n * Te
    else:
        rhsA = Ae / (1 + Te)
        rhsC = n - (scale[P] * c) / (1 + Te)
    names = tuple(small) + (r_sym, nu_sym)
    sf = StandardForm.from_series(
        (A_sym, chi_sym), psi_sym, [rhsA, rhsC], [jumpA, 0], eps=eps_sym, order=order,
        domain={A_sym: A_range}, small=names, names=("A", "chi"),
        **({} if provenance is None else {"provenance": provenance}))
    # the exact system in the model's symbols, and the maps of the chain's last step
    rhs = (A_dot / (1 + th_dot), n - c_om / (1 + th_dot))
    jump = ((u.rho - 1) * A_sym, sp.Integer(0))
    t_of = (n * psi_sym - chi_sym) / c_om
    fwd_vdp, checks = vdp.forward, vdp.checks
    om_expr = c_om

    def forward(values, t, s, v, phi_ref):
        (Aval, _), psi0 = fwd_vdp(values, t, s, v, phi_ref)
        W = float(sp.sympify(om_expr).xreplace(values))
        return np.array([Aval, n * psi0 - W * np.asarray(t, dtype=float)]), psi0

    form = SlowForm("slow-phase", (A_sym, chi_sym), psi_sym, rhs, jump, sp.Integer(0), sf.f,
                    sf.g, dict(vdp.inverse), ("explicit", t_of), {A_sym: A_range}, forward,
                    checks, {"Adot": A_dot, "thetadot": th_dot, "omega": c_om,
                             "chi": sp.Eq(chi_sym, n * psi_sym - c_om * t_sym)})
    h = sp.expand(u.Z + z_sym)
    return ForcedForm(model=model, n=n, omega=P, omega_factor=c, side=model.stops[0].side,
                      offset=u.offset, h=h, A_dot=A_dot, theta_dot=th_dot, standard_form=sf,
                      small=names, order=order, z_system=u, slow_form=form,
                      provenance=sf.provenance)


def chi_to_cs(e, C, S, message):
    """``e`` with cos chi -> C, sin chi -> S after trigonometric expansion; ``message``
    (formatted with the expression) is raised when chi is left inside another function."""
    e = sp.expand(sp.expand_trig(sp.expand(e)))
    e = e.xreplace({sp.cos(chi_sym): C, sp.sin(chi_sym): S})
    if e.has(chi_sym):
        raise TransformError(message.format(e))
    return e


def embedded_standard_form(ff: ForcedForm, order: int) -> StandardForm:
    """The standard form (58) in x = (A, C, S) = (A, cos chi, sin chi), psi independent.

    ``C' = -S chi'``, ``S' = C chi'``: the right-hand sides are trigonometric polynomials in psi
    with coefficients rational in (A, C, S).  ``A'/(1 + theta')`` and ``n - Omega/(1 + theta')``
    are expanded in eps by polynomial arithmetic (no ``series``).  Its E_1, E_2 mapped back
    (``E_chi = C E_S - S E_C``) equal those of (A, chi) in the zero-mean gauge; from order 3 its
    averaged flow leaves the circle C**2 + S**2 = 1 and differs: the slow flow of the model is
    the direct average of the (A, chi) form (chi an angle variable of the engine).
    """
    key = ("embedded", ff.standard_form, order)
    if key in _FORMS:
        return _FORMS[key]
    N = order

    def cs(e):
        return chi_to_cs(e, C_sym, S_sym, "cannot write {} with cos chi, sin chi")

    P, c = ff.omega, ff.omega_factor
    small = [s for s in ff.small if s not in (r_sym, nu_sym)]
    scale = {s: eps_sym * s for s in small}
    scale[P] = (ff.n - eps_sym * nu_sym) / c
    a = ser.coeffs(cs(ff.A_dot).xreplace(scale), eps_sym, N)
    th = ser.coeffs(cs(ff.theta_dot).xreplace(scale), eps_sym, N)
    if a[0] != 0 or th[0] != 0:
        raise TransformError("A' and theta' must vanish with the small parameters")
    # 1/(1 + theta') = sum_k (-theta')^k, truncated at eps^N
    inv = [sp.expand(x) for x in ser.inverse([sp.S.One, *th[1:]])]
    rA = [sp.expand(x) for x in ser.mul(a, inv)]
    W = ser.coeffs(ff.n - eps_sym * nu_sym, eps_sym, N)
    rX = [sp.expand(-x) for x in ser.mul(W, inv)]
    rX[0] += ff.n
    if sp.simplify(rX[0]) != 0:
        raise TransformError("dchi/dpsi must be O(eps)")
    f = [(rA[k], sp.expand(-S_sym * rX[k]), sp.expand(C_sym * rX[k])) for k in range(1, N + 1)]
    R = ff.model.stops[0].R
    jumpA = -r_sym * A_sym if len(R.free_symbols) == 1 else (R - 1) * A_sym
    g = [(jumpA, 0, 0)] + [(0, 0, 0)] * (N - 1)
    dom = dict(ff.standard_form.domain)
    dom.update({C_sym: (-1, 1), S_sym: (-1, 1)})
    sf = StandardForm((A_sym, C_sym, S_sym), psi_sym, f, g, eps=eps_sym, domain=dom,
                      small=ff.small, names=("A", "cos_chi", "sin_chi"))
    _FORMS[key] = sf
    return sf
