"""Frequency-response curves of resonantly forced impact oscillators (issue 7).

From the first-order slow flow of :mod:`vibroimpact.forced.transform` (resonance ``Omega ~ n``)::

    dA/dpsi   = E_A(A, chi; Omega) = a0(A) + a1(A) sin chi + a2(A) cos chi
    dchi/dpsi = E_chi(A, chi; Omega) = b0(A) + b1(A) sin chi + b2(A) cos chi

(the forcing enters f_1 linearly, so E_1 is linear in sin chi, cos chi -- checked, not assumed).
Stationary points: the 2x2 linear system gives (sin chi, cos chi) as functions of (A, Omega),
and ``sin^2 chi + cos^2 chi = 1`` is the *implicit closed form* ``G(A, Omega) = 0`` of the
frequency response (for ``forced-stop`` a quadratic in A).  Its numerator ``N(A, Omega)`` is
traced by pseudo-arclength continuation in the (Omega, A) plane, which follows the curve through
its folds; every point gets the eigenvalues of the slow-flow Jacobian d(E_A, E_chi)/d(A, chi)
(stable: both real parts negative), folds (saddle-nodes, det J = 0) are refined by Newton on
``N = N_A = 0``, the peak by Newton on ``N = N_Omega = 0``, and the backbone is ``b0 = 0``
(the unforced frequency-amplitude relation).  Validation: exact period-1 orbits
(:mod:`vibroimpact.forced.periodic`) and simulated sweeps up and down in Omega.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np
import sympy as sp

from .._json import dumps, jsonable
from .._version import __version__
from ..errors import TransformError, VibroImpactError, check_range
from ..model import ImpactOscillator, forcing_frequency, s_sym, t_sym, v_sym
from ._common import ResponseError, check_int, check_model, stationary_points
from .periodic import LinearForcedFlight, periodic_orbits
from .transform import A_sym, chi_sym, first_order, forced_standard_form, resonances_at

__all__ = ["FrequencyResponse", "Branch", "Fold", "frequency_response", "slow_flow_equations",
           "exact_errors", "sweep"]


# ---------------------------------------------------------------------------------- results
@dataclass(frozen=True)
class Branch:
    """A part of a response curve with one stability type.

    ``omega``, ``A``, ``chi`` are arrays along the curve; ``eigenvalues`` has shape (m, 2);
    ``flags`` one comma-separated string of validity flags per point ('' when valid).
    """

    index: int
    curve: int
    stable: bool
    omega: np.ndarray
    A: np.ndarray
    chi: np.ndarray
    eigenvalues: np.ndarray
    flags: tuple


@dataclass(frozen=True)
class Fold:
    """A saddle-node of the slow flow (a fold of the response curve in Omega)."""

    omega: float
    A: float
    chi: float
    det: float
    kind: str = "saddle-node"


@dataclass(frozen=True)
class FrequencyResponse:
    """First-order frequency response of a forced impact oscillator near ``Omega ~ n``.

    Attributes
    ----------
    model : str
    parameters : dict
        Parameter values (Omega is the varied one).
    n : int
        Resonance index: chi = n psi - Omega t, impacts every n pi / Omega.
    resonant_indices : tuple of int
        The first-order resonances n found among the indices tried (one stop: those whose
        resonance can meet the range; clearance: n <= max_index).
    equations : tuple of str
        ``dA/dpsi = ...``, ``dchi/dpsi = ...`` (first order, eps = 1).
    closed_form : str
        The implicit response ``N(A, Omega) = 0``.
    omega_range : (float, float)
    branches : tuple of Branch
    folds : tuple of Fold
    peak : dict or None
        ``{"omega", "A"}`` of the largest amplitude.
    backbone : dict
        ``{"omega": array, "A": array, "expr": str}``: free-oscillation Omega(A) = n omega(A).
    nonimpacting : dict
        ``{"omega", "amplitude", "exists"}``: the linear motion that does not reach the stop.
    exact : tuple of dict
        Predicted against exact periodic orbits (one row per pair, unmatched ones flagged).
    simulated : tuple of dict
        Sweep points (direction "up"/"down", Omega, measured amplitude, impacting, period-1).
    warnings : tuple of str
        Every validity problem found (grazing, coexisting motions, sticking, non-resonance).
    status : str
        "ok", "non-resonant" or "no-branch".
    order : int
        Averaging order of the branches (1 or 2).
    reference_branches : tuple of Branch
        At order 2: the first-order branches (drawn thin for comparison).
    message : str
    provenance : dict
    """

    model: str
    parameters: dict
    n: int
    resonant_indices: tuple
    equations: tuple
    closed_form: str
    omega_range: tuple
    branches: tuple
    folds: tuple
    peak: dict | None
    backbone: dict
    nonimpacting: dict
    exact: tuple = ()
    simulated: tuple = ()
    warnings: tuple = ()
    status: str = "ok"
    order: int = 1
    reference_branches: tuple = ()
    message: str = ""
    provenance: dict = field(default_factory=dict)

    # ------------------------------------------------------------------ views
    def to_frame(self):
        """One row per curve point: branch, stable, omega, A, chi, eigenvalues, flags."""
        import pandas as pd

        rows = []
        for b in self.branches:
            for i in range(len(b.omega)):
                ev = b.eigenvalues[i]
                rows.append({"branch": b.index, "curve": b.curve, "stable": b.stable,
                             "omega": b.omega[i], "A": b.A[i], "chi": b.chi[i],
                             "eig1_re": ev[0].real, "eig1_im": ev[0].imag,
                             "eig2_re": ev[1].real, "eig2_im": ev[1].imag,
                             "flags": b.flags[i]})
        return pd.DataFrame(rows, columns=["branch", "curve", "stable", "omega", "A", "chi",
                                           "eig1_re", "eig1_im", "eig2_re", "eig2_im", "flags"])

    def exact_frame(self):
        import pandas as pd

        return pd.DataFrame(list(self.exact))

    def simulated_frame(self):
        import pandas as pd

        return pd.DataFrame(list(self.simulated))

    def to_csv(self, path) -> None:
        """The curve points (:meth:`to_frame`) as CSV."""
        self.to_frame().to_csv(path, index=False)

    def to_dict(self) -> dict[str, Any]:
        conv = jsonable
        d = {k: getattr(self, k) for k in self.__dataclass_fields__}
        d["branches"] = [{**asdict(b), "eigenvalues": conv(b.eigenvalues)} for b in self.branches]
        d["reference_branches"] = [{**asdict(b), "eigenvalues": conv(b.eigenvalues)}
                                   for b in self.reference_branches]
        d["folds"] = [asdict(f) for f in self.folds]
        return conv(d)

    def to_json(self) -> str:
        return dumps(self.to_dict(), indent=1)

    def error_table(self) -> list[dict]:
        """Rows of the exact comparison with the largest errors per branch type."""
        return list(self.exact)

    def plot(self, ax=None, *, backbone: bool = True, legend: bool = True):
        """A against Omega: stable branches solid, unstable dashed, simulated points circles
        (filled: sweep up, open: sweep down), exact periodic orbits '+', folds triangles,
        the backbone dash-dotted and the non-impacting motion's range dotted."""
        from ..plotting import _axes

        ax = _axes(ax)
        for b in self.reference_branches:
            ax.plot(b.omega, b.A, "-" if b.stable else "--", color="0.7", lw=0.9)
        if self.reference_branches:
            ax.plot([], [], "-", color="0.7", lw=0.9, label="first order (reference)")
        faded = False
        for b in self.branches:
            graz = np.array(["near-grazing" in f for f in b.flags], bool)
            ls, col = ("-" if b.stable else "--"), ("C0" if b.stable else "C3")
            ax.plot(b.omega, np.where(graz, np.nan, b.A), ls, color=col, lw=1.6)
            if graz.any():
                # keep the joining point so that the faded part continues the line
                g2 = graz | np.r_[graz[1:], False] | np.r_[False, graz[:-1]]
                ax.plot(b.omega, np.where(g2, b.A, np.nan), ls, color=col, lw=1.0, alpha=0.3)
                faded = True
        if faded:
            ax.plot([], [], "-", color="0.5", alpha=0.3, label="near-grazing (outside validity)")
        ordname = {1: "1st", 2: "2nd"}.get(self.order, f"order {self.order}")
        ax.plot([], [], "-", color="C0", label=f"stable (averaged, {ordname} order)")
        ax.plot([], [], "--", color="C3", label=f"unstable (averaged, {ordname} order)")
        if backbone and len(self.backbone.get("omega", ())):
            ax.plot(self.backbone["omega"], self.backbone["A"], "-.", color="0.5", lw=1,
                    label="backbone")
        for f in self.folds:
            ax.plot(f.omega, f.A, "v", color="k", ms=6)
        if self.folds:
            ax.plot([], [], "v", color="k", label="fold (saddle-node)")
        if self.exact:
            ex = [r for r in self.exact if r.get("A_exact") is not None
                  and np.isfinite(r["A_exact"])]
            st = [r for r in ex if r["stable_exact"]]
            un = [r for r in ex if not r["stable_exact"]]
            if st:
                ax.plot([r["omega"] for r in st], [r["A_exact"] for r in st], "+", color="k",
                        ms=7, label="exact orbit, stable")
            if un:
                ax.plot([r["omega"] for r in un], [r["A_exact"] for r in un], "x", color="C3",
                        ms=5, label="exact orbit, unstable")
        if self.simulated:
            for direction, fill in (("up", "full"), ("down", "none")):
                pts = [r for r in self.simulated if r["direction"] == direction
                       and (r["period1"] or not r["impacting"])]
                if pts:
                    ax.plot([r["omega"] for r in pts], [r["A"] for r in pts], "o",
                            mfc="C2" if fill == "full" else "none", mec="C2", ms=5,
                            label=f"simulated, sweep {direction}")
            other = [r for r in self.simulated if r["impacting"] and not r["period1"]]
            if other:
                ax.plot([r["omega"] for r in other], [r["A"] for r in other], "o", mfc="none",
                        mec="0.5", ms=4, label="simulated, impacting, not period-1")
        ni = self.nonimpacting
        if len(ni.get("omega", ())):
            om = np.asarray(ni["omega"])
            amp = np.where(np.asarray(ni["exists"]), np.asarray(ni["amplitude"]), np.nan)
            if np.any(np.isfinite(amp)):
                ax.plot(om, amp, ":", color="0.3", lw=1,
                        label="non-impacting motion (exists)")
        ax.set_xlabel(r"forcing frequency $\Omega$")
        clearance = self.provenance.get("kind") == "clearance"
        ax.set_ylabel(r"amplitude $a=\sqrt{s^2+\dot s^2}$" if clearance
                      else r"amplitude $A$ of $z=|s-d|$")
        ax.set_xlim(*self.omega_range)
        tops = [float(np.max(b.A)) for b in self.branches]
        tops += [r["A"] for r in self.simulated if np.isfinite(r["A"])]
        ax.set_ylim(0, 1.25 * max(tops) if tops else None)
        pars = ", ".join(f"{k}={v:g}" for k, v in self.parameters.items() if k != "Omega")
        near = (f"{self.n}\\,\\omega(a)" if clearance and self.n != 1 else
                r"\omega(a)" if clearance else f"{self.n}")
        ax.set_title(f"{self.model}: response near $\\Omega\\approx{near}$  ({pars})",
                     fontsize=9)
        if legend:  # beside the axes: inside, it hides branch or simulated points
            ax.legend(fontsize=7, loc="upper left", bbox_to_anchor=(1.01, 1.0),
                      borderaxespad=0.0)
        return ax


