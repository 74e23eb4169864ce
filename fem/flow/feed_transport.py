"""The feed carried from the CG plane to an FEM inlet inside the rolls (docs/fem-flow.md, "Inlet plane").

The CG field is measured on the plane z_cg (the thesis' z1, thesis 3.3.2); the FEM inlet may lie downstream at
z_in, on the rolls at the roll angle θ_in. In between, the powder of a roll press's feed zone moves at its inlet
density without compaction (Johanson's slip region), as a plug that follows the narrowing section: every
streamline keeps its relative height η = y/h(z) and the flux it carries, and arrives after the plug's transit time:

    u_in(x, η h_in, t) = (A_cg / A_in) · u_cg(x, η h_cg, t − τ),      τ = ∫_{z_cg}^{z_in} A(z) dz / Q̄

h: the domain's half-height, A = 2 h w_R its section, Q̄ = ⟨∫ u_cg,z dA⟩ the time-mean volume rate through the CG
plane (m³/s). The mean flux and the pattern's shape across the section are those of the CG field; its phase is
moved by ω_S τ. The velocity is scaled as a vector (its direction is kept). Units: m, s, m/s.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["FeedTransport", "carried_inlet", "section_grid", "section_rate"]


@dataclass(frozen=True)
class FeedTransport:
    """The map from the CG plane to the FEM inlet plane."""
    z_cg: float            # m, the CG plane
    z_in: float            # m, the FEM inlet plane (z_in ≥ z_cg)
    h_cg: float            # m, half-height of the domain at z_cg
    h_in: float            # m, half-height at z_in
    area_ratio: float      # A_cg / A_in
    transit_s: float       # s, τ
    volume_rate: float     # m³/s, Q̄

    def as_dict(self) -> dict:
        return {"z_cg_m": self.z_cg, "z_in_m": self.z_in, "half_height_cg_m": self.h_cg,
                "half_height_in_m": self.h_in, "area_ratio": self.area_ratio, "transit_s": self.transit_s,
                "volume_rate_m3_s": self.volume_rate}


def section_grid(geo, z: float, n: int = 41, period: float = 1.0, n_t: int = 24):
    """The midpoint rule over the section |x| ≤ w_R/2, |y| ≤ h(z) and one period: points (n², 3), the area of
    each cell [m²] and the n_t phase times [s]."""
    h = float(geo.half_height(z))
    xs = ((np.arange(n) + 0.5) / n - 0.5) * geo.w_roll
    ys = ((np.arange(n) + 0.5) / n - 0.5) * 2 * h
    X, Y = np.meshgrid(xs, ys, indexing="xy")
    pts = np.column_stack([X.ravel(), Y.ravel(), np.full(X.size, z)])
    return pts, geo.w_roll * 2 * h / (n * n), (np.arange(n_t) + 0.5) / n_t * period


def section_rate(inlet, geo, z: float, period: float, n: int = 41, n_t: int = 24) -> float:
    """Time-mean ∫ u_z dA of ``inlet(points (k, 3), t)`` over the section at z [m³/s] (:func:`section_grid`)."""
    pts, dA, times = section_grid(geo, z, n, period, n_t)
    return float(np.mean([np.sum(np.asarray(inlet(pts, t), float)[:, 2]) * dA for t in times]))


def carried_inlet(inlet, geo, z_cg: float, period: float):
    """``inlet`` (a callable on the CG plane) carried to the FEM inlet plane ``geo.z_in``; returns the new callable
    and its :class:`FeedTransport`. With z_in = z_cg the callable is returned unchanged (τ = 0)."""
    z_in = float(geo.z_in)
    if z_in < z_cg - 1e-12:
        raise ValueError(f"the FEM inlet z_in = {z_in} m lies upstream of the CG plane z_cg = {z_cg} m")
    h_cg, h_in = float(geo.half_height(z_cg)), float(geo.half_height(z_in))
    q = section_rate(inlet, geo, z_cg, period)
    if not q > 0:
        raise ValueError(f"the feed through the CG plane z = {z_cg} m is {q:.4g} m^3/s: it must flow along +z")
    zz = np.linspace(z_cg, z_in, 401)
    vol = float(np.trapezoid(2.0 * geo.half_height(zz) * geo.w_roll, zz))
    tr = FeedTransport(z_cg=z_cg, z_in=z_in, h_cg=h_cg, h_in=h_in, area_ratio=h_cg / h_in, transit_s=vol / q,
                       volume_rate=q)
    if z_in - z_cg < 1e-12:
        return inlet, tr

    def carried(points, t):
        p = np.array(points, float, copy=True).reshape(-1, 3)
        p[:, 1] *= h_cg / h_in
        p[:, 2] = z_cg
        return tr.area_ratio * np.asarray(inlet(p, t - tr.transit_s), float).reshape(-1, 3)

    return carried, tr
