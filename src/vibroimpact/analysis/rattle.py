r"""The rattle / no-rattle boundary of a forced linear clearance in the (f0, q) plane.

The gear-rattle model ``s'' + 2 beta s' + s = f0 + q cos(Omega t)`` in the backlash
``-D1 <= s <= D2`` (any forced linear clearance ``s'' + c s' + s = f0 + q p(t)`` with unit
stiffness and the forcing linear in q).  Two curves q(f0) at fixed Omega:

* **q\*(f0), the no-rattle boundary** (exact).  Without impacts every motion tends to the linear
  steady motion ``s = f0 + X cos(Omega t - lag)``, ``X = q X1``, ``X1 = 1/|D(Omega)|``,
  ``|D| = sqrt((1 - Omega^2)^2 + (2 beta Omega)^2)``; it is a motion of the impact system iff it
  stays in the backlash, ``X <= min(D2 - f0, D1 + f0)``::

      q*(f0) = min(D2 - f0, D1 + f0) / X1 = |D(Omega)| min(D2 - f0, D1 + f0).

  Above q\* no impact-free motion exists: every motion rattles.  Below it the no-rattle motion
  exists and attracts the impact-free motions.
* **q_fold(f0), the fold of the rattling branch** (first-order averaging).  The stationary
  two-sided impacting motions near ``Omega = n omega(a)`` are the roots of the averaged flow of
  :class:`~vibroimpact.analysis.clearance_flow.ClearanceSlowFlow` (the energy-angle form about
  the equilibrium, stops at distances d1 = D1 + f0, d2 = D2 - f0).  Its forcing terms are linear
  in q: ``E = e0(a) + q (e_s(a) sin chi + e_c(a) cos chi)`` for both components, so a
  stationary point of amplitude a needs exactly ``q(a) = |M(a)^{-1} e0(a)|``,
  ``M = [[e_s, e_c]]_{a, chi}``, and the impacting branch exists for
  ``q >= q_fold = min_a q(a)``: its saddle-node in q, at the amplitude ``a_fold``.  Where
  ``q_fold < q*`` a rattling motion coexists with the no-rattle one (the gears rattle or not
  depending on the initial state); where ``q_fold > q*`` the boundary is q\* alone.  The
  minimum is O(eps)-accurate (first order); where the arc at the fold nearly grazes the
  farther stop, or ``Omega <= n pi/(2 alpha_g)`` (no orbit reaching both stops:
  ``alpha_g = (pi/2 + asin(min(d1, d2)/max(d1, d2)))/2``), it is not given (NaN, flagged).
  One-sided rattling (impacts on one stop only) is outside this curve.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import InputError, ResponseError
from ..model import ImpactOscillator, forcing_frequency
from ..plotting import axes
from ..results import Provenance, Result, frame
from .clearance_flow import ClearanceSlowFlow
from .orbits import LinearForcedFlight
from .validity import check_model

__all__ = ["RattleBoundary", "rattle_boundary"]

#: the largest q_fold counted as small for the averaging (the small-parameter test)
SMALL = 0.2
#: the smallest impact speed / amplitude at the farther stop where the averaging is trusted
GRAZING = 0.25


@dataclass(frozen=True)
class RattleBoundary(Result):
    """The rattle / no-rattle boundary at one forcing frequency (module docstring).

    Attributes
    ----------
    f0 : ndarray
        Mean forces, inside the backlash.
    q_star : ndarray
        The exact no-rattle boundary: above it every motion rattles.
    q_fold : ndarray
        The fold of the two-sided impacting branch (first-order averaging): above it a rattling
        motion exists; NaN where the theory gives none (see ``flags``).
    a_fold : ndarray
        The amplitude sqrt(w^2 + s'^2) about the equilibrium at the fold.
    flags : tuple of str
        Per f0: "" or comma-separated "no-two-sided-resonance", "near-grazing",
        "not-small" (q_fold above 0.2: the averaging assumes it small).
    omega : float
    n : int
        The resonance index Omega ~ n omega(a) of the rattling branch.
    amplitude, mean_force : str
        The model's parameter names of q and f0.
    """

    f0: np.ndarray
    q_star: np.ndarray
    q_fold: np.ndarray
    a_fold: np.ndarray
    flags: tuple
    omega: float
    n: int
    amplitude: str = "q"
    mean_force: str = "f0"
    status: str = "ok"
    message: str = ""
    provenance: Provenance = field(default_factory=Provenance, compare=False, repr=False)

    @property
    def coexistence(self) -> np.ndarray:
        """Where rattling and no-rattle motions coexist: q_fold < q* (bool per f0)."""
        return np.isfinite(self.q_fold) & (self.q_fold < self.q_star)

    def to_dict(self) -> dict:
        return {**self._base_dict(), "omega": self.omega, "n": self.n,
                "amplitude": self.amplitude, "mean_force": self.mean_force,
                "f0": self.f0.tolist(), "q_star": self.q_star.tolist(),
                "q_fold": [None if not math.isfinite(x) else float(x) for x in self.q_fold],
                "a_fold": [None if not math.isfinite(x) else float(x) for x in self.a_fold],
                "flags": list(self.flags)}

    def to_frame(self):
        return frame({"f0": self.f0, "q_star": self.q_star, "q_fold": self.q_fold,
                      "a_fold": self.a_fold, "coexistence": self.coexistence,
                      "flags": list(self.flags)})

    def plot(self, ax=None, *, legend: bool = True):
        """q*(f0) (solid: above, every motion rattles), q_fold(f0) (dashed: above, a rattling
        motion exists) and the band between them where both coexist."""
        ax = axes(ax)
        f, qs, qf = self.f0, self.q_star, self.q_fold
        ax.plot(f, qs, "k-", lw=1.8, label=r"$q^*$: no-rattle boundary (exact)")
        ok = np.isfinite(qf)
        ax.plot(f[ok], qf[ok], "C3--", lw=1.5,
                label=f"$q_{{fold}}$: rattling branch exists above (averaging, n = {self.n})")
        band = self.coexistence
        if band.any():
            ax.fill_between(f, np.where(band, qf, np.nan), np.where(band, qs, np.nan),
                            color="C3", alpha=0.15, lw=0, label="rattle and no-rattle coexist")
        top = np.nanmax(np.concatenate([qs, qf[ok]])) if ok.any() else np.nanmax(qs)
        ax.fill_between(f, qs, 1e3 * top, color="0.6", alpha=0.15, lw=0,
                        label="every motion rattles")
        ax.set_xlabel(f"mean force ${self.mean_force}$")
        ax.set_ylabel(f"forcing amplitude ${self.amplitude}$")
        ax.set_ylim(0, 1.15 * top)
        ax.set_title(rf"rattle boundary at $\Omega = {self.omega:g}$", fontsize=10)
        if legend:
            ax.legend(fontsize=7, loc="upper left")
        return ax


def _parameter(model, name, what):
    if not isinstance(name, str) or name not in model.values:
        raise InputError(f"{what} = {name!r} is not a parameter of model {model.name!r} "
                         f"(parameters: {sorted(model.values)})")
    return name


def _fold(model, n, W):
    """(q_fold, a_fold, flags) at the mean force f: the minimum over a of
    q(a) = |M(a)^{-1} e0(a)| of the first-order flow with q = 1 (module docstring)."""
    flow = ClearanceSlowFlow(model, n)
    geo = flow.geometry
    if W <= geo.omega_min(n) * (1 + 1e-9):
        return math.nan, math.nan, "no-two-sided-resonance"

    def q_of(a):
        (a0, a1, a2), (b0, b1, b2) = flow.parts(a, W)
        det = a1 * b2 - a2 * b1
        if det == 0:
            return math.inf
        # (sin chi, cos chi) = -(1/q) M^-1 (a0, b0) on the unit circle
        return math.hypot((b2 * a0 - a2 * b0) / det, (-b1 * a0 + a1 * b0) / det)

    # the averaging holds while the impact speed at the farther stop is >= a/4 (near grazing
    # the forcing terms of the action-angle form grow without bound and q(a) dips spuriously)
    lo = geo.a_min / math.sqrt(1 - GRAZING**2)
    a_bb = float(geo.amplitude(n * math.pi / (2 * W)))     # the backbone at Omega
    grid = np.geomspace(lo, max(3 * a_bb, 2 * lo), 600)
    vals = np.array([q_of(a) for a in grid])
    inner = np.nonzero((vals[1:-1] < vals[:-2]) & (vals[1:-1] <= vals[2:]))[0] + 1
    if not inner.size:
        return math.nan, math.nan, "near-grazing"
    i = int(inner[np.argmin(np.abs(grid[inner] - a_bb))])
    res = minimize_scalar(q_of, bounds=(grid[i - 1], grid[i + 1]), method="bounded",
                          options={"xatol": 1e-12 * grid[i + 1]})
    a, q = (float(res.x), float(res.fun)) if res.fun <= vals[i] else (grid[i], float(vals[i]))
    flags = ["not-small"] if q > SMALL else []
    return q, a, ",".join(flags)


def rattle_boundary(model: ImpactOscillator, f0=None, *, Omega: float | None = None,
                    n: int = 1, amplitude: str = "q", mean_force: str = "f0",
                    points: int = 41) -> RattleBoundary:
    """The rattle / no-rattle boundary q*(f0) and the fold q_fold(f0) of the rattling branch.

    Parameters
    ----------
    model : ImpactOscillator
        A forced linear clearance with unit stiffness, e.g. ``examples/gear_rattle.toml``.
    f0 : array_like, optional
        Mean forces, strictly inside the backlash (default: ``points`` values across it).
    Omega : float, optional
        Forcing frequency (default: the model's).
    n : int
        Resonance index of the rattling branch (Omega ~ n omega(a)).
    amplitude, mean_force : str
        The parameter names of the forcing amplitude q and the mean force f0.
    points : int
        Default number of f0 values (2..2001).

    Returns
    -------
    RattleBoundary
        ``status`` "ok", or "warning" where q_fold is flagged (not small, near-grazing, no
        two-sided resonance at some f0), with the reason in ``message``.
    """
    check_model(model)
    if len(model.stops) != 2:
        raise InputError(f"model {model.name!r}: the rattle boundary needs a clearance (two "
                         f"stops), it has {len(model.stops)}")
    _parameter(model, amplitude, "amplitude")
    _parameter(model, mean_force, "mean_force")
    P, fac = forcing_frequency(model)
    if Omega is not None:
        if not (isinstance(Omega, (int, float)) and math.isfinite(Omega) and Omega > 0):
            raise InputError(f"Omega must be a finite number > 0, got {Omega!r}")
        model = model.with_params(**{P.name: float(Omega) / float(fac)})
    W = float(fac * model.values[P.name])
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 7:
        raise InputError(f"n must be an integer in 1..7, got {n!r}")
    if isinstance(points, bool) or not isinstance(points, int) or not 2 <= points <= 2001:
        raise InputError(f"points must be an integer in 2..2001, got {points!r}")
    lo_i = next(i for i, st in enumerate(model.stops) if st.side == "lower")
    hi_i = next(i for i, st in enumerate(model.stops) if st.side == "upper")
    at0 = model.with_params(**{mean_force: 0.0, amplitude: 1.0})
    s_lo, s_hi = at0.stop_position(lo_i), at0.stop_position(hi_i)
    fl0 = LinearForcedFlight.from_model(at0)
    fl1 = LinearForcedFlight.from_model(at0.with_params(**{mean_force: 1.0}))
    if abs(fl0.k - 1.0) > 1e-12 or abs(fl1.f0 - fl0.f0 - 1.0) > 1e-12:
        raise InputError(f"model {model.name!r}: the rattle boundary needs s'' + c s' + s = "
                         f"{mean_force} + ... (unit stiffness, the static force {mean_force}); "
                         f"got k = {fl0.k:g}")
    # the equilibrium moves with f0: c(f0) = c0 + f0
    c0 = fl0.f0
    if f0 is None:
        pad = 1e-3 * (s_hi - s_lo)
        f0 = np.linspace(s_lo - c0 + pad, s_hi - c0 - pad, points)
    try:
        f0 = np.atleast_1d(np.asarray(f0, dtype=float))
    except (TypeError, ValueError):
        raise InputError(f"{mean_force} must be numbers, got {f0!r}") from None
    if f0.ndim != 1 or not f0.size or not np.all(np.isfinite(f0)) or f0.size > 2001:
        raise InputError(f"{mean_force} must be 1..2001 finite numbers")
    c = c0 + f0
    bad = (c <= s_lo) | (c >= s_hi)
    if bad.any():
        raise InputError(f"{mean_force} = {f0[bad][0]:g} puts the static equilibrium at or "
                         f"beyond a stop: {mean_force} must lie in ({s_lo - c0:g}, "
                         f"{s_hi - c0:g})")
    X1 = math.hypot(*fl0.ab)      # the linear steady amplitude at q = 1
    if X1 == 0:
        raise InputError(f"model {model.name!r}: the forcing does not depend on {amplitude} "
                         "(the linear response at q = 1 is zero)")
    q_star = np.minimum(s_hi - c, c - s_lo) / X1
    qf, af, flags = [], [], []
    for f in f0:
        try:
            q, a, fl = _fold(at0.with_params(**{mean_force: float(f)}), n, W)
        except ResponseError:
            q, a, fl = math.nan, math.nan, "no-two-sided-resonance"
        qf.append(q)
        af.append(a)
        flags.append(fl)
    kinds = sorted({x for fl in flags for x in fl.split(",") if x})
    text = {"no-two-sided-resonance": f"no two-sided impacting resonance Omega = {n} omega(a) "
            "at some f0 (Omega <= n pi/(2 alpha_g): the arc cannot reach both stops; one-sided "
            "rattling is not covered)",
            "near-grazing": "no fold of the rattling branch before it nearly grazes the farther "
            f"stop (impact speed < {GRAZING:g} a) at some f0: the averaging needs clear impacts",
            "not-small": f"q_fold > {SMALL:g} at some f0: the averaging assumes the forcing "
            "small"}
    message = "; ".join(text[k] for k in kinds) or (
        f"q* exact; q_fold by first-order averaging, coexistence at "
        f"{int(np.sum(np.isfinite(qf) & (np.asarray(qf) < q_star)))} of {f0.size} f0 values")
    prov = Provenance.of(model, method="closed form (q*) and first-order averaging (q_fold)",
                         order=1, options={"n": n, "amplitude": amplitude,
                                           "mean_force": mean_force})
    return RattleBoundary(f0=f0, q_star=q_star, q_fold=np.asarray(qf), a_fold=np.asarray(af),
                          flags=tuple(flags), omega=W, n=n, amplitude=amplitude,
                          mean_force=mean_force, status="warning" if kinds else "ok",
                          message=message, provenance=prov)
