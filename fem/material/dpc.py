"""Yield surfaces of the density-dependent Drucker-Prager Cap model (thesis section 3.2.4, eqs. 3.1-3.5).

Invariants (thesis eqs. 3.2, 3.3; p is the hydrostatic pressure, positive in compression):

    p = -tr(sigma) / 3,     q = sqrt(3/2 s:s) = sqrt(((s1-s2)^2 + (s2-s3)^2 + (s3-s1)^2) / 2),   s = sigma + p I.

Abaqus cap convention of the data tables: flow-stress ratio K = 1, so the deviatoric measure t equals q.
With X = d + Pa tan(beta) (the shear-line height above the cap top) and c_alpha = 1 + alpha - alpha / cos(beta):

    Fs = q - (d + p tan beta)                                                    (eq. 3.1, shear failure line)
    Fc = sqrt((p - Pa)^2 + (R q / c_alpha)^2) - R X                              (eq. 3.4, cap)
    Ft = sqrt((p - Pa)^2 + (q - (1 - alpha / cos beta) X)^2) - alpha X           (eq. 3.5, transition)

The cap is a quarter ellipse centred at (Pa, 0) with semi-axes R X (p) and B = c_alpha X (q); it meets the p axis at
Pb = Pa + R X. The transition is a circle of radius alpha X centred at (Pa, (1 - alpha/cos beta) X); it passes through
the cap top (Pa, B) with a horizontal tangent and touches the shear line at
(p_t, q_t) = (Pa - alpha X sin beta, (1 - alpha/cos beta) X + alpha X cos beta) with the shear line's normal, so the
composite surface is C1. Active regions (by pressure, as in Abaqus): shear for p < p_t, transition for p_t <= p < Pa,
cap for p >= Pa. All F are in Pa; alpha defaults to the thesis' 0.01.
"""

from __future__ import annotations

import numpy as np

from fem.material.tables import DPCParameters, MaterialInputError

__all__ = [
    "ALPHA",
    "SHEAR",
    "TRANSITION",
    "CAP",
    "stress_invariants",
    "shear_surface_Fs",
    "cap_surface_Fc",
    "transition_surface_Ft",
    "transition_tangent_point",
    "cap_top_B",
    "apex_pressure",
    "region",
    "yield_function",
    "surface_q",
]

ALPHA = 0.01
"""Transition parameter alpha of the thesis (chapter 3)."""

SHEAR, TRANSITION, CAP = 0, 1, 2


def _check_alpha(alpha: float) -> float:
    a = float(alpha)
    if not (np.isfinite(a) and 0.0 <= a < 0.2):
        raise MaterialInputError(f"alpha = {alpha!r}: the transition parameter must be in [0, 0.2)")
    return a


def stress_invariants(sigma) -> tuple[np.ndarray, np.ndarray]:
    """(p, q) of stress tensors ``sigma`` of shape (..., 3, 3), Pa (eqs. 3.2, 3.3; p > 0 in compression)."""
    s = np.asarray(sigma, dtype=float)
    if s.shape[-2:] != (3, 3):
        raise MaterialInputError(f"sigma has shape {s.shape}; expected (..., 3, 3)")
    p = -np.trace(s, axis1=-2, axis2=-1) / 3.0
    dev = s + p[..., None, None] * np.eye(3)
    q = np.sqrt(1.5 * np.einsum("...ij,...ij->...", dev, dev))
    return p, q


