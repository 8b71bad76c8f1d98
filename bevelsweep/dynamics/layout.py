"""The layout of the arrays the kernels share: parameter vector, state, modes (numpy only, no numba).

The kernels of :mod:`bevelsweep.dynamics.model` and the integrator read these indices and sizes;
the code that packs the inputs of a point or reads its state (a sweep's main process, which never runs
a kernel, among them) imports them from here, without loading numba.
"""

import math

import numpy as np

# --- parameter vector layout (float64 array ``p``) ---
P_OMEGA = 0      # dimensionless mesh frequency ω
P_F = 1          # mean load F
P_EPS = 2        # transmission-error amplitude ε
P_ZETA = 3       # mesh damping ζ
P_D = 4          # half backlash D
P_DB = 5         # bearing clearance d
P_ZB = 6         # 6 bearing damping ratios ζ_j, j over q
P_KB = 12        # 6 bearing stiffnesses k_j
P_C = 18         # 6 kinematic coupling coefficients c_j
P_KAPPA = 24     # harmonic stiffness amplitude κ
P_TORSIONAL = 25  # 1.0: torsional model (q frozen), 0.0: full model
P_RHO_P = 26     # mass ratio ρ_p = m_e/m_p of the pinion bearing rows (1: the printed model)
P_RHO_G = 27     # mass ratio ρ_g = m_e/m_g of the gear bearing rows
P_NH = 28        # number of transmission-error harmonics n_h that follow (0: none)
P_TE = 29        # a_1, b_1, a_2, b_2, ..., a_nh, b_nh: e_T(t) = Σ a_n cos nωt + b_n sin nωt
N_PARAMS = 29    # length of the vector without harmonics; with them N_PARAMS + 2 n_h

# The sizes and indices the kernels pass to one another are numpy integers: numba compiles a
# separate copy of a function for every plain-int constant it is called with (a literal type),
# and one for the rest; numpy integers are compiled once.
N_STATE = np.int64(14)  # the 14 state variables
IX = np.int64(12)       # index of x_n
IV = np.int64(13)       # index of ẋ_n
N_BEARINGS = 6          # bearing coordinates q_j = y[2j], j = 0..5 (x_p, y_p, z_p, x_g, y_g, z_g)
NQ_KERNEL = 5           # table quantities the kernel reads: k, r_x, r_y, r_z, h
TAB_SIZE = 16           # length of the scratch array that receives table values (>= NQ_KERNEL)
TWO_PI = 2.0 * math.pi

# --- switching groups: the surfaces whose crossing changes the mode ---
G_BACKLASH = 0                   # x_n = ±D (impact or release)
G_FORCE = 1                      # trial force K f(x_n) + 2ζẋ_n = 0 while |x_n| > D (contact lost or regained)
G_BEARING = 2                    # q_j = ±d, groups G_BEARING + j for the six bearing coordinates
N_GROUPS = G_BEARING + N_BEARINGS
N_MODE = N_GROUPS  # a mode holds one region per group: xr, fr, and the six bearing regions

# sign with which r_{j mod 3} F_m acts on q_j in Eq. 43 (x_p, y_p, z_p, x_g, y_g, z_g)
FORCE_SIGN = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