# ---------------------------------------------------------------------------------- slow flow
def _coeffs_trig(e):
    """(c0, c_sin, c_cos) with e = c0 + c_sin sin chi + c_cos cos chi (exact check)."""
    e = sp.expand(e)
    S, C = sp.symbols("S_ C_")
    ex = sp.expand(e.xreplace({sp.sin(chi_sym): S, sp.cos(chi_sym): C}))
    if ex.has(chi_sym):
        raise TransformError(f"E_1 = {e} is not linear in sin chi, cos chi")
    p = sp.Poly(ex, S, C)
    if p.total_degree() > 1:
        raise TransformError(f"E_1 = {e} is not linear in sin chi, cos chi")
    return (p.coeff_monomial(1), p.coeff_monomial(S), p.coeff_monomial(C))


def slow_flow_equations(model: ImpactOscillator, n: int):
    """First-order slow flow (E_A, E_chi) in A, chi and the model's symbols (eps = 1)."""
    ff = forced_standard_form(model, n, order=1)
    E = tuple(sp.expand(ff.to_physical(e)) for e in first_order(ff.standard_form))
    return ff, E


class _Flow:
    """Numeric functions of the first-order slow flow at fixed parameters (Omega free)."""

    def __init__(self, model: ImpactOscillator, n: int):
        ff, E = slow_flow_equations(model, n)
        self.ff, self.E = ff, E
        W = ff.omega
        vals = {p.symbol: model.values[p.name] for p in model.parameters if p.symbol != W}
        self.vals = vals
        Eb = [sp.expand(e.xreplace(vals)) for e in E]
        (a0, a1, a2), (b0, b1, b2) = (_coeffs_trig(e) for e in Eb)
        self.Wsym = W
        S_, C_ = sp.symbols("S_ C_")
        det = sp.simplify(a1 * b2 - a2 * b1)
        if det == 0:
            raise TransformError(
                f"model {model.name!r}: no forcing survives first-order averaging at n = {n} "
                "(the response has no forced branch at this resonance)")
        S = sp.together((-a0 * b2 + a2 * b0) / det)
        C = sp.together((-a1 * b0 + a0 * b1) / det)
        G = sp.together(S**2 + C**2 - 1)
        N = sp.expand(sp.numer(G))
        self.N_expr = N
        self.backbone_expr = b0
        self.rate_expr = -sp.diff(a0, A_sym)
        lam = lambda e: sp.lambdify((A_sym, W), e, "numpy")  # noqa: E731
        self.S, self.C = lam(S), lam(C)
        self.N, self.NA, self.NW = lam(N), lam(sp.diff(N, A_sym)), lam(sp.diff(N, W))
        self.NAA, self.NAW, self.NWW = (lam(sp.diff(N, A_sym, A_sym)),
                                        lam(sp.diff(N, A_sym, W)), lam(sp.diff(N, W, W)))
        args = (A_sym, chi_sym, W)
        J = sp.Matrix(Eb).jacobian([A_sym, chi_sym])
        self.J = sp.lambdify(args, J, "numpy")
        self.Ef = sp.lambdify(args, Eb, "numpy")
        try:
            self.poly_A = sp.Poly(N, A_sym)
            self.poly_coeffs = [sp.lambdify(W, c, "numpy") for c in self.poly_A.all_coeffs()]
        except sp.PolynomialError:
            self.poly_A = None
        # the same elimination with the parameters as symbols, for display
        (s0, s1, s2), (c0, c1, c2) = (_coeffs_trig(e) for e in E)
        dsym = sp.simplify(s1 * c2 - s2 * c1)
        Ssym = sp.together((-s0 * c2 + s2 * c0) / dsym)
        Csym = sp.together((-s1 * c0 + s0 * c1) / dsym)
        self.closed_form = sp.collect(sp.expand(sp.numer(sp.together(Ssym**2 + Csym**2 - 1))),
                                      A_sym, sp.factor)
        self.sin_cos = (sp.simplify(Ssym), sp.simplify(Csym))
        self.backbone_text = "; ".join(f"{W} = {e}" for e in sp.solve(sp.Eq(c0, 0), W))
        sol = sp.solve(sp.Eq(b0, 0), W)
        self.backbone_sol = [s for s in sol if s.is_real is not False]

    def roots(self, W, lo, hi):
        """All A in (lo, hi) with N(A, W) = 0 at one Omega."""
        if self.poly_A is not None:
            c = np.array([float(f(W)) * np.ones(1) for f in self.poly_coeffs]).ravel()
            nz = np.nonzero(np.abs(c) > 0)[0]
            if len(nz) == 0:
                return np.array([])
            r = np.roots(c[nz[0]:])
            r = r[np.abs(r.imag) <= 1e-9 * (1 + np.abs(r.real))].real
        else:
            g = np.geomspace(lo, hi, 2000)
            v = self.N(g, W)
            r = []
            from scipy.optimize import brentq
            for i in np.nonzero(np.sign(v[:-1]) * np.sign(v[1:]) < 0)[0]:
                r.append(brentq(lambda a: self.N(a, W), g[i], g[i + 1]))
            r = np.array(r)
        return np.sort(r[(r > lo) & (r < hi)])

    def predict(self, W, lo, hi):
        """[(A, chi, stable)] of every stationary point at one Omega."""
        return stationary_points(self, W, lo, hi)

    def point(self, A, W):
        chi = math.atan2(float(self.S(A, W)), float(self.C(A, W)))
        J = np.array(self.J(A, chi, W), dtype=float)
        return chi, np.linalg.eigvals(J), float(np.linalg.det(J)), float(np.trace(J))


