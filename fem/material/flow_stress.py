"""Single material point of the rigid-viscoplastic DPC flow formulation: stress from the strain rate.

Kinematics (docs/fem-material.md): D = sym grad u, eps_v = tr D (< 0 in compaction), e = D - (eps_v/3) I,
eps_q = sqrt(2/3 e:e). Stress from a point (p, q) of a yield surface: sigma = -p I + (2 q / (3 eps_q)) e.
Associated flow D = lambda dF/dsigma gives -eps_v = lambda dF/dp, eps_q = lambda dF/dq: the direction of D picks the
point (p, q) whose outward normal is parallel to (-eps_v, eps_q).

Flow surface (the yield surface the map returns points on), both halves centred at (Pa, 0) with q semi-axis
B = (1 + alpha - alpha/cos beta)(d + Pa tan beta):

- compaction (eps_v <= 0): the DPC cap of thesis eq. 3.4 itself, ((p - Pa)/A_c)^2 + (q/B)^2 = 1 with
  A_c = R (d + Pa tan beta). With p - Pa = A cos(theta), q = B sin(theta) the normal is parallel to
  (cos(theta)/A, sin(theta)/B), so tan(theta) = (B/A) eps_q / (-eps_v): explicit.
- dilation (eps_v > 0): the ellipse ((p - Pa)/A_s)^2 + (q/B)^2 = 1 with A_s = Pa + d / tan(beta), which joins the cap
  top (Pa, B) with the same horizontal tangent (C1) and reaches the DPC apex (-d/tan beta, 0). It is the plastic
  potential Abaqus uses on its shear/transition side, G_s = sqrt(((p - Pa) tan beta)^2 + (q / c_alpha)^2), made the
  yield surface here so that the flow stays associated. Reason: on the flat shear line (eq. 3.1) every point has the
  same normal, so the associated map is set-valued there and jumps from the transition to the apex; a non-associated
  rule with a stress on the shear line can dissipate negative power in a rigid-plastic model. The ellipse is
  strictly convex, so the map is single valued, continuous and monotone (it is the gradient of the support function of
  a convex set containing the origin), and the dissipation sigma:D = -Pa eps_v + N > 0 (N below). The price: on the
  dilation side the ellipse lies above the DPC shear line (the DPC is stronger there than tabulated); the material is
  exactly the DPC cap on the compaction side, which carries the roll pressure.

Both halves in one explicit formula, with A = A_c (eps_v <= 0) or A_s (eps_v > 0), N = sqrt((A eps_v)^2 + (B eps_q)^2):

    p = Pa - A^2 eps_v / N,      q = B^2 eps_q / N,      sigma_y(D) = -p I + (2 B^2 / (3 N)) e.

sigma_y is homogeneous of degree 0 in D and undefined at D = 0. Regularisation (rigid zones):

    "scale"   (default):  sigma = sigma_y(D) |D| / sqrt(|D|^2 + eps0^2) + c_v B D,       |D| = sqrt(D:D)
    "support":            N -> N_reg = sqrt(N^2 + (B eps0)^2) in the formulas for p and q, + c_v B D

with eps0 (1/s) well below the process rates and an optional Perzyna-like viscous term c_v (s) scaled by B (Pa).
"scale" shrinks the whole stress to 0 in rigid zones; "support" is the gradient of the convex, smooth potential
-Pa eps_v + sqrt((A eps_v)^2 + (B eps_q)^2 + (B eps0)^2) (so it stays monotone) and tends to -Pa I at D = 0 (the form
used by fem/flow/stress.py). Both return sigma_y as eps0 -> 0.
Units: Pa, 1/s.
"""

from __future__ import annotations

import numpy as np

from fem.material.dpc import ALPHA, _check_alpha
from fem.material.tables import DPCParameters, DPCTables, MaterialInputError, load_tables

__all__ = [
    "rate_invariants",
    "flow_surface_axes",
    "surface_point",
    "flow_direction",
    "flow_surface_residual",
    "yield_stress",
    "stress_from_rate",
]


def _parameters(rho, params) -> DPCParameters:
    if isinstance(params, DPCParameters):
        return params
    tables = load_tables() if params is None else params
    if not isinstance(tables, DPCTables):
        raise MaterialInputError(f"params = {type(params).__name__}: expected DPCTables, DPCParameters or None")
    return tables.parameters(rho)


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


def flow_surface_axes(par: DPCParameters, alpha: float = ALPHA):
    """(Pa, A_c, A_s, B) of the flow surface, Pa: centre, cap and dilation p semi-axes, common q semi-axis."""
    a = _check_alpha(alpha)
    X = par.X
    B = (1.0 + a - a / np.cos(par.beta)) * X
    return par.Pa, par.R * X, X / np.tan(par.beta), B


def surface_point(eps_v, eps_q, par: DPCParameters, alpha: float = ALPHA):
    """(p, q) on the flow surface whose normal is parallel to (-eps_v, eps_q), Pa. Needs (eps_v, eps_q) != 0."""
    eps_v, eps_q = np.broadcast_arrays(np.asarray(eps_v, float), np.asarray(eps_q, float))
    if np.any(eps_q < 0):
        raise MaterialInputError("eps_q must be >= 0 (it is a norm)")
    Pa, A_c, A_s, B = flow_surface_axes(par, alpha)
    A = np.where(eps_v <= 0.0, A_c, A_s)
    N = np.hypot(A * eps_v, B * eps_q)
    if np.any(N == 0.0):
        raise MaterialInputError("zero strain rate: the rate-independent stress is undefined (use eps0 > 0)")
    return Pa - A * A * eps_v / N, B * B * eps_q / N


