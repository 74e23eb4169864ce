"""Constant directional torque rolling friction (CDT), as LIGGGHTS 3.8 ``rolling_model_cdt.h``.

With ω_rel = ω_i − ω_j (rad/s; ω_i against a wall) and the elastic normal force F_el = k_n δ (N):

* M = −μ_r F_el R* ω_rel/|ω_rel|, then its component along n (torsion) is removed; M acts on i, −M on j (N m).

Known artefact: it chatters at rest (the torque keeps its full size while |ω_rel| → 0). A sphere rolling on a
plane decelerates at (5/7) μ_r g (verified in dem/verify.py).

Params record: 0 μ_roll (-). History: none.
"""
import numpy as np
from numba import njit

HISTORY = 0
NAMES = ("mu_roll",)


def params(mat) -> np.ndarray:
    return np.ascontiguousarray(mat.mu_roll[:, :, None])


@njit(cache=True, inline="always")
def torque(P, a, b, delta, Rs, Fn, Fel, nx, ny, nz, wx, wy, wz, hist, k, off, dt):
    wm = np.sqrt(wx * wx + wy * wy + wz * wz)
    if wm > 0.0:
        c = -P[a, b, 0] * Fel * Rs / wm
        M0 = c * wx
        M1 = c * wy
        M2 = c * wz
        mn = M0 * nx + M1 * ny + M2 * nz
        return M0 - mn * nx, M1 - mn * ny, M2 - mn * nz
    return 0.0, 0.0, 0.0
