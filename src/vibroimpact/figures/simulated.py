"""Simulations of the paper's systems with the parameters of its figures (interim ``reproduce``).

Until the paper-reproduction figures (prediction vs simulation) land, this module simulates the
systems of Thomsen & Fidlin (2008), Figs. 3, 6, 9 and 11, with the parameters of their captions
and writes one PNG plot per figure and one CSV of trajectory records per simulated case.

The system list is data: :data:`SIMULATED_FIGURES`, one :class:`SimulatedFigure` per paper figure.
Plots are drawn on :class:`matplotlib.figure.Figure` objects rendered by the Agg canvas, so
neither pyplot nor a display is involved and the caller's matplotlib backend is left alone.
"""

from __future__ import annotations

import math
import sys
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from ..catalog import model as catalog_model
from ..errors import VibroImpactError
from ..simulate import Trajectory, simulate


@dataclass(frozen=True)
class Case:
    """One simulation: catalogue parameters, initial state (s0, v0) at t = 0, final time."""

    label: str
    params: Mapping[str, float]
    s0: float
    v0: float
    t_end: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "params", MappingProxyType(dict(self.params)))


@dataclass(frozen=True)
class SimulatedFigure:
    """A paper figure's system, its simulated cases and how to show them.

    ``view`` is ``"position"`` (s(t), one panel per case), ``"position-velocity"`` (s(t) above
    s'(t)) or ``"tail-envelope"`` (the last ``tail`` time units above the envelope of the whole
    run, of s or, with ``envelope="v"``, of s'). ``frequency`` adds the stationary oscillation
    frequency measured from the last impacts (two impacts per period, as for the two-stop
    system of Eqs. 56-57).
    """

    key: str
    figure: str
    model: str
    caption: str
    cases: tuple[Case, ...]
    view: str = "position"
    tail: float = 30.0
    frequency: bool = False
    envelope: str = "s"
    notes: tuple[str, ...] = field(default_factory=tuple)


def _fig3_case(label: str, delta: float, one_minus_r: float, beta: float, t_end: float) -> Case:
    # s0 = -Delta (on the stop), v0 = 1: amplitude about 1, (C1, C2) = (1, 0) of the caption
    return Case(label, {"Delta": delta, "R": 1.0 - one_minus_r, "beta": beta}, -delta, 1.0, t_end)


#: The paper's figures whose systems are simulated, in paper order.
SIMULATED_FIGURES: tuple[SimulatedFigure, ...] = (
    SimulatedFigure(
        "fig3", "Fig. 3", "oscillator-stop",
        "oscillator with a near-elastic stop, Eq. (11); s0 = -Δ, v0 = 1",
        (_fig3_case("(a)", 0.01, 0.01, 0.01, 100.0),
         _fig3_case("(b)", -0.01, 0.01, 0.01, 100.0),
         _fig3_case("(c)", 0.1, 0.1, 0.1, 20.0),
         _fig3_case("(d)", -0.1, 0.1, 0.1, 20.0)),
        view="position"),
    SimulatedFigure(
        "fig6", "Fig. 6", "mass-clearance",
        "free mass in a clearance 2Δ, Eq. (23); s0 = 0, v0 = 1",
        (Case("", {"R": 0.9, "Delta": 1.0}, 0.0, 1.0, 40.0),),
        view="position-velocity"),
    SimulatedFigure(
        "fig9", "Fig. 9", "friction-stop",
        "friction oscillator with one stop, Eq. (33); s0 = 0, v0 = 0.1",
        (Case("", {"h1": -0.02, "h2": -0.1, "h3": 0.05, "R": 0.99, "Delta": 0.05},
              0.0, 0.1, 3000.0),),
        view="tail-envelope", tail=30.0),
    SimulatedFigure(
        "fig11", "Fig. 11", "friction-clearance",
        "friction oscillator between two stops, Eq. (43); s0 = 0, v0 = 1.2",
        (Case("", {"Delta": 1.0, "R": 0.95, "h2": 0.0, "h3": 0.0, "h1": -0.05},
              0.0, 1.2, 500.0),),
        view="tail-envelope", tail=30.0, frequency=True, envelope="v",
        notes=("the paper's Fig. 11 plots the stationary frequency against -h1; "
               "this is the single simulation at h1 = -0.05",)),
)

_SYMBOLS = {"Delta": "Δ", "beta": "β", "h1": "h₁", "h2": "h₂", "h3": "h₃", "v_b": "v_b"}


def _param_text(params: Mapping[str, float]) -> str:
    return ", ".join(f"{_SYMBOLS.get(k, k)} = {v:g}" for k, v in params.items())


