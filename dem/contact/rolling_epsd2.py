"""Elastic-plastic spring-dashpot rolling friction, spring only (EPSD2), as LIGGGHTS 3.8 ``rolling_model_epsd2.h``.

With the rolling part of the relative spin ω_t = ω_rel − (ω_rel·n) n (rad/s):

* k_r = k_t R*² with k_t = 8 G* sqrt(R* δ)                    (N m/rad)
* M ← M − k_r ω_t dt  (history, torque on i; kept perpendicular to n)
* |M| ≤ μ_r |F_n| R* (scaled back to the limit when exceeded)

Params record: 0 μ_roll (-), 1 G* (Pa). History: M (3 values, N m).
"""
import numpy as np
from numba import njit

HISTORY = 3
NAMES = ("mu_roll", "Gstar")


def params(mat) -> np.ndarray:
    return np.ascontiguousarray(np.stack([mat.mu_roll, mat.Gstar], axis=-1))


@njit(cache=True, inline="always")
def torque(P, a, b, delta, Rs, Fn, Fel, nx, ny, nz, wx, wy, wz, hist, k, off, dt):
    wn = wx * nx + wy * ny + wz * nz
    tx = wx - wn * nx
    ty = wy - wn * ny
    tz = wz - wn * nz
    kr = 8.0 * P[a, b, 1] * np.sqrt(Rs * delta) * Rs * Rs
    M0 = hist[k, off] - kr * tx * dt
    M1 = hist[k, off + 1] - kr * ty * dt
    M2 = hist[k, off + 2] - kr * tz * dt
    mn = M0 * nx + M1 * ny + M2 * nz
    M0 -= mn * nx
    M1 -= mn * ny
    M2 -= mn * nz
    Mm = np.sqrt(M0 * M0 + M1 * M1 + M2 * M2)
    Mlim = P[a, b, 0] * abs(Fn) * Rs
    if Mm > Mlim and Mm > 0.0:
        r = Mlim / Mm
        M0 *= r
        M1 *= r
        M2 *= r
    hist[k, off] = M0
    hist[k, off + 1] = M1
    hist[k, off + 2] = M2
    return M0, M1, M2
