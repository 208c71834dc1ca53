r"""The impact damper with the impulses fed back on the primary: four slow variables.

The damper ``x'' + 2 zeta x' + x = f cos(Omega t)``, a free mass y of mass ratio mu in
``|r| <= Delta``, r = y - x, with ``x'+ = x'- + (1 + R) mu/(1 + mu) r'-`` and ``r'+ = -R r'-`` at
an impact (the impact law of :class:`~vibroimpact.catalog.multibody.MultibodyOscillator`).  Near
the primary's resonance, with the bouncing locked 1:1 to the forcing, there is one fast phase,
the unfolded coordinate z of the free mass (``r = (2 Delta/pi) Pi(z)``), and four slow
variables: the primary's amplitude and phase, ``x = a cos(psi)``, ``x' = -a Omega sin(psi)``,
``psi = Omega t + phi`` (van der Pol with the forcing frequency), and those of the bouncing,
``z' = w = Omega + xi`` and ``chi = z - Omega t``.  With z independent (``Omega t = z - chi``,
so ``psi = z - chi + phi``)::

    da/dz   = -G sin(psi)/(Omega w),      dphi/dz = -G cos(psi)/(Omega a w),
    dxi/dz  = M(z) r''/(k w),             dchi/dz = 1 - Omega/w,
    G = f cos(z - chi) - 2 zeta x' + (Omega**2 - 1) x,
    r'' = -x'' = x + 2 zeta x' - f cos(z - chi)

and at z = pi/2 + j pi (both stops give the same jump, the motion being antisymmetric)::

    xi+ - xi- = -(1 - R) w,     a+ = a sqrt(1 - 2 delta sin(psi0) + delta**2),
    phi+ - phi- = atan(-delta cos(psi0)/(1 - delta sin(psi0))),
    delta = (1 + R) mu/(1 + mu) k w/(a Omega),   psi0 = pi/2 - chi + phi.

The ordering that makes all four rates O(mu_s) (one slow scale, mu_s the eps of the standard
form): ``zeta, Omega**2 - 1 ~ mu_s``, ``1 - R, a ~ mu_s**2``, ``f, mu ~ mu_s**3`` — the
primary near its resonance with an amplitude small against the clearance, and a mass ratio
whose impulses (mu V per impact) move the primary by O(1) relative to its amplitude: the first
correction in mu to the light-mass limit, where that limit's feedback condition fails.  The
standard form is in generic symbols (``mu, zeta, f, Omega, Delta, r = 1 - R, dW =
Omega**2 - 1``; :func:`damper_values` gives their values for a model), derived once.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import sympy as sp

from ..catalog.multibody import MultibodyOscillator
from ..errors import TransformError, TransformInputError
from ..forms import StandardForm, chi_sym, eps_sym
from ..results import Provenance, Result
from . import series as ser
from .free_clearance import xi_sym
from .unfold import z_sym

__all__ = ["CoupledDamperForm", "coupled_damper_form", "damper_values", "a_sym", "phi_sym",
           "DAMPER_SYMBOLS"]

#: the primary's amplitude and phase, x = a cos(Omega t + phi)
a_sym = sp.Symbol("a", positive=True)
phi_sym = sp.Symbol("phi", real=True)
#: the parameters of the form: mass ratio, damping ratio, forcing, frequency, half clearance,
#: 1 - R and Omega**2 - 1
DAMPER_SYMBOLS = tuple(sp.Symbol(n, real=True) for n in ("mu", "zeta", "f", "Omega", "Delta",
                                                           "r", "dW"))
_MU, _ZETA, _F, _W, _D, _R, _DW = DAMPER_SYMBOLS


@dataclass(frozen=True)
class CoupledDamperForm(Result):
    """The impact damper in the standard form (58) with four slow variables (module docstring).

    Attributes
    ----------
    standard_form : StandardForm
        x = (a, phi, xi, chi), z independent, jumps at z = -pi/2 + j pi, in the generic symbols
        :data:`DAMPER_SYMBOLS`; evaluate with eps = 1.
    order : int
    rhs, jump : tuple of sympy.Expr
        The exact system (module docstring): dx/dz with M(z) = sign(cos z), and the jump.
    status, message, provenance
        The result convention.
    """

    standard_form: StandardForm
    order: int
    rhs: tuple = field(default=(), compare=False, repr=False)
    jump: tuple = field(default=(), compare=False, repr=False)
    status: str = field(default="ok", compare=False)
    message: str = field(default="", compare=False)
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "order": self.order,
                "standard_form": self.standard_form.to_dict()}

    def to_frame(self):
        return self.standard_form.to_frame()


_FORMS: dict = {}


def coupled_damper_form(order: int = 1) -> CoupledDamperForm:
    """The impact damper's four-variable standard form to ``order`` (1..3) in mu_s."""
    if isinstance(order, bool) or not isinstance(order, (int, np.integer)) or \
            not 1 <= order <= 3:
        raise TransformInputError(f"order must be an integer in 1..3, got {order!r}")
    order = int(order)
    if order not in _FORMS:
        _FORMS[order] = _build(order)
    return _FORMS[order]


