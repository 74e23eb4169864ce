"""Mindlin tangential spring with history and Coulomb limit, as LIGGGHTS 3.8 ``tangential_model_history.h``.

Per step, with tangential relative velocity at the contact v_t (m/s, spin terms included by the caller):

* s ← s + v_t dt, then s ← s − (s·n) n              (spring displacement, m; rotates with the contact)
* k_t = S_t = 8 G* sqrt(R* δ),  γ_t = −2 sqrt(5/6) β sqrt(S_t m*)
* F_t = −k_t s; if |F_t| > μ |F_n| (gross sliding): F_t ← F_t μ|F_n|/|F_t| and s ← −F_t/k_t (no damping);
  otherwise F_t ← F_t − γ_t v_t.

Params record (per material pair, columns): 0 G* (Pa), 1 β (-), 2 μ_slide (-). History: s (3 values, m).
"""
import numpy as np
from numba import njit

HISTORY = 3
NAMES = ("Gstar", "beta", "mu_slide")
_C = 2.0 * np.sqrt(5.0 / 6.0)


def params(mat) -> np.ndarray:
    """(n, n, 3) table [G*, β, μ_slide]."""
    return np.ascontiguousarray(np.stack([mat.Gstar, mat.beta, mat.mu_slide], axis=-1))


@njit(cache=True, inline="always")
def force(P, a, b, delta, Rs, ms, Fn, nx, ny, nz, vtx, vty, vtz, hist, k, off, dt):
    """Update the spring ``hist[k, off:off+3]`` and return the tangential force on i (N)."""
    s0 = hist[k, off] + vtx * dt
    s1 = hist[k, off + 1] + vty * dt
    s2 = hist[k, off + 2] + vtz * dt
    sn = s0 * nx + s1 * ny + s2 * nz
    s0 -= sn * nx
    s1 -= sn * ny
    s2 -= sn * nz
    kt = 8.0 * P[a, b, 0] * np.sqrt(Rs * delta)
    F0 = -kt * s0
    F1 = -kt * s1
    F2 = -kt * s2
    Fs = kt * np.sqrt(s0 * s0 + s1 * s1 + s2 * s2)
    Ff = P[a, b, 2] * abs(Fn)
    if Fs > Ff:
        if Fs > 0.0:
            ratio = Ff / Fs
            F0 *= ratio
            F1 *= ratio
            F2 *= ratio
            s0 = -F0 / kt
            s1 = -F1 / kt
            s2 = -F2 / kt
    else:
        gt = -_C * P[a, b, 1] * np.sqrt(kt * ms)
        F0 -= gt * vtx
        F1 -= gt * vty
        F2 -= gt * vtz
    hist[k, off] = s0
    hist[k, off + 1] = s1
    hist[k, off + 2] = s2
    return F0, F1, F2
