"""Plots of results; matplotlib is imported lazily. Each function: f(result, *, ax=None) -> Axes."""

from __future__ import annotations

import numpy as np


def axes(ax=None):
    """``ax``, or the Axes of a new figure (pyplot where it can show, else Agg)."""
    if ax is not None:
        return ax
    import matplotlib

    if matplotlib.get_backend().lower() not in ("agg", "module://matplotlib_inline.backend_inline"):
        try:
            import matplotlib.pyplot as plt  # noqa: F401
        except Exception:  # pragma: no cover - headless fallback
            matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    _, ax = plt.subplots(figsize=(8, 3.5), layout="constrained")
    return ax


def plot_trajectory(traj, *, ax=None, velocity=False, n=4000, label=None, **kwargs):
    """s(t) (or s'(t)) from the dense output, impacts as dots, stops as grey lines."""
    ax = axes(ax)
    t = np.linspace(traj.t[0], traj.t[-1], n)
    t = np.union1d(t, np.concatenate([traj.impacts.t, np.nextafter(traj.impacts.t, -np.inf)]))
    t = t[(t >= traj.t[0]) & (t <= traj.t[-1])]
    s, v = traj(t)
    y = v if velocity else s
    ax.plot(t, y, label=label or traj.provenance.model or "simulation", **kwargs)
    if not velocity:
        for stop in traj.provenance.stops:
            ax.axhline(stop["position"], color="0.6", lw=0.8, ls=":")
    if not velocity and len(traj.impacts):
        pos = [traj.s[np.searchsorted(traj.t, ti)] for ti in traj.impacts.t]
        ax.plot(traj.impacts.t, pos, ".", ms=3, color="k", label="impacts")
    ax.set_xlabel("time t")
    ax.set_ylabel("velocity ds/dt" if velocity else "displacement s")
    params = traj.provenance.parameters
    ax.set_title(f"{traj.provenance.model or ''}  "
                 + ", ".join(f"{k}={v:g}" for k, v in params.items()), fontsize=9)
    ax.legend(loc="upper right", fontsize=8)
    return ax


def save_figure(fig, path, *, dpi: int = 120) -> None:
    """``fig.savefig(path)`` after checking that matplotlib can write the file's format.

    Raises :class:`~vibroimpact.errors.VibroImpactError` naming the supported suffixes
    instead of matplotlib's error from deep inside its backends.
    """
    from pathlib import Path

    from .errors import VibroImpactError

    supported = fig.canvas.get_supported_filetypes()
    suffix = Path(path).suffix.lower().lstrip(".")
    if suffix not in supported:
        raise VibroImpactError(f"cannot write a plot to {str(path)!r}: unsupported format "
                               f"{('.' + suffix) if suffix else '(no suffix)'}; use one of "
                               + ", ".join("." + k for k in sorted(supported)))
    fig.savefig(path, dpi=dpi)
