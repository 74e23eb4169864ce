"""Flow stress of the rigid-viscoplastic DPC flow, the map the FEM solver uses, in UFL and NumPy forms.

Kinematics: D = sym grad u (1/s), eps_v = tr D (< 0 in compaction), e = D - (eps_v / 3) I, eps_q = sqrt(2/3 e:e).
Associated flow on a convex yield surface K: sigma(D) is the gradient of the support function max over K of sigma:D,
so the stress point (p, q) is the one whose outward normal is parallel to (-eps_v, eps_q). K is two quarter ellipses
centred at (Pa, 0) with the common q semi-axis B (:mod:`fem.dpc.parameters`): the cap of thesis eq. 3.4 (p semi-axis
A) when compacting, eps_v <= 0, and the ellipse of p semi-axis A_t from the cap top to the shear line's apex when
dilating. With A^ = A (eps_v <= 0) or A_t (eps_v > 0), the regularising rate eps0 (1/s) and c_v (s):

    N = sqrt(A^2 eps_v^2 + B^2 eps_q^2 + B^2 eps0^2),     p = Pa - A^2 eps_v / N,     q = B^2 eps_q / N,
    sigma = -p I + (2 B^2 / (3 N)) e + c_v B D                                                        [Pa]

the gradient of the convex potential -Pa eps_v + N (so monotone; sigma -> -Pa I at D = 0). eps0 = c_v = 0 gives the
rate-independent stress on K, homogeneous of degree 0 in D. The dilatant ellipse lies above the shear line of eq. 3.1
(see :mod:`fem.dpc.surface` for why it replaces it).
"""

from __future__ import annotations

import numpy as np

from fem.dpc.parameters import DPCParameters, dpc_parameters
from fem.dpc.table import DPCTable, MaterialInputError

__all__ = ["stress_ufl", "stress_from_rate", "rate_invariants", "surface_point", "flow_direction",
           "flow_surface_residual"]


def stress_ufl(D, Pa, A, A_t, B, rate0, c_v):
    """UFL stress tensor for the rate tensor D (UFL, 3x3, symmetric) and coefficients Pa, A, A_t, B (Pa), rate0 (1/s),
    c_v (s)."""
    import ufl  # optional dependency: the FEniCSx stack (UFL)

    I = ufl.Identity(3)
    ev = ufl.tr(D)
    e = D - ev / 3.0 * I
    eq2 = 2.0 / 3.0 * ufl.inner(e, e)
    Ah = ufl.conditional(ufl.le(ev, 0.0), A, A_t)
    N = ufl.sqrt(Ah ** 2 * ev ** 2 + B ** 2 * eq2 + B ** 2 * rate0 ** 2)
    p = Pa - Ah ** 2 * ev / N
    return -p * I + (2.0 * B ** 2 / (3.0 * N)) * e + c_v * B * D


def rate_invariants(D) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(eps_v, eps_q, e) of strain rates D (..., 3, 3) (symmetric part taken), 1/s: tr D, sqrt(2/3 e:e), dev D."""
    D = np.asarray(D, dtype=float)
    if D.shape[-2:] != (3, 3):
        raise MaterialInputError(f"D has shape {D.shape}; expected (3, 3) or (..., 3, 3)")
    if not np.all(np.isfinite(D)):
        raise MaterialInputError("D contains non-finite values")
    D = 0.5 * (D + np.swapaxes(D, -1, -2))
    eps_v = np.trace(D, axis1=-2, axis2=-1)
    e = D - (eps_v / 3.0)[..., None, None] * np.eye(3)
    eps_q = np.sqrt(2.0 / 3.0 * np.einsum("...ij,...ij->...", e, e))
    return eps_v, eps_q, e


def stress_from_rate(D, rho, table: DPCTable | None = None, eps0: float = 0.0, c_v: float = 0.0) -> np.ndarray:
    """NumPy form of :func:`stress_ufl`, with the parameters at relative density ``rho``, Pa, shape of D.

    D: strain rate (3, 3) or (..., 3, 3), 1/s (symmetric part taken); rho: scalar or broadcastable to D.shape[:-2];
    table: default the packaged tables; eps0 >= 0 (1/s); c_v >= 0 (s). eps0 = 0 needs D != 0."""
    eps0, c_v = float(eps0), float(c_v)
    if not (np.isfinite(eps0) and eps0 >= 0.0):
        raise MaterialInputError(f"eps0 = {eps0!r}: the regularising rate must be finite and >= 0 (1/s)")
    if not (np.isfinite(c_v) and c_v >= 0.0):
        raise MaterialInputError(f"c_v = {c_v!r}: the viscous coefficient must be finite and >= 0 (s)")
    eps_v, eps_q, e = rate_invariants(D)
    par = dpc_parameters(rho, table)
    B = par.B
    Ah = np.where(eps_v <= 0.0, par.A, par.A_t)
    N = np.sqrt(Ah ** 2 * eps_v ** 2 + B ** 2 * eps_q ** 2 + B ** 2 * eps0 ** 2)
    if np.any(N == 0.0):
        raise MaterialInputError("D = 0 at some points and eps0 = 0: the stress is undefined (use eps0 > 0)")
    p = par.Pa - Ah ** 2 * eps_v / N
    Dsym = e + (eps_v / 3.0)[..., None, None] * np.eye(3)
    sig = (-p)[..., None, None] * np.eye(3) + (2.0 * B ** 2 / (3.0 * N))[..., None, None] * e \
        + (c_v * B)[..., None, None] * Dsym
    if not np.all(np.isfinite(sig)):
        raise MaterialInputError("non-finite stress from finite input (check the tables and rho)")
    return sig


def surface_point(eps_v, eps_q, par: DPCParameters):
    """(p, q) on K whose outward normal is parallel to (-eps_v, eps_q), Pa (eps0 = 0). Needs (eps_v, eps_q) != 0."""
    eps_v, eps_q = np.broadcast_arrays(np.asarray(eps_v, float), np.asarray(eps_q, float))
    if np.any(eps_q < 0):
        raise MaterialInputError("eps_q must be >= 0 (it is a norm)")
    A = np.where(eps_v <= 0.0, par.A, par.A_t)
    N = np.hypot(A * eps_v, par.B * eps_q)
    if np.any(N == 0.0):
        raise MaterialInputError("zero strain rate: the rate-independent stress is undefined (use eps0 > 0)")
    return par.Pa - A * A * eps_v / N, par.B ** 2 * eps_q / N


def flow_direction(p, q, par: DPCParameters):
    """Unit outward normal (n_p, n_q) of K at (p, q) on K: the direction of (-eps_v, eps_q) (inverse of
    :func:`surface_point`)."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    A = np.where(p >= par.Pa, par.A, par.A_t)
    n_p, n_q = (p - par.Pa) / A ** 2, q / par.B ** 2
    n = np.hypot(n_p, n_q)
    return n_p / n, n_q / n


def flow_surface_residual(p, q, par: DPCParameters) -> np.ndarray:
    """sqrt(((p - Pa)/A^)^2 + (q/B)^2) - 1 with A^ = A (p >= Pa) or A_t (p < Pa): 0 on K, dimensionless."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    A = np.where(p >= par.Pa, par.A, par.A_t)
    return np.hypot((p - par.Pa) / A, q / par.B) - 1.0
