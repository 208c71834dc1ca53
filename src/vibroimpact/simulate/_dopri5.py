"""Dormand-Prince 5(4) coefficients (Dormand & Prince 1980; Hairer, Norsett & Wanner, DOPRI5),
with Hairer's quartic dense output (contd5).

Stage i is at ``t + C[i] h`` with ``y + h sum_j A[i, j] k_j``; ``B`` gives the 5th-order
solution (stage 7 = FSAL at the new point), ``E`` the difference of the 5th- and 4th-order
solutions (the error estimate), ``D`` the coefficients of the dense output's last term.
numba treats these module-level arrays as compile-time constants.
"""

import numpy as np

N_STAGES = 7

C = np.array([0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0])

A = np.zeros((N_STAGES, N_STAGES))
A[1, 0] = 1.0 / 5.0
A[2, :2] = 3.0 / 40.0, 9.0 / 40.0
A[3, :3] = 44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0
A[4, :4] = 19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0
A[5, :5] = 9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0

B = np.array([35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0,
              0.0])
A[6, :] = B

E = np.array([71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0,
              22.0 / 525.0, -1.0 / 40.0])

D = np.array([-12715105075.0 / 11282082432.0, 0.0, 87487479700.0 / 32700410799.0,
              -10690763975.0 / 1880347072.0, 701980252875.0 / 199316789632.0,
              -1453857185.0 / 822651844.0, 69997945.0 / 29380423.0])