def cap_top_B(par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Height of the cap top, B = (1 + alpha - alpha / cos beta)(d + Pa tan beta), Pa (the q semi-axis of eq. 3.4)."""
    a = _check_alpha(alpha)
    return (1.0 + a - a / np.cos(par.beta)) * par.X


def apex_pressure(par: DPCParameters) -> np.ndarray:
    """Pressure of the shear line's apex on the p axis, p = -d / tan(beta), Pa (tensile, <= 0)."""
    return -par.d / np.tan(par.beta)


def shear_surface_Fs(p, q, par: DPCParameters) -> np.ndarray:
    """Fs = q - d - p tan(beta), Pa (eq. 3.1)."""
    return np.asarray(q, float) - par.d - np.asarray(p, float) * np.tan(par.beta)


def cap_surface_Fc(p, q, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Fc = sqrt((p - Pa)^2 + (R q / (1 + alpha - alpha/cos beta))^2) - R (d + Pa tan beta), Pa (eq. 3.4)."""
    a = _check_alpha(alpha)
    c = 1.0 + a - a / np.cos(par.beta)
    return np.hypot(np.asarray(p, float) - par.Pa, par.R * np.asarray(q, float) / c) - par.R * par.X


def transition_surface_Ft(p, q, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Ft = sqrt((p - Pa)^2 + (q - (1 - alpha/cos beta)(d + Pa tan beta))^2) - alpha (d + Pa tan beta), Pa (eq. 3.5)."""
    a = _check_alpha(alpha)
    qc = (1.0 - a / np.cos(par.beta)) * par.X
    return np.hypot(np.asarray(p, float) - par.Pa, np.asarray(q, float) - qc) - a * par.X


def transition_tangent_point(par: DPCParameters, alpha: float = ALPHA) -> tuple[np.ndarray, np.ndarray]:
    """Point (p_t, q_t) where the transition circle (eq. 3.5) touches the shear line (eq. 3.1), Pa."""
    a = _check_alpha(alpha)
    r = a * par.X
    qc = (1.0 - a / np.cos(par.beta)) * par.X
    return par.Pa - r * np.sin(par.beta), qc + r * np.cos(par.beta)


def region(p, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Active surface for pressure p: SHEAR (0) for p < p_t, TRANSITION (1) for p_t <= p < Pa, CAP (2) for p >= Pa."""
    p = np.asarray(p, float)
    p_t, _ = transition_tangent_point(par, alpha)
    return np.where(p >= par.Pa, CAP, np.where(p >= p_t, TRANSITION, SHEAR)).astype(np.int8)


def yield_function(p, q, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """Composite yield function (Pa): < 0 inside, 0 on the surface, > 0 outside.

    Fs for p < p_t, Fc for p >= Pa; in the transition band p_t <= p < Pa, Ft (eq. 3.5) where q lies above the
    circle's centre height q_c = (1 - alpha/cos beta) X, and below it (where Ft would measure the distance to the far
    side of the small circle and be positive although the point is inside) the continuous extension
    Ft(p, q_c) + (q - q_c) < 0. The three pieces have different scales off the surface (|grad Fs| = 1/cos beta,
    |grad Ft| = 1), so use the value for its sign and zero set, the gradients of the active piece for directions."""
    a = _check_alpha(alpha)
    p, q = np.asarray(p, float), np.asarray(q, float)
    reg = region(p, par, a)
    qc = (1.0 - a / np.cos(par.beta)) * par.X
    ft = np.where(q > qc, transition_surface_Ft(p, q, par, a), np.abs(p - par.Pa) - a * par.X + (q - qc))
    return np.where(reg == CAP, cap_surface_Fc(p, q, par, a),
                    np.where(reg == TRANSITION, ft, shear_surface_Fs(p, q, par)))


def surface_q(p, par: DPCParameters, alpha: float = ALPHA) -> np.ndarray:
    """q on the composite yield surface at pressure p (p_apex <= p <= Pb), Pa: the surface as a function q(p)."""
    a = _check_alpha(alpha)
    p = np.asarray(p, float)
    lo, hi = apex_pressure(par), par.Pb
    bad = (p < lo * (1 + 1e-14)) | (p > hi * (1 + 1e-14)) | ~np.isfinite(p)
    if np.any(bad):
        raise MaterialInputError(f"p = {p[bad].ravel()[0]!r} Pa: surface_q needs -d/tan(beta) <= p <= Pb")
    reg = region(p, par, a)
    c = 1.0 + a - a / np.cos(par.beta)
    qc = (1.0 - a / np.cos(par.beta)) * par.X
    q_cap = (c / par.R) * np.sqrt(np.maximum((par.R * par.X) ** 2 - (p - par.Pa) ** 2, 0.0))
    q_tr = qc + np.sqrt(np.maximum((a * par.X) ** 2 - (p - par.Pa) ** 2, 0.0))
    q_sh = np.maximum(par.d + p * np.tan(par.beta), 0.0)
    return np.where(reg == CAP, q_cap, np.where(reg == TRANSITION, q_tr, q_sh))
