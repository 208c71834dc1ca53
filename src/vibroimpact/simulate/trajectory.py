"""The result of a simulation: an immutable :class:`Trajectory` with its impacts."""

from __future__ import annotations

import threading
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._json import dumps
from ..errors import SimulationError
from ..results import Provenance, Result, frame

# a frozen dataclass built without its __init__: a new object given its __dict__ whole
_new, _set = object.__new__, object.__setattr__


@dataclass(frozen=True)
class Impacts:
    """The impacts of a trajectory, in time order: (t, v-, v+, stop index).

    A part of a :class:`Trajectory` (whose status and provenance it shares), not a result of
    its own.
    """

    t: np.ndarray
    v_minus: np.ndarray
    v_plus: np.ndarray
    stop: np.ndarray

    @classmethod
    def _of(cls, imp: np.ndarray, stop: np.ndarray) -> Impacts:
        """The impacts of the rows (t, v-, v+) of ``imp`` and the stop indices ``stop``, the
        fields set as the generated ``__init__`` sets them, without its ``object.__setattr__``
        per field."""
        obj = _new(cls)
        _set(obj, "__dict__", {"t": imp[0], "v_minus": imp[1], "v_plus": imp[2], "stop": stop})
        return obj

    def __len__(self) -> int:
        return int(self.t.shape[0])

    def to_frame(self):
        """The impacts as a pandas DataFrame (columns t, v_minus, v_plus, stop)."""
        return frame({"t": self.t, "v_minus": self.v_minus, "v_plus": self.v_plus,
                      "stop": self.stop})