class _FlowN:
    """Slow flow of order N >= 2 at fixed parameters: H(A, chi; Omega) = (E_A, E_chi) summed
    over the orders (eps = 1).  No closed form in general (E_2 has sin chi cos chi, cos^2 chi):
    stationary points by Newton from the first-order ones and pseudo-arclength continuation in
    (Omega, A, chi)."""

    def __init__(self, model: ImpactOscillator, n: int, order: int, first: _Flow):
        from .transform import slow_flow

        Ek = slow_flow(model, n, order)
        self.first = first
        self.Ek = Ek
        self.E = tuple(sp.Add(*[row[i] for row in Ek]) for i in range(2))
        W = first.Wsym
        self.Wsym = W
        vals = first.vals
        Eb = [e.xreplace(vals) for e in self.E]
        args = (A_sym, chi_sym, W)
        self.H = sp.lambdify(args, Eb, "numpy")
        self.Jfull = sp.lambdify(args, sp.Matrix(Eb).jacobian([A_sym, chi_sym, W]), "numpy")
        # backbone: forcing amplitude -> 0 (the symbols multiplying the t-dependent terms of F)
        F = model.F
        trig_t = {a: 0 for a in F.atoms(sp.sin, sp.cos) if a.has(t_sym)}
        amp = (sp.expand(F) - sp.expand(F).xreplace(trig_t)).free_symbols - {W, t_sym}
        amp -= {s_sym, v_sym}
        bb = sp.expand(self.E[1].xreplace({a: 0 for a in amp}))
        self.backbone_text = "; ".join(f"{W} = {sp.simplify(e)}"
                                       for e in sp.solve(sp.Eq(bb, 0), W))
        self.backbone_sol = [e.xreplace(vals) for e in sp.solve(sp.Eq(bb, 0), W)]
        self.rate_expr = first.rate_expr

    def jac(self, A, chi, W):
        return np.array(self.Jfull(A, chi, W), dtype=float)

    def point(self, A, W, chi):
        J = self.jac(A, chi, W)[:, :2]
        return chi, np.linalg.eigvals(J), float(np.linalg.det(J)), float(np.trace(J))

    def correct(self, A, chi, W):
        def F(y):
            return self.H(y[0], y[1], W)

        def J(y):
            return self.jac(y[0], y[1], W)[:, :2]

        y, ok = _newton2(F, J, np.array([A, chi], float))
        return (float(y[0]), float(y[1])) if ok and y[0] > 0 else None

    def predict(self, W, lo, hi):
        out = []
        for a, chi, _ in self.first.predict(W, lo, hi):
            c = self.correct(a, chi, W)
            if c is None or not lo < c[0] < hi:
                continue
            if any(abs(c[0] - o[0]) < 1e-9 * (1 + c[0]) for o in out):
                continue
            _, eig, _, _ = self.point(c[0], W, c[1])
            out.append((c[0], _wrap(c[1]), bool(np.max(eig.real) < 0)))
        return sorted(out)


def _correct(F, J, pred, t):
    """Pseudo-arclength corrector: Newton on ``F(z) = 0, t.(z - pred) = 0`` from ``pred``.

    Scaled coordinates are O(1): converged at |dz| < 1e-10, or < 1e-8 after 12 steps (F carries
    rounding ~1e-16 of its largest terms).  Returns ``(z, converged)``.
    """
    z = np.array(pred, float)
    dz = np.full(len(z), np.inf)
    for _ in range(12):
        f = np.concatenate([np.asarray(F(z), float).ravel(), [np.dot(t, z - pred)]])
        M = np.vstack([np.asarray(J(z), float), t])
        try:
            dz = np.linalg.solve(M, -f)
        except np.linalg.LinAlgError:
            return z, False
        z = z + dz
        if np.max(np.abs(dz)) < 1e-10:
            return z, True
    return z, bool(np.max(np.abs(dz)) < 1e-8)


def _trace_curve3(flow, y0, box, h0, scale, max_steps=4000):
    """Pseudo-arclength continuation of H(A, chi; W) = 0 in y = (W, A, chi), both ways."""
    sc = np.array([scale[0], scale[1], 1.0])

    def Hs(z):
        y = z * sc
        return np.asarray(flow.H(y[1], y[2], y[0]), float)

    def Js(z):
        y = z * sc
        J = flow.jac(y[1], y[2], y[0])          # columns A, chi, W
        return np.array([J[:, 2], J[:, 0], J[:, 1]]).T * sc

    return _continue(Hs, Js, y0, sc, box, h0, max_steps)


def _continue(F, J, y0, sc, box, h0, max_steps):
    """Pseudo-arclength continuation of ``F(z) = 0`` (m equations, m + 1 unknowns) through
    ``y0`` in both directions, in scaled coordinates ``z = y / sc`` (``J``: the m x (m + 1)
    Jacobian in z).  Stops when (y[0], y[1]) = (Omega, A) leaves ``box`` or the curve closes.
    Returns ``(points y, closed)``."""
    (wlo, whi), (alo, ahi) = box

    def tangent(z, prev=None):
        Jz = np.atleast_2d(np.asarray(J(z), float))
        t = np.array([-Jz[0, 1], Jz[0, 0]]) if len(Jz) == 1 else np.cross(Jz[0], Jz[1])
        nt = np.linalg.norm(t)
        if nt == 0:
            return None
        t /= nt
        if prev is not None and np.dot(t, prev) < 0:
            t = -t
        return t

    z0 = np.array(y0, float) / sc
    halves = []
    for direction in (1.0, -1.0):
        z = z0.copy()
        t = tangent(z)
        if t is None:
            break
        t = direction * t
        pts = [z * sc]
        h = h0
        for _ in range(max_steps):
            x, ok = _correct(F, J, z + h * t, t)
            if not ok or np.linalg.norm(x - z) > 2.5 * h:
                h *= 0.5
                if h < 1e-7:
                    break
                continue
            tn = tangent(x, t)
            if tn is None:
                break
            z, t = x, tn
            y = z * sc
            pts.append(y)
            h = min(h * 1.3, h0)
            if not (wlo <= y[0] <= whi and alo <= y[1] <= ahi):
                break
            if len(pts) > 10 and np.linalg.norm((z - z0)[:2]) < 0.5 * h:
                return np.array(pts), True  # closed curve
        halves.append(np.array(pts))
    if len(halves) == 1:
        return halves[0], False
    return np.vstack([halves[1][::-1], halves[0][1:]]), False


def _second_order(out, model, first, n, order, box, scale, d_eff, grazing_ratio, detuning_tol,
                  fl_lin):
    """Replace the branches of a first-order result by those of order ``order``."""
    from dataclasses import replace

    flow = _FlowN(model, n, order, first)
    (wlo, whi), (alo, ahi) = box
    seeds = []
    for b in out.branches:
        for i in np.linspace(0, len(b.omega) - 1, 7).astype(int):
            seeds.append((b.omega[i], b.A[i], b.chi[i]))
    curves = []
    h0 = 0.004
    for w, a, chi in seeds:
        if curves and any(np.min(np.hypot((c[:, 0] - w) / scale[0], (c[:, 1] - a) / scale[1]))
                          < 0.02 for c in curves):
            continue
        c = flow.correct(a, chi, w)
        if c is None:
            continue
        pts, _ = _trace_curve3(flow, (w, c[0], c[1]), box, h0, scale)
        curves.append(pts)
    branches, folds = _branches_of(
        curves, lambda p: (p[:, 0] >= wlo) & (p[:, 0] <= whi) & (p[:, 1] > alo) & (p[:, 1] <= ahi),
        lambda p: flow.point(p[1], p[0], p[2]),
        lambda pts, info: np.array([_wrap(x) for x in pts[:, 2]]),
        lambda pts, i, det: _refine_fold3(flow, pts[i], pts[i + 1], det[i], det[i + 1]),
        lambda w, a: _flags(w, a, n, d_eff, grazing_ratio, detuning_tol, fl_lin))
    peak = None
    for pts in curves:
        i = int(np.argmax(pts[:, 1]))
        if 0 < i < len(pts) - 1:
            # quadratic through three points along the curve
            ss = np.array([-1.0, 0.0, 1.0])
            ca = np.polyfit(ss, pts[i - 1:i + 2, 1], 2)
            cw = np.polyfit(ss, pts[i - 1:i + 2, 0], 2)
            sm = -ca[1] / (2 * ca[0]) if ca[0] != 0 else 0.0
            cand = {"omega": float(np.polyval(cw, sm)), "A": float(np.polyval(ca, sm)),
                    "interior": True}
        else:
            cand = {"omega": float(pts[i, 0]), "A": float(pts[i, 1]), "interior": False}
        if peak is None or cand["A"] > peak["A"]:
            peak = cand
    A = np.geomspace(max(alo, 1e-9), ahi, 400)
    bb = {"omega": np.array([]), "A": np.array([]), "expr": flow.backbone_text}
    for sol in flow.backbone_sol:
        f = sp.lambdify(A_sym, sol, "numpy")
        with np.errstate(all="ignore"):
            w = np.broadcast_to(np.asarray(f(A), float), A.shape).copy()
        keep = np.isfinite(w) & (w >= wlo) & (w <= whi)
        bb = {"omega": w[keep], "A": A[keep], "expr": flow.backbone_text}
        break
    eqs = tuple(f"dA/dpsi = {flow.E[0]}" if i == 0 else f"dchi/dpsi = {flow.E[1]}"
                for i in range(2))
    res = replace(out, order=order, branches=tuple(branches),
                  folds=tuple(sorted(folds, key=lambda f: f.omega)), peak=peak, backbone=bb,
                  equations=eqs, reference_branches=out.branches,
                  closed_form=f"(first order) {out.closed_form}",
                  message=f"{len(branches)} branch(es), {len(folds)} fold(s) near Omega ~ {n} "
                  f"(order {order})",
                  provenance={**out.provenance, "order": order,
                              "method": f"order-{order} averaging, Newton from first order, "
                              "pseudo-arclength in (Omega, A, chi)"})
    return res, flow