def _stops(traj_model) -> list[float]:
    return [traj_model.stop_position(i) for i in range(len(traj_model.stops))]


def _draw_stops(ax, positions: Iterable[float]) -> None:
    for i, d in enumerate(positions):
        ax.axhline(d, color="0.5", ls="--", lw=0.8, label="stop" if i == 0 else None)


def stationary_frequency(traj: Trajectory, *, last: int = 20) -> float:
    """Frequency 2π/T of a two-impacts-per-period motion from its last impacts (Eq. 56).

    T is twice the mean free-flight time between the last ``last`` successive impacts;
    NaN if there are fewer than three impacts.
    """
    ti = traj.impacts.t[-(last + 1):]
    if ti.shape[0] < 3:
        return math.nan
    return math.pi / float(np.mean(np.diff(ti)))


def _envelope(traj: Trajectory, window: float, *, velocity: bool = False):
    """Max and min of s (or s') over consecutive windows: (window centres, upper, lower)."""
    t0, t1 = float(traj.t[0]), float(traj.t[-1])
    n_win = max(1, int((t1 - t0) // window))
    edges = np.linspace(t0, t0 + n_win * window, n_win + 1)
    per = 64
    tq = np.linspace(t0, edges[-1], n_win * per + 1)[:-1]
    s, v = traj(tq)
    s = (v if velocity else s).reshape(n_win, per)
    # the records themselves (impacts included) refine the extrema
    idx = np.minimum(((traj.t - t0) // window).astype(int), n_win - 1)
    upper, lower = s.max(axis=1), s.min(axis=1)
    rec = traj.v if velocity else traj.s
    np.maximum.at(upper, idx, rec)
    np.minimum.at(lower, idx, rec)
    return 0.5 * (edges[:-1] + edges[1:]), upper, lower


def _legend_outside(ax) -> None:
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0.0)


def _plot_window(ax, traj: Trajectory, t_from: float, *, label: str) -> None:
    t1 = float(traj.t[-1])
    tq = np.linspace(t_from, t1, 3000)
    tq = np.union1d(tq, traj.impacts.t[traj.impacts.t >= t_from])
    s, _ = traj(tq)
    ax.plot(tq, s, lw=1.2, label=label)
    sel = traj.impacts.t >= t_from
    if np.any(sel):
        ti = traj.impacts.t[sel]
        si = traj(ti)[0]
        ax.plot(ti, si, ".", ms=4, color="k", label="impacts")
    ax.set_xlim(t_from, t1)


def _render(spec: SimulatedFigure, results: list[tuple[Case, Trajectory, list[float]]], path):
    from matplotlib.figure import Figure

    n = len(results)
    if spec.view == "position":
        ncols = 2 if n > 1 else 1
        nrows = math.ceil(n / ncols)
        fig = Figure(figsize=(6.0 * ncols, 3.4 * nrows), layout="constrained")
        axes = fig.subplots(nrows, ncols, squeeze=False).ravel()
        for ax, (case, traj, stops) in zip(axes, results, strict=False):
            traj.plot(ax=ax, label=f"simulation ({traj.method})", lw=1.0)
            _draw_stops(ax, stops)
            ax.set_title(f"{case.label} {_param_text(case.params)}".strip(), fontsize=10)
            ax.legend(loc="upper right", fontsize=8)
        for ax in axes[n:]:
            ax.set_visible(False)
    elif spec.view == "position-velocity":
        (case, traj, stops), = results
        fig = Figure(figsize=(9.5, 6.0), layout="constrained")
        ax_s, ax_v = fig.subplots(2, 1, sharex=True)
        traj.plot(ax=ax_s, label=f"simulation ({traj.method})", lw=1.0)
        _draw_stops(ax_s, stops)
        ax_s.set_title(f"position  ({_param_text(case.params)})", fontsize=10)
        ax_s.set_xlabel("")
        traj.plot(ax=ax_v, velocity=True, label=f"simulation ({traj.method})", lw=1.0)
        ax_v.axhline(0.0, color="0.7", lw=0.6)
        ax_v.set_title("velocity", fontsize=10)
        for ax in (ax_s, ax_v):
            _legend_outside(ax)
    elif spec.view == "tail-envelope":
        (case, traj, stops), = results
        n_ax = 3 if spec.frequency else 2
        fig = Figure(figsize=(10.0, 3.1 * n_ax + 0.4), layout="constrained")
        axes = fig.subplots(n_ax, 1)
        ax_t, ax_e = axes[0], axes[1]
        t0, t1 = float(traj.t[0]), float(traj.t[-1])
        t_from = max(t0, t1 - spec.tail)
        _plot_window(ax_t, traj, t_from, label=f"simulation ({traj.method})")
        _draw_stops(ax_t, stops)
        ax_t.set_xlabel("time t")
        ax_t.set_ylabel("displacement s")
        ax_t.set_title(f"last {t1 - t_from:g} time units  ({_param_text(case.params)})",
                       fontsize=10)
        velocity = spec.envelope == "v"
        tq = np.linspace(t0, t1, 40_000)
        s_q, v_q = traj(tq)
        y = v_q if velocity else s_q
        name = "s'" if velocity else "s"
        ax_e.plot(tq, y, lw=0.3, color="C0", alpha=0.35, label=f"{name}(t)")
        tc, up, lo = _envelope(traj, 2.0 * math.pi, velocity=velocity)
        ax_e.plot(tc, up, color="C3", lw=1.2, label="envelope (max / min per 2π)")
        ax_e.plot(tc, lo, color="C3", lw=1.2)
        if not velocity:
            _draw_stops(ax_e, stops)
        ax_e.axvspan(t_from, t1, color="C1", alpha=0.2, label="window above")
        ax_e.set_xlim(t0, t1)
        ax_e.set_xlabel("time t")
        ax_e.set_ylabel("velocity ds/dt" if velocity else "displacement s")
        ax_e.set_title(f"whole run, t ∈ [{t0:g}, {t1:g}]", fontsize=10)
        if spec.frequency:
            ax_f = axes[2]
            ti = traj.impacts.t
            omega = math.pi / np.diff(ti)
            ax_f.plot(0.5 * (ti[1:] + ti[:-1]), omega, lw=1.0, color="C2",
                      label="π / (time between successive impacts)")
            w = stationary_frequency(traj)
            ax_f.axhline(w, color="k", ls=":", lw=1.0,
                         label=f"stationary ω ≈ {w:.4f} (last 20 impacts)")
            ax_f.set_xlim(t0, t1)
            ax_f.set_xlabel("time t")
            ax_f.set_ylabel("frequency ω")
            ax_f.set_title("oscillation frequency, two impacts per period (Eq. 56-57)",
                           fontsize=10)
        for ax in axes:
            _legend_outside(ax)
    else:  # pragma: no cover - guarded by the data above
        raise VibroImpactError(f"unknown figure view {spec.view!r}")
    title = f"{spec.figure} (simulation only): {spec.model} — {spec.caption}"
    if spec.notes:
        title += "\n" + "; ".join(spec.notes)
    fig.suptitle(title, fontsize=11)
    fig.savefig(path, dpi=120)


def reproduce_simulations(out_dir, *, progress: bool = True,
                          only: Iterable[str] | None = None) -> list[Path]:
    """Simulate the systems of the paper's figures and write PNG plots and CSV records.

    Parameters
    ----------
    out_dir : path-like
        Created if missing. Receives ``<key>.png`` per figure and ``<key><label>.csv`` per case
        (e.g. ``fig3.png``, ``fig3a.csv`` ... ``fig3d.csv``, ``fig6.csv``).
    progress : bool
        Show a tqdm progress bar (one tick per simulation) on stderr.
    only : iterable of str, optional
        Figure keys to reproduce (e.g. ``["fig3"]``); default all of :data:`SIMULATED_FIGURES`.

    Returns
    -------
    list of pathlib.Path
        The files written, in order.
    """
    from tqdm import tqdm

    specs = list(SIMULATED_FIGURES)
    if only is not None:
        wanted = list(only)
        known = {s.key for s in specs}
        unknown = [k for k in wanted if k not in known]
        if unknown:
            raise VibroImpactError(f"unknown figure(s) {', '.join(unknown)}; "
                                   f"available: {', '.join(s.key for s in specs)}")
        specs = [s for s in specs if s.key in wanted]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written: list[Path] = []
    total = sum(len(s.cases) for s in specs)
    with tqdm(total=total, desc="reproduce", unit="sim", file=sys.stderr,
              disable=not progress) as bar:
        for spec in specs:
            results = []
            for case in spec.cases:
                bar.set_postfix_str(f"{spec.figure} {case.label}".strip())
                m = catalog_model(spec.model, **case.params)
                traj = simulate(m, case.s0, case.v0, case.t_end)
                csv = out / f"{spec.key}{case.label.strip('()')}.csv"
                traj.to_csv(csv)
                written.append(csv)
                results.append((case, traj, _stops(m)))
                bar.update(1)
            png = out / f"{spec.key}.png"
            _render(spec, results, png)
            written.append(png)
    return written


__all__ = ["Case", "SimulatedFigure", "SIMULATED_FIGURES", "reproduce_simulations",
           "stationary_frequency"]
