"""Yield surface of the density-dependent Drucker-Prager Cap as the thesis writes it (section 3.2.4, eqs. 3.1-3.5).

Invariants (eqs. 3.2, 3.3; p is the hydrostatic pressure, positive in compression):

    p = -tr(sigma) / 3,     q = sqrt(3/2 s:s),     s = sigma + p I.

With X = d + Pa tan(beta) and c_alpha = 1 + alpha - alpha / cos(beta) (flow-stress ratio K = 1, so t = q):

    Fs = q - d - p tan(beta)                                                      (eq. 3.1, shear failure line)
    Fc = sqrt((p - Pa)^2 + (R q / c_alpha)^2) - R X                                (eq. 3.4, cap)
    Ft = sqrt((p - Pa)^2 + (q - (1 - alpha / cos beta) X)^2) - alpha X             (eq. 3.5, transition)

The cap is a quarter ellipse centred at (Pa, 0) with semi-axes R X (p) and B = c_alpha X (q), foot at p = Pb. The
transition circle passes through the cap top (Pa, B) with a horizontal tangent and touches the shear line at
(p_t, q_t) = (Pa - alpha X sin beta, (1 - alpha / cos beta) X + alpha X cos beta), so the surface is C1. Regions (by
pressure, as in Abaqus): shear for p < p_t, transition for p_t <= p < Pa, cap for p >= Pa. All F in Pa.
The flow solver's dilatant side (p < Pa) is not Fs/Ft but the ellipse of :mod:`fem.dpc.flow_stress`, because on the flat
shear line every point has the same normal, so the associated flow would be set valued there.
"""

from __future__ import annotations

import numpy as np

from fem.dpc.parameters import DPCParameters
from fem.dpc.table import MaterialInputError

__all__ = ["SHEAR", "TRANSITION", "CAP", "stress_invariants", "shear_surface_Fs", "cap_surface_Fc",
           "transition_surface_Ft", "transition_tangent_point", "apex_pressure", "region", "yield_function",
           "surface_q"]

SHEAR, TRANSITION, CAP = 0, 1, 2


def stress_invariants(sigma) -> tuple[np.ndarray, np.ndarray]:
    """(p, q) of stress tensors ``sigma`` of shape (..., 3, 3), Pa (eqs. 3.2, 3.3; p > 0 in compression)."""
    s = np.asarray(sigma, dtype=float)
    if s.shape[-2:] != (3, 3):
        raise MaterialInputError(f"sigma has shape {s.shape}; expected (..., 3, 3)")
    p = -np.trace(s, axis1=-2, axis2=-1) / 3.0
    dev = s + p[..., None, None] * np.eye(3)
    q = np.sqrt(1.5 * np.einsum("...ij,...ij->...", dev, dev))
    return p, q


def _q_centre(par: DPCParameters) -> np.ndarray:
    """Height of the transition circle's centre, (1 - alpha / cos beta) X, Pa."""
    return (1.0 - par.alpha / np.cos(par.beta)) * par.X


def apex_pressure(par: DPCParameters) -> np.ndarray:
    """Pressure of the shear line's apex on the p axis, p = -d / tan(beta), Pa (tensile, <= 0)."""
    return -par.d / np.tan(par.beta)


def shear_surface_Fs(p, q, par: DPCParameters) -> np.ndarray:
    """Fs = q - d - p tan(beta), Pa (eq. 3.1)."""
    return np.asarray(q, float) - par.d - np.asarray(p, float) * np.tan(par.beta)


def cap_surface_Fc(p, q, par: DPCParameters) -> np.ndarray:
    """Fc = sqrt((p - Pa)^2 + (R q / (1 + alpha - alpha/cos beta))^2) - R (d + Pa tan beta), Pa (eq. 3.4)."""
    c = 1.0 + par.alpha - par.alpha / np.cos(par.beta)
    return np.hypot(np.asarray(p, float) - par.Pa, par.R * np.asarray(q, float) / c) - par.A


def transition_surface_Ft(p, q, par: DPCParameters) -> np.ndarray:
    """Ft = sqrt((p - Pa)^2 + (q - (1 - alpha/cos beta)(d + Pa tan beta))^2) - alpha (d + Pa tan beta), Pa (eq. 3.5)."""
    return np.hypot(np.asarray(p, float) - par.Pa, np.asarray(q, float) - _q_centre(par)) - par.alpha * par.X


def transition_tangent_point(par: DPCParameters) -> tuple[np.ndarray, np.ndarray]:
    """Point (p_t, q_t) where the transition circle (eq. 3.5) touches the shear line (eq. 3.1), Pa."""
    r = par.alpha * par.X
    return par.Pa - r * np.sin(par.beta), _q_centre(par) + r * np.cos(par.beta)


def region(p, par: DPCParameters) -> np.ndarray:
    """Active surface at pressure p: SHEAR (0) for p < p_t, TRANSITION (1) for p_t <= p < Pa, CAP (2) for p >= Pa."""
    p = np.asarray(p, float)
    p_t, _ = transition_tangent_point(par)
    return np.where(p >= par.Pa, CAP, np.where(p >= p_t, TRANSITION, SHEAR)).astype(np.int8)


def yield_function(p, q, par: DPCParameters) -> np.ndarray:
    """Composite yield function (Pa): < 0 inside, 0 on the surface, > 0 outside.

    Fs for p < p_t, Fc for p >= Pa; in the transition band Ft above the circle's centre height q_c, and below it the
    continuous extension |p - Pa| - alpha X + (q - q_c) (Ft would be positive there although the point is inside).
    The pieces have different scales off the surface: use the value for its sign and zero set only."""
    p, q = np.asarray(p, float), np.asarray(q, float)
    reg = region(p, par)
    qc = _q_centre(par)
    ft = np.where(q > qc, transition_surface_Ft(p, q, par), np.abs(p - par.Pa) - par.alpha * par.X + (q - qc))
    return np.where(reg == CAP, cap_surface_Fc(p, q, par),
                    np.where(reg == TRANSITION, ft, shear_surface_Fs(p, q, par)))


def surface_q(p, par: DPCParameters) -> np.ndarray:
    """q on the composite yield surface at pressure p (-d/tan(beta) <= p <= Pb), Pa: the surface as a function q(p)."""
    p = np.asarray(p, float)
    lo, hi = apex_pressure(par), par.Pb
    bad = (p < lo * (1 + 1e-14)) | (p > hi * (1 + 1e-14)) | ~np.isfinite(p)
    if np.any(bad):
        raise MaterialInputError(f"p = {p[bad].ravel()[0]!r} Pa: surface_q needs -d/tan(beta) <= p <= Pb")
    reg = region(p, par)
    q_cap = (par.B / par.A) * np.sqrt(np.maximum(par.A ** 2 - (p - par.Pa) ** 2, 0.0))
    q_tr = _q_centre(par) + np.sqrt(np.maximum((par.alpha * par.X) ** 2 - (p - par.Pa) ** 2, 0.0))
    q_sh = np.maximum(par.d + p * np.tan(par.beta), 0.0)
    return np.where(reg == CAP, q_cap, np.where(reg == TRANSITION, q_tr, q_sh))