def _refine_fold3(flow, p, q, dp, dq):
    lam = dp / (dp - dq)
    y = np.asarray(p) + lam * (np.asarray(q) - np.asarray(p))   # (W, A, chi)

    def G(y):
        W, A, chi = y
        h = flow.H(A, chi, W)
        return np.array([h[0], h[1], np.linalg.det(flow.jac(A, chi, W)[:, :2])], float)

    for _ in range(30):
        g = G(y)
        J = np.zeros((3, 3))
        for j in range(3):
            e = np.zeros(3)
            e[j] = 1e-7 * max(1.0, abs(y[j]))
            J[:, j] = (G(y + e) - G(y - e)) / (2 * e[j])
        try:
            dy = np.linalg.solve(J, -g)
        except np.linalg.LinAlgError:
            return None
        y = y + dy
        if np.max(np.abs(dy)) < 1e-12 * (1 + np.max(np.abs(y))):
            break
    else:
        return None
    W, A, chi = y
    return Fold(omega=float(W), A=float(A), chi=float(_wrap(chi)), det=float(G(y)[2]))


def _newton2(F, Jf, y, tol=1e-13, maxit=40):
    """Newton; converged at |dy| < tol, or at the rounding floor (|dy| < 1e-9) after maxit."""
    dy = np.full(len(y), np.inf)
    for _ in range(maxit):
        f = np.asarray(F(y), float)
        J = np.asarray(Jf(y), float)
        try:
            dy = np.linalg.solve(J, -f)
        except np.linalg.LinAlgError:
            return y, False
        y = y + dy
        if np.max(np.abs(dy)) < tol * (1 + np.max(np.abs(y))):
            return y, True
    return y, bool(np.all(np.isfinite(y)) and
                   np.max(np.abs(dy)) < 1e-9 * (1 + np.max(np.abs(y))))


def _trace_curve(flow, y0, box, h0, scale, max_steps=4000):
    """Pseudo-arclength continuation of N(A, W) = 0 from y0 = (W, A), both directions."""
    sc = np.array(scale, float)

    def F(z):
        return [flow.N(z[1] * sc[1], z[0] * sc[0])]

    def grad(z):
        # in scaled coordinates u = W/sx, w = A/sy
        W, A = z * sc
        return [[flow.NW(A, W) * sc[0], flow.NA(A, W) * sc[1]]]

    return _continue(F, grad, y0, sc, box, h0, max_steps)


#: highest resonance index averaged by :func:`frequency_response` (symbolic cost grows with n)
MAX_INDEX = 12


def _omega_grid(omega):
    if isinstance(omega, (str, bytes)):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi or an array of positive "
                            f"frequencies, got the string {omega!r} (the LO:HI:NUM form is for "
                            "the command line, --omega)")
    try:
        w = np.asarray(omega, float).ravel()
    except (TypeError, ValueError):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi or an array of positive "
                            f"frequencies, got {omega!r}") from None
    if w.size < 2 or not all(math.isfinite(x) for x in w.tolist()) or np.any(w <= 0):
        raise ResponseError(f"omega must be (lo, hi) with 0 < lo < hi (finite) or an array of "
                            f"at least two finite positive frequencies, got {omega!r}")
    if w.size == 2:
        if not w[0] < w[1]:
            raise ResponseError(f"omega = (lo, hi) needs lo < hi, got {omega!r}")
        return np.linspace(w[0], w[1], 121)
    return np.sort(w)


def _count_arg(name, value):
    """``exact`` / ``simulate``: a bool or an integer >= 0 (number of frequencies)."""
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)) and value >= 0:
        return int(value)
    raise ResponseError(f"{name} must be a bool or an integer >= 0 (number of frequencies), "
                        f"got {value!r}")


def _index_arg(name, value, high=None):
    """A positive integer (resonance index), at most ``high``."""
    return check_int(name, value, 1, high)


def _check_args(A_range, sim_time, grazing_ratio, detuning_tol):
    if A_range is not None:
        try:
            lo, hi = (float(x) for x in A_range)
        except (TypeError, ValueError):
            raise ResponseError(f"A_range must be (lo, hi) with 0 < lo < hi, got "
                                f"{A_range!r}") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and 0 < lo < hi):
            raise ResponseError(f"A_range must be (lo, hi) with 0 < lo < hi (finite), got "
                                f"{A_range!r}")
        A_range = (lo, hi)
    if sim_time is not None:
        sim_time = check_range("sim_time", sim_time, 0, None, low_open=True,
                               error=ResponseError)
    grazing_ratio = check_range("grazing_ratio", grazing_ratio, 0, 1, error=ResponseError)
    detuning_tol = check_range("detuning_tol", detuning_tol, 0, 1, low_open=True,
                               high_open=True, error=ResponseError)
    return A_range, sim_time, grazing_ratio, detuning_tol


def _candidate_indices(wlo, whi, tol, kmax):
    """Resonance indices n whose resonance Omega ~ n (within the relative detuning ``tol``)
    can meet [wlo, whi], nearest to the centre first; and whether the range needs n > kmax."""
    centre = 0.5 * (wlo + whi)
    lo_n = max(1, math.ceil(wlo / (1 + tol) - 1e-12))
    hi_n = math.floor(whi / (1 - tol) + 1e-12)
    cand = sorted(range(lo_n, min(hi_n, kmax) + 1), key=lambda k: (abs(k - centre), k))
    return cand, hi_n > kmax and lo_n > kmax


def _small_warnings(model, W):
    """A warning for every declared small parameter (and 1 - R) with |value| > SMALL."""
    Rsyms = set().union(*(st.R.free_symbols for st in model.stops)) if model.stops else set()
    names, bad = [], []
    for p in model.parameters:
        v = float(model.values[p.name])
        if p.symbol in Rsyms:
            names.append("1 - R")
            if abs(1 - v) > SMALL:
                bad.append(("1 - R", 1 - v))
            continue
        if not p.small or p.symbol == W:
            continue
        names.append(p.name if p.low is not None and p.low >= 0 else f"|{p.name}|")
        if abs(v) > SMALL:
            bad.append((p.name, v))
    if not Rsyms and model.stops:
        R = float(model.numeric_R(0))
        names.append("1 - R")
        if abs(1 - R) > SMALL:
            bad.append(("1 - R", 1 - R))
    assume = ", ".join(names)
    return [f"{k} = {v:g} is not small: the averaged response assumes {assume} << 1 "
            f"(here |{k}| > {SMALL:g}), the branches are outside the validity of the theory"
            for k, v in bad]


#: a declared small parameter above this (in absolute value) triggers a warning
SMALL = 0.2