def _build(order):
    L = order + 2                        # series length: the jumps of a are divided by mu_s**2

    def T(c):
        return list(c) + [sp.S.Zero] * (L + 1 - len(c))

    k = 2 * _D / sp.pi
    w = T([_W, xi_sym])
    inv_w = ser.inverse(w)
    psi = z_sym - chi_sym + phi_sym
    c, s = sp.cos(psi), sp.sin(psi)
    amp = T([0, 0, a_sym])                                   # a = mu_s**2 a
    x, xd = ser.scale(amp, c), ser.scale(amp, -_W * s)
    force = T([0, 0, 0, _F * sp.cos(z_sym - chi_sym)])       # f = mu_s**3 f
    zeta = T([0, _ZETA])                                     # zeta = mu_s zeta
    G = ser.add(force, ser.scale(ser.mul(zeta, xd), -2), ser.mul(T([0, _DW]), x))
    rdd = ser.add(x, ser.scale(ser.mul(zeta, xd), 2), ser.scale(force, -1))
    rates = []
    for sigma in (1, -1):
        da = ser.mul(ser.scale(G, -s / _W), inv_w)           # O(mu_s**3): / mu_s**2, / mu_s
        dphi = ser.mul(ser.scale(G[2:] + [0, 0], -c / (_W * a_sym)), inv_w)
        dxi = ser.mul(ser.scale(rdd, sigma / k), inv_w)      # O(mu_s**2): / mu_s
        rates.append((da[3:], dphi[1:], dxi[2:]))
    rc = ser.scale(inv_w, -_W)
    rc[0] += 1
    # the jumps at z = pi/2 (the same at 3 pi/2: x, x', r' all change sign there)
    psi0 = sp.pi / 2 - chi_sym + phi_sym
    mu = T([0, 0, 0, _MU])                                   # mu = mu_s**3 mu
    onepR = T([2, 0, -_R])                                   # 1 + R, R = 1 - mu_s**2 r
    dx = ser.scale(ser.mul(ser.mul(onepR, ser.mul(mu, ser.inverse(ser.add(T([1]), mu)))), w), k)
    delta = ser.scale(dx[2:] + [0, 0], 1 / (a_sym * _W))    # dx'/(a Omega), a = mu_s**2 a
    u = ser.add(ser.scale(delta, -2 * sp.sin(psi0)), ser.mul(delta, delta))
    root, uk = T([1]), T([1])
    for j in range(1, L + 1):                                # sqrt(1 + u), u = O(mu_s)
        uk = ser.mul(uk, u)
        root = ser.add(root, ser.scale(uk, sp.binomial(sp.Rational(1, 2), j)))
    ja = ser.scale(root, a_sym)
    ja[0] -= a_sym
    jphi = ser.atan0(ser.mul(ser.scale(delta, -sp.cos(psi0)),
                             ser.inverse(ser.add(T([1]), ser.scale(delta, -sp.sin(psi0))))))
    jxi = T([0, -_R * _W, -_R * xi_sym])
    f, g = [], []
    for q in range(order):
        row = [tuple(sp.expand(rates[p][i][q]) for p in (0, 1)) for i in range(3)]
        f.append([*row, sp.expand(rc[q + 1])])
        g.append([sp.expand(ja[q + 1]), sp.expand(jphi[q + 1]), jxi[q + 1], sp.S.Zero])
    sf = StandardForm(x=(a_sym, phi_sym, xi_sym, chi_sym), phi=z_sym, f=f, g=g, eps=eps_sym,
                      domain={a_sym: (0.01, 10.0), xi_sym: (-0.05, 0.05), _W: (0.5, 2.0),
                              _D: (0.5, 2.0)},
                      small=(_MU, _ZETA, _F, _R, _DW), names=("a", "phi", "xi", "chi"),
                      jump_phase=-sp.pi / 2, validate=False,
                      provenance=Provenance(method="impact damper: clearance -> velocity -> "
                                                   "slow phase, primary van der Pol",
                                            order=order))
    # the exact system (eps = 1)
    W = _W
    wx = W + xi_sym
    xe, xde = a_sym * c, -a_sym * W * s
    Ge = _F * sp.cos(z_sym - chi_sym) - 2 * _ZETA * xde + _DW * xe
    rdde = xe + 2 * _ZETA * xde - _F * sp.cos(z_sym - chi_sym)
    rhs = (-Ge * s / (W * wx), -Ge * c / (W * a_sym * wx),
           sp.sign(sp.cos(z_sym)) * rdde / (k * wx), 1 - W / wx)
    de = (2 - _R) * _MU / (1 + _MU) * k * wx / (a_sym * W)
    jump = (a_sym * (sp.sqrt(1 - 2 * de * sp.sin(psi0) + de**2) - 1),
            sp.atan(-de * sp.cos(psi0) / (1 - de * sp.sin(psi0))), -_R * wx, sp.S.Zero)
    return CoupledDamperForm(standard_form=sf, order=order, rhs=rhs, jump=jump,
                             provenance=sf.provenance)


