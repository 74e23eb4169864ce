"""Solid finite cylinder (press roll): ρ <= R, |z| <= h (h = width/2) in its frame, axis a (x for the rolls).

Outside: exact distance to the solid, including its flat ends and rim edges,
    q = (min(ρ, R), clamp(z, −h, h)),  d = |(ρ, z) − q|,  n = ((ρ, z) − q)/d.
Inside (centre within the roll): d = −min(R − ρ, h − |z|) (negative: penetration depth to the nearest face) with the
normal of that face, so the particle is pushed out through the nearest face.
"""
import math

from numba import njit

__all__ = ["solid_cylinder_closest"]


@njit(cache=True, inline="always")
def solid_cylinder_closest(R, h, x, y, z):
    """(d, nx, ny, nz) for the point (x, y, z) in the roll frame; d < 0 inside."""
    rho = math.sqrt(x * x + y * y)
    if rho > 0.0:
        ex = x / rho
        ey = y / rho
    else:
        ex = 1.0
        ey = 0.0
    er = rho - R
    az = abs(z)
    ez = az - h
    sz = 1.0 if z >= 0.0 else -1.0
    if er > 0.0 or ez > 0.0:
        er = max(er, 0.0)
        ez = max(ez, 0.0)
        d = math.sqrt(er * er + ez * ez)
        return d, er / d * ex, er / d * ey, ez / d * sz
    if -er <= -ez:
        return er, ex, ey, 0.0
    return ez, 0.0, 0.0, sz