def frequency_response(model: ImpactOscillator, omega=(1.8, 2.2), *, n: int | None = None,
                       A_range: tuple[float, float] | None = None, exact: int | bool = False,
                       simulate: int | bool = False, sim_time: float | None = None,
                       grazing_ratio: float = 0.25, detuning_tol: float = 0.15,
                       max_index: int | None = None, order: int = 1) -> FrequencyResponse:
    """First-order frequency response ``A(Omega)`` of a forced one-stop impact oscillator.

    Parameters
    ----------
    model : ImpactOscillator
        E.g. ``vibroimpact.model("forced-stop", beta=0.01, q=0.01, R=0.99, Delta=0.01)``;
        one stop, harmonic forcing ``cos(Omega t)``; the model's value of Omega is ignored.
    omega : (lo, hi) or array
        Forcing frequencies (the curve is traced continuously over [min, max]).
    n : int, optional
        Resonance index (Omega ~ n); default: the resonant index (found by averaging) nearest
        to the centre of the range.
    A_range : (float, float), optional
        Amplitudes considered (default: (|d|/10 or 1e-4, 10 * the largest root)).
    exact : int or bool
        Compare with exact period-1 orbits at this many frequencies (True: 25).
    simulate : int or bool
        Simulated sweeps up and down in Omega at this many frequencies (True: 25), each point
        continuing from the previous final state.
    sim_time : float, optional
        Simulated time per sweep point (default 60 / damping rate of the slow flow).
    grazing_ratio : float
        Flag points with ``|d - f0/k| / A`` above this ("near-grazing": the theory needs the
        stop distance small against A).
    detuning_tol : float
        Flag points with ``|Omega - n| / n`` above this ("non-resonant").
    max_index : int, optional
        Highest resonance index averaged, 1..12 (default 12).  Only the indices n whose
        resonance ``|Omega - n|/n <= detuning_tol`` can meet the range are averaged (the
        nearest resonant one to the centre is used); a range needing n > max_index gives a
        "non-resonant" result ("Omega range beyond the resonances computed").  For a clearance
        (odd n, Omega ~ n omega(a)) the default is 7.
    order : {1, 2}
        Averaging order.  Order 1: implicit closed form + continuation; order 2: E_1 + E_2 of
        the embedded (A, cos chi, sin chi) form, no closed form, stationary points continued in
        (Omega, A, chi) from the first-order ones.

    Returns
    -------
    FrequencyResponse
    """
    check_model(model)
    if isinstance(order, bool) or order not in (1, 2):
        raise ResponseError(f"order must be 1 or 2, got {order!r}")
    W = _omega_grid(omega)
    if n is not None:
        n = _index_arg("n", n)
    kmax = MAX_INDEX if max_index is None else _index_arg("max_index", max_index, MAX_INDEX)
    exact, simulate = _count_arg("exact", exact), _count_arg("simulate", simulate)
    A_range, sim_time, grazing_ratio, detuning_tol = _check_args(A_range, sim_time,
                                                                 grazing_ratio, detuning_tol)
    P, fac = forcing_frequency(model)
    small = _small_warnings(model, P)
    if len(model.stops) == 2:
        if order != 1:
            raise ResponseError("the clearance response is first order only (order=1)")
        out = _clearance_response(model, W, n=n, A_range=A_range, exact=exact,
                                  simulate=simulate, sim_time=sim_time,
                                  grazing_ratio=grazing_ratio,
                                  max_index=min(kmax, max_index or 7))
    else:
        out = _one_stop_response(model, W, P, fac, n=n, A_range=A_range, exact=exact,
                                 simulate=simulate, sim_time=sim_time,
                                 grazing_ratio=grazing_ratio, detuning_tol=detuning_tol,
                                 kmax=kmax, explicit_max=max_index is not None, order=order)
    if small:
        from dataclasses import replace

        out = replace(out, warnings=tuple(small) + tuple(out.warnings))
    return out


def _one_stop_response(model, W, P, fac, *, n, A_range, exact, simulate, sim_time,
                       grazing_ratio, detuning_tol, kmax, explicit_max, order):
    wlo, whi = float(W[0]), float(W[-1])
    if fac != 1:
        raise ResponseError(f"the forcing frequency of {model.name!r} is {fac}*{P}; "
                            "frequency_response varies the angular forcing frequency itself: "
                            f"declare it as a parameter (e.g. Omega = {fac}*{P}) and write the "
                            "forcing as cos(Omega*t)")
    centre = 0.5 * (wlo + whi)
    warnings: list[str] = []
    params = {p.name: float(model.values[p.name]) for p in model.parameters}
    prov = {"model": model.name, "version": __version__, "order": 1,
            "method": "first-order averaging, implicit closed form, pseudo-arclength"}
    cand, beyond = _candidate_indices(wlo, whi, detuning_tol, kmax)
    if n is not None:
        if n > kmax:
            raise ResponseError(f"n = {n} is beyond the resonances computed (n <= {kmax}, "
                                f"max_index at most {MAX_INDEX})")
        cand = [n]
    elif beyond and not cand:
        msg = (f"Omega range beyond the resonances computed (n <= {kmax}): [{wlo:g}, {whi:g}] "
               f"needs n > {kmax}" + ("" if explicit_max else
                                      f" (max_index is at most {MAX_INDEX})"))
        return _empty(model, params, 0, (), (wlo, whi), "non-resonant", msg, prov)
    # average only the candidate indices; the nearest resonant one to the centre is used
    found = []
    for k in cand:
        if resonances_at(model, k):
            found.append(k)
            if n is None:
                break
    if n is None and not found:
        # nothing resonant in the window: name the nearest resonance outside it (cheap indices)
        near = range(1, min(kmax, 2 * math.ceil(whi) + 2) + 1)
        for k in sorted(set(near) - set(cand), key=lambda k: (abs(k - centre), k)):
            if resonances_at(model, k):
                found.append(k)
                break
    found = tuple(sorted(found))
    if n is None:
        if not found:
            return _empty(model, params, 0, found, (wlo, whi), "non-resonant",
                          f"no first-order resonance Omega ~ n near [{wlo:g}, {whi:g}] "
                          f"(n tried: {sorted(cand)}, |Omega - n|/n <= {detuning_tol:g}): the "
                          "averaged forcing vanishes; no forced impacting branch at first order",
                          prov)
        n = found[0]
    elif n not in found:
        return _empty(model, params, n, found, (wlo, whi), "non-resonant",
                      f"Omega ~ {n} is not a first-order resonance of {model.name!r} "
                      "(the averaged forcing vanishes at this n)", prov)
    if abs(centre - n) / n > detuning_tol:
        return _empty(model, params, n, found, (wlo, whi), "non-resonant",
                      f"the range {wlo:g}..{whi:g} is far from the resonance Omega ~ {n} "
                      f"(|Omega - n|/n > {detuning_tol:g}); choose n nearer the range", prov)
    flow = _Flow(model, n)
    fl_lin = _linear_data(model)
    d_eff = abs(fl_lin["gap"])

    # ------------------------------------------------------------- roots on the grid
    Wfine = np.linspace(wlo, whi, max(401, 4 * len(W)))
    big = 1e3
    lo0 = A_range[0] if A_range else max(1e-6, 0.02 * d_eff if d_eff > 0 else 1e-4)
    hi0 = A_range[1] if A_range else big
    roots = [flow.roots(w, lo0, hi0) for w in Wfine]
    allr = np.concatenate([r for r in roots if len(r)] or [np.array([])])
    if allr.size == 0:
        out = _empty(model, params, n, found, (wlo, whi), "no-branch",
                     f"no stationary impacting motion of the first-order slow flow for Omega in "
                     f"[{wlo:g}, {whi:g}] (the forcing is too weak for the damping or the range "
                     "misses the resonance); see backbone and nonimpacting", prov)
        return _finish_empty(out, flow, model, W, fl_lin, n)
    amax = float(np.max(allr))
    alo = lo0
    ahi = A_range[1] if A_range else 3.0 * amax
    scale = (whi - wlo, amax)
    box = ((wlo, whi), (alo, ahi))
    curves = []
    covered = np.zeros(sum(len(r) for r in roots), bool)
    flat = [(w, a) for w, rr in zip(Wfine, roots, strict=True) for a in rr]
    h0 = 0.004
    for k, (w, a) in enumerate(flat):
        if covered[k] or a >= ahi:
            continue
        pts, closed = _trace_curve(flow, (w, a), box, h0, scale)
        curves.append(pts)
        for j, (wj, aj) in enumerate(flat):
            if not covered[j]:
                dist = np.min(np.hypot((pts[:, 0] - wj) / scale[0], (pts[:, 1] - aj) / scale[1]))
                if dist < 3 * h0:
                    covered[j] = True
        covered[k] = True
    # ------------------------------------------------------------- stability, branches, folds
    branches, folds = _branches_of(
        curves, lambda p: (p[:, 0] >= wlo) & (p[:, 0] <= whi) & (p[:, 1] > alo) & (p[:, 1] <= ahi),
        lambda p: flow.point(p[1], p[0]), _chi_of_info,
        lambda pts, i, det: _refine_fold(flow, pts[i], pts[i + 1]),
        lambda w, a: _flags(w, a, n, d_eff, grazing_ratio, detuning_tol, fl_lin))
    folds = sorted(folds, key=lambda f: f.omega)
    peak = _peak(flow, curves, box)
    backbone = _backbone(flow, n, alo, max(ahi, amax), wlo, whi)
    nonimp = _nonimpacting(model, W, fl_lin)
    warnings += _warnings(branches, nonimp, fl_lin, model, d_eff, grazing_ratio, detuning_tol, n)
    out = FrequencyResponse(
        model=model.name, parameters=params, n=n, resonant_indices=found,
        equations=(f"dA/dpsi = {flow.E[0]}", f"dchi/dpsi = {flow.E[1]}"),
        closed_form=f"{flow.closed_form} = 0", omega_range=(wlo, whi), branches=tuple(branches),
        folds=tuple(folds), peak=peak, backbone=backbone, nonimpacting=nonimp,
        warnings=tuple(warnings), status="ok",
        message=f"{len(branches)} branch(es), {len(folds)} fold(s) near Omega ~ {n}",
        provenance=prov)
    if order > 1:
        out, flow = _second_order(out, model, flow, n, order, box, scale, d_eff, grazing_ratio,
                                  detuning_tol, fl_lin)
    if exact:
        m_exact = 25 if exact is True else int(exact)
        out = _with_exact(out, model, flow, n, np.linspace(wlo, whi, m_exact), alo, ahi)
    if simulate:
        m_sim = 25 if simulate is True else int(simulate)
        out = _with_simulation(out, model, flow, n, np.linspace(wlo, whi, m_sim), sim_time,
                               fl_lin)
    return out


