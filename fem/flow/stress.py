"""Rigid-viscoplastic stress from the strain rate for the density-dependent DPC cap (associated flow).

With D = sym ∇u, ε̇_v = tr D, ė = D − ε̇_v I/3, ε̇_q² = (2/3) ė:ė, the rate-independent stress of an associated flow
rule on a convex yield surface K is the gradient of its support function φ(D) = max_{σ∈K} σ:D.  For the cap ellipse
((p − Pa)/A)² + (q/B)² = 1 (eq. 3.4 with A, B of dpc_params) φ = −Pa ε̇_v + sqrt(A² ε̇_v² + B² ε̇_q²); on the dilatant
side (ε̇_v > 0) A is replaced by A_t = Pa + d/tan β (a quarter ellipse from the cap top to the shear-line apex; it
joins the cap with a horizontal tangent, so φ stays convex and C¹).  Regularised (ε̇_0 > 0, c_v ≥ 0):

    N = sqrt(Â² ε̇_v² + B² ε̇_q² + B² ε̇_0²),   Â = A (ε̇_v ≤ 0) or A_t (ε̇_v > 0)
    p = Pa − Â² ε̇_v / N,      q = B² ε̇_q / N
    σ = −p I + (2 B² / (3 N)) ė + c_v B D                                            [Pa]

For |D| ≫ ε̇_0 (and c_v → 0) (p, q) lies on the DPC cap with normal ∥ (−ε̇_v, ε̇_q); at D → 0 the stress tends to
−Pa I (inside the yield surface).  The same formulas in NumPy (``stress_numpy``) serve the tests.
"""
from __future__ import annotations

import numpy as np

__all__ = ["stress_ufl", "stress_numpy", "pq_numpy"]


def stress_ufl(D, Pa, A, A_t, B, rate0, c_v):
    """UFL stress tensor for the rate tensor D (UFL, 3×3) and coefficient expressions (Pa, A, A_t, B in Pa)."""
    import ufl

    I = ufl.Identity(3)
    ev = ufl.tr(D)
    e = D - ev / 3.0 * I
    eq2 = 2.0 / 3.0 * ufl.inner(e, e)
    Ah = ufl.conditional(ufl.le(ev, 0.0), A, A_t)
    N = ufl.sqrt(Ah ** 2 * ev ** 2 + B ** 2 * eq2 + B ** 2 * rate0 ** 2)
    p = Pa - Ah ** 2 * ev / N
    return -p * I + (2.0 * B ** 2 / (3.0 * N)) * e + c_v * B * D


def stress_numpy(D, Pa, A, A_t, B, rate0=0.0, c_v=0.0):
    """NumPy twin of :func:`stress_ufl` for one or many rate tensors D (..., 3, 3)."""
    D = np.asarray(D, float)
    I = np.eye(3)
    ev = np.trace(D, axis1=-2, axis2=-1)
    e = D - ev[..., None, None] / 3.0 * I
    eq2 = 2.0 / 3.0 * np.einsum("...ij,...ij->...", e, e)
    Ah = np.where(ev <= 0.0, A, A_t)
    N = np.sqrt(Ah ** 2 * ev ** 2 + B ** 2 * eq2 + B ** 2 * rate0 ** 2)
    p = Pa - Ah ** 2 * ev / N
    B_ = np.asarray(B, float)[..., None, None]
    return (-p)[..., None, None] * I + (2.0 * B ** 2 / (3.0 * N))[..., None, None] * e + c_v * B_ * D


def pq_numpy(sigma):
    """(p, q) of stress tensors: p = −tr σ/3 (compression positive), q = sqrt(3/2 s:s)."""
    sigma = np.asarray(sigma, float)
    p = -np.trace(sigma, axis1=-2, axis2=-1) / 3.0
    s = sigma + p[..., None, None] * np.eye(3)
    q = np.sqrt(1.5 * np.einsum("...ij,...ij->...", s, s))
    return p, q
