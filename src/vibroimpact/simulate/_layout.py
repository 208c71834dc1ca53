"""Layout of the float64 / int64 arrays the kernels take, and their status codes as plain ints.

Pure Python (numba reads module-level ints as compile-time constants). A kernel call is
``kernel(state, par, stops, fopt, iopt, rec, imp, cnt, dco)``:

- ``state`` (float64, 5): t, s, v, h, stuck stop (-1: in flight); read on entry, written on exit
  so that a call ending with a full buffer resumes where it stopped;
- ``par`` (float64): the model's parameter values (integrators) or the linear flight's
  (f0, k, c) (stitching);
- ``stops`` (float64, 3 x n): rows position, sign (+1: lower stop), restitution R;
- ``fopt`` (float64, 6) and ``iopt`` (int64, 3): the options below;
- ``rec`` (float64, 5 x N): records (t, s, v, a, rest); ``imp`` (float64, 4 x M): impacts
  (t, v-, v+, stop); ``cnt`` (int64, N_COUNTERS): counters; ``dco``: dense coefficients (0
  columns: none kept).
"""

from .methods import Status

# state
S_T, S_S, S_V, S_H, S_STUCK = range(5)
# stops rows
P_POS, P_SIGN, P_R = range(3)
# float options
O_T_END, O_VLIM, O_RTOL, O_ATOL, O_HMAX, O_CHATTER = range(6)
# int options: autonomous flag, step budget, and the order the kernel module was generated for
# (5, 8; informative) or the flight kind (stitching)
I_AUTONOMOUS, I_MAX_STEPS, I_ORDER = range(3)
N_IOPT = 3
I_KIND = I_ORDER
# counters
C_RECORDS, C_IMPACTS, C_STEPS, C_REJECTED, C_RHS = range(5)
N_COUNTERS = 5
# stitching flight kinds
KIND_OSCILLATOR = 0
KIND_CONSTANT = 1

DONE = int(Status.DONE)
RECORDS_FULL = int(Status.RECORDS_FULL)
IMPACTS_FULL = int(Status.IMPACTS_FULL)
STICKING = int(Status.STICKING)
SLIP_LIMIT = int(Status.SLIP_LIMIT)
MAX_STEPS = int(Status.MAX_STEPS)
STEP_TOO_SMALL = int(Status.STEP_TOO_SMALL)
NONFINITE = int(Status.NONFINITE)
MAX_IMPACTS = int(Status.MAX_IMPACTS)
MAX_RECORDS = int(Status.MAX_RECORDS)
