"""Cylinder with a window: the casing under the hopper (a static cylinder sector), exact distance.

Wall frame (u, v, a) with φ measured from u towards v: the surface ρ = R, z0 <= z <= z1 without the open sector
φ_a < φ < φ_b (0 <= φ_a < φ_b <= π: the hopper opening on the +v side). For a point (ρ, φ, z):

* φ outside the window: the nearest surface point lies in the point's own meridian, q = (R, φ, clamp(z, z0, z1))
  (nearest point of the full cylinder, which belongs to the sector);
* φ inside the window: |p − q|² = ρ² + R² − 2 ρ R cos(φ − φ') + (z − z')² is smallest at the window edge φ' ∈
  {φ_a, φ_b} closest in angle, q = (R, φ', clamp(z, z0, z1)).

d = |p − q| (m), n = (p − q)/d (from the wall to the point); two-sided thin shell (the inward normal −e_ρ is used
when the point lies exactly on the surface). The scene runs this wall as dem.walls' cylinder sector
(``add_cylinder(..., phi_range=...)``); :func:`window_closest` is the independent reference it is tested against.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from dem.walls.frames import frame_from_axis

__all__ = ["window_closest", "triangulate_window", "window_par"]


@njit(cache=True, inline="always")
def window_closest(R, z0, z1, pa, pb, x, y, z):
    """(d, nx, ny, nz) of the point (x, y, z) in the wall frame."""
    rho = math.sqrt(x * x + y * y)
    phi = math.atan2(y, x) if rho > 0.0 else -0.5 * math.pi
    if pa < phi < pb:
        phi = pa if (phi - pa) <= (pb - phi) else pb
    qx = R * math.cos(phi)
    qy = R * math.sin(phi)
    qz = min(max(z, z0), z1)
    ex = x - qx
    ey = y - qy
    ez = z - qz
    d = math.sqrt(ex * ex + ey * ey + ez * ez)
    if d == 0.0:
        return 0.0, -math.cos(phi), -math.sin(phi), 0.0
    return d, ex / d, ey / d, ez / d


def window_par(params) -> list:
    """Compiled parameters [R, z0, z1, φ_a, φ_b] from the Part params."""
    pa, pb = float(params["phi_a"]), float(params["phi_b"])
    if not 0.0 <= pa < pb <= math.pi:
        raise ValueError(f"window cylinder: phi_a = {pa!r}, phi_b = {pb!r}; need 0 <= phi_a < phi_b <= pi")
    return [float(params["radius"]), float(params["z_min"]), float(params["z_max"]), pa, pb]


def triangulate_window(params, resolution):
    """(vertices, faces) of the window cylinder (m), edges no longer than ``resolution``."""
    R, z0, z1, pa, pb = window_par(params)
    u, v, a = frame_from_axis(params["axis_dir"], np.array([1.0, 0.0, 0.0]))
    o = np.asarray(params["axis_point"], float)
    span = 2 * math.pi - (pb - pa)
    nphi = max(8, int(math.ceil(span * R / resolution)))
    nz = max(1, int(math.ceil((z1 - z0) / resolution)))
    phi = np.linspace(pb, pa + 2 * math.pi, nphi + 1)
    zz = np.linspace(z0, z1, nz + 1)
    P = (o + R * np.cos(phi)[:, None, None] * u + R * np.sin(phi)[:, None, None] * v
         + zz[None, :, None] * a)
    idx = np.arange((nphi + 1) * (nz + 1)).reshape(nphi + 1, nz + 1)
    a0, b0, c0, d0 = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    F = np.concatenate([np.stack([a0, b0, c0], 1), np.stack([a0, c0, d0], 1)])
    return P.reshape(-1, 3), F.astype(np.int64)
