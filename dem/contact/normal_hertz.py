"""Hertz normal force with Tsuji-type damping, as LIGGGHTS 3.8 ``normal_model_hertz.h``.

With overlap δ > 0 (m), normal relative velocity v_n = (v_i − v_j)·n (m/s, negative when approaching, n from j to i):

* S_n = 2 Y* sqrt(R* δ),  k_n = (4/3) Y* sqrt(R* δ)              (N/m)
* γ_n = −2 sqrt(5/6) β sqrt(S_n m*)                                (kg/s)
* F_n = k_n δ − γ_n v_n                                             (N, along n on particle i)

F_n is not clipped when the damping makes it attractive near the end of a contact (LIGGGHTS' default,
``limitForce off``); the restitution cases of dem/verify.py are measured with this choice.

Params record (per material pair, columns): 0 Y* (Pa), 1 β (-). History: none.
"""
import numpy as np
from numba import njit

HISTORY = 0
NAMES = ("Ystar", "beta")
_C = 2.0 * np.sqrt(5.0 / 6.0)


def params(mat) -> np.ndarray:
    """(n, n, 2) table [Y*, β] from :class:`dem.materials.CompiledMaterials`."""
    return np.ascontiguousarray(np.stack([mat.Ystar, mat.beta], axis=-1))


@njit(cache=True, inline="always")
def force(P, a, b, delta, vn, Rs, ms, hist, k, off):
    """Return (F_n total, F_n elastic) in N; ``hist[k, off:]`` unused (HISTORY = 0)."""
    Ys = P[a, b, 0]
    sq = np.sqrt(Rs * delta)
    Sn = 2.0 * Ys * sq
    kn = (4.0 / 3.0) * Ys * sq
    gn = -_C * P[a, b, 1] * np.sqrt(Sn * ms)
    Fel = kn * delta
    return Fel - gn * vn, Fel
