"""Linear oscillators with N degrees of freedom and one contact (e.g. the impact damper).

Canonical form::

    M q'' + C q' + K q = f(t),   f = f0 + fc cos(Omega t) + fs sin(Omega t)   between impacts,
    lower <= r = w . q <= upper                                              (the contact),
    q'+ = q'- - (1 + R) (w . q'-) M^-1 w / (w . M^-1 w)                      at an impact,

so that ``r'+ = -R r'-`` and, for an internal contact (sum of w = 0, e.g. r = x2 - x1), the
momentum ``1 . M q'`` is kept: the impulse acts along the contact normal, equal and opposite on
the two bodies. The matrices, the forcing and the contact are expressions of the parameters
(the forcing also of t), parsed safely (:mod:`vibroimpact.expressions`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property, lru_cache
from typing import NamedTuple

import numpy as np
import sympy as sp

from ..errors import ModelError, TransformError
from ..expressions import parse_expression
from ..model import ImpactOscillator, Parameter, Stop, check_parameter_name, t_sym

__all__ = ["MultibodyOscillator", "NumericMultibody", "LightMassLimit"]

#: a condition of the light-mass limit (mass ratio, feedback, 1 - R, X/Delta) above this fails
LIGHT_MASS_THRESHOLD = 0.2


class NumericMultibody(NamedTuple):
    """Float view of a :class:`MultibodyOscillator` at its parameter values."""

    M: np.ndarray
    C: np.ndarray
    K: np.ndarray
    f0: np.ndarray
    fc: np.ndarray
    fs: np.ndarray
    omega: float
    w: np.ndarray
    lower: float
    upper: float
    R: float


def _matrix(rows, n, what, syms) -> tuple:
    if not isinstance(rows, Sequence) or isinstance(rows, str) or len(rows) != n:
        raise ModelError(f"{what} must be a list of {n} rows of {n} entries", key=what)
    out = []
    for i, row in enumerate(rows):
        if not isinstance(row, Sequence) or isinstance(row, str) or len(row) != n:
            raise ModelError(f"{what} row {i} must have {n} entries", key=what)
        out.append(tuple(_expr(x, f"{what}[{i}][{j}]", syms) for j, x in enumerate(row)))
    return tuple(out)


def _expr(x, what, syms) -> sp.Expr:
    if isinstance(x, bool):
        raise ModelError(f"{what} must be an expression or a number, got {x!r}", key=what)
    if isinstance(x, (int, float)):
        if not math.isfinite(x):
            raise ModelError(f"{what} must be finite, got {x!r}", key=what)
        return sp.Float(x) if isinstance(x, float) else sp.Integer(x)
    if isinstance(x, sp.Basic):
        return x
    if not isinstance(x, str):
        raise ModelError(f"{what} must be an expression or a number, got {x!r}", key=what)
    return parse_expression(x, syms, what=what)


@lru_cache(maxsize=64)
def _moving_clearance(name, coordinate, P, c, R, fixed) -> ImpactOscillator:
    """The light-mass limit's model with its parameters at their defaults (one per structure:
    the symbolic derivation of the moving frame is done once; values by ``with_params``)."""
    W = c * P
    Xc_, Xs_, De = (sp.Symbol(x, real=True) for x in ("Xc", "Xs", "Delta"))
    e = Xc_ * sp.cos(W * t_sym) + Xs_ * sp.sin(W * t_sym)
    params = [Parameter("Xc", 0.0, small=True, description="stop motion -e(t): cos amplitude"),
              Parameter("Xs", 0.0, small=True, description="stop motion -e(t): sin amplitude"),
              Parameter("Delta", 1.0, 0, low_open=True, description="half clearance"), *fixed]
    return ImpactOscillator.with_moving_stops(
        f"{name}-light-mass", sp.Integer(0), [Stop(-De + e, "lower", R), Stop(De + e, "upper", R)],
        params, reference=f"light-mass limit of {name!r}",
        description=f"free mass {coordinate!r} of {name!r} in the clearance moving with the "
                    "steady motion of the rest", forcing_frequency=W)


@dataclass(frozen=True)
class LightMassLimit:
    """A free mass in the clearance moving with the steady motion of the rest of the system.

    The reduction of :meth:`MultibodyOscillator.light_mass_limit`.

    Attributes
    ----------
    model : ImpactOscillator
        The one-degree-of-freedom moving clearance in ``s = r - c`` (the contact coordinate
        from the centre c of its clearance): ``s'' = -e''(t)``, stops at -Delta and +Delta,
        ``s'+ = -R s'-`` (built by :meth:`ImpactOscillator.with_moving_stops` from the stops
        moving with -e(t), ``e = Xc cos(Omega t) + Xs sin(Omega t)``; Xc, Xs declared small).
    free : int
        Index of the free coordinate (no spring, damper or force on it).
    mass_ratio : float
        ``mu = m_j (w_p . M_p^-1 w_p)/w_j**2``: the share mu/(1 + mu) of the relative velocity
        change that an impact gives the rest of the system (the mass ratio of the damper).
    amplitude : float
        X = |e|, the amplitude of the clearance's motion along the contact.
    feedback : float
        The primary's response along the contact to the fundamental of the impulses of the 1:1
        bouncing (speed V = 2 Delta Omega/pi, two alternating impulses per period), over X.
    conditions : tuple of str
        The conditions of the limit that fail (empty when all hold).
    """

    model: ImpactOscillator
    free: int
    mass_ratio: float
    amplitude: float
    feedback: float
    conditions: tuple = ()

    @property
    def holds(self) -> bool:
        return not self.conditions

    def summary(self, *notes: str) -> str:
        """One line: the reduction, its mass ratio, and where it does not hold (the failing
        conditions, then ``notes``, e.g. those of what was computed on it)."""
        failing = [*self.conditions, *(n for n in notes if n)]
        return (f"{self.model.reference} (mass ratio {self.mass_ratio:.3g}): "
                f"{self.model.description}"
                + (f"; where it does not hold: {'; '.join(failing)}" if failing else ""))


@dataclass(frozen=True, eq=False)
class MultibodyOscillator:
    """An N-degree-of-freedom linear oscillator with one contact (module docstring).

    Build it with :meth:`from_strings` (or a model file with ``coordinates``, see
    ``examples/impact_damper.toml``); set parameter values with :meth:`with_params`.

    Attributes
    ----------
    name, description, reference : str
    coordinates : tuple of str
    mass, damping, stiffness : tuple of tuples of sympy.Expr
        M, C, K (N x N), in the parameters.
    forcing : tuple of sympy.Expr
        f(t) (N entries), constants plus ``cos``/``sin`` of ``forcing_frequency * t``.
    forcing_frequency : sympy.Expr or None
    contact : tuple of sympy.Expr
        w, the contact coordinate r = w . q.
    lower, upper : sympy.Expr or None
        The stops of r (at least one).
    R : sympy.Expr
        Coefficient of restitution of the contact, in (0, 1].
    parameters : tuple of Parameter
    values : mapping name -> float
    """

    name: str
    coordinates: tuple
    mass: tuple
    damping: tuple
    stiffness: tuple
    forcing: tuple
    contact: tuple
    lower: sp.Expr | None
    upper: sp.Expr | None
    R: sp.Expr
    parameters: tuple = ()
    values: Mapping[str, float] = field(default_factory=dict)
    forcing_frequency: sp.Expr | None = None
    reference: str = ""
    description: str = ""

    def __post_init__(self) -> None:
        names = [p.name for p in self.parameters]
        if len(set(names)) != len(names):
            raise ModelError(f"model {self.name!r}: duplicate parameter names {names}")
        by_name = {p.name: p for p in self.parameters}
        for k in self.values:
            if k not in by_name:
                raise ModelError(f"model {self.name!r} has no parameter {k!r}; its parameters "
                                 f"are: {', '.join(names) or '(none)'}")
        vals = {p.name: p.check(self.values.get(p.name, p.default)) for p in self.parameters}
        object.__setattr__(self, "values", vals)
        if self.lower is None and self.upper is None:
            raise ModelError(f"model {self.name!r}: the contact needs a lower or an upper stop",
                             key="contact")
        self.numeric  # noqa: B018 - validates the numbers once (checks below raise ModelError)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_strings(cls, name: str, coordinates: Sequence[str], *, mass, stiffness,
                     damping=None, forcing=None, contact: str, lower=None, upper=None,
                     R="1", parameters: Sequence[Parameter] = (),
                     forcing_frequency: str | None = None,
                     values: Mapping[str, float] | None = None, reference: str = "",
                     description: str = "") -> MultibodyOscillator:
        """Build a model from safe-parsed text (no ``eval``).

        The impact damper, for example::

            MultibodyOscillator.from_strings(
                "impact-damper", ["x", "y"], mass=[["1", "0"], ["0", "mu"]],
                damping=[["2*zeta", "0"], ["0", "0"]], stiffness=[["1", "0"], ["0", "0"]],
                forcing=["f*cos(Omega*t)", "0"], contact="y - x", lower="-d/2", upper="d/2",
                R="R", parameters=params, forcing_frequency="Omega")
        """
        coords = tuple(coordinates)
        if not coords or len(set(coords)) != len(coords):
            raise ModelError(f"model {name!r}: coordinates must be distinct names, got "
                             f"{list(coords)}", key="coordinates")
        for c in coords:
            if not isinstance(c, str) or not c.isidentifier() or c == "t":
                raise ModelError(f"model {name!r}: coordinate {c!r} is not an identifier "
                                 "(and not t)", key="coordinates")
            if c in {p.name for p in parameters}:
                raise ModelError(f"model {name!r}: coordinate {c!r} is also a parameter",
                                 key="coordinates")
        n = len(coords)
        psyms = {check_parameter_name(p.name): p.symbol for p in parameters}
        zero = [["0"] * n for _ in range(n)]
        M = _matrix(mass, n, "mass", psyms)
        C = _matrix(zero if damping is None else damping, n, "damping", psyms)
        K = _matrix(stiffness, n, "stiffness", psyms)
        f_in = ["0"] * n if forcing is None else forcing
        if not isinstance(f_in, Sequence) or isinstance(f_in, str) or len(f_in) != n:
            raise ModelError(f"model {name!r}: forcing must be a list of {n} expressions",
                             key="forcing")
        tsyms = {**psyms, "t": t_sym}
        f = tuple(_expr(x, f"forcing[{i}]", tsyms) for i, x in enumerate(f_in))
        qsyms = {c: sp.Symbol(c, real=True) for c in coords}
        r = _expr(contact, "contact", {**psyms, **qsyms})
        try:
            poly = sp.Poly(r, *qsyms.values())
        except sp.PolynomialError:
            poly = None
        if poly is None or poly.total_degree() != 1 or poly.coeff_monomial(1) != 0:
            raise ModelError(f"model {name!r}: the contact coordinate {r} must be linear and "
                             f"homogeneous in the coordinates {list(coords)}", key="contact")
        w = tuple(poly.coeff_monomial(q) for q in qsyms.values())
        lo = None if lower is None else _expr(lower, "contact lower", psyms)
        hi = None if upper is None else _expr(upper, "contact upper", psyms)
        ff = (None if forcing_frequency is None else
              _expr(forcing_frequency, "forcing_frequency", psyms))
        return cls(name, coords, M, C, K, f, w, lo, hi, _expr(R, "contact R", psyms),
                   tuple(parameters), dict(values or {}), ff, reference, description)

    def with_params(self, **values: float) -> MultibodyOscillator:
        """A copy with some parameter values replaced (validated against their ranges)."""
        return replace(self, values={**self.values, **values})

    # ------------------------------------------------------------------ numbers
    def _num(self, e: sp.Expr, what: str) -> float:
        subs = {p.symbol: self.values[p.name] for p in self.parameters}
        try:
            x = float(sp.sympify(e).xreplace(subs))
        except TypeError:
            raise ModelError(f"model {self.name!r}: {what} = {e} is not a number at the "
                             "parameter values (undeclared symbol?)", key=what) from None
        if not math.isfinite(x):
            raise ModelError(f"model {self.name!r}: {what} = {x} is not finite", key=what)
        return x

    def _forcing_parts(self):
        """``(f0, fc, fs)`` symbolic with f = f0 + fc cos(Omega t) + fs sin(Omega t)."""
        W = self.forcing_frequency
        c, s = sp.Dummy("c"), sp.Dummy("s")
        parts = []
        for i, fi in enumerate(self.forcing):
            fi = sp.expand(fi)
            if fi.has(t_sym):
                if W is None:
                    raise ModelError(f"model {self.name!r}: forcing[{i}] = {fi} depends on t; "
                                     "declare forcing_frequency (e.g. Omega)",
                                     key="forcing_frequency")
                fi = sp.expand(fi.xreplace({sp.cos(W * t_sym): c, sp.sin(W * t_sym): s}))
            try:
                poly = sp.Poly(fi, c, s)
            except sp.PolynomialError:
                poly = None
            if (poly is None or poly.total_degree() > 1
                    or any(x.has(t_sym) for x in poly.coeffs())):
                raise ModelError(f"model {self.name!r}: forcing[{i}] = {self.forcing[i]} is not "
                                 f"f0 + fc cos({W} t) + fs sin({W} t)", key="forcing")
            parts.append(tuple(poly.coeff_monomial(m) for m in (1, c, s)))
        return parts

    @cached_property
    def numeric(self) -> NumericMultibody:
        """The matrices and vectors as floats (validated: M symmetric positive definite, R in
        (0, 1], lower < upper, w not zero)."""
        n = len(self.coordinates)

        def mat(rows, what):
            return np.array([[self._num(rows[i][j], f"{what}[{i}][{j}]") for j in range(n)]
                             for i in range(n)])

        M, C, K = mat(self.mass, "mass"), mat(self.damping, "damping"), mat(self.stiffness,
                                                                            "stiffness")
        if not np.allclose(M, M.T) or np.any(np.linalg.eigvalsh((M + M.T) / 2) <= 0):
            raise ModelError(f"model {self.name!r}: the mass matrix {M.tolist()} must be "
                             "symmetric positive definite", key="mass")
        parts = self._forcing_parts()
        f0, fc, fs = (np.array([self._num(p[k], f"forcing[{i}]") for i, p in enumerate(parts)])
                      for k in range(3))
        omega = 0.0 if self.forcing_frequency is None else self._num(self.forcing_frequency,
                                                                     "forcing_frequency")
        if np.any(fc) or np.any(fs):
            if not omega > 0:
                raise ModelError(f"model {self.name!r}: forcing_frequency = {omega:g} must be "
                                 "> 0", key="forcing_frequency")
        w = np.array([self._num(x, f"contact[{i}]") for i, x in enumerate(self.contact)])
        if not np.any(w):
            raise ModelError(f"model {self.name!r}: the contact coordinate is zero",
                             key="contact")
        lo = -math.inf if self.lower is None else self._num(self.lower, "contact lower")
        hi = math.inf if self.upper is None else self._num(self.upper, "contact upper")
        if not lo < hi:
            raise ModelError(f"model {self.name!r}: the lower stop {lo:g} of the contact is not "
                             f"below the upper one {hi:g}", key="contact")
        R = self._num(self.R, "contact R")
        if not 0.0 < R <= 1.0:
            raise ModelError(f"model {self.name!r}: R = {R:g} is outside (0, 1]", key="contact")
        return NumericMultibody(M, C, K, f0, fc, fs, omega, w, lo, hi, R)

    @property
    def equation_text(self) -> str:
        """``M q'' + C q' + K q = f(t), q = (...)`` (the provenance's equation)."""
        return f"M q'' + C q' + K q = f(t), q = ({', '.join(self.coordinates)})"

    def describe(self) -> str:
        """A few lines: coordinates, matrices, forcing, contact and parameters."""
        q = ", ".join(self.coordinates)
        r = " + ".join(f"({w})*{c}" for w, c in zip(self.contact, self.coordinates, strict=True)
                       if w != 0)
        lines = [f"{self.name}: M q'' + C q' + K q = f(t), q = ({q})",
                 f"  M = {[list(r_) for r_ in self.mass]}",
                 f"  C = {[list(r_) for r_ in self.damping]}",
                 f"  K = {[list(r_) for r_ in self.stiffness]}",
                 f"  f = {list(self.forcing)}",
                 f"  contact r = {r}: {self.lower} <= r <= {self.upper}, R = {self.R}"]
        lines += [f"  {p.name} = {self.values[p.name]:g}  in {p.range_text}"
                  + (f"  {p.description}" if p.description else "") for p in self.parameters]
        return "\n".join(lines)

    # ------------------------------------------------------------------ light-mass limit
    def light_mass_limit(self, threshold: float = LIGHT_MASS_THRESHOLD) -> LightMassLimit:
        r"""The free mass in a clearance moving with the rest of the system, for a light mass.

        For a light free mass (coordinate j: no spring, damper or force on it) the impulses
        of the impacts leave the rest of the system ("the primary", coordinates p) in its
        steady forced motion ``q_p(t) = q_s + Re(Q e^{i Omega t})``,
        ``(K_p - Omega**2 M_p + i Omega C_p) Q = fc_p - i fs_p``, ``K_p q_s = f0_p`` (q_s only
        shifts the centre of the clearance).  The
        contact coordinate ``r = w_j y + w_p . q_p(t)`` then moves as
        ``r'' = e''(t)``, ``e = w_p . (q_p - q_s)``, in the fixed stops [lower, upper], with
        ``r'+ = -R r'-`` (the limit mu -> 0 of the impact law): a moving clearance.

        It holds where (each checked, the failing ones in ``conditions``): the mass ratio mu
        and the feedback of the impulses on the primary are small (the feedback's share of the
        bouncing's forcing, feedback X/Delta, also against the impact losses 2 (1 - R)/pi
        that decide the stability of the bouncing at second order), the contact is
        near-elastic (1 - R small), the clearance's motion is small against the clearance
        (X << Delta), the primary is damped (its free motion dies out: one fast phase, the
        bouncing's), and the forcing can sustain a 1:1 bouncing locked to it (first-order
        averaging: X >= (1 - R) Delta/pi).  The thresholds are ``threshold`` (0.2).

        Raises
        ------
        TransformError
            No single free coordinate, a one-sided contact, no harmonic forcing, a primary
            without a steady forced motion (a singular dynamic stiffness, a static force without
            stiffness).
        ModelError
            ``threshold`` outside (0, 1).
        """
        if isinstance(threshold, bool) or not isinstance(threshold, (int, float)) or \
                not 0 < threshold < 1:
            raise ModelError(f"threshold must be a number in (0, 1), got {threshold!r}")
        nm = self.numeric
        N = nm.M.shape[0]
        name = self.name

        def free(j):
            others = [i for i in range(N) if i != j]
            return (not np.any(nm.M[j, others]) and not np.any(nm.C[j]) and not np.any(nm.C[:, j])
                    and not np.any(nm.K[j]) and not np.any(nm.K[:, j])
                    and nm.f0[j] == nm.fc[j] == nm.fs[j] == 0 and nm.w[j] != 0)

        cand = [j for j in range(N) if free(j)] if N > 1 else []
        if len(cand) != 1:
            raise TransformError(
                f"model {name!r}: the light-mass limit needs exactly one free coordinate (no "
                "spring, damper or force on it, in the contact) beside the rest of the system; "
                f"found {[self.coordinates[j] for j in cand]}: the engine cannot transform this "
                "N-degree-of-freedom model (simulate it with simulate_multibody)")
        (j,) = cand
        if not (math.isfinite(nm.lower) and math.isfinite(nm.upper)):
            raise TransformError(f"model {name!r}: the light-mass limit needs a clearance (a "
                                 "lower and an upper stop of the contact)")
        if not (nm.omega > 0 and (np.any(nm.fc) or np.any(nm.fs))):
            raise TransformError(f"model {name!r}: no harmonic forcing: the clearance of the "
                                 "free mass does not move (the autonomous free mass in a fixed "
                                 "clearance is the 1-DOF model, Sec. 4.2)")
        p = [i for i in range(N) if i != j]
        Mp, Cp, Kp = (A[np.ix_(p, p)] for A in (nm.M, nm.C, nm.K))
        wp, wj = nm.w[p], float(nm.w[j])
        Z = Kp - nm.omega**2 * Mp + 1j * nm.omega * Cp
        try:
            Q = np.linalg.solve(Z, nm.fc[p] - 1j * nm.fs[p])
            Zi = np.linalg.inv(Z)
        except np.linalg.LinAlgError:
            raise TransformError(f"model {name!r}: the rest of the system has no steady forced "
                                 f"motion at Omega = {nm.omega:g} (undamped resonance)") from None
        if np.any(nm.f0[p]) and np.linalg.matrix_rank(Kp) < len(p):
            raise TransformError(f"model {name!r}: a static force on the rest of the system, "
                                 "which has no stiffness against it: no steady motion")
        ec, es = float(wp @ Q.real) + 0.0, float(-(wp @ Q.imag)) + 0.0
        D = (nm.upper - nm.lower) / 2
        R = nm.R
        X = math.hypot(ec, es)
        wMw_p = float(wp @ np.linalg.solve(Mp, wp))
        mu = float(nm.M[j, j] * wMw_p / wj**2)
        # the 1:1 bouncing: |r'| = V, impulses (1 + R) V w_p/(w . M^-1 w) alternating every
        # pi/Omega, whose fundamental is 2 Omega/pi times one impulse
        V = 2 * D * nm.omega / math.pi
        lam1 = 2 * nm.omega / math.pi * (1 + R) * V / (wj**2 / nm.M[j, j] + wMw_p)
        feedback = float(abs(wp @ Zi @ wp) * lam1 / X) if X > 0 else math.inf
        conds = []
        if mu > threshold:
            conds.append(f"the mass ratio mu = {mu:.3g} is not small (> {threshold:g})")
        if feedback > threshold:
            conds.append(f"the impacts change the primary's motion: the fundamental of their "
                         f"impulses moves the contact by {feedback:.3g} of its amplitude X "
                         f"(> {threshold:g}); the primary is not in its unperturbed steady "
                         "motion")
        elif feedback * X / D > threshold * 2 * (1 - R) / math.pi:
            conds.append(f"the impulses' feedback on the bouncing, {feedback:.3g} X/Delta = "
                         f"{feedback * X / D:.3g}, is not small against the impact losses "
                         f"2 (1 - R)/pi = {2 * (1 - R) / math.pi:.3g} that decide its stability")
        if 1 - R > threshold:
            conds.append(f"the contact is not near-elastic: 1 - R = {1 - R:.3g} > {threshold:g}")
        if X > threshold * D:
            conds.append(f"the clearance's motion X = {X:.3g} is not small against the half "
                         f"clearance Delta = {D:.3g} (X/Delta > {threshold:g})")
        modes = np.linalg.eigvals(np.block([[np.zeros_like(Mp), np.eye(len(p))],
                                            [-np.linalg.solve(Mp, Kp), -np.linalg.solve(Mp, Cp)]]))
        if np.any(modes.real >= 0):
            conds.append("the primary is undamped (a mode with Re >= 0): its free motion does "
                         "not die out and a second fast phase remains beside the bouncing")
        if X < (1 - R) * D / math.pi:
            conds.append(f"no bouncing locked 1:1 to the forcing: X = {X:.3g} < (1 - R) Delta/pi "
                         f"= {(1 - R) * D / math.pi:.3g} (the forcing cannot make up for the "
                         "impact losses)")
        P, c = self._frequency()
        Rsym = self.R if isinstance(self.R, sp.Symbol) else None
        fixed = [next(q for q in self.parameters if q.name == P.name)]
        if Rsym is not None:
            fixed.append(next(q for q in self.parameters if q.name == Rsym.name))
        template = _moving_clearance(name, self.coordinates[j], P, c,
                                     Rsym if Rsym is not None else sp.Float(R), tuple(fixed))
        one = template.with_params(Xc=0.0 - ec, Xs=0.0 - es, Delta=D,
                                   **{q.name: self.values[q.name] for q in fixed})
        return LightMassLimit(one, j, mu, X, feedback, tuple(conds))

    def _frequency(self):
        """``(P, c)`` with the forcing frequency ``c P``, P a parameter."""
        ff = self.forcing_frequency
        syms = sorted(ff.free_symbols, key=str) if ff is not None else []
        c = sp.nsimplify(ff / syms[0]) if len(syms) == 1 else None
        if c is None or c.free_symbols or syms[0].name not in self.values:
            raise TransformError(f"model {self.name!r}: the forcing frequency {ff} must be one "
                                 "parameter times a number for the light-mass limit")
        return sp.Symbol(syms[0].name, real=True), c