def _chi_of_info(pts, info):
    return np.array([i[0] for i in info])


def _branches_of(curves, keep, point, chi_of, refine, flag_of):
    """Branches and folds of traced curves: the points with ``keep(pts)`` (a mask), each point
    ``point(row) -> (chi, eigenvalues, det, trace)``, cut by :func:`_split_curve`."""
    branches, folds = [], []
    for ci, pts in enumerate(curves):
        pts = pts[keep(pts)]
        if len(pts) < 2:
            continue
        info = [point(p) for p in pts]
        _split_curve(ci, pts, info, chi_of(pts, info),
                     lambda i, det, pts=pts: refine(pts, i, det), flag_of, branches, folds)
    return branches, folds


def _split_curve(ci, pts, info, chi, refine, flag_of, branches, folds):
    """Cut one traced curve ``pts`` (rows (Omega, A, ...)) into pieces of one stability type.

    ``info[i] = (chi, eigenvalues, det J, trace J)`` at ``pts[i]``; appends a :class:`Branch`
    per piece to ``branches`` (flags from ``flag_of(Omega, A)``) and to ``folds`` the refined
    saddle-node ``refine(i, det)`` at every sign change of det J between points i and i + 1.
    """
    eig = np.array([i[1] for i in info])
    det = np.array([i[2] for i in info])
    stab = np.max(eig.real, axis=1) < 0
    for i in range(len(pts) - 1):
        if det[i] * det[i + 1] < 0:
            f = refine(i, det)
            if f is not None:
                folds.append(f)
    start = 0
    for i in range(1, len(pts) + 1):
        if i == len(pts) or stab[i] != stab[start]:
            sl = slice(start, min(i + 1, len(pts)))
            om, aa = pts[sl, 0], pts[sl, 1]
            flags = tuple(flag_of(w, a) for w, a in zip(om, aa, strict=True))
            branches.append(Branch(len(branches), ci, bool(stab[start]), om, aa, chi[sl],
                                   eig[sl], flags))
            start = i


def _empty(model, params, n, found, rng, status, message, prov):
    return FrequencyResponse(model=model.name, parameters=params, n=n, resonant_indices=found,
                             equations=(), closed_form="", omega_range=rng, branches=(),
                             folds=(), peak=None, backbone={"omega": np.array([]),
                                                             "A": np.array([]), "expr": ""},
                             nonimpacting={"omega": np.array([]), "amplitude": np.array([]),
                                           "exists": np.array([], bool)},
                             warnings=(message,), status=status, message=message,
                             provenance=prov)


def _finish_empty(out, flow, model, W, fl_lin, n):
    from dataclasses import replace

    pre = _preload_warnings(fl_lin)
    message = "; ".join([*pre, out.message]) if pre else out.message
    return replace(out, equations=(f"dA/dpsi = {flow.E[0]}", f"dchi/dpsi = {flow.E[1]}"),
                   closed_form=f"{flow.closed_form} = 0",
                   nonimpacting=_nonimpacting(model, W, fl_lin),
                   warnings=(*pre, *out.warnings), message=message)


def _refine_fold(flow, p, q):
    y0 = 0.5 * (np.asarray(p) + np.asarray(q))

    def F(y):
        return [flow.N(y[1], y[0]), flow.NA(y[1], y[0])]

    def J(y):
        return [[flow.NW(y[1], y[0]), flow.NA(y[1], y[0])],
                [flow.NAW(y[1], y[0]), flow.NAA(y[1], y[0])]]

    y, ok = _newton2(F, J, y0)
    span = np.abs(np.asarray(p) - np.asarray(q)) + 1e-12
    if not ok or np.any(np.abs(y - y0) > 20 * np.max(span)) and \
            np.any(np.abs(y - y0) / span > 20):
        return None
    chi, _, det, _ = flow.point(y[1], y[0])
    return Fold(omega=float(y[0]), A=float(y[1]), chi=float(chi), det=float(det))


def _peak(flow, curves, box):
    best = None
    for pts in curves:
        if len(pts) == 0:
            continue
        i = int(np.argmax(pts[:, 1]))
        if best is None or pts[i, 1] > best[1]:
            best = pts[i]
    if best is None:
        return None

    def F(y):
        return [flow.N(y[1], y[0]), flow.NW(y[1], y[0])]

    def J(y):
        return [[flow.NW(y[1], y[0]), flow.NA(y[1], y[0])],
                [flow.NWW(y[1], y[0]), flow.NAW(y[1], y[0])]]

    y, ok = _newton2(F, J, np.array(best, float))
    (wlo, whi), _ = box
    if ok and wlo <= y[0] <= whi and y[1] >= best[1] - 1e-9 * (1 + best[1]):
        return {"omega": float(y[0]), "A": float(y[1]), "interior": True}
    return {"omega": float(best[0]), "A": float(best[1]), "interior": False}


def _backbone(flow, n, alo, ahi, wlo, whi):
    A = np.geomspace(max(alo, 1e-9), ahi, 400)
    W = flow.Wsym
    for sol in flow.backbone_sol:
        f = sp.lambdify(A_sym, sol, "numpy")
        with np.errstate(all="ignore"):
            w = np.broadcast_to(np.asarray(f(A), float), A.shape).copy()
        keep = (w >= wlo) & (w <= whi)
        return {"omega": w[keep], "A": A[keep], "expr": flow.backbone_text or f"{W} = {sol}"}
    return {"omega": np.array([]), "A": np.array([]), "expr": ""}


def _linear_data(model):
    """Offset of the stop from the static equilibrium and the forcing amplitude.

    For flights that are not linear the data come from the linearization about the static
    equilibrium (``linearized`` True): the non-impacting motion is then an estimate."""
    st = model.stops[0]
    g = 1.0 if st.side == "lower" else -1.0
    d = model.stop_position(0)
    linearized = False
    try:
        fl = LinearForcedFlight.from_model(model)
    except TransformError:
        linearized = True
        vals = {p.symbol: model.values[p.name] for p in model.parameters}
        P, fac = forcing_frequency(model)
        F = sp.expand(model.F.xreplace(vals))
        trig = {a: 0 for a in F.atoms(sp.sin, sp.cos) if a.has(t_sym)}
        F0 = F.xreplace(trig).xreplace({v_sym: 0})
        try:
            s_eq = float(sp.nsolve(F0, s_sym, 0.0))
        except (ValueError, TypeError, ZeroDivisionError):
            s_eq = 0.0
        at = {s_sym: s_eq, v_sym: 0}
        k = float(-sp.diff(F.xreplace(trig), s_sym).xreplace(at))
        c = float(-sp.diff(F.xreplace(trig), v_sym).xreplace(at))
        W0 = float((fac * P).xreplace(vals))
        Ft = sp.expand(sp.expand_trig(F - F.xreplace(trig))).xreplace(at)
        qc = float(Ft.coeff(sp.cos(W0 * t_sym)))
        qs = float(Ft.coeff(sp.sin(W0 * t_sym)))
        fl = LinearForcedFlight(k, c, k * s_eq, qc, qs, W0)
    eq = fl.f0 / fl.k
    return {"flight": fl, "d": d, "g": g, "equilibrium": eq, "gap": g * (eq - d),
            "forcing": math.hypot(fl.qc, fl.qs), "k": fl.k, "linearized": linearized}


def _nonimpacting(model, W, lin):
    fl0 = lin["flight"]
    amp, exists, meanA = [], [], []
    for w in W:
        fl = LinearForcedFlight(fl0.k, fl0.c, fl0.f0, fl0.qc, fl0.qs, float(w))
        a, b = fl.ab
        am = math.hypot(a, b)
        amp.append(am)
        exists.append(lin["gap"] - am > 0)
        t = np.linspace(0, 2 * math.pi / w, 256, endpoint=False)
        s, v, _ = fl.particular(t)
        meanA.append(float(np.mean(np.hypot(s - lin["d"], v))))
    return {"omega": np.asarray(W, float), "amplitude": np.asarray(meanA),
            "s_amplitude": np.asarray(amp), "exists": np.asarray(exists, bool)}


def _flags(w, a, n, d_eff, grazing_ratio, detuning_tol, lin):
    f = []
    if a <= 0 or d_eff / a > grazing_ratio:
        f.append("near-grazing")
    if abs(w - n) / n > detuning_tol:
        f.append("non-resonant")
    fl0 = lin["flight"]
    a_, b_ = LinearForcedFlight(fl0.k, fl0.c, fl0.f0, fl0.qc, fl0.qs, float(w)).ab
    if lin["gap"] - math.hypot(a_, b_) > 0:
        f.append("coexists-nonimpacting")
    return ",".join(f)