@dataclass(frozen=True)
class Trajectory(Result):
    """A simulated motion of an impact oscillator.

    Attributes
    ----------
    t, s, v, a : ndarray
        Records: step ends (integrator), flight ends (stitching), and both sides of every
        impact (two records with the same t: before, then after).
    impacts : Impacts
    status : str
        ``"done"`` (reached t_end), ``"sticking"`` (came to rest on a stop after chatter and
        stays there), ``"slip_limit"`` (s' reached v_b: the friction law no longer holds),
        ``"max_impacts"``, ``"max_records"`` (a bound given to ``simulate`` was reached),
        ``"max_steps"``, ``"step_too_small"``, ``"nonfinite"``, ``"failed"`` (scipy); see
        :class:`~vibroimpact.simulate.methods.Status`.
    message : str
        What happened, in words, with what to do about it.
    method : str
        ``"stitch"``, ``"dopri5"``, ``"dop853"`` or ``"scipy-<method>"``.
    counters : dict
        steps, rejected steps, rhs evaluations, impacts, records.
    provenance : Provenance
        model, parameters, stops, method and options (tolerances, s0, v0, t0, t_end), version.
    sticking : list of (t_start, t_end, stop)
        Intervals during which the mass rests on a stop.

    Call ``traj(t)`` for the dense state ``(s, v)`` at any times in [t[0], t[-1]]
    (right-continuous at impacts: the state after the impact).

    A trajectory of the compiled backends builds its provenance at its first read.
    """

    t: np.ndarray
    s: np.ndarray
    v: np.ndarray
    a: np.ndarray
    impacts: Impacts
    status: str
    message: str
    method: str
    counters: dict[str, int]
    provenance: Provenance
    sticking: list[tuple[float, float, int]] = field(default_factory=list)
    _interp: Any = field(default=None, repr=False, compare=False)

    @classmethod
    def _deferred(cls, built: dict) -> Trajectory:
        """A trajectory with the fields ``built`` (taken as its ``__dict__``), whose other
        fields ``built["_pending"].build(name)`` makes at the first read of one of them (a dict
        of the fields it made, ``name``'s among them; ``pending.complete`` once all are
        made)."""
        obj = _new(cls)
        _set(obj, "__dict__", built)
        return obj

    def __getstate__(self):
        if "_pending" in self.__dict__:
            for name in _FIELDS:
                getattr(self, name)
        return self.__dict__

    def __call__(self, t) -> tuple[np.ndarray, np.ndarray]:
        try:
            tq = np.asarray(t, dtype=float)
        except (TypeError, ValueError):
            raise SimulationError(f"t must be a number or an array of numbers, got {t!r}") from None
        t = self.t
        if tq.size and (tq.min() < t[0] - 1e-12 or tq.max() > t[-1] + 1e-12):
            raise SimulationError(f"t must lie in the simulated interval [{t[0]:g}, "
                                  f"{t[-1]:g}]")
        s, v = self._interp(tq)
        return s, v

    @property
    def t_end(self) -> float:
        return float(self.t[-1])

    def to_dict(self) -> dict[str, Any]:
        """Status, message, provenance and a summary of the run (no arrays)."""
        return {
            **self._base_dict(),
            "method": self.method,
            "t_end": self.t_end,
            "final_state": {"s": float(self.s[-1]), "v": float(self.v[-1])},
            "impacts": len(self.impacts),
            "counters": dict(self.counters),
            "sticking": [list(x) for x in self.sticking],
        }

    def to_frame(self):
        """The records as a pandas DataFrame (columns t, s, v, a, impact, stop)."""
        impact, stop = self._impact_columns()
        return frame({"t": self.t, "s": self.s, "v": self.v, "a": self.a,
                             "impact": impact, "stop": stop})

    def _impact_columns(self):
        """Per record: 1 before an impact, 2 after it, 0 otherwise; and the stop index."""
        impact = np.zeros(self.t.shape, dtype=int)
        stop = np.full(self.t.shape, -1, dtype=int)
        for ti, si in zip(self.impacts.t, self.impacts.stop, strict=True):
            j = np.searchsorted(self.t, ti, side="left")
            if j + 1 < self.t.shape[0] and self.t[j + 1] == ti:
                impact[j], impact[j + 1] = 1, 2
                stop[j] = stop[j + 1] = si
        return impact, stop

    def to_csv(self, path) -> None:
        """Write the records as CSV (t, s, v, a, impact, stop), with provenance as comments."""
        impact, stop = self._impact_columns()
        header = "# " + dumps(self.provenance.to_dict()) + "\n"
        with open(path, "w") as fh:
            fh.write(header)
            fh.write("t,s,v,a,impact,stop\n")
            for row in zip(self.t, self.s, self.v, self.a, impact, stop, strict=True):
                fh.write(f"{row[0]:.17g},{row[1]:.17g},{row[2]:.17g},{row[3]:.17g},"
                         f"{row[4]},{row[5]}\n")

    def plot(self, ax=None, *, velocity: bool = False, **kwargs):
        """Plot s(t) (or s'(t)) with impacts marked; returns the matplotlib Axes."""
        from ..plotting import plot_trajectory

        return plot_trajectory(self, ax=ax, velocity=velocity, **kwargs)


class _Deferred:
    """The field ``name`` of a deferred :class:`Trajectory`, built at its first read.

    A non-data descriptor, set on the class after the dataclass is made: an instance's own
    ``__dict__`` entry (every field of a built trajectory) is found first, so a built field is
    read as fast as before; the descriptor is reached only for a field not built yet (as
    ``functools.cached_property``), without the failed lookup a ``__getattr__`` would cost.
    """

    __slots__ = ("name",)

    def __init__(self, name: str):
        self.name = name

    def __get__(self, obj, cls=None):
        if obj is None:
            return self
        d = obj.__dict__
        name = self.name
        with _BUILDING:  # one thread builds; another one reading meanwhile waits for it
            if name not in d:
                pending = d.get("_pending")
                if pending is None:
                    raise AttributeError(f"{cls.__name__!r} object has no attribute {name!r}")
                d.update(pending.build(name))
                if pending.complete:
                    del d["_pending"]
        return d[name]


_FIELDS = tuple(f.name for f in fields(Trajectory))
_BUILDING = threading.Lock()
for _name in _FIELDS:
    setattr(Trajectory, _name, _Deferred(_name))
