"""No rolling resistance (effect ``rolling_friction: none``): zero torque, no history, compiled away."""
import numpy as np
from numba import njit

HISTORY = 0
NAMES = ()


def params(mat) -> np.ndarray:
    return np.zeros((mat.n, mat.n, 1))


@njit(cache=True, inline="always")
def torque(P, a, b, delta, Rs, Fn, Fel, nx, ny, nz, wx, wy, wz, hist, k, off, dt):
    return 0.0, 0.0, 0.0