def _preload_warnings(lin) -> list[str]:
    """Sticking on a pre-loaded stop (it lies beyond the static equilibrium)."""
    if lin["gap"] >= 0:
        return []
    F_push = lin["g"] * (lin["k"] * (lin["equilibrium"] - lin["d"])) + lin["forcing"]
    if F_push <= 0:
        return ["sticking: the stop is pre-loaded (it lies beyond the static equilibrium) and "
                "the forcing amplitude does not exceed the pre-load, so a state at rest on the "
                "stop coexists; low-velocity impacting motions chatter and stick"]
    return ["pre-loaded stop: the mass presses on the stop between lift-offs; low-velocity "
            "impacts may chatter and stick for part of a period"]


def _warnings(branches, nonimp, lin, model, d_eff, grazing_ratio, detuning_tol, n):
    out = []
    graz = [b for b in branches if any("near-grazing" in f for f in b.flags)]
    if graz:
        amin = min(float(np.min(b.A)) for b in graz)
        out.append(f"near-grazing: parts of {len(graz)} branch(es) have |d|/A > {grazing_ratio:g}"
                   f" (down to A = {amin:.3g}, stop distance |d| = {d_eff:.3g}); the first-order "
                   "theory needs |d| << A there and the exact orbit may not exist (see flags)")
    if lin.get("linearized"):
        out.append("nonlinear flights: the non-impacting motion and the stop distance are "
                   "estimated from the linearization about the static equilibrium, and exact "
                   "periodic orbits (linear flights only) are not available")
    if np.any(nonimp["exists"]):
        om = nonimp["omega"][nonimp["exists"]]
        out.append(f"coexisting non-impacting motion (the linear forced response stays clear of "
                   f"the stop) for Omega in [{om.min():.4g}, {om.max():.4g}]: it is stable and "
                   "attracts part of the initial conditions; the unstable impacting branch "
                   "separates the basins")
    out += _preload_warnings(lin)
    F = lin["forcing"]
    weak = [b for b in branches if F / max(float(np.min(b.A)), 1e-300) > SMALL]
    if weak:
        amin = min(float(np.min(b.A)) for b in weak)
        out.append(f"forcing not small against the amplitude: the van der Pol phase "
                   f"theta' = -h sin(psi)/A is O(eps) only if |h|/A <= (|d| + q)/A + 2 beta "
                   f"<< 1, but q/A > {SMALL:g} (A < {F / SMALL:.3g}, q = {F:.3g}) on "
                   f"{len(weak)} branch(es), down to A = {amin:.3g}")
    nonres = [b for b in branches if any("non-resonant" in f for f in b.flags)]
    if nonres:
        out.append(f"non-resonant: part of the range has |Omega - {n}|/{n} > {detuning_tol:g}, "
                   "outside the O(eps) detuning of the theory")
    return out


# ---------------------------------------------------------------------------------- validation
def _predicted_at(flow, w, alo, ahi):
    return flow.predict(w, alo, ahi)


def _with_exact(out, model, flow, n, Ws, alo, ahi):
    from dataclasses import replace

    rows = []
    try:
        periodic_orbits(model.with_params(**{flow.Wsym.name: float(Ws[0])}), n, samples=8)
    except VibroImpactError as exc:
        return replace(out, warnings=out.warnings + (f"no exact periodic orbits: {exc}",))
    for w in Ws:
        pred = flow.predict(w, alo, ahi)
        orbs = periodic_orbits(model.with_params(**{flow.Wsym.name: float(w)}), n)
        rows += _match(float(w), n, pred, orbs)
    return replace(out, exact=tuple(rows))


def _wrap(x):
    return (x + math.pi) % (2 * math.pi) - math.pi


def _assign(cost, limit):
    """Optimal pairing (rows: predictions, columns: exact orbits), pairs with cost < limit."""
    from scipy.optimize import linear_sum_assignment

    if cost.size == 0:
        return {}
    r, c = linear_sum_assignment(cost)
    return {int(i): int(j) for i, j in zip(r, c, strict=True) if cost[i, j] < limit}


def _pair_rows(w, pred, orbs, exact_of):
    """Rows pairing predicted stationary points ``(A, chi, stable)`` with exact orbits.

    ``exact_of(o) -> (A_exact, chi_exact, v)`` reads an orbit; the pairing is optimal in
    ``|dA|/A + |dchi|/pi`` (pairs with cost < 0.5), unpaired points on either side get a row.
    """
    ex = [exact_of(o) for o in orbs]
    cost = np.array([[abs(e[0] - a) / max(a, 1e-12) + abs(_wrap(e[1] - chi)) / math.pi
                      for e in ex] for a, chi, _ in pred]).reshape(len(pred), len(orbs))
    pairs = _assign(cost, 0.5)
    rows, used = [], set()
    for i, (a, chi, st) in enumerate(pred):
        bj = pairs.get(i)
        row = {"omega": w, "A_pred": float(a), "chi_pred": float(_wrap(chi)), "stable_pred": st}
        if bj is None:
            row.update({"A_exact": math.nan, "chi_exact": math.nan, "stable_exact": None,
                        "error_A": math.nan, "error_phase": math.nan,
                        "note": "no exact period-1 orbit"})
        else:
            used.add(bj)
            (A_e, chi_e, v), o = ex[bj], orbs[bj]
            row.update({"A_exact": A_e, "chi_exact": chi_e, "stable_exact": o.stable,
                        "v_minus": v, "error_A": abs(A_e - a),
                        "error_phase": abs(_wrap(chi_e - chi)),
                        "note": "" if o.stable == st else "stability differs"})
        rows.append(row)
    for j, o in enumerate(orbs):
        if j not in used:
            A_e, chi_e, v = ex[j]
            rows.append({"omega": w, "A_pred": math.nan, "chi_pred": math.nan,
                         "stable_pred": None, "A_exact": A_e, "chi_exact": chi_e,
                         "stable_exact": o.stable, "v_minus": v, "error_A": math.nan,
                         "error_phase": math.nan, "note": "exact orbit without prediction"})
    return rows


def _match(w, n, pred, orbs):
    """One stop: chi, A of an exact orbit are its psi-means."""
    return _pair_rows(w, pred, orbs, lambda o: (o.A_psi, o.chi_psi, o.v_minus))


def sweep(model: ImpactOscillator, omegas, *, s0: float, v0: float, t_settle: float,
          n_window: int = 8, direction: str = "up") -> list[dict]:
    """Quasi-static simulated sweep: each Omega continues from the previous final state.

    The forcing phase is kept continuous across a change of Omega (the new start time t0'
    satisfies Omega' t0' = Omega t_end).  Each point reports the time mean of
    ``sqrt((s - d)^2 + s'^2)`` over the last impact period (or forcing period when there is no
    impact), whether the motion impacts, and whether it is period-1 (equal impact velocities).
    """
    from ..simulate import simulate as _sim

    W = forcing_frequency(model)[0].name
    # amplitude about the stop (one stop, z = |s - d|) or about the centre (clearance)
    d = model.stop_position(0) if len(model.stops) == 1 else 0.0
    rows = []
    t0, s, v = 0.0, float(s0), float(v0)
    phase = 0.0
    for w in omegas:
        w = float(w)
        m = model.with_params(**{W: w})
        t0 = phase / w
        tr = _sim(m, s, v, t0 + t_settle, t0=t0, rtol=1e-9)
        if tr.status not in ("done",):
            rows.append({"direction": direction, "omega": w, "A": math.nan, "impacting": None,
                         "period1": False, "status": tr.status, "message": tr.message})
            if not np.isfinite(tr.s[-1]):
                break
        te = float(tr.t[-1])
        s, v = float(tr.s[-1]), float(tr.v[-1])
        phase = (w * te) % (2 * math.pi)
        Tf = 2 * math.pi / w
        imp = tr.impacts.t[tr.impacts.t > te - n_window * Tf]
        impacting = len(imp) >= 2
        if impacting:
            ta, tb = imp[-2], imp[-1]
            vm = np.abs(tr.impacts.v_minus[tr.impacts.t > te - n_window * Tf])
            period1 = bool(np.ptp(vm) <= 1e-3 * np.max(vm))
        else:
            ta, tb = te - Tf, te
            period1 = False
        tq = np.linspace(ta, tb, 801)[1:-1]
        sq, vq = tr(tq)
        rows.append({"direction": direction, "omega": w,
                     "A": float(np.mean(np.hypot(sq - d, vq))), "impacting": bool(impacting),
                     "period1": period1, "status": tr.status, "message": ""})
    return rows