def flow_direction(p, q, par: DPCParameters, alpha: float = ALPHA):
    """Unit outward normal (n_p, n_q) of the flow surface at (p, q), i.e. the direction of (-eps_v, eps_q).

    The inverse of :func:`surface_point` (for points on the surface)."""
    Pa, A_c, A_s, B = flow_surface_axes(par, alpha)
    p, q = np.asarray(p, float), np.asarray(q, float)
    A = np.where(p >= Pa, A_c, A_s)
    n_p, n_q = (p - Pa) / A**2, q / B**2
    n = np.hypot(n_p, n_q)
    return n_p / n, n_q / n


def flow_surface_residual(p, q, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Relative distance from the flow surface: sqrt(((p - Pa)/A)^2 + (q/B)^2) - 1 (A = A_c for p >= Pa, else A_s)."""
    Pa, A_c, A_s, B = flow_surface_axes(par, alpha)
    p, q = np.asarray(p, float), np.asarray(q, float)
    A = np.where(p >= Pa, A_c, A_s)
    return np.hypot((p - Pa) / A, q / B) - 1.0


def _sigma_y(eps_v, eps_q, e, par, alpha):
    Pa, A_c, A_s, B = flow_surface_axes(par, alpha)
    A = np.where(eps_v <= 0.0, A_c, A_s)
    N = np.hypot(A * eps_v, B * eps_q)
    Nsafe = np.where(N > 0.0, N, 1.0)
    p = Pa - A * A * eps_v / Nsafe
    g = 2.0 * B * B / (3.0 * Nsafe)
    sig = -p[..., None, None] * np.eye(3) + g[..., None, None] * e
    return sig, N, B


def yield_stress(D, rho, params=None, alpha: float = ALPHA) -> np.ndarray:
    """Rate-independent stress sigma_y(D) on the flow surface, Pa, shape of D. Raises for D = 0."""
    eps_v, eps_q, e = rate_invariants(D)
    par = _parameters(rho, params)
    sig, N, _ = _sigma_y(eps_v, eps_q, e, par, alpha)
    if np.any(N == 0.0):
        raise MaterialInputError("D = 0 at some points: the rate-independent stress is undefined (use eps0 > 0)")
    return sig


def stress_from_rate(D, rho, params=None, eps0: float = 0.0, alpha: float = ALPHA, c_v: float = 0.0,
                     regularisation: str = "scale") -> np.ndarray:
    """Regularised stress sigma = sigma_y(D) |D| / sqrt(|D|^2 + eps0^2) + c_v B(rho) D, Pa (or "support", see module).

    D: strain rate (3, 3) or (..., 3, 3), 1/s; rho: relative density, scalar or broadcastable to D.shape[:-2];
    params: DPCTables (default: packaged MCC PH-102 tables) or precomputed DPCParameters; eps0 >= 0 (1/s);
    alpha: transition parameter of B; c_v >= 0 (s): optional viscous term. eps0 = 0 returns sigma_y (D != 0 needed).
    """
    eps0, c_v = float(eps0), float(c_v)
    if regularisation not in ("scale", "support"):
        raise MaterialInputError(f"regularisation = {regularisation!r}: allowed 'scale', 'support'")
    if not (np.isfinite(eps0) and eps0 >= 0.0):
        raise MaterialInputError(f"eps0 = {eps0!r}: the regularising rate must be finite and >= 0 (1/s)")
    if not (np.isfinite(c_v) and c_v >= 0.0):
        raise MaterialInputError(f"c_v = {c_v!r}: the viscous coefficient must be finite and >= 0 (s)")
    eps_v, eps_q, e = rate_invariants(D)
    par = _parameters(rho, params)
    if regularisation == "support" and eps0 > 0.0:
        Pa, A_c, A_s, B = flow_surface_axes(par, alpha)
        A = np.where(eps_v <= 0.0, A_c, A_s)
        Nr = np.sqrt((A * eps_v) ** 2 + (B * eps_q) ** 2 + (B * eps0) ** 2)
        out = -(Pa - A * A * eps_v / Nr)[..., None, None] * np.eye(3) + (2.0 * B * B / (3.0 * Nr))[..., None, None] * e
        return _add_viscous(out, c_v, B, e, eps_v)
    sig, N, B = _sigma_y(eps_v, eps_q, e, par, alpha)
    Dn = np.sqrt(np.einsum("...ij,...ij->...", e, e) + eps_v * eps_v / 3.0)  # |sym D|
    if eps0 == 0.0:
        if np.any(N == 0.0):
            raise MaterialInputError("D = 0 at some points and eps0 = 0: the stress is undefined (use eps0 > 0)")
        factor = np.ones_like(Dn)
    else:
        factor = Dn / np.sqrt(Dn * Dn + eps0 * eps0)
    return _add_viscous(sig * factor[..., None, None], c_v, B, e, eps_v)


def _add_viscous(out, c_v, B, e, eps_v):
    if c_v > 0.0:
        Dsym = e + (eps_v / 3.0)[..., None, None] * np.eye(3)
        out = out + (c_v * B)[..., None, None] * Dsym
    if not np.all(np.isfinite(out)):
        raise MaterialInputError("non-finite stress from finite input (check the tables and rho)")
    return out
