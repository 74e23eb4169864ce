"""What the powder in the FEM domain should weigh: two 1-D estimates for a given feed (docs/fem-flow.md, "Checks").

Roll angle θ(z) = arcsin((z4 − z)/R), domain height H(z) = 2 h(z), width w_R, mass-balance ribbon density ρ_gap.

No slip (the powder moves with the roll surface, u_z = ω_R R cos θ, from wherever it has to be denser than the
feed on):    ρ_ns(z) = max(ρ_in, ρ_gap δ_min / (H(z) cos θ)).

Johanson (1965, fem/johanson.py): no slip below the nip angle α (J2's mass balance, ρ_J = ρ_α g(α)/g(θ),
ρ_α = ρ_gap g(0)/g(α), g(θ) = (1 + S/D − cos θ) cos θ), and the slip region above it at the nip-angle density ρ_α
(Johanson's slip region does not compact): ρ_J(z) = max(ρ_α, ρ_α g(α)/g(θ)) for θ ≤ α, ρ_α for θ > α.

Each mass is M = ∫ ρ(z) H(z) w_R dz over the domain (relative density × m³), next to the cold start ρ_in everywhere.
"""
from __future__ import annotations

import numpy as np

__all__ = ["domain_mass_estimates"]


def _theta(geo, z):
    return np.arcsin(np.clip((geo.z_gap - np.asarray(z, float)) / geo.radius, 0.0, 1.0))


def domain_mass_estimates(geo, rho_gap: float, rho_in: float, johanson_alpha: float | None = None,
                          n: int = 2001) -> dict:
    """The no-slip and Johanson masses of the domain ``geo`` (NipGeometry) for the ribbon density ``rho_gap``
    (relative density × m³), with the cold-start mass; ``johanson_alpha`` [rad] the nip angle (None: no Johanson
    estimate)."""
    z = np.linspace(geo.z_in, geo.z_gap, n)
    H = 2.0 * np.asarray(geo.half_height(z), float)
    area = H * geo.w_roll
    th = _theta(geo, z)
    rho_ns = np.maximum(rho_in, rho_gap * geo.gap / (H * np.cos(th)))
    out = {"cold_start": float(np.trapezoid(rho_in * area, z)), "no_slip": float(np.trapezoid(rho_ns * area, z)),
           "rho_gap": float(rho_gap)}
    if johanson_alpha is not None:
        s = geo.gap / geo.d_roll
        g = lambda t: (1.0 + s - np.cos(t)) * np.cos(t)  # noqa: E731
        rho_a = rho_gap * g(0.0) / g(johanson_alpha)
        rho_j = np.where(th <= johanson_alpha, rho_a * g(johanson_alpha) / g(th), rho_a)
        out.update(johanson=float(np.trapezoid(rho_j * area, z)), johanson_nip_angle_deg=float(np.degrees(
            johanson_alpha)), johanson_rho_alpha=float(rho_a))
    return out