def _with_simulation(out, model, flow, n, Ws, sim_time, lin):
    from dataclasses import replace

    rate = float(flow.rate_expr.xreplace({A_sym: 1}))  # first-order decay rate
    t_settle = sim_time or 60.0 / max(rate, 1e-6)
    A0 = out.peak["A"] if out.peak else 1.0
    d, g = lin["d"], lin["g"]
    up = sweep(model, Ws, s0=d, v0=g * A0, t_settle=t_settle, direction="up")
    down = sweep(model, Ws[::-1], s0=d, v0=g * A0, t_settle=t_settle, direction="down")
    rows = up + down
    for r in rows:
        pred = flow.predict(r["omega"], 1e-12, 1e9)
        stab = [a for a, _, st in pred if st]
        r["A_pred_stable"] = (min(stab, key=lambda a: abs(a - r["A"])) if stab else math.nan)
        r["error_A"] = (abs(r["A"] - r["A_pred_stable"]) if r["impacting"] and stab
                        else math.nan)
    return replace(out, simulated=tuple(rows),
                   provenance={**out.provenance, "sim_time_per_point": t_settle})


def exact_errors(model: ImpactOscillator, omegas, *, n: int = 2, order: int = 1) -> list[dict]:
    """Averaged stationary points of order 1 or 2 against exact period-1 orbits, per Omega.

    One row per predicted or exact point: ``A_pred``, ``A_exact`` (psi-mean), ``chi_pred``,
    ``chi_exact``, ``error_A``, ``error_phase``, ``stable_pred``, ``stable_exact``, ``note``.
    """
    check_model(model)
    n = _index_arg("n", n, MAX_INDEX)
    if isinstance(order, bool) or order not in (1, 2):
        raise ResponseError(f"order must be 1 or 2, got {order!r}")
    first = _Flow(model, n)
    flow = first if order == 1 else _FlowN(model, n, order, first)
    W = first.Wsym.name
    rows = []
    for w in np.atleast_1d(np.asarray(omegas, float)):
        orbs = periodic_orbits(model.with_params(**{W: float(w)}), n)
        rows += _match(float(w), n, flow.predict(float(w), 1e-9, 1e9), orbs)
    return rows


# ---------------------------------------------------------------------------------- clearance
def _clearance_response(model, W, *, n, A_range, exact, simulate, sim_time, grazing_ratio,
                        max_index):
    """First-order response of a forced clearance oscillator (energy-angle slow form)."""
    from dataclasses import replace

    from .clearance import ClearanceFlow, clearance_orbits, clearance_resonances

    wlo, whi = float(W[0]), float(W[-1])
    params = {p.name: float(model.values[p.name]) for p in model.parameters}
    prov = {"model": model.name, "version": __version__, "order": 1,
            "method": "energy-angle slow form, quadrature averages, pseudo-arclength"}
    found = clearance_resonances(model, max_index=int(max_index or 7))
    if n is None:
        n = found[0]
    if n not in found:
        return _empty(model, params, n, found, (wlo, whi), "non-resonant",
                      f"n = {n} is not a first-order resonance of {model.name!r} (odd n only: "
                      f"{list(found)})", prov)
    flow = ClearanceFlow(model, n)
    D = flow.Delta
    lo = A_range[0] if A_range else D * (1 + 1e-4)
    hi = A_range[1] if A_range else 50 * D
    Wfine = np.linspace(wlo, whi, max(201, 2 * len(W)))
    flow.set_grid(wlo, whi, lo, hi)
    roots = [flow.roots(w, lo, hi) for w in Wfine]
    flat = [(w, a) for w, rr in zip(Wfine, roots, strict=True) for a in rr]
    bb_a = np.geomspace(D * (1 + 1e-4), hi, 600)
    bb_w = np.array([n * flow.omega(a) for a in bb_a])
    keep = (bb_w >= wlo) & (bb_w <= whi)
    backbone = {"omega": bb_w[keep], "A": bb_a[keep], "expr": flow.backbone_text}
    fl0 = LinearForcedFlight.from_model(model)
    nonimp = _nonimpacting(model, W, {"flight": fl0, "d": 0.0, "gap": D})
    prov["kind"] = "clearance"
    base = dict(model=model.name, parameters=params, n=n, resonant_indices=found,
                equations=("da/dphi = <v f>/(a omega(a)) - (1-R)(a^2-Delta^2)/(pi a)",
                           "dchi/dphi = n - Omega/omega(a) + (Omega/omega^2) <phi_a v f / a>",
                           "omega(a) = pi/(2 asin(Delta/a)); averages by quadrature"),
                closed_form=flow.closed_form, omega_range=(wlo, whi), backbone=backbone,
                nonimpacting=nonimp, provenance=prov)
    if not flat:
        return FrequencyResponse(**base, branches=(), folds=(), peak=None, status="no-branch",
                                 message="no stationary impacting motion in the range",
                                 warnings=("no stationary impacting motion in the range",))
    amax = max(a for _, a in flat)
    scale = (whi - wlo, amax - D)
    box = ((wlo, whi), (lo, hi))
    curves, covered = [], [False] * len(flat)
    h0 = 0.004
    for k, (w, a) in enumerate(flat):
        if covered[k]:
            continue
        pts, _ = _trace_curve(flow, (w, a), box, h0, scale)
        curves.append(pts)
        for j, (wj, aj) in enumerate(flat):
            if not covered[j] and np.min(np.hypot((pts[:, 0] - wj) / scale[0],
                                                  (pts[:, 1] - aj) / scale[1])) < 3 * h0:
                covered[j] = True
        covered[k] = True
    def flag_of(w, a):
        f = []
        if math.sqrt(max(a * a - D * D, 0.0)) / a < grazing_ratio:
            f.append("near-grazing")
        if nonimp["exists"][int(np.argmin(np.abs(W - w)))]:
            f.append("coexists-nonimpacting")
        return ",".join(f)

    branches, folds = _branches_of(
        curves, lambda p: (p[:, 0] >= wlo) & (p[:, 0] <= whi) & (p[:, 1] > lo) & (p[:, 1] < hi),
        lambda p: flow.point(p[1], p[0]), _chi_of_info,
        lambda pts, i, det: _refine_fold(flow, pts[i], pts[i + 1]), flag_of)
    warnings = []
    graz = [b for b in branches if any("near-grazing" in f for f in b.flags)]
    if graz:
        warnings.append(f"near-grazing: parts of {len(graz)} branch(es) have impact speed "
                        f"sqrt(a^2 - Delta^2) < {grazing_ratio:g} a (a close to Delta = {D:g}); "
                        "the averaged theory is not valid there and no exact orbit may exist")
    if np.any(nonimp["exists"]):
        om = nonimp["omega"][nonimp["exists"]]
        warnings.append(f"coexisting non-impacting motion (the linear forced response stays "
                        f"inside the clearance) for Omega in [{om.min():.4g}, {om.max():.4g}]")
    warnings.append("strongly nonlinear resonance: the first-order theory is valid in an O(eps) "
                    "band about the backbone Omega = n omega(a), where the branches lie")
    out = FrequencyResponse(**base, branches=tuple(branches),
                            folds=tuple(sorted(folds, key=lambda f: f.omega)),
                            peak=_peak(flow, curves, box), warnings=tuple(warnings),
                            status="ok",
                            message=f"{len(branches)} branch(es), {len(folds)} fold(s) near "
                            f"Omega ~ {n} omega(a) (clearance)")
    if exact:
        rows = []
        for w in np.linspace(wlo, whi, 25 if exact is True else int(exact)):
            orbs = clearance_orbits(model.with_params(**{flow.Wsym.name: float(w)}), n)
            rows += _match_clearance(float(w), flow.predict(float(w), lo, hi), orbs)
        out = replace(out, exact=tuple(rows))
    if simulate:
        Ws = np.linspace(wlo, whi, 25 if simulate is True else int(simulate))
        a0 = out.peak["A"] if out.peak else 1.5 * D
        rate = flow.r / math.pi + fl0.c / 2
        t_settle = sim_time or 60.0 / max(rate, 1e-6)
        v0 = math.sqrt(max(a0 * a0 - D * D, 1e-12))
        rows = (sweep(model, Ws, s0=-D, v0=v0, t_settle=t_settle, direction="up")
                + sweep(model, Ws[::-1], s0=-D, v0=v0, t_settle=t_settle, direction="down"))
        for r in rows:
            stab = [a for a, _, st in flow.predict(r["omega"], lo, hi) if st]
            r["A_pred_stable"] = (min(stab, key=lambda a: abs(a - r["A"])) if stab
                                  else math.nan)
            r["error_A"] = (abs(r["A"] - r["A_pred_stable"]) if r["impacting"] and stab
                            else math.nan)
        out = replace(out, simulated=tuple(rows),
                      provenance={**out.provenance, "sim_time_per_point": t_settle})
    return out


def _match_clearance(w, pred, orbs):
    """Pair predictions with exact symmetric orbits; chi is compared at the lower impact."""
    return _pair_rows(w, pred, orbs,
                      lambda o: (o.amplitude, float(_wrap(-o.phase)), o.v_plus))