def damper_values(model: MultibodyOscillator) -> dict:
    """The values of :data:`DAMPER_SYMBOLS` (by name) for a damper model: a primary
    ``m x'' + c x' + m x = fc cos(Omega t)`` (natural frequency 1) and a free mass in the
    contact ``r = +-(y - x)`` with a clearance [-Delta, Delta].

    Raises
    ------
    TransformError
        Another structure (the message says which part).
    """
    lim = model.light_mass_limit()          # the free coordinate, or its refusal
    nm = model.numeric
    if nm.M.shape[0] != 2:
        raise TransformError(f"model {model.name!r}: the four-variable damper form needs two "
                             f"coordinates, the model has {nm.M.shape[0]}")
    j, p = lim.free, 1 - lim.free
    M, C, K = nm.M[p, p], nm.C[p, p], nm.K[p, p]
    if not math.isclose(K, M, rel_tol=1e-12):
        raise TransformError(f"model {model.name!r}: the primary's natural frequency is "
                             f"{math.sqrt(K / M):g}, not 1 (rescale time)")
    if nm.fs[p] != 0 or nm.f0[p] != 0:
        raise TransformError(f"model {model.name!r}: the four-variable damper form takes a "
                             "primary forced by fc cos(Omega t) only (no sin part, no static "
                             "force: shift the time origin)")
    if abs(nm.w[j]) != 1 or nm.w[p] != -nm.w[j] or abs(nm.lower + nm.upper) > 1e-12 * nm.upper:
        raise TransformError(f"model {model.name!r}: the contact must be +-(y - x) with a "
                             "symmetric clearance")
    # r = sgn (y - x); for sgn = -1 the mirror x -> -x, y -> -y gives r = y - x, f -> -f
    sgn = float(nm.w[j])
    W = nm.omega
    return {"mu": float(nm.M[j, j] / M), "zeta": float(C / (2 * M)),
            "f": sgn * float(nm.fc[p] / M), "Omega": W, "Delta": nm.upper, "r": 1 - nm.R,
            "dW": W**2 - 1}
