"""The names of ``simulate``: its methods and the statuses of a run (no numerics imported).

Light on purpose: the command line builds its parser from :data:`METHODS` without importing
numba or the kernels.
"""

from __future__ import annotations

from enum import IntEnum

#: the ``method`` argument of :func:`vibroimpact.simulate`
METHODS = ("auto", "stitch", "dopri5", "dop853", "scipy")


class Status(IntEnum):
    """How a run ended: the kernels' return codes; :attr:`label` is ``Trajectory.status``.

    ``RECORDS_FULL`` and ``IMPACTS_FULL`` are internal (the driver enlarges the buffer and
    resumes); every other member is an outcome a :class:`Trajectory` can report.
    """

    DONE = 0
    RECORDS_FULL = 1
    IMPACTS_FULL = 2
    STICKING = 3
    SLIP_LIMIT = 4
    MAX_STEPS = 5
    STEP_TOO_SMALL = 6
    NONFINITE = 7
    MAX_IMPACTS = 8
    MAX_RECORDS = 9
    FAILED = 10

    @property
    def label(self) -> str:
        """The snake_case status string, e.g. ``"max_records"``."""
        return self.name.lower()


#: statuses that are failures of the run (a resource or the integrator gave out) rather than
#: outcomes of the model
FAILED_STATUSES = tuple(s.label for s in (Status.MAX_STEPS, Status.STEP_TOO_SMALL,
                                          Status.NONFINITE, Status.MAX_RECORDS, Status.FAILED))

__all__ = ["METHODS", "Status", "FAILED_STATUSES"]
