"""Time-derivative coefficients of the density march (fem/flow/solver.py, docs/fem-flow.md "Time").

Variable-step BDF2: with the step h = t_{n+1} − t_n, the previous step h_prev = t_n − t_{n−1} and ω = h / h_prev,

    dρ/dt (t_{n+1}) ≈ (a0 ρ_{n+1} + a1 ρ_n + a2 ρ_{n−1}) / h,
    a0 = (1 + 2ω)/(1 + ω),   a1 = −(1 + ω),   a2 = ω²/(1 + ω),

the derivative at t_{n+1} of the quadratic through the three levels (exact for quadratics in t; a0 + a1 + a2 = 0;
3/2, −2, 1/2 at ω = 1).  Backward Euler is a0 = 1, a1 = −1, a2 = 0: the first step, a step without history, and the
scheme "euler".  Above ω = 1 + √2 variable-step BDF2 is not zero-stable (Grigorieff 1983); such a step (a step
after several halvings, see ``NipFlow.step``) is taken by backward Euler instead.
"""
from __future__ import annotations

import math

__all__ = ["bdf2_coefficients", "EULER", "OMEGA_MAX", "extrapolation_factor", "oscillation_amplification"]

#: backward Euler (a0, a1, a2)
EULER = (1.0, -1.0, 0.0)

#: largest step ratio h / h_prev taken by BDF2 (zero-stability bound of variable-step BDF2)
OMEGA_MAX = 1.0 + math.sqrt(2.0)


def bdf2_coefficients(h: float, h_prev: float | None) -> tuple[float, float, float]:
    """(a0, a1, a2) of dρ/dt ≈ (a0 ρ_{n+1} + a1 ρ_n + a2 ρ_{n−1}) / h (module docstring); backward Euler when
    there is no previous step (``h_prev`` None or ≤ 0) or the step ratio exceeds ``OMEGA_MAX``."""
    if h_prev is None or not h_prev > 0 or not h > 0:
        return EULER
    w = h / h_prev
    if w > OMEGA_MAX:
        return EULER
    return (1.0 + 2.0 * w) / (1.0 + w), -(1.0 + w), w * w / (1.0 + w)


def extrapolation_factor(h: float, h_prev: float | None) -> float:
    """ω = h / h_prev of the linear extrapolation u* = u_n + ω (u_n − u_{n−1}) to t_{n+1} (second order); 0 (u* = u_n)
    where ``bdf2_coefficients`` falls back to backward Euler."""
    if h_prev is None or not h_prev > 0 or not h > 0 or h / h_prev > OMEGA_MAX:
        return 0.0
    return h / h_prev


def oscillation_amplification(steps_per_period: int, scheme: str = "bdf2") -> float:
    """|amplification|^N over one period of N constant steps for the pure oscillation y' = iΩy (ΩΔt = 2π/N): the
    damping per period a scheme applies to a signal it carries.  Backward Euler: |1/(1 − iΩΔt)|^N; BDF2: the
    principal root ξ of (a0 − iΩΔt) ξ² + a1 ξ + a2 = 0 (a = 3/2, −2, 1/2), |ξ|^N."""
    import numpy as np
    n = int(steps_per_period)
    z = 2j * np.pi / n
    if scheme == "euler":
        return float(abs(1.0 / (1.0 - z)) ** n)
    a0, a1, a2 = bdf2_coefficients(1.0, 1.0)
    roots = np.roots([a0 - z, a1, a2])
    xi = roots[np.argmin(np.abs(roots - np.exp(z)))]
    return float(abs(xi) ** n)
